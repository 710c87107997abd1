// The autocal command end to end: exit codes, messages that name the file and
// the place, and the Section 5 run. Runs the built binary.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include <yaml-cpp/yaml.h>

#include "tests/common/cli.h"
#include "tests/common/text.h"

namespace {

using autocal::testing::Slurp;
using autocal::testing::Replace;

namespace fs = std::filesystem;
const std::string kBinary = AUTOCAL_BINARY;
const std::string kSource = AUTOCAL_SOURCE_DIR;

using autocal::testing::Outcome;
using autocal::testing::RunAutocal;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("autocal_cli_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string Write(const std::string& name, const std::string& text) const {
    return autocal::testing::WriteIn(path_, name, text);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

// A small valid config; the malformed cases below each break one thing in it.
const char* kValid = R"(name: small
rig:
  arm:
    - {convention: dh, theta_off: -0.9, a: 1.1, free: [theta_off, a]}
    - {convention: dh, theta_off: 0.1, a: 1.1, free: [theta_off, a]}
    - {convention: dh, theta_off: 0.1, a: 1.1, free: [theta_off, a]}
  head:
    - {convention: dh, s: 0.1, alpha: pi/2}
    - {convention: dh, theta_off: 0.1, a: 0.4, free: [theta_off, a]}
    - {convention: dh, theta_off: 0.1, alpha: -pi/2, free: [theta_off]}
    - {convention: dh, s: 0.11, free: [s]}
  cameras:
    left: {dimensions: 1, f: 0.06, free: [f]}
    right: {dimensions: 1, f: 0.06, free: [f]}
data:
  simulate:
    truth: {arm.0.a: 1, arm.1.a: 1, arm.2.a: 1, arm.0.theta_off: -0.8}
    grid:
      joint_1: [0, 0.1, 0.2]
      joint_2: [0, 0.1, 0.2]
      cam_right: [0, 0.1, 0.2]
      cam_left: [0, 0.1, 0.2]
solver:
  residual: image
)";

struct BadConfig {
  const char* name;
  std::string text;
  const char* place;  // ":line:column:" expected after the file name (or ":" for the whole file)
  const char* says;   // a phrase of the message
};

std::vector<BadConfig> BadConfigs() {
  const std::string v = kValid;
  return {
      {"syntax", Replace(v, "    - {convention: dh, s: 0.11, free: [s]}", "    - {convention: dh, s: 0.11, free: [s]"),
       ":12:", "YAML syntax error"},
      {"unknown_top_key", Replace(v, "solver:", "solvr:"), ":23:1:", "did you mean 'solver'"},
      {"unknown_link_key", Replace(v, "theta_off: -0.9, a: 1.1", "thetaoff: -0.9, a: 1.1"), ":4:24:",
       "did you mean 'theta_off'"},
      {"not_a_number", Replace(v, "a: 0.4,", "a: big,"), ":9:43:", "must be a number"},
      {"three_head_links", Replace(v, "    - {convention: dh, s: 0.11, free: [s]}\n", ""), ":8:5:",
       "exactly four links"},
      {"bad_convention", Replace(v, "{convention: dh, s: 0.1,", "{convention: dhh, s: 0.1,"), ":8:20:",
       "did you mean 'dh'"},
      {"free_unknown_parameter", Replace(v, "free: [theta_off]}", "free: [gamma]}"), ":10:61:",
       "'gamma' is not a parameter of head.2"},
      {"redundant_free", Replace(v, "free: [s]}", "free: [s, a]}"), ":11:39:", "head.3.a is redundant"},
      {"missing_camera", Replace(v, "    right: {dimensions: 1, f: 0.06, free: [f]}\n", ""), ":13:5:",
       "rig.cameras needs 'right'"},
      {"bad_dimensions", Replace(v, "left: {dimensions: 1,", "left: {dimensions: 3,"), ":13:24:",
       "from 1 to 2"},
      {"negative_focal", Replace(v, "left: {dimensions: 1, f: 0.06", "left: {dimensions: 1, f: -0.06"), ":13:11:",
       "positive focal length"},
      {"samples_and_simulate", Replace(v, "data:\n", "data:\n  samples: x.csv\n"), ":16:3:",
       "exactly one of 'samples'"},
      {"grid_missing_reading", Replace(v, "      cam_left: [0, 0.1, 0.2]\n", ""), ":19:7:",
       "needs a list of values for 'cam_left'"},
      {"unknown_truth_name", Replace(v, "arm.0.theta_off: -0.8", "arm.0.theta: -0.8"), ":17:49:",
       "did you mean 'arm.0.theta_off'"},
      {"bad_residual", Replace(v, "residual: image", "residual: taks"), ":24:13:", "did you mean 'task'"},
      {"bad_loss", Replace(v, "residual: image", "residual: image\n  loss: hubber"), ":25:9:",
       "did you mean 'huber'"},
      {"bad_boolean", Replace(v, "residual: image", "residual: image\n  reject_outliers: yes please"), ":25:20:",
       "must be true or false"},
      {"unknown_tracker_key", Replace(v, "residual: image", "residual: image\ntracker:\n  backgrund: mog2"), ":26:3:",
       "did you mean 'background'"},
      {"bad_background", Replace(v, "residual: image", "residual: image\ntracker:\n  background: mgo2"), ":26:15:",
       "did you mean 'mog2'"},
      {"bad_tracker_setting", Replace(v, "residual: image", "residual: image\ntracker:\n  min_fill: 2"), ":26:13:",
       "min_fill must lie in (0, 1]"},
      {"validation_one_fold", Replace(v, "residual: image", "residual: image\nvalidation:\n  folds: 1"), ":26:10:",
       "validation.folds must be 0 (off) or at least 2"},
      {"unknown_validation_key", Replace(v, "residual: image", "residual: image\nvalidation:\n  fold: 5"), ":26:3:",
       "did you mean 'folds'"},
      {"empty_file", "", ":", "the config is empty"},
  };
}

TEST(AppCli, MalformedConfigsNameTheFileAndThePlace) {
  TempDir dir;
  const auto cases = BadConfigs();
  ASSERT_GE(cases.size(), 10u);
  for (const BadConfig& c : cases) {
    const std::string path = dir.Write(std::string(c.name) + ".yaml", c.text);
    const Outcome o = RunAutocal("run '" + path + "' --out '" + (dir / c.name) + "'");
    EXPECT_EQ(o.exit_code, 2) << c.name << ": " << o.output;
    EXPECT_NE(o.output.find(path + c.place), std::string::npos)
        << c.name << ": expected " << path << c.place << " in: " << o.output;
    EXPECT_NE(o.output.find(c.says), std::string::npos) << c.name << ": " << o.output;
    EXPECT_FALSE(fs::exists(dir / (std::string(c.name) + "/result.yaml"))) << c.name;
  }
}

TEST(AppCli, MissingConfigFileIsBadInput) {
  const Outcome o = RunAutocal("run /nonexistent/config.yaml");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find("/nonexistent/config.yaml: no such config file"), std::string::npos) << o.output;
}

TEST(AppCli, MalformedSamplesCsvNamesTheLine) {
  TempDir dir;
  std::string text = kValid;
  text = text.substr(0, text.find("data:")) + "data:\n  samples: s.csv\n";
  const std::string clean = dir.Write("clean.yaml", text);
  struct Case { const char* csv; const char* place; const char* says; };
  const std::vector<Case> cases = {
      {"joint_1,joint_2,cam_right,cam_left,u_left\n0,0,0,0,0.1\n", ":1:1:", "missing column 'u_right'"},
      {"joint_1,joint_2,cam_right,cam_left,u_left,u_right\n0,0,0,0,0.1,0.2\n0,0,x,0,0.1,0.2\n", ":3:5:",
       "'x' in column cam_right is not a number"},
      {"joint_1,joint_2,cam_right,cam_left,u_left,u_right\n0,0,0,0,nan,0.2\n", ":2:9:", "holds nan"},
      {"joint_1,joint_2,cam_right,cam_left,u_left,u_right\n0,0,0,0,0.1\n", ":2:1:", "has 5 fields"},
      {"", ":", "the samples file is empty"},
  };
  for (const Case& c : cases) {
    const std::string csv = dir.Write("s.csv", c.csv);
    const Outcome o = RunAutocal("calibrate '" + clean + "' --out '" + (dir / "r.yaml") + "'");
    EXPECT_EQ(o.exit_code, 2) << c.csv << o.output;
    EXPECT_NE(o.output.find(csv + c.place), std::string::npos) << csv << c.place << " in " << o.output;
    EXPECT_NE(o.output.find(c.says), std::string::npos) << o.output;
  }
}

TEST(AppCli, PaperPlanarRunRecoversTheTruth) {
  TempDir dir;
  const Outcome o = RunAutocal("run '" + kSource + "/samples/paper_planar.yaml' --out '" + (dir / "out") + "'");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("status: converged"), std::string::npos) << o.output;
  // The table has true, start, estimate and std side by side.
  EXPECT_NE(o.output.find("true"), std::string::npos);
  EXPECT_NE(o.output.find("start"), std::string::npos);
  EXPECT_NE(o.output.find("estimate"), std::string::npos);
  EXPECT_NE(o.output.find("std"), std::string::npos);
  const size_t at = o.output.find("largest error against the truth: ");
  ASSERT_NE(at, std::string::npos);
  const double worst = std::stod(o.output.substr(at + 33));
  EXPECT_LT(worst, 1e-8);
  std::ifstream result(dir / "out/result.yaml");
  std::stringstream text;
  text << result.rdbuf();
  EXPECT_NE(text.str().find("autocal_result: 2"), std::string::npos);
  EXPECT_NE(text.str().find("status: converged"), std::string::npos);
  // A second run keeps the first result.
  ASSERT_EQ(RunAutocal("run '" + kSource + "/samples/paper_planar.yaml' --out '" + (dir / "out") + "'").exit_code, 0);
  EXPECT_TRUE(fs::exists(dir / "out/result.prev.yaml"));
}

// run validates on held-out configurations and writes the report: plots,
// a self-contained report.html and summary.md.
TEST(AppCli, RunValidatesAndWritesTheReport) {
  TempDir dir;
  const Outcome o = RunAutocal("run '" + kSource + "/samples/stereo_arm6.yaml' --out '" + (dir / "out") + "'");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("5-fold validation: held-out prediction error"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the calibration generalises"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("Held-out tip error"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("weakest parameters"), std::string::npos) << o.output;
  for (const char* plot : {"residuals", "histogram", "structure", "cost", "parameters", "singular_values", "coverage"})
    EXPECT_TRUE(fs::exists(dir / ("out/plots/" + std::string(plot) + ".png"))) << plot;
  const std::string html = Slurp(dir / "out/report.html");
  EXPECT_EQ(html.find("src=\"plots/"), std::string::npos);  // nothing linked: it opens offline
  size_t images = 0;
  for (size_t at = html.find("data:image/png;base64,"); at != std::string::npos;
       at = html.find("data:image/png;base64,", at + 1))
    ++images;
  EXPECT_EQ(images, 7u);  // six plots and the image coverage (2-D cameras)
  const std::string md = Slurp(dir / "out/summary.md");
  EXPECT_NE(md.find("**Validation:**"), std::string::npos) << md;
  EXPECT_NE(md.find("| arm.1.a |"), std::string::npos) << md;
  EXPECT_NE(md.find("**Residual structure:**"), std::string::npos) << md;
}

// Too few configurations for the folds: run says so instead of validating.
TEST(AppCli, RunSaysWhenThereAreTooFewSamplesToValidate) {
  TempDir dir;
  const std::string config = Slurp(kSource + "/samples/stereo_arm6.yaml") + "\nvalidation: {folds: 1000}\n";
  const Outcome o = RunAutocal("run '" + dir.Write("c.yaml", config) + "' --out '" + (dir / "out") + "'");
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("not validated: 200 samples cannot fill 1000 folds"), std::string::npos) << o.output;
}

// A rerun reuses the rendered recording and the tracked samples while their
// inputs are unchanged; --fresh and a changed config redo them. (12
// configurations are too few for 52 parameters: each run stops after tracking
// with status 1, which is enough here.)
TEST(AppCli, RunReusesFinishedStages) {
  TempDir dir;
  std::string config = Slurp(kSource + "/samples/default.yaml");
  config.replace(config.find("\n  count: 60\n"), 13, "\n  count: 12\n");
  const std::string path = dir.Write("short.yaml", config);
  const std::string run = "run '" + path + "' --out '" + (dir / "out") + "'";
  const Outcome first = RunAutocal(run);
  EXPECT_EQ(first.exit_code, 1) << first.output;
  EXPECT_NE(first.output.find("wrote a recording"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("samples written to"), std::string::npos) << first.output;
  const Outcome again = RunAutocal(run);
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_NE(again.output.find("simulate: reusing the recording"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("track: reusing"), std::string::npos) << again.output;
  const Outcome fresh = RunAutocal(run + " --fresh");
  EXPECT_EQ(fresh.output.find("reusing"), std::string::npos) << fresh.output;
  dir.Write("short.yaml", config + "\ntracker: {min_detections: 4}\n");  // the tracker's settings changed
  const Outcome changed = RunAutocal(run);
  EXPECT_NE(changed.output.find("simulate: reusing the recording"), std::string::npos) << changed.output;
  EXPECT_EQ(changed.output.find("track: reusing"), std::string::npos) << changed.output;
}

// A rendered recording whose joint log runs 40 ms ahead of the cameras
//: the default experiment shortened to 16 configurations, tracked
// with the moving arm's frames (tracker.motion) and solved with the clock
// offsets free, finds both offsets to well within 0.5 ms, and finds them
// again from its samples.csv. The same samples solved with the offsets held
// at 0 fit 40 times worse. (Measured 2026-12-19: 40.06 and 39.94 ms, std
// 0.19–0.20 ms; image RMS 0.070 px free, 4.19 px held at 0. 12
// configurations, 48 settled rows for 52 parameters, stopped at the
// iteration limit once the plan left the clocks out; they had converged on
// the plan that counted them. While tracked samples went unweighted, and
// settled rows read back took their readings from the log, the second run
// differed from the first: 0.0709 px against 0.0704.)
// The default experiment shortened to 16 configurations, its joint log's
// clock `clock` (recording keys, replacing clock_offset), tracked with the
// moving arm's frames and solved with `time_offset` (solver.time_offset).
std::string ClockConfig(const std::string& clock, const std::string& time_offset) {
  std::string config = Slurp(kSource + "/samples/default.yaml");
  config = Replace(config, "\n  count: 60\n", "\n  count: 16\n");
  config = Replace(config, "      clock_offset: 0.013 ", "      " + clock + " ");
  config = Replace(config, "  loss_scale: 0.03\n", "  loss_scale: 0.3\n  time_offset: " + time_offset + "\n");
  config = Replace(config, "  folds: 5 ", "  folds: 0 ");
  return config + "tracker:\n  motion: {enabled: true}\n";
}

TEST(AppCli, ARecordingWhoseJointLogIs40MillisecondsOffGivesItsClocks) {
  TempDir dir;
  const std::string config = ClockConfig("clock_offset: 0.040", "{free: true}");
  const std::string out = dir / "out";
  const Outcome free = RunAutocal("run '" + dir.Write("free.yaml", config) + "' --out '" + out + "'");
  ASSERT_EQ(free.exit_code, 0) << free.output;
  EXPECT_NE(free.output.find("moving arm: "), std::string::npos) << free.output;
  const YAML::Node fit = YAML::LoadFile(out + "/result.yaml");
  for (const char* name : {"left.time_offset", "right.time_offset"}) {
    const YAML::Node p = fit["parameters"][name];
    ASSERT_TRUE(p && p["free"].as<bool>()) << name;
    EXPECT_NEAR(p["value"].as<double>(), 0.040, 0.0005) << name;
    EXPECT_LT(p["std"].as<double>(), 0.0005) << name;
  }
  const double free_rms = fit["image_rms"].as<double>();
  EXPECT_LT(free_rms, 0.2);
  // Again: the samples now come back from samples.csv, weighted by their
  // sigma as the tracked ones were, so the solve is the same.
  const Outcome again = RunAutocal("run '" + (dir / "free.yaml") + "' --out '" + out + "'");
  EXPECT_NE(again.output.find("track: reusing"), std::string::npos) << again.output;
  const YAML::Node refit = YAML::LoadFile(out + "/result.yaml");
  EXPECT_NEAR(refit["image_rms"].as<double>(), free_rms, 1e-6 * free_rms);
  EXPECT_NEAR(refit["parameters"]["left.time_offset"]["value"].as<double>(),
              fit["parameters"]["left.time_offset"]["value"].as<double>(), 1e-7);

  const Outcome held = RunAutocal("run '" + dir.Write("held.yaml", Replace(config, "time_offset: {free: true}",
                                                                          "time_offset: {free: false, start: 0}")) +
                                  "' --out '" + out + "'");
  EXPECT_NE(held.output.find("simulate: reusing the recording"), std::string::npos) << held.output;
  EXPECT_GT(YAML::LoadFile(out + "/result.yaml")["image_rms"].as<double>(), 10 * free_rms);
}

// The same with a joint-log clock that gains 300 ppm on the cameras' (11 ms
// over the 38 s recording) and solver.time_offset.drift: both rates come out
// at the truth within 4 std and 20 ppm, the offsets within 0.5 ms, and the
// console lists them with the rig. (Measured 2026-12-19: 297.8 and 302.5
// ppm, std 15 ppm; offsets 13.13 and 12.92 ms, std 0.35 ms.)
TEST(AppCli, ARecordingWhoseClockDriftsGivesItsRate) {
  TempDir dir;
  const std::string config =
      ClockConfig("clock_drift: 3.0e-4\n      clock_offset: 0.013", "{free: true, drift: true}");
  const std::string out = dir / "out";
  const Outcome run = RunAutocal("run '" + dir.Write("drift.yaml", config) + "' --out '" + out + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("left.time_drift"), std::string::npos) << run.output;
  const YAML::Node fit = YAML::LoadFile(out + "/result.yaml");
  for (const char* name : {"left.time_drift", "right.time_drift"}) {
    const YAML::Node p = fit["parameters"][name];
    ASSERT_TRUE(p && p["free"].as<bool>()) << name;
    EXPECT_NEAR(p["value"].as<double>(), 3.0e-4, std::min(2e-5, 4 * p["std"].as<double>())) << name;
  }
  for (const char* name : {"left.time_offset", "right.time_offset"})
    EXPECT_NEAR(fit["parameters"][name]["value"].as<double>(), 0.013, 0.0005) << name;
}

TEST(AppCli, TaskSpaceRunFromPhi0FailsWithTheCollapse) {
  TempDir dir;
  const Outcome o = RunAutocal("run '" + kSource + "/samples/paper_planar.yaml' --residual task --out '" +
                               (dir / "out") + "'");
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("status: degenerate"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("collapsed"), std::string::npos) << o.output;
}

TEST(AppCli, SimulateCalibratePredictRoundTrip) {
  TempDir dir;
  const std::string config = kSource + "/samples/paper_planar.yaml";
  ASSERT_EQ(RunAutocal("simulate '" + config + "' --samples-only --out '" + (dir / "s.csv") + "'").exit_code, 0);
  const Outcome cal = RunAutocal("calibrate '" + config + "' --samples '" + (dir / "s.csv") + "' --out '" +
                                 (dir / "r.yaml") + "'");
  ASSERT_EQ(cal.exit_code, 0) << cal.output;
  const Outcome pred = RunAutocal("predict '" + (dir / "r.yaml") + "' --samples '" + (dir / "s.csv") +
                                  "' --out '" + (dir / "p.csv") + "'");
  ASSERT_EQ(pred.exit_code, 0) << pred.output;
  // Predictions of the calibrated model reproduce the (noise-free) samples.
  std::ifstream s(dir / "s.csv"), p(dir / "p.csv");
  std::string sl, pl;
  std::getline(s, sl);
  std::getline(p, pl);
  EXPECT_EQ(pl.substr(0, 46), "joint_1,joint_2,cam_right,cam_left,u_left,v_le");
  int rows = 0;
  while (std::getline(s, sl) && std::getline(p, pl)) {
    std::vector<double> a, b;
    std::stringstream sa(sl), sb(pl);
    for (std::string f; std::getline(sa, f, ',');) a.push_back(std::stod(f));
    for (std::string f; std::getline(sb, f, ',');) b.push_back(std::stod(f));
    EXPECT_NEAR(b[4], a[4], 1e-12);  // u_left
    EXPECT_NEAR(b[6], a[5], 1e-12);  // u_right
    ++rows;
  }
  EXPECT_EQ(rows, 81);
}

TEST(AppCli, CheckReportsUnidentifiableFreeSet) {
  TempDir dir;
  const std::string bad = dir.Write("b.yaml", Replace(kValid, "{convention: dh, theta_off: 0.1, a: 0.4, free: [theta_off, a]}",
                                                      "{convention: dh, theta_off: 0.1, a: 0.4, free: [theta_off, s, a]}"));
  const Outcome o = RunAutocal("check '" + bad + "' --residual task");
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("head.1.s changes no residual"), std::string::npos) << o.output;
  const Outcome good = RunAutocal("check '" + kSource + "/samples/paper_planar.yaml'");
  EXPECT_EQ(good.exit_code, 0) << good.output;
  // run refuses to calibrate an unidentifiable free set.
  const Outcome run = RunAutocal("run '" + bad + "' --residual task --out '" + (dir / "o") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
}

// autocal plan writes a configurations CSV that a simulation reads back
// (data.simulate.configurations: FILE); a rig that sees nothing is exit 1.
TEST(AppCli, PlanWritesConfigurationsThatASimulationReads) {
  TempDir dir;
  const Outcome plan = RunAutocal("plan '" + kSource + "/samples/stereo_arm6.yaml' --count 40 --candidates 4000 --out '" +
                                  (dir / "c.csv") + "'");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_NE(plan.output.find("planned 40 configurations from 4000 candidates"), std::string::npos) << plan.output;
  EXPECT_NE(plan.output.find("joint travel"), std::string::npos) << plan.output;
  std::ifstream csv(dir / "c.csv");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) rows += !line.empty() && line[0] != '#';
  EXPECT_EQ(rows, 41);  // the header and 40 configurations
  std::string config = Slurp(kSource + "/samples/stereo_arm6.yaml");
  const size_t a = config.find("    random:"), b = config.find("    noise:");
  config.replace(a, b - a, "    configurations: c.csv\n");
  const std::string path = dir.Write("planned.yaml", config);
  const Outcome cal = RunAutocal("calibrate '" + path + "' --out '" + (dir / "r.yaml") + "'");
  EXPECT_EQ(cal.exit_code, 0) << cal.output;
  EXPECT_NE(cal.output.find("RMS 0."), std::string::npos) << cal.output;
  // Nothing is 400 px inside a 640 × 480 image: a sentence and exit 1.
  const std::string blind = dir.Write("blind.yaml", config + "\nplan: {margin: 400, count: 10, candidates: 100}\n");
  const Outcome none = RunAutocal("plan '" + blind + "' --out '" + (dir / "none.csv") + "'");
  EXPECT_EQ(none.exit_code, 1) << none.output;
  EXPECT_NE(none.output.find("had the tip outside an image"), std::string::npos) << none.output;
  EXPECT_FALSE(fs::exists(dir / "none.csv"));
  EXPECT_EQ(RunAutocal("plan '" + blind + "' --criterion e --out '" + (dir / "x.csv") + "'").exit_code, 2);
}

// A real rig's first steps:
// import urdf writes a rig.arm that loads; simulate takes configurations from
// a CSV; calibrate and run take --samples with no data section; predict takes
// a config; a tracked run's dropped configurations go to samples.dropped.csv.
TEST(AppCli, ARealRigsFirstSteps) {
  TempDir dir;
  // import urdf → a rig.arm section that a config can use as it is.
  const Outcome imported = RunAutocal("import urdf '" + kSource + "/samples/urdf/ur5.urdf' --base base_link --tip ee_link "
                                      "--tip-offset 0.02,0.1,0 --out '" + (dir / "arm.yaml") + "'");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  EXPECT_NE(imported.output.find("6 joints"), std::string::npos) << imported.output;
  std::ifstream arm_file(dir / "arm.yaml");
  std::stringstream arm;
  arm << arm_file.rdbuf();
  EXPECT_NE(arm.str().find("shoulder_lift_joint"), std::string::npos);
  std::ifstream sample_file(kSource + "/samples/fixed_cameras.yaml");
  std::stringstream sample;
  sample << sample_file.rdbuf();
  // The sample's arm is what the import writes.
  const std::string sample_arm = sample.str().substr(sample.str().find("  arm:"), sample.str().find("  cameras:") - sample.str().find("  arm:"));
  EXPECT_NE(arm.str().find(sample_arm), std::string::npos) << sample_arm;
  EXPECT_EQ(RunAutocal("import urdf '" + kSource + "/samples/urdf/ur5.urdf' --base base_link --tip nowhere --out '" +
                       (dir / "x.yaml") + "'").exit_code, 2);

  // simulate --configurations: the rows of a CSV instead of the config's.
  const std::string config = kSource + "/samples/fixed_cameras.yaml";
  dir.Write("configs.csv", "joint_1,joint_2,joint_3,joint_4,joint_5,joint_6\n"
                           "0.3,-1.2,1.0,-0.5,0.7,0.2\n0.1,-1.5,1.2,-0.3,0.9,-0.4\n-0.2,-1.0,0.8,0.4,1.1,0.6\n");
  const Outcome three = RunAutocal("simulate '" + config + "' --samples-only --configurations '" + (dir / "configs.csv") +
                                   "' --out '" + (dir / "three.csv") + "'");
  EXPECT_EQ(three.exit_code, 0) << three.output;
  EXPECT_NE(three.output.find("3 samples"), std::string::npos) << three.output;

  // A config without a data section calibrates from --samples.
  const Outcome simulated =
      RunAutocal("simulate '" + config + "' --samples-only --out '" + (dir / "fc.csv") + "'");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  std::string no_data = sample.str();
  no_data.erase(no_data.find("\ndata:"), no_data.find("\nsolver:") - no_data.find("\ndata:"));
  const std::string bare = dir.Write("bare.yaml", no_data);
  const Outcome cal = RunAutocal("calibrate '" + bare + "' --samples '" + (dir / "fc.csv") + "' --out '" +
                                 (dir / "r.yaml") + "'");
  EXPECT_EQ(cal.exit_code, 0) << cal.output;
  EXPECT_NE(cal.output.find("after initialisation"), std::string::npos) << cal.output;
  const Outcome run = RunAutocal("run '" + bare + "' --samples '" + (dir / "fc.csv") + "' --out '" + (dir / "out") + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir / "out/export/camera_poses.yaml"));
  const Outcome nothing = RunAutocal("calibrate '" + bare + "' --out '" + (dir / "r2.yaml") + "'");
  EXPECT_EQ(nothing.exit_code, 2) << nothing.output;
  EXPECT_NE(nothing.output.find("has no data section; give the samples with --samples"), std::string::npos)
      << nothing.output;

  // predict with a config: its nominal rig, or with --truth its true one.
  for (const std::string flag : {"", " --truth"}) {
    const Outcome pred = RunAutocal("predict '" + config + "'" + flag + " --samples '" + (dir / "configs.csv") +
                                    "' --out '" + (dir / "p.csv") + "'");
    EXPECT_EQ(pred.exit_code, 0) << pred.output;
    EXPECT_NE(pred.output.find("3 predictions"), std::string::npos) << pred.output;
  }
  EXPECT_EQ(RunAutocal("predict '" + bare + "' --truth --samples '" + (dir / "configs.csv") + "' --out '" +
                       (dir / "p.csv") + "'").exit_code, 2);
}

TEST(AppCli, UsageErrorsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(RunAutocal("").exit_code, 2);
  EXPECT_EQ(RunAutocal("frobnicate").exit_code, 2);
  EXPECT_EQ(RunAutocal("calibrate").exit_code, 2);
  const Outcome help = RunAutocal("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* cmd : {"run", "calibrate", "simulate", "predict", "check", "plan", "track", "export"})
    EXPECT_NE(help.output.find(cmd), std::string::npos) << cmd;
  EXPECT_EQ(RunAutocal("run --help").exit_code, 0);
  const Outcome video = RunAutocal("simulate '" + kSource + "/samples/paper_planar.yaml' --out /tmp/x");
  EXPECT_EQ(video.exit_code, 2);
  EXPECT_NE(video.output.find("--samples-only"), std::string::npos);
}

}  // namespace
