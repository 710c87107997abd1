// Inputs that once went wrong, each reproduced as it
// was found: a crash, a false success, a silently ignored column, a unit mixed
// up, a setting lost on the way through recording.yaml. Runs the built binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/common/cli.h"
#include "tests/common/text.h"

namespace {

using autocal::testing::Slurp;
using autocal::testing::Replace;

namespace fs = std::filesystem;
using autocal::testing::Outcome;
using autocal::testing::RunAutocal;
const std::string kSource = AUTOCAL_SOURCE_DIR;

class Findings : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = autocal::testing::ScratchDir("autocal_findings");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) const {
    return autocal::testing::WriteIn(dir_, name, text);
  }
  std::string Q(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  fs::path dir_;
};

// Every head link left at 0 in the nominal rig. The tip is then in
// front of the cameras but far outside both images; check and run crashed on
// an empty Jacobian. check must answer, and run calibrates (calibrate alone
// converges from this start).
TEST_F(Findings, NominalHeadAtZeroIsAnsweredNotACrash) {
  // stereo_arm6 as it was found: its configurations reaching back towards the
  // head (outside the PUMA's published limits, which are dropped here).
  std::string c = std::regex_replace(Slurp(kSource + "/samples/stereo_arm6.yaml"),
                                     std::regex(R"(limits: \[[^\]]*\], )"), "");
  const size_t a = c.find("      ranges:"), b = c.find("    noise:");
  c.replace(a, b - a, R"(      ranges:
        joint_1: [2.54, 3.74]
        joint_2: [-2.37, -0.77]
        joint_3: [0.77, 2.37]
        joint_4: [-1.5, 1.5]
        joint_5: [-1.2, 1.2]
        joint_6: [-3.14, 3.14]
        cam_right: [-0.2, 0.0]
        cam_left: [-0.2, 0.0]
)");
  c = Replace(c, "- {convention: dh, s: 0.03, alpha: -pi/2, free: [theta_off, s, a, alpha]}",
              "- {convention: dh, free: [theta_off, s, a, alpha]}");
  c = Replace(c, "- {convention: hayati, a: -0.25, free:", "- {convention: hayati, free:");
  c = Replace(c, "- {convention: dh, alpha: pi/2, free: [theta_off, s, a, alpha]}\n    - {convention: dh, s: -0.03,",
              "- {convention: dh, free: [theta_off, s, a, alpha]}\n    - {convention: dh,");
  const std::string path = Write("zero_head.yaml", c);
  const Outcome check = RunAutocal("check '" + path + "'");
  EXPECT_TRUE(check.exit_code == 0 || check.exit_code == 1) << check.output;
  EXPECT_NE(check.output.find("outside"), std::string::npos) << check.output;
  const Outcome run = RunAutocal("run '" + path + "' --out " + Q("out"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("status: converged"), std::string::npos) << run.output;
}

// The other way round: the nominal head turns the cameras away, so
// the tip is behind a camera in every configuration. Nothing can be evaluated
// at that start: one sentence, exit 2, for check and run alike.
TEST_F(Findings, TipBehindTheCamerasEverywhereIsBadInput) {
  std::string c = Slurp(kSource + "/samples/paper_planar.yaml");
  c = Replace(c, "{convention: dh, s: 0.1, alpha: pi/2}", "{convention: dh, s: 0.1}");
  c = Replace(c, "{convention: dh, theta_off: 0.1, alpha: -pi/2, free: [theta_off]}",
              "{convention: dh, theta_off: 0.1, free: [theta_off]}");
  c = Replace(c, "      head.1.a: 0.36\n", "      head.1.a: 0.36\n      head.0.alpha: pi/2\n      head.2.alpha: -pi/2\n");
  const std::string path = Write("behind.yaml", c);
  for (const std::string& cmd : {"check '" + path + "'", "run '" + path + "' --out " + Q("out")}) {
    const Outcome o = RunAutocal(cmd);
    EXPECT_EQ(o.exit_code, 2) << cmd << "\n" << o.output;
    EXPECT_NE(o.output.find("behind"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find(path), std::string::npos) << o.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "result.yaml"));
}

// With no length fixed the overall scale is free; calibrate said
// "converged" and wrote usable: true. It must fail, name the scale and say
// which length to fix.
TEST_F(Findings, FreeScaleIsNeverUsable) {
  const std::string path = Write("scale.yaml", Replace(Slurp(kSource + "/samples/paper_planar.yaml"),
                                                       "{convention: dh, s: 0.1, alpha: pi/2}",
                                                       "{convention: dh, s: 0.1, alpha: pi/2, free: [s]}"));
  const Outcome o = RunAutocal("calibrate '" + path + "' --out " + Q("r.yaml"));
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("overall scale"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("fix one length"), std::string::npos) << o.output;
  const std::string result = Slurp(dir_ / "r.yaml");
  EXPECT_NE(result.find("usable: false"), std::string::npos) << result;
  EXPECT_EQ(result.find("status: converged"), std::string::npos) << result;
}

// A column the rig does not have was silently ignored.
TEST_F(Findings, UnknownSamplesColumnIsAnError) {
  const std::string config = kSource + "/samples/stereo_arm6.yaml";
  ASSERT_EQ(RunAutocal("simulate '" + config + "' --samples-only --out " + Q("s.csv")).exit_code, 0);
  std::string csv = Slurp(dir_ / "s.csv");
  std::istringstream lines(csv);
  std::string header, row, with7;
  std::getline(lines, header);
  with7 = header + ",joint_7\n";
  while (std::getline(lines, row)) with7 += row + ",0.5\n";
  const std::string bad = Write("s7.csv", with7);
  const Outcome o = RunAutocal("calibrate '" + config + "' --samples '" + bad + "' --out " + Q("r.yaml"));
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find(bad + ":1:"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("joint_7"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "r.yaml"));
  // A documented extra column (the tracker's quality) is fine.
  std::string quality = header + ",quality_left\n";
  std::istringstream again(csv);
  std::getline(again, row);
  while (std::getline(again, row)) quality += row + ",0.9\n";
  const Outcome ok = RunAutocal("calibrate '" + config + "' --samples '" + Write("sq.csv", quality) + "' --out " +
                                Q("r.yaml"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

// The image-space figures are the ones validation and the report
// use, whatever residual was solved, and a sized camera's unit is px. After a
// task-space fit (residuals in metres), validation compared the held-out
// pixels with σ̂ in metres.
TEST_F(Findings, ValidationAfterATaskSpaceFitComparesPixelsWithPixels) {
  // stereo_arm6 without distortion (the task-space residual cannot model it).
  std::string c = Slurp(kSource + "/samples/stereo_arm6.yaml");
  for (int k = 0; k < 2; ++k)
    c = Replace(c, "k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]", "free: [f, aspect, u_off, v_off]");
  for (const char* truth : {"      left.k1: -0.241159\n", "      left.k2: 0.107939\n", "      right.k1: -0.250567\n",
                            "      right.k2: 0.110422\n"})
    c = Replace(c, truth, "");
  const std::string path = Write("task.yaml", c);
  const Outcome o = RunAutocal("run '" + path + "' --residual task --out " + Q("out"));
  ASSERT_TRUE(o.exit_code == 0 || o.exit_code == 1) << o.output;
  // The task-space fit's own RMS is in metres; what validation compares is in
  // pixels on both sides: the image-space σ̂ at the estimate is of the order of
  // the 0.3 px noise, where the metric one is of the order of millimetres.
  EXPECT_NE(o.output.find("task-space RMS "), std::string::npos) << o.output;
  const size_t at = o.output.find("against the fit's σ̂ ");
  ASSERT_NE(at, std::string::npos) << o.output;
  const double sigma = std::stod(o.output.substr(at + std::string("against the fit's σ̂ ").size()));
  EXPECT_GT(sigma, 0.1) << o.output;
  const std::string result = Slurp(dir_ / "out" / "result.yaml");
  EXPECT_NE(result.find("image_rms:"), std::string::npos);
  EXPECT_NE(result.find("image_sigma:"), std::string::npos);
  // A sized camera's residuals are in px, never "image units".
  const Outcome arm6 = RunAutocal("calibrate '" + kSource + "/samples/stereo_arm6.yaml' --out " + Q("r6.yaml"));
  ASSERT_EQ(arm6.exit_code, 0) << arm6.output;
  EXPECT_EQ(arm6.output.find("image units"), std::string::npos) << arm6.output;
  EXPECT_TRUE(std::regex_search(arm6.output, std::regex("RMS 0\\.[23][0-9]* px"))) << arm6.output;
}

// recording.yaml kept only part of the config, so `track` on it
// used other settings than `run` did.
TEST_F(Findings, RecordingConfigKeepsEverySetting) {
  std::string c = Slurp(kSource + "/samples/default.yaml");
  c = Replace(c, "\n  count: 60\n", "\n  count: 2\n");
  c = Replace(c, "  min_run: 6", "  min_run: 1");
  c = Replace(c, "      fps: 30", "      fps: 5");
  c += "\ntracker: {min_detections: 2, max_spread: 0.75, background: knn}\ncheck: {weak_threshold: 1e-5}\n";
  c = Replace(c, "solver:\n  residual: image", "solver:\n  residual: image\n  outlier_threshold: 3.5");
  c = Replace(c, "validation:\n  folds: 5", "validation:\n  folds: 4");
  const std::string path = Write("c.yaml", c);
  const Outcome o = RunAutocal("simulate '" + path + "' --out " + Q("rec"));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const std::string rec = Slurp(dir_ / "rec" / "recording.yaml");
  for (const char* expected : {"min_detections: 2", "max_spread: 0.75", "background: knn", "weak_threshold: 1e-05",
                               "outlier_threshold: 3.5", "folds: 4", "s: -0.298"})
    EXPECT_NE(rec.find(expected), std::string::npos) << expected << " in\n" << rec;
  EXPECT_EQ(rec.find("0.29799999"), std::string::npos) << rec;
}

// A rig with several points whose samples see only one of them: check took
// the samples' configurations and predicted the tip at each, so the seen
// point's parameters changed no residual and a determined free set was called
// unidentifiable. It judges each configuration at the point its sample saw.
TEST_F(Findings, CheckJudgesEachSampleAtThePointItSaw) {
  std::string config = Slurp(kSource + "/samples/fixed_cameras.yaml");
  config = Replace(config, "a: 0.1, free: [theta_off, s, a], limits", "a: 0.1, free: [], limits");
  config = Replace(config, "  cameras:\n",
                   "  points:\n    - {name: led1, theta_off: 2.1, s: 0.04, a: 0.07, free: [theta_off, s, a]}\n"
                   "  cameras:\n");
  const std::string path = Write("points.yaml", config);
  ASSERT_EQ(RunAutocal("simulate " + Q("points.yaml") + " --samples-only --out " + Q("all.csv")).exit_code, 0);
  // Only the rows of led1.
  std::istringstream all(Slurp((dir_ / "all.csv").string()));
  std::string line, kept;
  std::getline(all, line);
  kept = line + "\n";
  int rows = 0;
  while (std::getline(all, line))
    if (line.find(",led1") != std::string::npos) kept += line + "\n", ++rows;
  ASSERT_GT(rows, 50);
  Write("led1.csv", kept);
  const Outcome o = RunAutocal("check " + Q("points.yaml") + " --samples " + Q("led1.csv"));
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(o.output.find("changes no residual"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("identifiable"), std::string::npos) << o.output;
}

}  // namespace
