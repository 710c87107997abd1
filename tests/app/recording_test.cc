// Simulated recordings (autocal simulate): a folder like a real recording,
// consistent with itself and with `autocal predict`, deterministic.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "config/experiment.h"

namespace {

namespace fs = std::filesystem;

int Shell(const std::string& cmd) {
  const int status = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int Col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv ReadCsv(const fs::path& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) csv.header.push_back(f);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) row.push_back(std::stod(f));
    csv.rows.push_back(row);
  }
  return csv;
}

int CountFrames(const fs::path& video) {
  cv::VideoCapture cap(video.string());
  int n = 0;
  cv::Mat frame;
  while (cap.read(frame)) ++n;
  return n;
}

// samples/default.yaml with five chosen configurations instead of random ones:
// two seen by both cameras, one where the arm hides the tip from both, one with
// the left camera turned away, and one more in view.
std::string TestConfig() {
  std::ifstream in(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t a = s.find("    plan: {}"), b = s.find("    noise:");
  s.replace(a, b - a, R"(    configurations:
      columns: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6, cam_right, cam_left]
      rows:
        - [3.210519, -2.056778, 1.714386, -0.460893, 0.14351, -0.871019, -0.052551, -0.115469]
        - [2.881478, -1.102008, 2.335394, -0.019322, -0.286453, -1.793207, -0.193653, -0.18448]
        - [3.116039, -1.129304, 1.407392, 0.235406, -0.181071, 3.076147, -0.022383, -0.1345]
        - [2.881478, -1.102008, 2.335394, -0.019322, -0.286453, -1.793207, -0.193653, -0.9]
        - [2.839568, -1.643514, 1.793574, 1.167142, 0.585038, -2.559273, -0.020321, -0.113424]
)");
  const size_t f = s.find("      fps: 30");
  s.replace(f, 13, "      fps: 10");
  return s;
}

// The recording is rendered once for the whole suite: by the CTest fixture
// RecordingFixture.Render (tests/CMakeLists.txt), or, when the tests run on
// their own, by the first test that needs it. Outputs of the tests go to a
// scratch folder of their own process.
const fs::path kFixture = AUTOCAL_RECORDING_FIXTURE;
const std::string kBinary = AUTOCAL_BINARY;

int Render() {
  fs::remove_all(kFixture);
  fs::create_directories(kFixture);
  std::ofstream(kFixture / "config.yaml") << TestConfig();
  return Shell("'" + kBinary + "' simulate '" + (kFixture / "config.yaml").string() + "' --out '" +
               (kFixture / "a").string() + "'");
}

TEST(RecordingFixture, Render) { ASSERT_EQ(Render(), 0); }

class RecordingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(kFixture / "a" / "recording.yaml")) {
      ASSERT_EQ(Render(), 0);
    }
    dir_ = kFixture;
    scratch_ = fs::temp_directory_path() / ("autocal_recording_" + std::to_string(::getpid()));
    fs::create_directories(scratch_);
    bin_ = kBinary;
  }
  static void TearDownTestSuite() { fs::remove_all(scratch_); }
  static fs::path dir_, scratch_;
  static std::string bin_;
};
fs::path RecordingTest::dir_;
fs::path RecordingTest::scratch_;
std::string RecordingTest::bin_;

TEST_F(RecordingTest, FolderHoldsEveryFileOfARecording) {
  for (const char* f : {"left.avi", "right.avi", "left_frames.csv", "right_frames.csv", "joints.csv",
                        "truth.yaml", "truth_samples.csv", "recording.yaml"})
    EXPECT_TRUE(fs::exists(dir_ / "a" / f)) << f;
}

TEST_F(RecordingTest, FrameCountsEqualTimestampRowsAndTimesIncrease) {
  for (const char* cam : {"left", "right"}) {
    const Csv ts = ReadCsv(dir_ / "a" / (std::string(cam) + "_frames.csv"));
    EXPECT_EQ(CountFrames(dir_ / "a" / (std::string(cam) + ".avi")), static_cast<int>(ts.rows.size())) << cam;
    for (size_t i = 1; i < ts.rows.size(); ++i) EXPECT_GT(ts.rows[i][1], ts.rows[i - 1][1]) << cam << " row " << i;
  }
  const Csv log = ReadCsv(dir_ / "a" / "joints.csv");
  ASSERT_GT(log.rows.size(), 100u);
  for (size_t i = 1; i < log.rows.size(); ++i) EXPECT_GT(log.rows[i][0], log.rows[i - 1][0]);
  const Csv left = ReadCsv(dir_ / "a" / "left_frames.csv");
  // The log (on its own clock, 13 ms ahead) covers the whole video.
  EXPECT_LE(log.rows.front()[0], left.rows.front()[1] + 0.013);
  EXPECT_GE(log.rows.back()[0], left.rows.back()[1] + 0.013 - 0.01);
}

TEST_F(RecordingTest, TruthSamplesEqualPredictOnTheirOwnAngles) {
  const fs::path a = dir_ / "a";
  ASSERT_EQ(Shell("'" + bin_ + "' predict '" + (a / "truth.yaml").string() + "' --samples '" +
                  (a / "truth_samples.csv").string() + "' --out '" + (scratch_ / "p.csv").string() + "'"), 0);
  const Csv truth = ReadCsv(a / "truth_samples.csv"), pred = ReadCsv(scratch_ / "p.csv");
  ASSERT_EQ(truth.rows.size(), 5u);
  ASSERT_EQ(pred.rows.size(), 5u);
  for (size_t i = 0; i < 5; ++i)
    for (const char* c : {"u_left", "v_left", "u_right", "v_right"})
      EXPECT_NEAR(truth.rows[i][truth.Col(c)], pred.rows[i][pred.Col(c)], 1e-9) << c << " row " << i;
}

TEST_F(RecordingTest, HiddenAndOutOfViewTipsAreFlagged) {
  const Csv t = ReadCsv(dir_ / "a" / "truth_samples.csv");
  const int l = t.Col("visible_left"), r = t.Col("visible_right");
  const std::vector<std::pair<int, int>> expected{{1, 1}, {1, 1}, {0, 0}, {0, 1}, {1, 1}};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(t.rows[i][l], expected[i].first) << "configuration " << i;
    EXPECT_EQ(t.rows[i][r], expected[i].second) << "configuration " << i;
  }
  // Where the tip is flagged visible, the video shows a bright blob there;
  // where the arm hides it, it does not.
  const Csv frames = ReadCsv(dir_ / "a" / "left_frames.csv");
  cv::VideoCapture cap((dir_ / "a" / "left.avi").string());
  std::vector<cv::Mat> video;
  for (cv::Mat f; cap.read(f);) {
    cv::Mat grey;
    cv::extractChannel(f, grey, 0);
    video.push_back(grey);
  }
  for (int i : {0, 2}) {
    const double tm = t.rows[i][t.Col("t")];
    size_t f = 0;
    while (f + 1 < frames.rows.size() && frames.rows[f + 1][1] <= tm) ++f;
    const int u = static_cast<int>(std::lround(t.rows[i][t.Col("u_left")]));
    const int v = static_cast<int>(std::lround(t.rows[i][t.Col("v_left")]));
    double peak;
    cv::minMaxLoc(video[f](cv::Rect(u - 2, v - 2, 5, 5)), nullptr, &peak);
    if (i == 0) EXPECT_GT(peak, 235) << "visible tip";
    else EXPECT_LT(peak, 200) << "hidden tip";
  }
}

TEST_F(RecordingTest, SameConfigAndSeedGiveIdenticalFiles) {
  ASSERT_EQ(Shell("'" + bin_ + "' simulate '" + (dir_ / "config.yaml").string() + "' --out '" +
                  (scratch_ / "b").string() + "'"), 0);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  for (const char* f : {"joints.csv", "left_frames.csv", "right_frames.csv", "truth_samples.csv", "truth.yaml",
                        "left.avi", "right.avi"})
    EXPECT_TRUE(bytes(dir_ / "a" / f) == bytes(scratch_ / "b" / f)) << f;
  // And an earlier recording is not overwritten without --force.
  EXPECT_EQ(Shell("'" + bin_ + "' simulate '" + (dir_ / "config.yaml").string() + "' --out '" +
                  (scratch_ / "b").string() + "'"), 2);
}

TEST_F(RecordingTest, RecordingConfigLoadsAsARealRecording) {
  autocal::config::Experiment e;
  autocal::config::InputError error;
  ASSERT_TRUE(autocal::config::LoadExperiment((dir_ / "a" / "recording.yaml").string(), &e, &error)) << error.Format();
  ASSERT_NE(e.recording(), nullptr);
  EXPECT_EQ(e.recording()->left_video, (dir_ / "a" / "left.avi").lexically_normal().string());
  EXPECT_EQ(e.simulation(), nullptr);
  EXPECT_EQ(e.rig.params.NumFree(), 52);
}

// Check on a recording config dereferenced a
// simulation it does not have (bus error). It checks the configurations the
// joint log settles at, before any tracking.
TEST_F(RecordingTest, CheckOnARecordingUsesTheSettledConfigurationsOfItsJointLog) {
  const fs::path log = scratch_ / "check.log";
  const int code = Shell("{ '" + bin_ + "' check '" + (dir_ / "a" / "recording.yaml").string() + "' > '" +
                         log.string() + "' 2>&1; }");
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(code, 1) << text;  // 5 configurations cannot identify 52 parameters
  EXPECT_NE(text.find("5 configurations"), std::string::npos) << text;
  EXPECT_NE(text.find("joint log"), std::string::npos) << text;
  EXPECT_NE(text.find("Not identifiable"), std::string::npos) << text;
}

// autocal run on a recording tracks it into the output folder first. This
// recording's head moves at every configuration, so no still-head segment
// sees the arm move and no background can show the tip: run stops after
// tracking with status 1 and says why.
TEST_F(RecordingTest, RunTracksARecordingIntoItsOutputFolder) {
  const fs::path out = scratch_ / "run";
  EXPECT_EQ(Shell("{ '" + bin_ + "' run '" + (dir_ / "a" / "recording.yaml").string() + "' --out '" + out.string() +
                  "' > '" + (scratch_ / "run.log").string() + "' 2>&1; }"), 1);
  std::ifstream log(scratch_ / "run.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("samples written to " + (out / "samples.csv").string()), std::string::npos) << text;
  EXPECT_NE(text.find("no configuration gave a sample"), std::string::npos) << text;
  EXPECT_NE(text.find("keep the head still while the arm visits several configurations"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out / "samples.csv"));
  EXPECT_TRUE(fs::exists(out / "backgrounds" / "left_segment0.png"));
  EXPECT_FALSE(fs::exists(out / "result.yaml"));
  // Each dropped configuration: one short line in the log, the whole
  // sentence in samples.dropped.csv.
  EXPECT_NE(text.find("dropped configuration 0 ("), std::string::npos) << text;
  EXPECT_NE(text.find(out.string() + "/samples.dropped.csv"), std::string::npos) << text;
  std::ifstream dropped(out / "samples.dropped.csv");
  std::string line;
  std::getline(dropped, line);
  EXPECT_EQ(line, "configuration,t_begin,t_end,reason,detail");
  int rows = 0;
  for (; std::getline(dropped, line); ++rows) EXPECT_NE(line.find("no frame shows anything tip-like"), std::string::npos) << line;
  EXPECT_GE(rows, 1);
  for (size_t at = 0; (at = text.find("  dropped configuration", at)) != std::string::npos; ++at)
    EXPECT_LT(text.find('\n', at) - at, 100u) << text.substr(at, text.find('\n', at) - at);
}

}  // namespace
