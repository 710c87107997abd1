// The live loop end to end over loopback: a
// simulated robot in this process (robot/sim_robot.h, ports the OS picks),
// `autocal live` against it as a user runs it. A fast, small rig — eight
// configurations at two head poses, seven free parameters — so that the loop
// runs on every CI; every wait is bounded, and nothing passes or fails on
// the machine's speed alone: the loop's own clock is the robot's, and the
// simulated robot's clock waits for its renders on a loaded host.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "robot/client.h"
#include "robot/sim_robot.h"
#include "config/experiment.h"
#include "tests/common/cli.h"
#include "tests/common/text.h"
#include "tests/common/live_rig.h"

namespace {

using autocal::testing::Slurp;

namespace fs = std::filesystem;
using autocal::testing::Outcome;

// The config with a truth that differs from the nominal rig only in the free
// parameters: the model then fits to the tracker's noise (a few hundredths of
// a pixel), not to the errors of the parameters it holds fixed.
std::string ExactlyModelled(std::string config) {
  const std::string probe = (fs::temp_directory_path() / ("autocal_probe_" + std::to_string(::getpid()) + ".yaml")).string();
  std::ofstream(probe) << config;
  autocal::config::Experiment e;
  autocal::config::InputError error;
  if (!autocal::config::LoadExperiment(probe, &e, &error)) throw std::runtime_error(error.Format());
  fs::remove(probe);
  std::string out;
  std::stringstream in(config);
  const std::regex truth_line(R"(^      ((arm|head|left|right)\.[a-z0-9_]+(\.[a-z_]+)?): .*$)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, truth_line)) {
      const int p = e.rig.params.Find(m[1].str());
      if (p >= 0 && !e.rig.params[p].free) continue;
    }
    out += line + "\n";
  }
  return out;
}

class Live : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = autocal::testing::ScratchDir("autocal_live");
  }
  void TearDown() override {
    if (robot_) {
      robot_->Stop();
      std::printf("simulated robot: %.2f s of its own, of which its clock waited %.2f s for the renders\n",
                  robot_->Elapsed(), robot_->Held());
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // Starts the simulated robot of `config` and returns the arguments that
  // point `autocal live` at it.
  std::string Start(const std::string& config, const std::string& out = "out") {
    const std::string path = (dir_ / "live.yaml").string();
    std::ofstream(path) << config;
    return "'" + path + "'" + autocal::testing::StartSimRobot(path, &robot_) + " --out '" + (dir_ / out).string() + "'";
  }
  Outcome RunLive(const std::string& args) {
    return autocal::testing::RunCommand("timeout 300 '" + std::string(AUTOCAL_BINARY) + "' live " + args);
  }
  // What `autocal live` measured: how far the robot's clock runs ahead of the host's (s).
  static double ClockAhead(const std::string& output) {
    std::smatch m;
    if (!std::regex_search(output, m, std::regex("its clock runs ([0-9.]+) (ms|s|h) (ahead of|behind)"))) {
      ADD_FAILURE() << "no clock offset in\n" << output;
      return 0;
    }
    const double scale = m[2] == "ms" ? 1e-3 : m[2] == "s" ? 1 : 3600;
    return std::stod(m[1].str()) * scale * (m[3] == "behind" ? -1 : 1);
  }
  int SampleRows() const {
    std::ifstream in(dir_ / "out" / "samples.csv");
    int rows = -1;  // the header
    for (std::string line; std::getline(in, line);) rows += !line.empty() && line[0] != '#';
    return rows;
  }
  // `autocal live CONFIG --robot ros:/// --out DIR/OUT LIVE_ARGS` against
  // `autocal sim-robot CONFIG --ros SIM_ARGS`, two processes in a network
  // namespace of their own beside a real roscore (tests/ros/live_pair.sh).
  Outcome RunRosLive(const std::string& config, const std::string& sim_args, const std::string& live_args,
                     const std::string& out = "out") {
    const std::string path = (dir_ / "live.yaml").string();
    std::ofstream(path) << config;
    const std::string ros = std::string(AUTOCAL_SOURCE_DIR) + "/tests/ros/";
    Outcome o = autocal::testing::RunCommand(
        "timeout 300 unshare -n " + ros + "with_roscore.sh '" + dir_.string() + "' " + ros + "live_pair.sh '" +
        AUTOCAL_BINARY + "' '" + path + "' '" + sim_args + "' --out '" + (dir_ / out).string() + "' " + live_args);
    sim_robot_log_ = Slurp(dir_ / "ros" / "sim_robot.log");
    o.output += "\n(sim-robot --ros said:)\n" + sim_robot_log_ +
                "\n(needs roscore and unshare -n: ./dev.sh test installs the packages)";
    return o;
  }
  // Where the simulated robot's clock began (its log says), on that clock.
  double SimStart() const {
    std::smatch m;
    if (!std::regex_search(sim_robot_log_, m, std::regex("its clock read ([0-9.]+) s at the simulation's start"))) {
      ADD_FAILURE() << "no start in\n" << sim_robot_log_;
      return 0;
    }
    return std::stod(m[1].str());
  }
  // The t column of OUT/samples.csv, a value per sample (host clock, s).
  std::vector<double> SampleTimes(const std::string& out = "out") const {
    std::ifstream csv(dir_ / out / "samples.csv");
    std::string header;
    std::getline(csv, header);
    int t_column = 0, k = 0;
    std::stringstream h(header);
    for (std::string name; std::getline(h, name, ','); ++k)
      if (name == "t") t_column = k;
    std::vector<double> times;
    for (std::string line; std::getline(csv, line);) {
      std::stringstream row(line);
      std::string field;
      for (int c = 0; c <= t_column; ++c) std::getline(row, field, ',');
      times.push_back(std::stod(field));
    }
    return times;
  }
  fs::path dir_;
  std::unique_ptr<autocal::robot::SimRobot> robot_;
  std::string sim_robot_log_;
};

TEST_F(Live, ALoopbackRunCalibratesAndPublishesThroughTheStagesOfRun) {
  const Outcome o = RunLive(Start(ExactlyModelled(autocal::testing::SmallLiveConfig(""))));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("8 settled configurations in the joint log"), std::string::npos) << o.output;
  // The 13 ms clock offset, estimated from pings (to a few hundredths of a
  // ms), less what the simulation's clock had waited for its renders by then
  // on a loaded host (none on an idle one).
  const double ahead = ClockAhead(o.output) * 1000;
  EXPECT_LE(ahead, 13.0 + 0.2) << o.output;
  EXPECT_GE(ahead, 13.0 - robot_->Held() * 1000 - 0.2) << o.output;
  EXPECT_NE(o.output.find("max_configurations reached after 8 configurations"), std::string::npos) << o.output;
  // Every configuration a sample, on a loaded host too: the simulation's
  // clock waits for its renders, and the loop for the robot's clock.
  EXPECT_EQ(SampleRows(), 8) << o.output;
  // The status line after each sample, then what run prints.
  EXPECT_NE(o.output.find("live: sample 8"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("status: converged"), std::string::npos) << o.output;
  // No estimate of what is left once nothing is: the eighth configuration's
  // line says so instead of "about 0 s to go".
  EXPECT_EQ(o.output.find("about 0 s to go"), std::string::npos) << o.output;
  // The report says it is the live loop's, and shows its detections.
  const std::string html = Slurp(dir_ / "out" / "report.html");
  EXPECT_NE(html.find("<title>autocal live: "), std::string::npos);
  EXPECT_NE(html.find("<h2>Detections</h2>"), std::string::npos);
  const std::smatch m = [&] {
    std::smatch s;
    std::regex_search(o.output, s, std::regex("every free parameter within ([0-9.]+) std"));
    return s;
  }();
  ASSERT_FALSE(m.empty()) << o.output;
  std::printf("live loopback: every free parameter within %s std of the truth\n", m[1].str().c_str());
  // 4 std, not 3: of seven normal errors one passes 3 std in 2 % of runs;
  // a broken loop (a wrong clock offset, a sample from a moving arm) is off
  // by tens of std.
  EXPECT_LT(std::stod(m[1].str()), 4.0) << o.output;
  EXPECT_NE(Slurp(dir_ / "out" / "result.yaml").find("usable: true"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.html"));
}

// tracker.motion live: sim-robot's cameras stamp each frame with its
// exposure on the robot's clock, so the frames of the moving arm are placed
// where they were exposed and calibrate with the settled ones. Timed when
// the host grabbed them instead they fitted to 1.76 px RMS.
TEST_F(Live, TheMovingArmsFramesCalibrateLiveFromCamerasThatStampTheirExposure) {
  const Outcome o = RunLive(Start(ExactlyModelled(autocal::testing::SmallLiveConfig("tracker:\n  motion: {enabled: true}\n"))));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("moving arm: ([0-9]+) samples from"))) << o.output;
  // 145–147 of them, on an idle host and beside three busy loops alike (the
  // simulation's clock waits for its renders; the frames' phase along each
  // move varies from run to run).
  const int moving = std::stoi(m[1].str());
  EXPECT_GE(moving, 120) << o.output;
  EXPECT_NE(o.output.find(std::to_string(moving) + " from the moving arm"), std::string::npos) << o.output;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("([0-9]+) settled configurations in the joint log, ([0-9]+) dropped")))
      << o.output;
  EXPECT_EQ(SampleRows(), moving + std::stoi(m[1].str()) - std::stoi(m[2].str())) << o.output;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("fit: RMS ([0-9.e-]+) px")))
      << o.output;
  std::printf("live loopback with the moving arm: %d samples from it, fit RMS %s px\n", moving, m[1].str().c_str());
  // 0.074–0.092 px in four runs (idle and three at once), 0.146 px once
  // in CI; frames timed when the host grabbed them fit to 1.76 px.
  EXPECT_LT(std::stod(m[1].str()), 0.4) << o.output;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("every free parameter within ([0-9.]+) std"))) << o.output;
  std::printf("live loopback with the moving arm: every free parameter within %s std of the truth\n", m[1].str().c_str());
  // Their errors are biased along each move a little beyond their std
  // (docs/TRACKER.md), so 6 std; frames placed at the wrong time are off by
  // tens.
  EXPECT_LT(std::stod(m[1].str()), 6.0) << o.output;
}

// Cameras without exposure stamps: the loop says the moving arm's frames
// were not used, and calibrates from the settled configurations.
TEST_F(Live, CamerasWithoutExposureStampsGiveSettledSamplesOnly) {
  const Outcome o =
      RunLive(Start(ExactlyModelled(autocal::testing::SmallLiveConfig("  stamp_exposure: false\ntracker:\n  motion: {enabled: true}\n"))));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("frames not used: the camera does not stamp its frames with their exposure time"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(o.output.find("from the moving arm"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("status: converged"), std::string::npos) << o.output;
}

// A 2 s camera outage, a 1 s gap in the joint stream, a refused move: the
// loop finishes, every sample it reported is in samples.csv, none comes from
// the outage, and a second run resumes from them.
TEST_F(Live, FaultsAreSurvivedAndARestartResumes) {
  const std::string args = Start(autocal::testing::SmallLiveConfig(R"(  faults:
    - {kind: camera_outage, camera: right, at: 5, duration: 2}
    - {kind: joint_gap, at: 10, duration: 1}
    - {kind: refuse_move, move: 3}
)"));
  const Outcome o = RunLive(args + " --max-configurations 6");
  ASSERT_TRUE(o.exit_code == 0 || o.exit_code == 1) << o.output;  // six samples may not calibrate all seven
  EXPECT_NE(o.output.find("refused (refused (simulated fault refuse_move))"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the right camera"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("after 6 configurations (1 skipped)"), std::string::npos) << o.output;
  int reported = 0;
  for (size_t at = o.output.find("live: sample "); at != std::string::npos; at = o.output.find("live: sample ", at + 1))
    ++reported;
  EXPECT_EQ(SampleRows(), reported) << o.output;
  // No sample from the outage, 5–7 s of the simulation's clock. The samples'
  // t is the robot's clock less the offset `live` measured.
  const double to_robot = ClockAhead(o.output);
  for (const double sample_t : SampleTimes()) {
    const double t = sample_t + to_robot - robot_->RobotTime(0);
    EXPECT_FALSE(t > 5.0 && t < 7.0) << "a sample at " << t << " s, in the right camera's outage";
  }
  // Again, to eight configurations: it starts from the samples it has.
  const int before = SampleRows();
  const Outcome again = RunLive(args + " --max-configurations 3");
  ASSERT_TRUE(again.exit_code == 0 || again.exit_code == 1) << again.output;
  EXPECT_NE(again.output.find("resuming from the " + std::to_string(before) + " samples"), std::string::npos)
      << again.output;
  EXPECT_GE(SampleRows(), before);
}

// --watch against a calibration of the same rig, on a robot whose left
// camera's pan offset moves by 0.3° five seconds into its run: the drift is
// raised, put down to that camera's pan link (head.2), and the samples after it
// recalibrate the rig to the moved offset.
TEST_F(Live, WatchingNamesABumpedCameraAndRecalibrates) {
  const Outcome first = RunLive(Start(ExactlyModelled(autocal::testing::SmallLiveConfig(""))));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const fs::path watched = dir_ / "watched.yaml";
  fs::copy_file(dir_ / "out" / "result.yaml", watched);
  constexpr double kBump = 0.3 * M_PI / 180;
  std::string config = autocal::testing::SmallLiveConfig("  faults:\n    - {kind: bump, parameter: head.2.theta_off, delta: " +
                                   std::to_string(kBump) + ", at: 5}\n");
  config.replace(config.find("  stop: {"), 0, "  watch: {explain_samples: 2, recalibrate_after: 6}\n");
  const Outcome o = RunLive(Start(ExactlyModelled(config), "watch") + " --watch '" + watched.string() + "' --max-configurations 16");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  // It says at the start what it tests and when it ends, and each χ² with its threshold.
  EXPECT_NE(o.output.find("is tested against"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("The watch ends after 16 configurations"), std::string::npos) << o.output;
  EXPECT_TRUE(std::regex_search(o.output, std::regex("χ² [0-9.e+]+ (≤|>) [0-9.]+"))) << o.output;
  EXPECT_NE(o.output.find("live: DRIFT at"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the drift is best explained by head.2"), std::string::npos) << o.output;
  ASSERT_NE(o.output.find("live: recalibrated on the 6 samples after the drift"), std::string::npos) << o.output;
  // The new result has the moved offset back within 3 std.
  const YAML::Node before = YAML::LoadFile(watched.string())["parameters"]["head.2.theta_off"];
  const YAML::Node after = YAML::LoadFile((dir_ / "watch" / "result.yaml").string())["parameters"]["head.2.theta_off"];
  const double moved = after["value"].as<double>() - before["value"].as<double>();
  const double std_dev = std::hypot(after["std"].as<double>(), before["std"].as<double>());
  EXPECT_LT(std::abs(moved - kBump), 3 * std_dev) << "moved " << moved << " for a bump of " << kBump;
}

// The same loop through ROS: `autocal sim-robot --ros` publishes the
// simulated rig's joint states and camera images and takes its moves as
// JointTrajectory messages, and `autocal live --robot ros:///` calibrates
// it. Both transports run to the same tip target, 4 µm, which the small
// rig reaches once σ̂ counts as known (15 samples: about 2.5 µm there). At
// a target of 2.5 µm, on the curve's flat part, σ̂'s own scatter decided:
// 17 configurations through ROS and once 25 over TCP.
TEST_F(Live, ARosRobotCalibratesAsTheTcpOneDoes) {
  std::string config = ExactlyModelled(autocal::testing::SmallLiveConfig(""));
  config = std::regex_replace(config, std::regex("stop: \\{tip_std: 0, max_configurations: 8"),
                              "stop: {tip_std: 4e-6, max_configurations: 30");
  auto configurations = [](const std::string& output) {
    std::smatch m;
    if (!std::regex_search(output, m, std::regex("reached its target after ([0-9]+) configurations")))
      return -1;
    return std::stoi(m[1].str());
  };
  auto within = [](const std::string& output) {
    std::smatch m;
    return std::regex_search(output, m, std::regex("every free parameter within ([0-9.]+) std")) ? std::stod(m[1].str())
                                                                                                 : INFINITY;
  };
  const Outcome tcp = RunLive(Start(config, "tcp"));
  ASSERT_EQ(tcp.exit_code, 0) << tcp.output;
  robot_->Stop();
  robot_.reset();
  const Outcome ros = RunRosLive(config, "", "");
  ASSERT_EQ(ros.exit_code, 0) << ros.output;
  const int over_tcp = configurations(tcp.output), over_ros = configurations(ros.output);
  std::printf("live through ROS: the tip target after %d configurations (over TCP %d); every free parameter within "
              "%.2f std (over TCP %.2f)\n", over_ros, over_tcp, within(ros.output), within(tcp.output));
  ASSERT_GT(over_tcp, 0) << tcp.output;
  ASSERT_GT(over_ros, 0) << ros.output;
  EXPECT_LE(std::abs(over_ros - over_tcp), 0.2 * over_tcp) << ros.output;
  // 4 std as over TCP (of seven normal errors one passes 3 std in 2 % of runs).
  EXPECT_LT(within(ros.output), 4.0) << ros.output;
  // ROS time is the shared clock: the robot's stamps against this host's
  // arrival times give the simulated robot's 13 ms, less its delivery.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(ros.output, m, std::regex("its clock runs ([0-9.]+) ms ahead"))) << ros.output;
  EXPECT_NEAR(std::stod(m[1].str()), 13.0, 1.0) << ros.output;
  EXPECT_NE(Slurp(dir_ / "out" / "result.yaml").find("usable: true"), std::string::npos);
}

// Faults through ROS: the right camera's topic stops for 2 s, the joint
// states for 1 s, and a move is refused (which a JointTrajectory topic
// cannot say: it is not reached within move_timeout). Every sample `live`
// reported is in samples.csv, none comes from inside the outages, and a
// second run resumes from them.
TEST_F(Live, ThroughRosFaultsAreSurvivedAndARestartResumes) {
  std::string config = autocal::testing::SmallLiveConfig(R"(  faults:
    - {kind: camera_outage, camera: right, at: 5, duration: 2}
    - {kind: joint_gap, at: 10, duration: 1}
    - {kind: refuse_move, move: 3}
)");
  config.replace(config.find("  dwell: 0.4\n"), 0, "  move_timeout: 6\n");
  const Outcome o = RunRosLive(config, "", "--max-configurations 6");
  ASSERT_TRUE(o.exit_code == 0 || o.exit_code == 1) << o.output;  // six samples may not calibrate all seven
  EXPECT_NE(o.output.find("not reached within 6 s; that configuration is skipped"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the right camera"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("after 6 configurations (1 skipped)"), std::string::npos) << o.output;
  int reported = 0;
  for (size_t at = o.output.find("live: sample "); at != std::string::npos; at = o.output.find("live: sample ", at + 1))
    ++reported;
  EXPECT_EQ(SampleRows(), reported) << o.output;
  EXPECT_GE(reported, 5) << o.output;
  // The samples' t is the robot's clock (the stamps) less the offset `live`
  // measured; the faults' times count from the simulation's start.
  const double to_robot = ClockAhead(o.output), start = SimStart();
  for (const double sample_t : SampleTimes()) {
    const double t = sample_t + to_robot - start;
    EXPECT_FALSE(t > 5.0 && t < 7.0) << "a sample at " << t << " s, in the right camera's outage";
    EXPECT_FALSE(t > 10.0 && t < 11.0) << "a sample at " << t << " s, in the joint states' gap";
  }
  const int before = SampleRows();
  const Outcome again = RunRosLive(config, "", "--max-configurations 3");
  ASSERT_TRUE(again.exit_code == 0 || again.exit_code == 1) << again.output;
  EXPECT_NE(again.output.find("resuming from the " + std::to_string(before) + " samples"), std::string::npos)
      << again.output;
  EXPECT_GT(SampleRows(), before) << again.output;
}

// Clocks through ROS: the cameras' stamps are 8 ms after their exposures'
// middles (a driver that stamps at readout), and the frames of the moving
// arm, paired with the joint states by stamp, give each camera's clock
// offset in the final solve (solver.time_offset).
TEST_F(Live, ThroughRosTheMovingArmsFramesCalibrateTheCamerasStampDelay) {
  std::string config = ExactlyModelled(autocal::testing::SmallLiveConfig("tracker:\n  motion: {enabled: true}\n"));
  config.replace(config.find("solver:\n") + 8, 0, "  time_offset: {free: true, start: 0}\n");
  const Outcome o = RunRosLive(config, "--stamp-delay 0.008", "");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("moving arm: ([0-9]+) samples from"))) << o.output;
  EXPECT_GE(std::stoi(m[1].str()), 100) << o.output;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("fit: RMS ([0-9.e-]+) px"))) << o.output;
  EXPECT_LT(std::stod(m[1].str()), 0.4) << o.output;  // as over TCP; mistimed frames fit to pixels
  // Joint-log clock minus camera clock: the robot's 13 ms less the 8 ms the
  // stamps lag (the config's truth knows nothing of the delay). 0.11 ms off
  // in a first run (the moving arm's samples are biased a little along each
  // move, docs/TRACKER.md); uncalibrated, it would be 8 ms.
  const YAML::Node p = YAML::LoadFile((dir_ / "out" / "result.yaml").string())["parameters"];
  for (const char* name : {"left.time_offset", "right.time_offset"}) {
    const double offset = p[name]["value"].as<double>();
    std::printf("live through ROS, stamps 8 ms late: %s %.3f ms (13 − 8 = 5 ms)\n", name, offset * 1000);
    EXPECT_NEAR(offset, 0.005, 0.0005) << name << "\n" << o.output;
  }
}

// --watch through ROS, as over TCP: the left camera's pan offset moves by
// 0.3° five seconds into the robot's run; the drift is raised within five
// configurations and put down to that camera's pan link (head.2).
TEST_F(Live, ThroughRosWatchingNamesABumpedCamera) {
  const Outcome first = RunRosLive(ExactlyModelled(autocal::testing::SmallLiveConfig("")), "", "");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const fs::path watched = dir_ / "watched.yaml";
  fs::copy_file(dir_ / "out" / "result.yaml", watched);
  std::string config = autocal::testing::SmallLiveConfig(
      "  faults:\n    - {kind: bump, parameter: head.2.theta_off, delta: " + std::to_string(0.3 * M_PI / 180) +
      ", at: 5}\n");
  config.replace(config.find("  stop: {"), 0, "  watch: {explain_samples: 2, recalibrate_after: 6}\n");
  const Outcome o =
      RunRosLive(ExactlyModelled(config), "", "--watch '" + watched.string() + "' --max-configurations 12", "watch");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("live: DRIFT at"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the drift is best explained by head.2"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("live: recalibrated on the 6 samples after the drift"), std::string::npos) << o.output;
  // The first alarm, counted in samples (one a configuration) from the
  // first sample after the bump (5 s of the simulation's clock).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("live: sample ([0-9]+) [^\n]* ALARM"))) << o.output;
  const int alarm = std::stoi(m[1].str());
  const double to_robot = ClockAhead(o.output), start = SimStart();
  int before = 0;
  for (const double t : SampleTimes("watch")) before += t + to_robot - start < 5.0;
  std::printf("live through ROS: the 0.3° bump raised at the %d. sample after it\n", alarm - before);
  EXPECT_GT(alarm, before) << "an alarm before the bump\n" << o.output;
  EXPECT_LE(alarm - before, 5) << o.output;
}

// What a ROS user gets wrong, each said in one sentence that names the
// topic or the joint and the key that fixes it (exit 2): no robot
// publishing, joint states whose names are not the rig's, and a command
// topic nothing subscribes to.
TEST_F(Live, ThroughRosAMissingRobotJointOrControllerIsNamed) {
  std::string config = autocal::testing::SmallLiveConfig("");
  config.replace(config.find("connect_timeout: 20"), 19, "connect_timeout: 4");
  const std::string sim_path = (dir_ / "sim.yaml").string(), live_path = (dir_ / "live.yaml").string();
  const std::string ros = std::string(AUTOCAL_SOURCE_DIR) + "/tests/ros/";
  auto run = [&](const std::string& sim_config, const std::string& live_config, bool serve) {
    std::ofstream(sim_path) << sim_config;
    std::ofstream(live_path) << live_config;
    const std::string live = "'" + std::string(AUTOCAL_BINARY) + "' live '" + live_path + "' --robot ros:/// --out '" +
                             (dir_ / "out").string() + "'";
    const std::string both = serve ? "'" + std::string(AUTOCAL_BINARY) + "' sim-robot '" + sim_path +
                                         "' --ros > \"$ROS_HOME/sim_robot.log\" 2>&1 & s=$!; " + live +
                                         "; r=$?; kill -INT $s; wait $s; exit $r"
                                   : live;
    return autocal::testing::RunCommand("timeout 120 unshare -n " + ros + "with_roscore.sh '" + dir_.string() +
                                        "' sh -c '" + std::regex_replace(both, std::regex("'"), "'\\''") + "'");
  };
  // Nothing publishes joint states.
  Outcome o = run(config, config, false);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("no sensor_msgs/JointState came on /joint_states within 4 s"), std::string::npos)
      << o.output;
  // The robot calls its first joint "waist".
  std::string renamed = config;
  renamed.replace(renamed.find("  dwell: 0.4\n"), 0, "  robot: {ros: {joints: {joint_1: waist}}}\n");
  o = run(renamed, config, true);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("the joint states on /joint_states never name joint_1; they name waist,"), std::string::npos)
      << o.output;
  EXPECT_NE(o.output.find("Say which is which in live.robot.ros.joints, e.g. {joint_1: waist}"), std::string::npos)
      << o.output;
  // The loop is pointed at another controller's topic than the robot's.
  std::string other = config;
  other.replace(other.find("  dwell: 0.4\n"), 0, "  robot: {ros: {command: /other_controller/command}}\n");
  o = run(config, other, true);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("nothing subscribes to /other_controller/command within 4 s"), std::string::npos)
      << o.output;
}

}  // namespace
