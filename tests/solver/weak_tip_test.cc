// The tip's weak direction (solver/tip_uncertainty.h): on the fixed-camera
// sample, configurations from a small workspace leave the arm's parameters
// trading against both cameras' poses and principal points. Every parameter
// passes the scaled rank test, but along one direction the calibration knows
// the tip twenty times worse than one stereo view of it does; that
// direction is named with the parameters along it, the arm parameter to fix
// and the joint to turn. The sample's own configurations give none.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "tests/common/sample_config.h"

namespace autocal::solver {
namespace {

config::Experiment FixedCameras() { return testing::LoadSample("fixed_cameras.yaml"); }

TEST(WeakTip, ASmallWorkspaceIsNamedWithWhatToFixAndTheJointToTurn) {
  const config::Experiment e = FixedCameras();
  const model::Rig& truth = e.simulation()->truth;
  // A small workspace: joints 1-3 within ±0.3 rad and the wrist within
  // ±0.1 rad of one pose.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  const double centre[6] = {0, -1.6, 1.0, -1.58, 1.52, -0.3}, half[6] = {0.3, 0.3, 0.3, 0.1, 0.1, 0.1};
  double lo[6], hi[6];
  for (int j = 0; j < 6; ++j) lo[j] = centre[j] - half[j], hi[j] = centre[j] + half[j];
  std::vector<Eigen::VectorXd> configurations;
  for (int k = 0; k < 600; ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(truth.layout.NumReadings());
    for (int j = 0; j < 6; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
    configurations.push_back(q);
  }
  const auto samples = sim::VisibleSamples(sim::SimulateSamples(truth, configurations, {0.3, 1}));
  ASSERT_GT(samples.size(), 100u);
  // From the truth: LM crawls along the loose direction from the nominal
  // rig, and what is tested is the covariance at the estimate.
  const CalibrationResult r = Calibrate(truth, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  const WeakTipDirection& w = r.tip_uncertainty.weakest;
  ASSERT_TRUE(w.valid);
  const std::string sentence = WeakTipSentence(r.tip_uncertainty, e.unit);
  std::printf("%s\n", sentence.c_str());
  EXPECT_TRUE(w.weak) << w.ratio;
  EXPECT_GT(w.ratio, 15.0);
  EXPECT_GE(w.members.size(), 2u) << sentence;
  EXPECT_TRUE(w.fix.rfind("arm.", 0) == 0) << sentence;
  EXPECT_NE(sentence.find("fix " + w.fix), std::string::npos) << sentence;
  // Turning one more joint at the same configurations would pin it.
  EXPECT_GE(w.joint, 1) << sentence;
  EXPECT_LT(w.std_after, 0.5 * w.std) << sentence;
  EXPECT_NE(sentence.find("turn joint " + std::to_string(w.joint)), std::string::npos) << sentence;
}

TEST(WeakTip, TheSamplesOwnConfigurationsLeaveNone) {
  const config::Experiment e = FixedCameras();
  const auto samples = sim::VisibleSamples(
      sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations, e.simulation()->noise));
  const CalibrationResult r = Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  const WeakTipDirection& w = r.tip_uncertainty.weakest;
  ASSERT_TRUE(w.valid);
  std::printf("worst direction %.3g times one view's std\n", w.ratio);
  EXPECT_FALSE(w.weak) << w.ratio;
  EXPECT_LT(w.ratio, 1.0);
  EXPECT_EQ(WeakTipSentence(r.tip_uncertainty, e.unit), "");
}

}  // namespace
}  // namespace autocal::solver
