// Several arms, one pair of cameras (rig.arms, samples/dual_arm.yaml): both
// arms and the shared cameras recovered together within 3 std, each arm's
// samples narrowing the cameras for the other; the samples file's arm
// column; a plan that takes turns between the arms and determines both; the
// config and the URDF with both chains.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include <unistd.h>

#include "app/export.h"
#include "config/experiment.h"
#include "config/samples_csv.h"
#include "model/loop.h"
#include "plan/planner.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/identifiability.h"
#include "tests/common/sample_config.h"
#include "tests/common/urdf_frames.h"

namespace autocal::app {
namespace {

namespace fs = std::filesystem;

config::Experiment DualArm() { return testing::LoadSample("dual_arm.yaml"); }
std::vector<model::Sample> Samples(const config::Experiment& e) { return testing::SimulatedSamples(e); }

TEST(DualArm, BothArmsAndTheSharedCamerasAreRecoveredWithin3Std) {
  const config::Experiment e = DualArm();
  const model::RigLayout& layout = e.rig.layout;
  ASSERT_EQ(layout.NumArms(), 2);
  EXPECT_EQ(layout.ArmPrefix(1), "arm.right");
  const auto samples = Samples(e);
  int of[2] = {0, 0};
  for (const model::Sample& s : samples) ++of[layout.TargetArm(s.point)];
  std::printf("samples: %d of the left arm, %d of the right\n", of[0], of[1]);
  ASSERT_GT(of[0], 100);
  ASSERT_GT(of[1], 100);
  // From the truth's neighbourhood: the nominal cameras are tape-measured,
  // and `run` finds their start by PnP (solver.initialize); the test is of
  // the joint solve and its covariance.
  const solver::CalibrationResult r = solver::Calibrate(e.simulation()->truth, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  double worst = 0;
  std::string name;
  for (int i : r.free) {
    const double z = std::abs(model::ParameterDifference(r.rig.params[i].name, r.rig.params[i].value,
                                                         e.simulation()->truth.params[i].value)) /
                     r.std_dev[i];
    if (z > worst) worst = z, name = r.rig.params[i].name;
  }
  std::printf("%zu free parameters, worst %.2f std (%s), RMS %.3f px\n", r.free.size(), worst, name.c_str(), r.rms);
  EXPECT_LT(worst, 3.0) << name;
  EXPECT_EQ(r.free.size(), 67u);

  // The left arm alone (the right arm's parameters fixed, its samples left
  // out) knows the cameras worse: the right arm's samples pin them too.
  model::Rig left_only = e.simulation()->truth;
  for (int i = 0; i < left_only.params.size(); ++i)
    if (left_only.params[i].name.rfind("arm.right.", 0) == 0) left_only.params[i].free = false;
  std::vector<model::Sample> left_samples;
  for (const model::Sample& s : samples)
    if (layout.TargetArm(s.point) == 0) left_samples.push_back(s);
  const solver::CalibrationResult l = solver::Calibrate(left_only, left_samples, e.calibration);
  ASSERT_TRUE(l.IsSolutionUsable()) << l.message;
  for (const char* p : {"left.f", "right.f", "left.u_off", "right.v_off"}) {
    const int i = e.rig.params.Find(p);
    std::printf("%s: std %.3g with both arms, %.3g with the left alone\n", p, r.std_dev[i], l.std_dev[i]);
    EXPECT_LT(r.std_dev[i], 0.9 * l.std_dev[i]) << p;
  }
}

TEST(DualArm, SamplesFilesNameEachRowsArm) {
  const config::Experiment e = DualArm();
  const auto samples = Samples(e);
  const fs::path dir = fs::temp_directory_path() / ("autocal_dual_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "samples.csv").string();
  std::string error;
  ASSERT_TRUE(config::WriteSamplesCsv(path, e.rig.layout, samples, &error)) << error;
  std::vector<model::Sample> back;
  config::InputError input;
  ASSERT_TRUE(config::ReadSamplesCsv(path, e.rig.layout, &back, &input)) << input.Format();
  ASSERT_EQ(back.size(), samples.size());
  for (size_t i = 0; i < back.size(); ++i) EXPECT_EQ(back[i].point, samples[i].point) << i;
  // An arm the rig lacks is named with what it has.
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  std::ofstream(dir / "bad.csv") << header << "\n" << row.substr(0, row.rfind(',') + 1) << "rihgt\n";
  EXPECT_FALSE(config::ReadSamplesCsv((dir / "bad.csv").string(), e.rig.layout, &back, &input));
  EXPECT_NE(input.Format().find("'rihgt' in column arm is not an arm of this rig (did you mean 'right'?)"),
            std::string::npos)
      << input.Format();
  fs::remove_all(dir);
}

TEST(DualArm, ThePlanTakesTurnsBetweenTheArmsAndDeterminesBoth) {
  const config::Experiment e = DualArm();
  plan::Options options = e.plan;
  options.candidates = 4000;
  options.count = 60;
  const plan::Plan plan = plan::PlanConfigurations(e.rig, options);
  ASSERT_TRUE(plan.summary.ok) << plan.summary.message;
  ASSERT_EQ(plan.points.size(), plan.configurations.size());
  int of[2] = {0, 0};
  for (int t : plan.points) ++of[e.rig.layout.TargetArm(t)];
  std::printf("planned: %d for the left arm, %d for the right\n", of[0], of[1]);
  EXPECT_GE(of[0], 15);
  EXPECT_GE(of[1], 15);
  // Each configuration at the arm it was planned for, as the nominal rig sees it.
  const model::LoopModel model(e.rig.layout);
  const Eigen::VectorXd v = e.rig.params.Values();
  std::vector<model::Sample> seen;
  for (size_t i = 0; i < plan.configurations.size(); ++i) {
    const model::Prediction p = model.Predict(v.data(), plan.configurations[i], plan.points[i]);
    model::Sample s;
    s.readings = plan.configurations[i];
    s.point = plan.points[i];
    s.u_left = p.uv_left[0], s.v_left = p.uv_left[1], s.u_right = p.uv_right[0], s.v_right = p.uv_right[1];
    seen.push_back(s);
  }
  const solver::IdentifiabilityReport report =
      solver::AnalyzeIdentifiability(e.rig, seen, model::ResidualKind::kImage, e.identifiability);
  EXPECT_TRUE(report.Identifiable()) << report.message;
}

TEST(DualArm, TheConfigAndTheUrdfCarryBothChains) {
  const config::Experiment e = DualArm();
  // Written back and read again: the same rig.
  const fs::path dir = fs::temp_directory_path() / ("autocal_dual_cfg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string yaml = config::ExperimentYaml(e, dir.string());
  EXPECT_NE(yaml.find("arms:"), std::string::npos);
  std::ofstream(dir / "back.yaml") << yaml;
  config::Experiment back;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment((dir / "back.yaml").string(), &back, &error)) << error.Format() << yaml;
  ASSERT_EQ(back.rig.params.size(), e.rig.params.size());
  for (int i = 0; i < e.rig.params.size(); ++i) {
    EXPECT_EQ(back.rig.params[i].name, e.rig.params[i].name);
    // (A fixed camera's pose goes through rvec/tvec: its angles may come back a turn apart.)
    EXPECT_NEAR(model::ParameterDifference(e.rig.params[i].name, back.rig.params[i].value, e.rig.params[i].value), 0,
                1e-9)
        << e.rig.params[i].name;
    EXPECT_EQ(back.rig.params[i].free, e.rig.params[i].free) << e.rig.params[i].name;
  }
  EXPECT_EQ(back.rig.layout.ArmLimit(1, 2), e.rig.layout.ArmLimit(1, 2));
  fs::remove_all(dir);

  // The URDF's chains reproduce each arm's tip.
  const model::Rig& rig = e.simulation()->truth;
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  const std::vector<UrdfJoint> joints = UrdfJoints(rig);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(rig.layout.NumReadings());
    for (int k = 0; k < 6; ++k) q[k] = U(rng);
    std::map<std::string, Eigen::Isometry3d> base_from = testing::UrdfFrames(joints, q);
    for (int a = 0; a < 2; ++a) {
      const std::string tip = rig.layout.ArmName(a) + "_tip";
      ASSERT_TRUE(base_from.count(tip)) << tip;
      EXPECT_LT((base_from[tip].matrix() - loop.BaseFromTip(v.data(), q.data(), rig.layout.ArmTip(a)).matrix()).norm(),
                1e-9)
          << tip;
    }
  }
}

}  // namespace
}  // namespace autocal::app
