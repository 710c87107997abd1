// The YAML experiment reader and the samples CSV: the paper's config equals the
// rig pinned in DESIGN.md §4, and the CSV round-trips.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "config/experiment.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "tests/common/rigs.h"

namespace autocal::config {
namespace {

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
    EXPECT_DOUBLE_EQ(e.simulate->truth.params[i].value, truth.params[i].value) << truth.params[i].name;
  }
  EXPECT_EQ(e.simulate->configurations.size(), 81u);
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
  EXPECT_EQ(e.samples_path, (std::filesystem::path(path).parent_path() / "none.csv").string());
  std::remove(path.c_str());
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
  // Reordered columns, a comment, an extra column and a t column.
  std::ofstream(path) << "# recorded by hand\nu_right,quality,cam_left,t,joint_2,joint_1,cam_right,u_left\n"
                      << "0.5,0.9,0.2,12.5,0.1,0.3,0.4,0.25\n";
  ASSERT_TRUE(ReadSamplesCsv(path, rig.layout, &back, &error)) << error.Format();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].readings, Eigen::Vector4d(0.3, 0.1, 0.4, 0.2));
  EXPECT_EQ(back[0].u_left, 0.25);
  EXPECT_EQ(back[0].u_right, 0.5);
  std::remove(path.c_str());
}

TEST(ConfigResult, WrittenResultLoadsAsTheSameRig) {
  solver::CalibrationResult r;
  r.rig = testing::Spatial3DRig(true);
  r.std_dev.setConstant(r.rig.params.size(), 0.5);
  const std::string path = TempPath("result.yaml");
  std::string werr;
  ASSERT_TRUE(WriteResult(path, r, {"x", "m", nullptr}, &werr)) << werr;
  model::Rig back;
  InputError error;
  ASSERT_TRUE(LoadResultRig(path, &back, &error)) << error.Format();
  ASSERT_EQ(back.params.size(), r.rig.params.size());
  EXPECT_EQ(back.layout.head[1], model::Convention::kHayati);
  for (int i = 0; i < back.params.size(); ++i) {
    EXPECT_EQ(back.params[i].value, r.rig.params[i].value) << back.params[i].name;
    EXPECT_EQ(back.params[i].free, r.rig.params[i].free);
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace autocal::config

namespace autocal::config {
namespace {

TEST(ConfigRandom, HeadHoldKeepsTheHeadStillForRunsOfConfigurations) {
  Experiment e;
  InputError error;
  ASSERT_TRUE(LoadExperiment(kSource + "/samples/default.yaml", &e, &error)) << error.Format();
  const auto& q = e.simulate->configurations;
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
