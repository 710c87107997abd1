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
  fs::path dir_;
  std::unique_ptr<autocal::robot::SimRobot> robot_;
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
  std::ifstream csv(dir_ / "out" / "samples.csv");
  std::string header;
  std::getline(csv, header);
  int t_column = 0;
  {
    std::stringstream h(header);
    int k = 0;
    for (std::string name; std::getline(h, name, ','); ++k)
      if (name == "t") t_column = k;
  }
  for (std::string line; std::getline(csv, line);) {
    std::stringstream row(line);
    std::string field;
    for (int k = 0; k <= t_column; ++k) std::getline(row, field, ',');
    const double t = std::stod(field) + to_robot - robot_->RobotTime(0);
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

}  // namespace
