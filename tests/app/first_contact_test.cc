// What a new user met on a first try (docs/RELIABILITY.md, "First contact"):
// the tour's commands in its order, figures that must agree wherever they
// are printed, and inputs well formed but wrong in meaning. Each test runs the
// built binary (or the library piece the finding was in) as the finding was
// made, and fails on the code before its fix.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "config/experiment.h"
#include "robot/protocol.h"
#include "robot/sim_robot.h"
#include "robot/socket.h"
#include "solver/calibration.h"
#include "sim/samples.h"
#include "solver/validation.h"
#include "tests/common/cli.h"
#include "tests/common/text.h"
#include "tests/common/live_rig.h"
#include "tests/common/rigs.h"
#include "tracker/stream.h"
#include "tracker/tracker.h"

namespace {

using autocal::testing::Slurp;
using autocal::testing::Replace;

namespace fs = std::filesystem;
using autocal::testing::Outcome;
using autocal::testing::RunAutocal;
using autocal::testing::RunCommand;
const std::string kSource = AUTOCAL_SOURCE_DIR;

class FirstContact : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = autocal::testing::ScratchDir("autocal_first");
  }
  void TearDown() override {
    if (robot_) robot_->Stop();
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Write(const std::string& name, const std::string& text) const {
    return autocal::testing::WriteIn(dir_, name, text);
  }
  // autocal run from dir_ (or a folder inside it) as the working folder.
  Outcome In(const std::string& folder, const std::string& args) const {
    return RunCommand("cd '" + (dir_ / folder).string() + "' && '" + autocal::testing::Binary() + "' " + args);
  }
  // stereo_arm6: 200 simulated samples, no video, a run of a second.
  static std::string QuickConfig() { return Slurp(kSource + "/samples/stereo_arm6.yaml"); }
  // The same with its configurations planned (data.simulate.plan), as the default's are.
  static std::string PlannedQuickConfig() {
    const std::string c = QuickConfig();
    return c.substr(0, c.find("    random:")) + "    plan: {}\n" + c.substr(c.find("    noise:"));
  }
  // A simulated robot of the config at `path` in this process; the arguments
  // that point `autocal live` at it.
  std::string StartRobot(const std::string& path) { return autocal::testing::StartSimRobot(path, &robot_); }
  fs::path dir_;
  std::unique_ptr<autocal::robot::SimRobot> robot_;
};

// ---------------------------------------------------------------- the tour

// Tour, section 5 after section 1: `live` on the config `run` used keeps a
// folder of its own, says nothing of --fresh (which it does not take), and
// tries the robot before it plans. It used to resume from run's samples.csv
// and then refuse it.
TEST_F(FirstContact, LiveKeepsItsOwnFolderBesideRunsAndConnectsFirst) {
  std::string c = PlannedQuickConfig();
  c += "\nlive: {connect_timeout: 0.3, robot: 'tcp://127.0.0.1:9'}\nplan: {count: 60, candidates: 2000}\n";
  Write("exp/planned.yaml", c);
  const Outcome run = In("exp", "run planned.yaml");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string run_samples = Slurp(dir_ / "exp/autocal-out/stereo_arm6/samples.csv");
  const Outcome live = In("exp", "live planned.yaml");
  EXPECT_EQ(live.exit_code, 2) << live.output;
  EXPECT_NE(live.output.find("cannot connect to 127.0.0.1:9"), std::string::npos) << live.output;
  EXPECT_EQ(live.output.find("other columns"), std::string::npos) << live.output;
  EXPECT_EQ(live.output.find("resuming"), std::string::npos) << live.output;
  EXPECT_EQ(live.output.find("--fresh"), std::string::npos) << live.output;
  EXPECT_EQ(live.output.find("planning"), std::string::npos) << live.output;  // the robot first
  EXPECT_TRUE(fs::is_directory(dir_ / "exp/autocal-out/stereo_arm6-live")) << live.output;
  EXPECT_EQ(Slurp(dir_ / "exp/autocal-out/stereo_arm6/samples.csv"), run_samples);
  // --watch keeps its own too.
  const Outcome watch = In("exp", "live planned.yaml --watch autocal-out/stereo_arm6/result.yaml");
  EXPECT_EQ(watch.exit_code, 2) << watch.output;
  EXPECT_TRUE(fs::is_directory(dir_ / "exp/autocal-out/stereo_arm6-watch")) << watch.output;
}

// A samples file the live loop cannot append to is refused before it is
// read to resume from, naming the column that differs.
TEST_F(FirstContact, ASamplesFileOfAnotherJobIsRefusedByTheColumnItLacks) {
  const std::string config = Write("c.yaml", QuickConfig() + "\nlive: {connect_timeout: 0.3, robot: 'tcp://127.0.0.1:9'}\n");
  Write("out/samples.csv",
        "joint_1,joint_2,joint_3,joint_4,joint_5,joint_6,cam_right,cam_left,u_left,v_left,u_right,v_right,t,"
        "configuration,detections,spread_left,spread_right,quality_left,quality_right\n"
        "0,0,0,0,0,0,0,0,1,1,1,1,0,0,1,0,0,1,1\n");
  const Outcome o = RunAutocal("live '" + config + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("it lacks the column(s) recording"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("resuming"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("cannot connect"), std::string::npos) << o.output;  // refused before the robot
}

// "a joint reading needs -589059911 values": the loop returned while the
// robot's states still came, and the reader thread gave one to the tracker
// as it was destroyed. Here the loop ends at once after connecting (the
// planner finds no candidate) against a robot that sends 2000 states a
// second, five times over.
TEST_F(FirstContact, ARobotStateAfterTheLoopEndsReachesNoTracker) {
  std::string c = Replace(autocal::testing::SmallLiveConfig(""), "sim_robot:\n", "sim_robot:\n  state_rate: 2000\n");
  c = Replace(c, "plan: {count: 8,", "plan: {margin: 400, count: 8,");
  const std::string config = Write("live.yaml", c);
  const std::string robot = StartRobot(config);
  for (int k = 0; k < 5; ++k) {
    const Outcome o = RunCommand("timeout 60 '" + autocal::testing::Binary() + "' live '" + config + "'" + robot +
                                 " --out '" + (dir_ / ("out" + std::to_string(k))).string() + "'");
    EXPECT_EQ(o.exit_code, 1) << o.output;
    EXPECT_NE(o.output.find("had the tip outside an image"), std::string::npos) << o.output;
    EXPECT_EQ(o.output.find("was not taken"), std::string::npos) << o.output;
  }
}

// The robot's clock 17.77 s behind the host's is said in seconds, not as
// "-1.777e+04 ms ahead".
TEST_F(FirstContact, AClockFarBehindIsSaidSoInSeconds) {
  std::string c = Replace(autocal::testing::SmallLiveConfig(""), "plan: {count: 8,", "plan: {margin: 400, count: 8,");
  c = std::regex_replace(c, std::regex("clock_offset: [-0-9.e]+"), "clock_offset: -17.77");
  const std::string config = Write("live.yaml", c);
  const Outcome o = RunCommand("timeout 60 '" + autocal::testing::Binary() + "' live '" + config + "'" +
                               StartRobot(config) + " --out '" + (dir_ / "out").string() + "'");
  // 17.77 s, less what the simulation's clock waited for its renders by then
  // (much under the sanitizers).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("its clock runs ([0-9.]+) s behind this host's"))) << o.output;
  EXPECT_GE(std::stod(m[1].str()), 17.7) << o.output;
}

// Copying a recording's config elsewhere breaks its relative paths; the
// message says where autocal looked.
TEST_F(FirstContact, ARecordingConfigAwayFromItsFilesSaysWhereItLooked) {
  const std::string recording = R"(data:
  recording:
    left_video: left.avi
    right_video: right.avi
    joint_log: joints.csv
)";
  std::string c = QuickConfig();
  c = c.substr(0, c.find("\ndata:")) + "\n" + recording;
  Write("copy/rig.yaml", c);
  const Outcome o = In("copy", "track rig.yaml --out s.csv");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("looked for " + (dir_ / "copy").string() + "/"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("relative to the config's own folder"), std::string::npos) << o.output;
}

// A copied config keeps its `name:`, so its run would write into the other
// experiment's default folder: refused, naming the one whose output it is.
TEST_F(FirstContact, AnotherConfigOfTheSameNameLeavesTheFirstsOutputAlone) {
  Write("a/first.yaml", QuickConfig());
  Write("a/second.yaml", Replace(QuickConfig(), "noise: {sigma: 0.3", "noise: {sigma: 0.5"));
  ASSERT_EQ(In("a", "run first.yaml").exit_code, 0);
  const std::string result = Slurp(dir_ / "a/autocal-out/stereo_arm6/result.yaml");
  const Outcome second = In("a", "run second.yaml");
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("holds the output of `autocal run " + (dir_ / "a/first.yaml").string()),
            std::string::npos)
      << second.output;
  EXPECT_NE(second.output.find("own `name:`"), std::string::npos) << second.output;
  EXPECT_EQ(Slurp(dir_ / "a/autocal-out/stereo_arm6/result.yaml"), result);
  // Asked for with --out, the folder is the user's to give: taken over, and said so.
  const Outcome asked = In("a", "run second.yaml --out autocal-out/stereo_arm6");
  EXPECT_EQ(asked.exit_code, 0) << asked.output;
  EXPECT_NE(asked.output.find("held the output of `autocal run"), std::string::npos) << asked.output;
}

// ---------------------------------------------------------------- figures

// The RMS, σ̂ and iterations are one figure each, printed alike in the
// console, summary.md and result.yaml: with a Huber loss the console's RMS
// was the loss's, and the iterations were counted three ways.
TEST_F(FirstContact, TheFitsFiguresAreTheSameEverywhere) {
  const std::string config = Write("c.yaml", Replace(QuickConfig(), "solver:\n", "solver:\n  loss: huber\n  loss_scale: 0.3\n"));
  const Outcome o = RunAutocal("run '" + config + "' --out '" + (dir_ / "out").string() + "'");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::smatch fit;
  ASSERT_TRUE(std::regex_search(o.output, fit, std::regex("fit: (RMS [^\n]*)"))) << o.output;
  const std::string summary = Slurp(dir_ / "out/summary.md");
  EXPECT_NE(summary.find(fit[1].str()), std::string::npos) << fit[1] << "\n" << summary;
  const YAML::Node r = YAML::LoadFile((dir_ / "out/result.yaml").string());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("RMS ([0-9.e-]+) px, σ̂ ([0-9.e-]+) px"))) << o.output;
  // Printed to 4 digits.
  EXPECT_NEAR(std::stod(m[1].str()), r["rms"].as<double>(), 5e-4 * r["rms"].as<double>());
  EXPECT_NEAR(std::stod(m[2].str()), r["image_sigma"].as<double>(), 5e-4 * r["image_sigma"].as<double>());
  // The std's own scale, the loss's σ̂, is said beside it, with why it differs.
  EXPECT_NE(o.output.find("the std are scaled by"), std::string::npos) << o.output;
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex("after ([0-9]+) iterations"))) << o.output;
  const int iterations = std::stoi(m[1].str());
  EXPECT_EQ(r["iterations"].as<int>(), iterations);
  ASSERT_TRUE(std::regex_search(o.output, m, std::regex(", ([0-9]+) iterations \\(([0-9]+) steps accepted\\)")))
      << o.output;
  EXPECT_EQ(std::stoi(m[1].str()), iterations);
  EXPECT_EQ(r["cost_history"].size(), std::stoul(m[2].str()) + 1);  // the start and each accepted step
}

// `plan` quotes the tip σ it predicts for its plan and for random
// configurations, at the image noise it says: the README's figures come from
// it. Coverage is counted on the plan's grid in the report too.
TEST_F(FirstContact, ThePlansTipFigureAndItsGridAreTheOnesTheReportUses) {
  const std::string config = Write("c.yaml", QuickConfig() + "\nplan: {count: 60, candidates: 2000, coverage_x: 4, coverage_y: 3}\n");
  const Outcome plan = RunAutocal("plan '" + config + "' --out '" + (dir_ / "c.csv").string() + "'");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_TRUE(std::regex_search(plan.output, std::regex("of 12 image cells")));
  EXPECT_TRUE(std::regex_search(plan.output, std::regex("predicted tip σ at 0.05 px of image noise \\(it scales with "
                                                         "the noise\\): [0-9.]+ mm \\(median over the candidates\\) "
                                                         "against [0-9.]+ mm for as many random candidates")))
      << plan.output;
  const Outcome run = RunAutocal("run '" + config + "' --out '" + (dir_ / "out").string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(Slurp(dir_ / "out/summary.md").find("cells of the planner's 4 × 3 grid"), std::string::npos);
}

// ---------------------------------------------------------------- silent nonsense

// A plan is configurations, not measurements: calibrating on one gave the
// nominal rig back at 3e-14 px, exit 0.
TEST_F(FirstContact, APlanIsNotTakenForSamples) {
  const std::string config = Write("c.yaml", QuickConfig() + "\nplan: {count: 60, candidates: 2000}\n");
  ASSERT_EQ(RunAutocal("plan '" + config + "' --out '" + (dir_ / "c.csv").string() + "'").exit_code, 0);
  const Outcome o =
      RunAutocal("calibrate '" + config + "' --samples '" + (dir_ / "c.csv").string() + "' --out '" + (dir_ / "r.yaml").string() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("this is a plan (autocal plan), not measured samples"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "r.yaml"));
}

// A run whose fit is not usable leaves no earlier run's exports beside its
// result (they are moved aside and said so), lists none, and prints no "nan".
TEST_F(FirstContact, AnUnusableRunLeavesNoEarlierExportsBesideIt) {
  const std::string out = (dir_ / "out").string();
  const std::string planar = kSource + "/samples/paper_planar.yaml";
  ASSERT_EQ(RunAutocal("run '" + planar + "' --out '" + out + "'").exit_code, 0);
  ASSERT_TRUE(fs::exists(dir_ / "out/export"));
  const Outcome o = RunAutocal("run '" + planar + "' --residual task --out '" + out + "'");
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "out/export")) << o.output;
  EXPECT_TRUE(fs::exists(dir_ / "out/export.prev")) << o.output;
  EXPECT_NE(o.output.find("moved the earlier run's exports to"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("nan"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find(out + "/export\n"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("weakest parameters"), std::string::npos) << o.output;
  EXPECT_EQ(Slurp(dir_ / "out/summary.md").find("`export/"), std::string::npos);
}

// ---------------------------------------------------------------- the report

TEST_F(FirstContact, TheReportHasUnitsTheHeldOutTipErrorAndWhatTheHistogramShows) {
  const std::string config = Write("c.yaml", QuickConfig());
  ASSERT_EQ(RunAutocal("run '" + config + "' --out '" + (dir_ / "out").string() + "'").exit_code, 0);
  const std::string html = Slurp(dir_ / "out/report.html");
  EXPECT_NE(html.find("<th>unit</th>"), std::string::npos);
  EXPECT_NE(html.find("<td>arm.1.s</td><td>m</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>left.f</td><td>px</td>"), std::string::npos);
  EXPECT_NE(html.find("Held-out tip error"), std::string::npos);
  EXPECT_NE(html.find("robust width (1.4826 MAD)"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "out/summary.md").find("| arm.1.theta_off | rad |"), std::string::npos);
}

// The histogram's residuals are standardised by their leverage: on
// Gaussian noise with a correct model their spread is 1, where r/σ̂ alone
// comes out narrower by sqrt((N − n)/N).
TEST_F(FirstContact, TheHistogramsWidthIsOneOnGaussianNoise) {
  std::string c = QuickConfig();
  c = Replace(c, "noise: {sigma: 0.3", "noise: {sigma: 1.0");
  const std::string config = Write("c.yaml", c);
  const Outcome o = RunAutocal("run '" + config + "' --out '" + (dir_ / "out").string() + "'");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::smatch m;
  const std::string html = Slurp(dir_ / "out/report.html");
  ASSERT_TRUE(std::regex_search(html, m, std::regex("robust width \\(1.4826 MAD\\) ([0-9.]+): as N\\(0,1\\)"))) << html.substr(0, 2000);
  EXPECT_NEAR(std::stod(m[1].str()), 1.0, 0.12);  // 800 residuals: the MAD's sampling error is about 4 %
}

// ---------------------------------------------------------------- help and wording

TEST_F(FirstContact, HelpSaysTheDefaultPortAndTheHeadAnglesOrder) {
  EXPECT_NE(RunAutocal("sim-robot --help").output.find("=7000"), std::string::npos);
  EXPECT_NE(RunAutocal("export --help").output.find("right camera first"), std::string::npos);
  const std::string config = Write("c.yaml", QuickConfig());
  ASSERT_EQ(RunAutocal("run '" + config + "' --out '" + (dir_ / "out").string() + "'").exit_code, 0);
  const std::string result = (dir_ / "out/result.yaml").string();
  for (const char* angles : {"-0.1,-0.12", "right=-0.1,left=-0.12", "left=-0.12,right=-0.1"}) {
    const std::string folder = (dir_ / ("e" + std::to_string(std::hash<std::string>()(angles)))).string();
    const Outcome o = RunAutocal("export '" + result + "' --head-angles " + angles + " --out '" + folder + "'");
    ASSERT_EQ(o.exit_code, 0) << angles << "\n" << o.output;
    static std::string first;
    const std::string poses = Slurp(folder + "/camera_poses.yaml");
    if (first.empty()) first = poses;
    EXPECT_EQ(poses, first) << angles;
  }
  for (const char* bad : {"-0.1", "right=-0.1,right=0", "up=0,left=0", "-0.1,left=0", "a,b"}) {
    const Outcome o = RunAutocal("export '" + result + "' --head-angles " + bad + " --out '" + (dir_ / "x").string() + "'");
    EXPECT_EQ(o.exit_code, 2) << bad << "\n" << o.output;
  }
}

// Every subcommand's help names the config's keys, not the code's variables
// ("default: a->count" was printed for a while).
TEST_F(FirstContact, HelpNamesTheConfigsKeysNotTheCodes) {
  for (const char* cmd : {"run", "calibrate", "simulate", "predict", "check", "track", "plan", "live", "sim-robot", "export", "import", "import urdf"}) {
    const Outcome o = RunAutocal(std::string(cmd) + " --help");
    ASSERT_EQ(o.exit_code, 0) << cmd << "\n" << o.output;
    EXPECT_EQ(o.output.find("a->"), std::string::npos) << cmd << "\n" << o.output;
    EXPECT_EQ(o.output.find("args."), std::string::npos) << cmd << "\n" << o.output;
  }
  EXPECT_NE(RunAutocal("plan --help").output.find("the config's plan.count"), std::string::npos);
}

// Folds that stop unconverged are named with why, not taken for a failure
// to generalise when the held-out error is within the limit.
TEST(FirstContactValidation, AFoldThatStopsIsNamedNotCalledAFailureToGeneralise) {
  using namespace autocal;
  const model::Rig rig = autocal::testing::StereoArm6Rig();
  const auto samples =
      sim::VisibleSamples(sim::SimulateSamples(rig, autocal::testing::StereoArm6Configurations(rig, 60, 3), {0.3, 7}));
  solver::CalibrationOptions options;
  const solver::CalibrationResult full = solver::Calibrate(rig, samples, options);
  ASSERT_TRUE(full.IsSolutionUsable()) << full.message;
  solver::CalibrationOptions tight = options;
  tight.solver.max_iterations = 1;  // each fold's fit, started at the full fit, then stops at the limit
  tight.solver.gradient_tolerance = 0;
  tight.solver.parameter_tolerance = 0;
  tight.solver.function_tolerance = 0;
  const solver::ValidationResult v = solver::CrossValidate(full, samples, tight, {});
  ASSERT_TRUE(v.ran);
  EXPECT_GT(v.failed_folds, 0);
  EXPECT_FALSE(v.generalises);
  EXPECT_EQ(v.message.find("does NOT generalise"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("ran out of iterations"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("Not validated in full"), std::string::npos) << v.message;
}

// ---------------------------------------------------------------- inputs wrong in meaning

const char* kUrdfHead = R"(<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="LOWER" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
)";

std::string Urdf(const std::string& lower, const std::string& extra) {
  return Replace(kUrdfHead, "LOWER", lower) + extra + "</robot>\n";
}

TEST_F(FirstContact, AUrdfWithACycleIsRefusedNotWalkedForEver) {
  // A joint from the tip back up to l1. With j1 too, l1 has two parents;
  // without it, l1, l2 and the tip are a loop of one parent each, which the
  // walk up from the tip went round until memory ran out.
  for (const bool with_j1 : {true, false}) {
    std::string text = Urdf("-1", R"(  <joint name="back" type="fixed"><parent link="tip"/><child link="l1"/></joint>
)");
    if (!with_j1) {
      const size_t a = text.find("  <joint name=\"j1\""), b = text.find("  <joint name=\"j2\"");
      text.erase(a, b - a);
    }
    const std::string urdf = Write("cycle.urdf", text);
    const Outcome o = RunCommand("timeout 20 '" + autocal::testing::Binary() + "' import urdf '" + urdf +
                                 "' --base base --tip tip --out '" + (dir_ / "arm.yaml").string() + "'");
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find(with_j1 ? "link 'l1' is the child of two joints" : "form a cycle through link"),
              std::string::npos)
        << o.output;
  }
}

TEST_F(FirstContact, AUrdfLinkWithTwoParentsIsRefusedNamingBoth) {
  const std::string urdf = Write("two.urdf", Urdf("-1", R"(  <link name="other"/>
  <joint name="j0" type="fixed"><parent link="base"/><child link="other"/></joint>
  <joint name="also" type="fixed"><parent link="other"/><child link="l2"/></joint>
)"));
  const Outcome o = RunAutocal("import urdf '" + urdf + "' --base base --tip tip --out '" + (dir_ / "arm.yaml").string() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("link 'l2' is the child of two joints"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("'also'"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("'j2'"), std::string::npos) << o.output;
}

TEST_F(FirstContact, ReversedUrdfLimitsAreRefused) {
  const std::string urdf = Write("rev.urdf", Urdf("2", ""));
  const Outcome o = RunAutocal("import urdf '" + urdf + "' --base base --tip tip --out '" + (dir_ / "arm.yaml").string() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("joint 'j2' has the limits lower 2 and upper 1"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "arm.yaml"));
}

TEST_F(FirstContact, ATipOffsetThatIsNoNumberIsRefused) {
  const std::string urdf = Write("ok.urdf", Urdf("-1", ""));
  for (const char* offset : {"nan,0.1,0", "0,inf,0"}) {
    const Outcome o = RunAutocal("import urdf '" + urdf + "' --base base --tip tip --tip-offset " + offset +
                                 " --out '" + (dir_ / "arm.yaml").string() + "'");
    EXPECT_EQ(o.exit_code, 2) << offset << "\n" << o.output;
    EXPECT_FALSE(fs::exists(dir_ / "arm.yaml")) << offset;
  }
}

// A joint held at one angle by its limits: `plan` says what `check` says
// of its plan (the null directions), and exits 1, as check does.
TEST_F(FirstContact, APlanThatLeavesParametersUndeterminedSaysWhatCheckSays) {
  std::string c = PlannedQuickConfig();
  c = Replace(c, "limits: [-1.9199, 2.9671]", "limits: [0.5, 0.5]");
  const std::string config = Write("c.yaml", c + "\nplan: {count: 60, candidates: 2000}\n");
  const Outcome check = RunAutocal("check '" + config + "'");
  EXPECT_EQ(check.exit_code, 1) << check.output;
  const Outcome plan = RunAutocal("plan '" + config + "' --out '" + (dir_ / "c.csv").string() + "'");
  EXPECT_EQ(plan.exit_code, 1) << plan.output;
  EXPECT_NE(plan.output.find("do not determine every free parameter"), std::string::npos) << plan.output;
  EXPECT_NE(plan.output.find("Not identifiable"), std::string::npos) << plan.output;
  EXPECT_NE(plan.output.find("rank 48 of 52"), std::string::npos) << plan.output;  // the joint held: 4 null directions
  EXPECT_EQ(plan.output.find("predicted tip σ"), std::string::npos) << plan.output;  // no figure for what is not determined
}

// Timed samples outside their joint log are named, exit 2; the solver used
// to run 200 iterations and blame the nominal rig.
TEST_F(FirstContact, TimedSamplesOutsideTheirJointLogAreNamed) {
  const std::string motion = kSource + "/samples/motion.yaml";
  ASSERT_EQ(RunAutocal("simulate '" + motion + "' --samples-only --out '" + (dir_ / "s.csv").string() + "'").exit_code, 0);
  // The log cut at half its length.
  std::ifstream log(dir_ / "s.joints.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(log, line);) rows.push_back(line);
  std::string half;
  for (size_t k = 0; k < rows.size() / 2; ++k) half += rows[k] + "\n";
  Write("short.csv", half);
  std::string c = Slurp(motion);
  c = c.substr(0, c.find("\ndata:")) + "\ndata: {samples: s.csv, joint_log: short.csv}\n" + c.substr(c.find("\nsolver:"));
  const Outcome o = RunAutocal("run '" + Write("c.yaml", c) + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("short.csv: the joint log runs from"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("timed samples fall outside it"), std::string::npos) << o.output;
}

// Leaving one group out needs two groups.
TEST_F(FirstContact, GroupingByAColumnWithOneValueIsRefused) {
  const std::string config = Write("c.yaml", QuickConfig());
  ASSERT_EQ(RunAutocal("simulate '" + config + "' --samples-only --out '" + (dir_ / "s.csv").string() + "'").exit_code, 0);
  std::ifstream in(dir_ / "s.csv");
  std::string text;
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    text += line + (header ? ",recording\n" : ",monday\n");
    header = false;
  }
  Write("g.csv", text);
  const std::string grouped = Write("g.yaml", QuickConfig() + "\nvalidation: {group_by: recording}\n");
  const Outcome o = RunAutocal("run '" + grouped + "' --samples '" + (dir_ / "g.csv").string() + "' --out '" +
                               (dir_ / "out").string() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("has the same recording ('monday'), so none can be left out"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("does not generalise"), std::string::npos) << o.output;
}

TEST_F(FirstContact, AnExclusionThatTakesEveryConfigurationIsNamed) {
  const std::string config = Write(
      "c.yaml", QuickConfig() + "\nplan:\n  count: 20\n  candidates: 200\n  exclude:\n    - {readings: {joint_1: [-4, 4]}}\n");
  const Outcome o = RunAutocal("plan '" + config + "' --out '" + (dir_ / "c.csv").string() + "'");
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("lay in an exclusion (plan.exclude)"), std::string::npos) << o.output;
}

// A robot sending bad states: the first few are said, the rest counted; a
// state at t = −1e308 prints no 300-digit number.
TEST_F(FirstContact, BadRobotStatesAreSaidAFewTimesThenCounted) {
  using namespace autocal::robot;
  Listener listener;
  std::string error;
  ASSERT_TRUE(listener.Listen(0, &error)) << error;
  std::atomic<bool> done{false};
  std::thread robot([&] {
    Connection c(listener.Accept(30));
    c.SendLine(Encode(Hello{kProtocolVersion, "bad states", 6, 2}));
    double t = 100;
    int sent = 0;
    while (!done) {
      std::string line;
      const auto read = c.ReadLine(&line, 0.005);
      if (read == Connection::Read::kClosed) break;
      Message m;
      if (read == Connection::Read::kLine && Decode(line, &m, &error)) {
        if (auto* p = std::get_if<Ping>(&m)) c.SendLine(Encode(Pong{p->id, t}));
        if (auto* mv = std::get_if<Move>(&m)) c.SendLine(Encode(Refused{mv->id, "no"}));
      }
      // States whose time runs backwards, one at −1e308.
      if (sent < 300) c.SendLine(Encode(State{sent == 3 ? -1e308 : t - sent * 0.01, std::vector<double>(6, 0), {0, 0}, false})), ++sent;
    }
  });
  const std::string config = Write("c.yaml", QuickConfig() + "\nlive: {connect_timeout: 5, left: 'http://127.0.0.1:9/l', right: 'http://127.0.0.1:9/r', stop: {max_time: 3}}\nplan: {count: 8, candidates: 500}\n");
  const Outcome o = RunCommand("timeout 60 '" + autocal::testing::Binary() + "' live '" + config +
                               "' --robot tcp://127.0.0.1:" + std::to_string(listener.port()) + " --out '" +
                               (dir_ / "out").string() + "'");
  done = true;
  robot.join();
  int said = 0;
  for (size_t at = 0; (at = o.output.find("a robot state was not taken", at)) != std::string::npos; ++at) ++said;
  EXPECT_GE(said, 1) << o.output;
  EXPECT_LE(said, 5) << o.output;
  EXPECT_TRUE(std::regex_search(o.output, std::regex("[0-9]+ robot states were not taken in all"))) << o.output;
  EXPECT_FALSE(std::regex_search(o.output, std::regex("[0-9]{30}"))) << o.output;
}

// ---------------------------------------------------------------- the tracker's times

// A robot whose clock counts from an epoch: a dropped configuration's times
// are said from the log's start, not as 1797918834.140.
TEST(FirstContactTracker, TimesOnAnEpochClockAreSaidFromTheLogsStart) {
  autocal::tracker::Stats st;
  st.log_start = 1797918822.0;
  st.dropped.push_back({0, 1797918834.140, 1797918834.9, "no frames", ""});
  const std::string text = autocal::tracker::FormatStats(st);
  EXPECT_EQ(text.find("1797918834"), std::string::npos) << text;
  EXPECT_NE(text.find("12.140–12.900 s into the joint log"), std::string::npos) << text;
  // A log from its own start keeps its times.
  st.log_start = 0;
  EXPECT_NE(autocal::tracker::FormatStats(st).find("1797918834.140"), std::string::npos);
}

TEST(FirstContactTracker, AStateAtMinusOneE308IsSaidInAFewDigits) {
  const autocal::model::Rig rig = autocal::testing::StereoArm6Rig();
  const autocal::model::RigLayout& layout = rig.layout;
  autocal::tracker::StreamTracker stream(rig, {});
  std::string error;
  ASSERT_TRUE(stream.PushReadings(1.0, std::vector<double>(layout.NumReadings(), 0.0), &error)) << error;
  EXPECT_FALSE(stream.PushReadings(-1e308, std::vector<double>(layout.NumReadings(), 0.0), &error));
  EXPECT_LT(error.size(), 120u) << error;
}

}  // namespace
