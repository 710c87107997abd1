// The YAML experiment reader and the samples CSV: the paper's config equals the
// rig pinned in docs/ARCHITECTURE.md §6, and the CSV round-trips.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <unistd.h>

#include "config/experiment.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "sim/samples.h"
#include "tests/common/rigs.h"
#include "tests/common/same_rig.h"
#include "tests/common/text.h"

namespace autocal::config {
namespace {

using autocal::testing::Slurp;

const std::string kSource = AUTOCAL_SOURCE_DIR;

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("autocal_config_test_" + name)).string();
}

TEST(ConfigExperiment, PaperPlanarMatchesThePinnedGeometry) {
  Experiment e;
  InputError error;
  ASSERT_TRUE(LoadExperiment(kSource + "/samples/paper_planar.yaml", &e, &error)) << error.Format();
  const model::Rig start = testing::PaperRig(testing::PaperStart());
  const model::Rig truth = testing::PaperRig(testing::PaperTruth());
  ASSERT_EQ(e.rig.params.size(), start.params.size());
  for (int i = 0; i < start.params.size(); ++i) {
    EXPECT_DOUBLE_EQ(e.rig.params[i].value, start.params[i].value) << start.params[i].name;
    EXPECT_EQ(e.rig.params[i].free, start.params[i].free) << start.params[i].name;
    EXPECT_DOUBLE_EQ(e.simulation()->truth.params[i].value, truth.params[i].value) << truth.params[i].name;
  }
  EXPECT_EQ(e.simulation()->configurations.size(), 81u);
  EXPECT_EQ(e.calibration.residual, model::ResidualKind::kImage);
  EXPECT_EQ(e.name, "paper_planar");
}

TEST(ConfigExperiment, AnglesMayBeWrittenWithPi) {
  const std::string path = TempPath("pi.yaml");
  std::ofstream(path) << R"(
rig:
  arm:
    - {alpha: pi/2, theta_off: -pi/4}
    - {alpha: 2*pi/3, theta_off: -pi}
  head: [{}, {}, {}, {}]
  cameras: {left: {f: 500}, right: {f: 500}}
data: {samples: none.csv}
)";
  Experiment e;
  InputError error;
  ASSERT_TRUE(LoadExperiment(path, &e, &error)) << error.Format();
  EXPECT_DOUBLE_EQ(e.rig.params[e.rig.params.Find("arm.0.alpha")].value, M_PI / 2);
  EXPECT_DOUBLE_EQ(e.rig.params[e.rig.params.Find("arm.0.theta_off")].value, -M_PI / 4);
  EXPECT_DOUBLE_EQ(e.rig.params[e.rig.params.Find("arm.1.alpha")].value, 2 * M_PI / 3);
  EXPECT_DOUBLE_EQ(e.rig.params[e.rig.params.Find("arm.1.theta_off")].value, -M_PI);
  // The samples path is taken from the config's folder.
  EXPECT_EQ(*e.samples_file(), (std::filesystem::path(path).parent_path() / "none.csv").string());
  std::remove(path.c_str());
}

// One ball: a simulated recording renders the rig's tip_radius unless its
// own key names another.
TEST(ConfigExperiment, TheRenderedBallIsTheRigsUnlessTheRecordingNamesOne) {
  auto load = [](const std::string& recording) {
    const std::string path = TempPath("ball.yaml");
    std::ofstream(path) << R"(
rig:
  arm: [{a: 0.5}, {a: 0.4}]
  head: [{}, {}, {}, {}]
  cameras: {left: {f: 500}, right: {f: 500}}
  tip_radius: 0.005
data:
  simulate:
    grid: {joint_1: [0, 0.1], cam_right: [0], cam_left: [0]}
    recording: )" << recording << "\n";
    Experiment e;
    InputError error;
    EXPECT_TRUE(LoadExperiment(path, &e, &error)) << error.Format();
    std::remove(path.c_str());
    return e.simulation() ? e.simulation()->recording.tip_radius : NAN;
  };
  EXPECT_EQ(load("{fps: 30}"), 0.005);
  EXPECT_EQ(load("{fps: 30, tip_radius: 0.008}"), 0.008);
}

// recording.world starts the imaging keys from a preset; the recording's
// own keys override it, whichever comes first in the file.
TEST(ConfigExperiment, AWorldPresetSetsTheImagingKeysTheRecordingMayOverride) {
  auto load = [](const std::string& recording) {
    const std::string path = TempPath("world.yaml");
    std::ofstream(path) << R"(
rig:
  arm: [{a: 0.5}, {a: 0.4}]
  head: [{}, {}, {}, {}]
  cameras: {left: {f: 500}, right: {f: 500}}
data:
  simulate:
    grid: {joint_1: [0, 0.1], cam_right: [0], cam_left: [0]}
    recording: )" << recording << "\n";
    Experiment e;
    InputError error;
    EXPECT_TRUE(LoadExperiment(path, &e, &error)) << error.Format();
    std::remove(path.c_str());
    return e.simulation() ? e.simulation()->recording : sim::RecordingOptions{};
  };
  const sim::RecordingOptions harsh = load("{world: harsh}");
  EXPECT_EQ(harsh.world, "harsh");
  EXPECT_EQ(harsh.defocus, 1.0);
  EXPECT_EQ(harsh.jpeg_quality, 70);
  EXPECT_EQ(harsh.sensor_noise, 3.0);
  EXPECT_TRUE(harsh.distractor);
  const sim::RecordingOptions sharp = load("{defocus: 0, world: harsh}");
  EXPECT_EQ(sharp.defocus, 0.0);
  EXPECT_EQ(sharp.jpeg_quality, 70);
  EXPECT_EQ(load("{fps: 30}").world, "none");
  EXPECT_EQ(load("{fps: 30}").defocus, 0.0);
}

// solver.time_offset.drift frees both clocks' drift rates (started at 0);
// a simulated recording's clock_drift is their truth; drift without free
// offsets is refused with a sentence.
TEST(ConfigExperiment, TheClocksDriftRatesAreFreedByTimeOffsetDrift) {
  auto load = [](const std::string& time_offset, Experiment* e, InputError* error) {
    const std::string path = TempPath("drift.yaml");
    std::ofstream(path) << R"(
rig:
  arm: [{a: 0.5}, {a: 0.4}]
  head: [{}, {}, {}, {}]
  cameras: {left: {f: 500}, right: {f: 500}}
data:
  simulate:
    grid: {joint_1: [0, 0.1], cam_right: [0], cam_left: [0]}
    recording: {clock_offset: 0.02, clock_drift: 4.0e-5}
solver:
  time_offset: )" << time_offset << "\n";
    const bool ok = LoadExperiment(path, e, error);
    std::remove(path.c_str());
    return ok;
  };
  Experiment e;
  InputError error;
  ASSERT_TRUE(load("{free: true, drift: true}", &e, &error)) << error.Format();
  for (const char* cam : {"left", "right"}) {
    const model::Parameter& p = e.rig.params[e.rig.params.Find(std::string(cam) + ".time_drift")];
    EXPECT_TRUE(p.free) << cam;
    EXPECT_EQ(p.value, 0.0) << cam;
    const model::Rig& truth = e.simulation()->truth;
    EXPECT_EQ(truth.params[truth.params.Find(std::string(cam) + ".time_drift")].value, 4.0e-5) << cam;
    EXPECT_EQ(truth.params[truth.params.Find(std::string(cam) + ".time_offset")].value, 0.02) << cam;
  }
  ASSERT_TRUE(load("{free: true}", &e, &error)) << error.Format();
  EXPECT_FALSE(e.rig.params[e.rig.params.Find("left.time_drift")].free);
  EXPECT_FALSE(load("{free: false, drift: true}", &e, &error));
  EXPECT_NE(error.message.find("needs their offsets free"), std::string::npos) << error.Format();
}

TEST(ConfigSamplesCsv, RoundTripsAndAcceptsAnyColumnOrder) {
  const model::Rig rig = testing::PaperRig(testing::PaperTruth());
  const auto samples = testing::PaperSamples();
  const std::string path = TempPath("samples.csv");
  std::string werr;
  ASSERT_TRUE(WriteSamplesCsv(path, rig.layout, samples, &werr)) << werr;
  std::vector<model::Sample> back;
  InputError error;
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  ASSERT_EQ(back.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(back[i].readings, samples[i].readings);
    EXPECT_EQ(back[i].u_left, samples[i].u_left);  // 17 digits: exact
    EXPECT_EQ(back[i].u_right, samples[i].u_right);
  }
  // Reordered columns, a comment, documented extra columns (the tracker's
  // quality, a t column) and a user's own x_ column.
  std::ofstream(path) << "# recorded by hand\nu_right,quality_left,cam_left,t,joint_2,x_note,joint_1,cam_right,u_left\n"
                      << "0.5,0.9,0.2,12.5,0.1,7,0.3,0.4,0.25\n";
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].readings, Eigen::Vector4d(0.3, 0.1, 0.4, 0.2));
  EXPECT_EQ(back[0].u_left, 0.25);
  EXPECT_EQ(back[0].u_right, 0.5);
  std::remove(path.c_str());
}

// A frame time and a sample's own noise estimate. Weights are
// σ_ref/σ with σ_ref the median sigma; without the column every weight is 1;
// a sigma that is not a positive number is an error naming its place.
TEST(ConfigSamplesCsv, ReadsFrameTimesAndSigmas) {
  const model::Rig rig = testing::PaperRig(testing::PaperTruth());
  const std::string path = TempPath("sigma.csv");
  std::ofstream(path) << "t,joint_1,joint_2,cam_right,cam_left,u_left,u_right,sigma\n"
                      << "1.5,0,0,0,0,0.1,0.2,0.1\n2.0,0,0,0,0,0.1,0.2,0.2\n2.5,0,0,0,0,0.1,0.2,0.4\n";
  std::vector<model::Sample> back;
  InputError error;
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[1].t, 2.0);
  EXPECT_EQ(back[2].sigma, 0.4);
  EXPECT_DOUBLE_EQ(back[0].weight, 2.0);
  EXPECT_DOUBLE_EQ(back[1].weight, 1.0);
  EXPECT_DOUBLE_EQ(back[2].weight, 0.5);
  std::ofstream(path) << "joint_1,joint_2,cam_right,cam_left,u_left,u_right\n0,0,0,0,0.1,0.2\n";
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  EXPECT_EQ(back[0].weight, 1.0);
  EXPECT_FALSE(back[0].t == back[0].t);  // no t: NaN
  // A settled configuration's row (the tracker's configuration ≥ 0) holds
  // its readings' medians: untimed, whatever its t; a moving frame's (−1)
  // keeps its t.
  std::ofstream(path) << "joint_1,joint_2,cam_right,cam_left,u_left,u_right,t,configuration\n"
                      << "0,0,0,0,0.1,0.2,1.5,0\n0,0,0,0,0.1,0.2,1.7,-1\n";
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  EXPECT_FALSE(back[0].t == back[0].t);
  EXPECT_EQ(back[1].t, 1.7);
  std::ofstream(path) << "joint_1,joint_2,cam_right,cam_left,u_left,u_right,sigma\n0,0,0,0,0.1,0.2,0\n";
  EXPECT_FALSE(ReadSamplesCsv(path, rig.layout, &back, &error));
  EXPECT_NE(error.Format().find(path + ":2:"), std::string::npos) << error.Format();
  EXPECT_NE(error.message.find("positive number of pixels"), std::string::npos) << error.message;
  std::remove(path.c_str());
}

// A moving-arm sample's move (the covariance counts a move's shared error):
// written when any sample has one, read back, −1 for a settled one; a move
// that is not an integer from −1 is an error naming its place.
TEST(ConfigSamplesCsv, WritesAndReadsEachMovingSamplesMove) {
  const model::Rig rig = testing::PaperRig(testing::PaperTruth());
  const std::string path = TempPath("move.csv");
  std::vector<model::Sample> samples(3);
  for (model::Sample& s : samples) s.readings = Eigen::VectorXd::Zero(rig.layout.NumReadings());
  samples[1].move = 4, samples[2].move = 7;
  std::string werr;
  ASSERT_TRUE(WriteSamplesCsv(path, rig.layout, samples, &werr)) << werr;
  std::vector<model::Sample> back;
  InputError error;
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].move, -1);
  EXPECT_EQ(back[1].move, 4);
  EXPECT_EQ(back[2].move, 7);
  samples[1].move = samples[2].move = -1;
  ASSERT_TRUE(WriteSamplesCsv(path, rig.layout, samples, &werr)) << werr;
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.find("move"), std::string::npos) << header;
  for (const char* bad : {"1.5", "-2"}) {
    std::ofstream(path) << "joint_1,joint_2,cam_right,cam_left,u_left,u_right,move\n0,0,0,0,0.1,0.2," << bad << "\n";
    EXPECT_FALSE(ReadSamplesCsv(path, rig.layout, &back, &error)) << bad;
    EXPECT_NE(error.Format().find(path + ":2:"), std::string::npos) << error.Format();
    EXPECT_NE(error.message.find("index of a moving-arm sample's move"), std::string::npos) << error.message;
  }
  std::remove(path.c_str());
}

// A column the rig does not have was silently ignored.
TEST(ConfigSamplesCsv, AColumnTheRigDoesNotHaveIsAnErrorNamingIt) {
  const model::Rig rig = testing::PaperRig(testing::PaperTruth());  // two joints, one-dimensional cameras
  const std::string path = TempPath("foreign.csv");
  struct Case {
    const char* header;
    const char* place;
    const char* says;
  };
  for (const Case& c : std::vector<Case>{
           {"joint_1,joint_2,joint_3,cam_right,cam_left,u_left,u_right", ":1:17:", "'joint_3' is not a reading"},
           {"joint_1,joint_2,cam_right,cam_left,u_left,v_left,u_right", ":1:43:", "one-dimensional"},
           {"joint_1,joint_2,cam_right,cam_left,u_left,u_right,quality", ":1:51:", "did you mean 'quality_left'"},
       }) {
    std::ofstream(path) << c.header << "\n0,0,0,0,0.1,0.2,0.3\n";
    std::vector<model::Sample> back;
    InputError error;
    EXPECT_FALSE(ReadSamplesCsv(path, rig.layout, &back, &error)) << c.header;
    EXPECT_NE(error.Format().find(path + c.place), std::string::npos) << error.Format();
    EXPECT_NE(error.message.find(c.says), std::string::npos) << error.message;
  }
  std::remove(path.c_str());
}

TEST(ConfigResult, WrittenResultLoadsAsTheSameRig) {
  for (bool timed : {false, true}) {
  solver::CalibrationResult r;
  r.rig = testing::Spatial3DRig(true);
  if (timed) {  // the clocks' offsets come back with the rig
    model::RigLayout layout = r.rig.layout;
    layout.timed = true;
    r.rig = model::WithLayout(r.rig, layout);
    r.rig.params[r.rig.params.Find("left.time_offset")].value = 0.0131;
    r.rig.params[r.rig.params.Find("right.time_offset")].value = -0.0042;
    r.rig.params[r.rig.params.Find("right.time_offset")].free = true;
    r.rig.params[r.rig.params.Find("left.time_drift")].value = 3.5e-5;  // and their drift rates
    r.rig.params[r.rig.params.Find("left.time_drift")].free = true;
    layout.tip_radius = 0.008;  // and the tip's ball
    r.rig = model::WithLayout(r.rig, layout);
  }
  r.std_dev.setConstant(r.rig.params.size(), 0.5);
  const std::string path = TempPath("result.yaml");
  std::string werr;
  ASSERT_TRUE(WriteResult(path, r, {"x", "m", nullptr}, &werr)) << werr;
  model::Rig back;
  InputError error;
  ASSERT_TRUE(LoadResultRig(path, &back, &error)) << error.Format();
  ASSERT_EQ(back.params.size(), r.rig.params.size());
  EXPECT_EQ(back.layout.head[1], model::Convention::kHayati);
  EXPECT_EQ(back.layout.timed, timed);
  EXPECT_EQ(back.layout.tip_radius, timed ? 0.008 : 0.0);
  for (int i = 0; i < back.params.size(); ++i) {
    EXPECT_EQ(back.params[i].value, r.rig.params[i].value) << back.params[i].name;
    EXPECT_EQ(back.params[i].free, r.rig.params[i].free);
  }
  // A result of the format before (conventions: and cameras: instead of
  // rig:) is refused with the way out, not misread.
  {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    std::string old = text.str();
    old.replace(old.find("autocal_result: 2"), 17, "autocal_result: 1");
    std::ofstream(path) << old;
  }
  EXPECT_FALSE(LoadResultRig(path, &back, &error));
  EXPECT_NE(error.message.find("this result is in format 1; this autocal reads format 2: run calibrate"),
            std::string::npos)
      << error.Format();
  std::remove(path.c_str());
  }
}

// `parameters` sets each free flag; one the rig's form refuses (here
// head.3.a, fixed 0 by the head's convention) is refused there too, naming
// the entry, rather than loading a rig that writes a result it cannot read
// (the result fuzzer found it).
TEST(ConfigResult, AFreeFlagTheRigRefusesIsRefusedInParameters) {
  solver::CalibrationResult r;
  r.rig = testing::Spatial3DRig(true);
  r.std_dev.setConstant(r.rig.params.size(), 0.5);
  const std::string path = TempPath("result_free.yaml");
  std::string werr;
  ASSERT_TRUE(WriteResult(path, r, {"x", "m", nullptr}, &werr)) << werr;
  std::string text;
  {
    std::ifstream in(path);
    std::stringstream all;
    all << in.rdbuf();
    text = all.str();
  }
  const std::string entry = "head.3.a: {value: 0, std: ~, free: false}";
  ASSERT_NE(text.find(entry), std::string::npos) << text;
  text.replace(text.find(entry), entry.size(), "head.3.a: {value: 0, std: ~, free: true}");
  std::ofstream(path) << text;
  model::Rig back;
  InputError error;
  EXPECT_FALSE(LoadResultRig(path, &back, &error));
  EXPECT_NE(error.message.find("head.3.a cannot be free: it is redundant"), std::string::npos) << error.Format();
  EXPECT_GT(error.line, 0);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace autocal::config

namespace autocal::config {
namespace {

TEST(ConfigRandom, HeadHoldKeepsTheHeadStillForRunsOfConfigurations) {
  // stereo_arm6 with 60 random configurations, the head still for runs of 6.
  std::ifstream in(kSource + "/samples/stereo_arm6.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml.replace(yaml.find("      count: 200"), 16, "      count: 60\n      head_hold: 6");
  const std::string path = kSource + "/samples/.head_hold_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << yaml;
  Experiment e;
  InputError error;
  const bool loaded = LoadExperiment(path, &e, &error);
  std::remove(path.c_str());
  ASSERT_TRUE(loaded) << error.Format();
  const auto& q = e.simulation()->configurations;
  ASSERT_EQ(q.size(), 60u);
  const int n = e.rig.layout.NumJoints();
  int changes = 0;
  for (size_t i = 1; i < q.size(); ++i) {
    const bool head_moved = q[i][n] != q[i - 1][n] || q[i][n + 1] != q[i - 1][n + 1];
    changes += head_moved;
    if (i % 6 != 0) {
      EXPECT_FALSE(head_moved) << "configuration " << i;
    }
    EXPECT_NE(q[i][0], q[i - 1][0]);  // the arm moves every time
  }
  EXPECT_EQ(changes, 9);  // ten head poses
}

}  // namespace
}  // namespace autocal::config

namespace autocal::config {
namespace {

// Writing a config and reading it back gives every field
// back, for every sample config, with numbers in their shortest exact form.
TEST(ConfigRoundTrip, EverySampleConfigWritesAndLoadsBackTheSame) {
  int configs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/samples")) {
    if (entry.path().extension() != ".yaml") continue;
    // Not the hidden copies other tests write beside the samples while they
    // run (ConfigRandom's .head_hold_*, this test's .roundtrip_*): run in
    // parallel, one was listed here and gone by the time it was loaded.
    if (entry.path().filename().string().front() == '.') continue;
    ++configs;
    Experiment e;
    InputError error;
    ASSERT_TRUE(LoadExperiment(entry.path().string(), &e, &error)) << error.Format();
    const std::string folder = entry.path().parent_path().string();
    const std::string text = ExperimentYaml(e, folder);
    // Written beside the original, so relative paths resolve the same.
    const std::string copy = folder + "/.roundtrip_" + std::to_string(::getpid()) + "_" + entry.path().filename().string();
    std::ofstream(copy) << text;
    Experiment back;
    const bool loaded = LoadExperiment(copy, &back, &error);
    std::remove(copy.c_str());
    ASSERT_TRUE(loaded) << entry.path() << ": " << error.Format() << "\n" << text;
    // Fixed cameras are written as OpenCV extrinsics (rvec, tvec), the form
    // users give; their poses come back to rounding, not bit for bit, and so
    // does the text (tests/common/same_rig.h).
    if (!e.rig.layout.fixed_cameras) {
      EXPECT_EQ(ExperimentYaml(back, folder), text) << entry.path();
    }
    EXPECT_EQ(back.name, e.name);
    EXPECT_EQ(back.rig.layout.arm, e.rig.layout.arm);
    EXPECT_EQ(back.rig.layout.head, e.rig.layout.head);
    EXPECT_EQ(back.rig.layout.tip_radius, e.rig.layout.tip_radius);
    EXPECT_EQ(testing::RigDifference(e.rig, back.rig), "") << entry.path();
    EXPECT_EQ(back.data.index(), e.data.index());
    if (e.simulation()) {
      ASSERT_EQ(back.simulation()->configurations.size(), e.simulation()->configurations.size());
      for (size_t k = 0; k < e.simulation()->configurations.size(); ++k)
        EXPECT_EQ(back.simulation()->configurations[k], e.simulation()->configurations[k]);
      EXPECT_EQ(testing::RigDifference(e.simulation()->truth, back.simulation()->truth), "") << entry.path();
    }
  }
  EXPECT_GE(configs, 3);
  // Shortest exact numbers: 0.298, not 0.29799999999999999.
  Experiment e;
  InputError error;
  ASSERT_TRUE(LoadExperiment(kSource + "/samples/stereo_arm6.yaml", &e, &error));
  const std::string text = ExperimentYaml(e, "");
  EXPECT_NE(text.find("s: -0.298,"), std::string::npos) << text;
  EXPECT_EQ(text.find("99999"), std::string::npos) << text;
}

// A fixed camera level on the base's x axis has θ = π exactly; written as
// extrinsics it came back as θ = −π, the same pose (the config fuzz target's
// finding of 2026-12-20). The round trip compares poses, not those numbers.
TEST(ConfigRoundTrip, AFixedCameraAtThetaPiComesBackAsTheSamePose) {
  std::string text;
  {
    std::ifstream in(kSource + "/samples/fixed_cameras.yaml");
    std::stringstream all;
    all << in.rdbuf();
    text = all.str();
  }
  const std::string right = "pose: {position: [1.6, -0.3, 0.8], look_at: [0.35, 0.0, 0.3]}";
  ASSERT_NE(text.find(right), std::string::npos);
  text.replace(text.find(right), right.size(), "pose: {position: [1.6, 0, 0.8], look_at: [0.35, 0, 0.8]}");
  const std::string dir = TempPath("theta_pi");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/level.yaml") << text;
  Experiment e, back;
  InputError error;
  ASSERT_TRUE(LoadExperiment(dir + "/level.yaml", &e, &error)) << error.Format();
  EXPECT_EQ(std::abs(e.rig.params[e.rig.params.Find("head.0.theta_off")].value), M_PI);
  std::ofstream(dir + "/again.yaml") << ExperimentYaml(e, dir);
  ASSERT_TRUE(LoadExperiment(dir + "/again.yaml", &back, &error)) << error.Format();
  EXPECT_EQ(testing::RigDifference(e.rig, back.rig), "");
  // And a real difference is found: the camera 1 µm away.
  const int s = back.rig.params.Find("head.0.s");
  back.rig.params[s].value += 1e-6;
  EXPECT_NE(testing::RigDifference(e.rig, back.rig).find("right camera's pose"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// Every key a table reads is written, and a changed value comes back.
TEST(ConfigRoundTrip, EveryOptionKeyIsWrittenAndReadBack) {
  Experiment e;
  InputError error;
  ASSERT_TRUE(LoadExperiment(kSource + "/samples/default.yaml", &e, &error)) << error.Format();
  // With samples/motion.yaml for the optional sections (solver.time_offset,
  // data.simulate.motion).
  Experiment motion;
  ASSERT_TRUE(LoadExperiment(kSource + "/samples/motion.yaml", &motion, &error)) << error.Format();
  // A ROS robot's topics are written where live.robot is one.
  motion.live.robot = "ros:///";
  motion.live.ros.joints = {{"joint_1", "shoulder_pan_joint"}};
  const std::string text = ExperimentYaml(e, "") + ExperimentYaml(motion, "");
  std::set<std::string> written;  // the keys of block and flow mappings
  const std::regex key(R"(([A-Za-z_][A-Za-z0-9_]*):(?=[ \n]))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), key); it != std::sregex_iterator(); ++it)
    written.insert((*it)[1].str());
  for (const auto& [section, keys] : OptionKeys())
    for (const std::string& key : keys) EXPECT_TRUE(written.count(key)) << section << "." << key << " is not written";
  // Non-default values survive.
  e.tracker.max_spread = 0.625;
  e.tracker.hue_min = 170, e.tracker.hue_max = 10;
  e.tracker.background = tracker::BackgroundMethod::kKnn;
  e.calibration.solver.loss.kind = solver::LossKind::kCauchy;
  e.calibration.max_rejection_rounds = 7;
  e.identifiability.member_threshold = 0.2;
  e.validation.seed = 12;
  const std::string path = TempPath("all_keys.yaml");
  std::ofstream(path) << ExperimentYaml(e, "");
  Experiment back;
  ASSERT_TRUE(LoadExperiment(path, &back, &error)) << error.Format();
  std::remove(path.c_str());
  EXPECT_EQ(back.tracker.max_spread, 0.625);
  EXPECT_EQ(back.tracker.hue_min, 170);
  EXPECT_EQ(back.tracker.hue_max, 10);
  EXPECT_EQ(back.tracker.background, tracker::BackgroundMethod::kKnn);
  EXPECT_EQ(back.calibration.solver.loss.kind, solver::LossKind::kCauchy);
  EXPECT_EQ(back.calibration.max_rejection_rounds, 7);
  EXPECT_EQ(back.identifiability.member_threshold, 0.2);
  EXPECT_EQ(back.validation.seed, 12u);
  motion.live.ros.command = "/ur_controller/command";
  std::ofstream(path) << ExperimentYaml(motion, "");
  ASSERT_TRUE(LoadExperiment(path, &back, &error)) << error.Format();
  std::remove(path.c_str());
  EXPECT_TRUE(back.live.IsRos());
  EXPECT_EQ(back.live.ros.command, "/ur_controller/command");
  ASSERT_EQ(back.live.ros.joints.size(), 1u);
  EXPECT_EQ(back.live.ros.joints[0].second, "shoulder_pan_joint");
}

// docs describe every key of every table (docs/CONFIG.md, and the tracker's,
// the renderer's and the planner's own pages).
TEST(ConfigRoundTrip, EveryOptionKeyIsDocumented) {
  const std::string docs = Slurp(kSource + "/docs/CONFIG.md") + Slurp(kSource + "/docs/TRACKER.md") +
                           Slurp(kSource + "/docs/RECORDING.md") + Slurp(kSource + "/docs/PLAN.md") +
                           Slurp(kSource + "/docs/LIVE.md");
  for (const auto& [section, keys] : OptionKeys())
    for (const std::string& key : keys)
      EXPECT_NE(docs.find("`" + key + "`"), std::string::npos) << section << "." << key << " is not in docs/";
}

}  // namespace
}  // namespace autocal::config

// rig.points: several markers on the last link. The config reads and writes
// them, a simulation gives one sample per configuration and point, the samples
// CSV names each row's point, and the result format keeps them.
namespace autocal::config {
namespace {

TEST(ConfigPoints, MarkersRoundTripThroughConfigSamplesAndResult) {
  std::string text = Slurp(kSource + "/samples/stereo_arm6.yaml");
  const size_t data = text.find("\ndata:");
  ASSERT_NE(data, std::string::npos);
  text.insert(data, "\n  points:\n    - {name: led1, theta_off: 2.1, s: 0.04, a: 0.07, free: [theta_off, s, a]}\n"
                    "    - {name: led2, theta_off: -2.1, s: -0.03, a: 0.06, free: [theta_off, s, a]}\n");
  const std::string dir = std::filesystem::temp_directory_path() / ("autocal_points_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/points.yaml";
  std::ofstream(path) << text;
  Experiment e;
  InputError error;
  ASSERT_TRUE(LoadExperiment(path, &e, &error)) << error.Format();
  ASSERT_EQ(e.rig.layout.points, (std::vector<std::string>{"led1", "led2"}));
  EXPECT_EQ(e.rig.params[e.rig.params.Find("point.2.theta_off")].value, -2.1);
  EXPECT_TRUE(e.rig.params[e.rig.params.Find("point.1.a")].free);

  // Written and read back.
  const std::string again = dir + "/again.yaml";
  std::ofstream(again) << ExperimentYaml(e, dir);
  Experiment back;
  ASSERT_TRUE(LoadExperiment(again, &back, &error)) << error.Format();
  EXPECT_EQ(back.rig.layout.points, e.rig.layout.points);
  for (int i = 0; i < e.rig.params.size(); ++i) EXPECT_EQ(back.rig.params[i].value, e.rig.params[i].value);

  // Samples: every point of every configuration, named in the CSV.
  const auto samples = sim::VisibleSamples(sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations,
                                                                e.simulation()->noise));
  std::set<int> seen;
  for (const auto& s : samples) seen.insert(s.point);
  EXPECT_EQ(seen, (std::set<int>{0, 1, 2}));
  const std::string csv = dir + "/samples.csv";
  std::string werr;
  ASSERT_TRUE(WriteSamplesCsv(csv, e.rig.layout, samples, &werr)) << werr;
  EXPECT_NE(Slurp(csv).find(",led2\n"), std::string::npos);
  std::vector<model::Sample> read;
  ASSERT_TRUE(ReadSamplesCsv(csv, e.rig.layout, &read, &error)) << error.Format();
  ASSERT_EQ(read.size(), samples.size());
  for (size_t k = 0; k < read.size(); ++k) EXPECT_EQ(read[k].point, samples[k].point);

  // A point this rig does not have is named with the ones it has.
  std::ofstream(dir + "/bad.csv") << Slurp(csv).replace(Slurp(csv).find(",led2\n"), 6, ",led3\n");
  EXPECT_FALSE(ReadSamplesCsv(dir + "/bad.csv", e.rig.layout, &read, &error));
  EXPECT_NE(error.message.find("'led3' in column point is not a point of this rig"), std::string::npos)
      << error.message;

  // The result keeps the points.
  solver::CalibrationResult r;
  r.rig = e.rig;
  ASSERT_TRUE(WriteResult(dir + "/result.yaml", r, {}, &werr)) << werr;
  model::Rig loaded;
  ASSERT_TRUE(LoadResultRig(dir + "/result.yaml", &loaded, &error)) << error.Format();
  EXPECT_EQ(loaded.layout.points, e.rig.layout.points);
  EXPECT_EQ(loaded.params[loaded.params.Find("point.1.s")].value, 0.04);

  // Names must be new words; alpha is the point's redundant parameter.
  for (const char* bad : {"{name: tip, a: 0.1}", "{name: led1, a: 0.1}, {name: led1, a: 0.2}",
                                 "{name: led1, a: 0.1, free: [alpha]}"}) {
    std::string t = Slurp(kSource + "/samples/stereo_arm6.yaml");
    t.insert(t.find("\ndata:"), std::string("\n  points: [") + bad + "]\n");
    std::ofstream(dir + "/bad.yaml") << t;
    Experiment x;
    EXPECT_FALSE(LoadExperiment(dir + "/bad.yaml", &x, &error)) << bad;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace autocal::config

// A bad rig: a tip that sits inside the arm's own links in most
// configurations (a pointer shorter than the links' radius) is refused with a
// sentence, whether the configurations are random, listed or planned.
namespace autocal::config {
namespace {

TEST(ConfigBadRig, ATipInsideTheArmIsRefusedWithASentence) {
  const std::string dir = std::filesystem::temp_directory_path() / ("autocal_badrig_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // samples/fixed_cameras.yaml with its marker 2 cm off the flange axis, inside the last link.
  std::string text = Slurp(kSource + "/samples/fixed_cameras.yaml");
  const std::string pointer = "{convention: dh, s: 0.1023, a: 0.1,";
  ASSERT_NE(text.find(pointer), std::string::npos);
  text.replace(text.find(pointer), pointer.size(), "{convention: dh, s: 0.1323, a: 0.02,");
  text.replace(text.find("      arm.6.a: 0.099532"), 22, "      arm.6.a: 0.019532");
  std::ofstream(dir + "/random.yaml") << text;
  Experiment e;
  InputError error;
  EXPECT_FALSE(LoadExperiment(dir + "/random.yaml", &e, &error));
  EXPECT_NE(error.message.find("inside the arm's own body"), std::string::npos) << error.Format();
  EXPECT_NE(error.message.find("arm.6"), std::string::npos) << error.Format();
  // The same rig at a planned design.
  const size_t a = text.find("    random:"), b = text.find("    noise:");
  std::string planned = text;
  planned.replace(a, b - a, "    plan: {count: 20}\n");
  std::ofstream(dir + "/planned.yaml") << planned;
  EXPECT_FALSE(LoadExperiment(dir + "/planned.yaml", &e, &error));
  EXPECT_NE(error.message.find("inside the arm's own body"), std::string::npos) << error.Format();
  std::filesystem::remove_all(dir);
}

// A camera's model is named by `model:`, and its intrinsics are that
// model's: an unknown model, or another model's coefficient, is refused
// with the names that are.
TEST(ConfigBadRig, ACameraModelAndItsCoefficientsAreChecked) {
  const std::string dir = std::filesystem::temp_directory_path() / ("autocal_badlens_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string text = Slurp(kSource + "/samples/fisheye_head.yaml");
  auto load = [&](const std::string& from, const std::string& to, InputError* error) {
    std::string changed = text;
    const size_t at = changed.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    changed.replace(at, from.size(), to);
    std::ofstream(dir + "/lens.yaml") << changed;
    Experiment e;
    return LoadExperiment(dir + "/lens.yaml", &e, error);
  };
  InputError error;
  EXPECT_FALSE(load("left:  {model: equidistant,", "left:  {model: equidistand,", &error));
  EXPECT_NE(error.message.find("did you mean 'equidistant'"), std::string::npos) << error.Format();
  EXPECT_NE(error.message.find("pinhole_opencv, rational_opencv, equidistant or double_sphere"), std::string::npos)
      << error.Format();
  EXPECT_FALSE(load("k1: 0.02, k2: -0.005, free", "k1: 0.02, p1: 0.001, free", &error));
  EXPECT_NE(error.message.find("p1"), std::string::npos) << error.Format();
  EXPECT_NE(error.message.find("k4"), std::string::npos) << "names the keys the model has: " << error.Format();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace autocal::config
