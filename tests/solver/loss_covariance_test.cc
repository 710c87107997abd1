// The std under a robust loss (solver/covariance.h): a Huber loss whose
// scale is below most of the noise still reports the spread of the
// estimates over draws of that noise, Gaussian or with heavy tails, where
// the loss's own cost scaling its down-weighted normal matrix did not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "config/experiment.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "tests/common/sample_config.h"

namespace autocal::solver {
namespace {

// Over 16 draws: the RMS of error/std, and the mean std over least squares'.
void DrawsUnderHuber(double heavy_share, double* rms_z, double* std_ratio) {
  config::Experiment e = testing::LoadSample("fixed_cameras.yaml");
  const model::Rig& truth = e.simulation()->truth;
  CalibrationOptions huber = e.calibration;
  huber.solver.loss.kind = LossKind::kHuber;
  huber.solver.loss.scale = 0.1;  // px
  sim::NoiseOptions exact = e.simulation()->noise;
  exact.sigma = 0;
  const std::vector<model::Sample> clean =
      sim::VisibleSamples(sim::SimulateSamples(truth, e.simulation()->configurations, exact));
  double sum = 0, ratio = 0;
  int count = 0;
  for (int draw = 0; draw < 16; ++draw) {
    // 0.3 px a coordinate; with heavy tails that share of the tips at 1 px.
    std::mt19937 rng(200 + draw);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> uniform;
    std::vector<model::Sample> samples = clean;
    for (model::Sample& s : samples) {
      const double sigma = uniform(rng) < heavy_share ? 1.0 : 0.3;
      s.u_left += sigma * normal(rng), s.v_left += sigma * normal(rng);
      s.u_right += sigma * normal(rng), s.v_right += sigma * normal(rng);
    }
    const CalibrationResult r = Calibrate(e.rig, samples, huber);
    const CalibrationResult plain = Calibrate(e.rig, samples, e.calibration);
    ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
    ASSERT_TRUE(plain.IsSolutionUsable()) << plain.message;
    for (int i : r.free) {
      const double z = (r.rig.params[i].value - truth.params[i].value) / r.std_dev[i];
      sum += z * z, ++count;
      ratio += r.std_dev[i] / plain.std_dev[i];
    }
  }
  *rms_z = std::sqrt(sum / count);
  *std_ratio = ratio / count;
}

TEST(LossCovariance, AHuberLossBelowTheNoiseStillReportsTheEstimatesSpread) {
  double rms_z = 0, std_ratio = 0;
  DrawsUnderHuber(0, &rms_z, &std_ratio);
  std::printf("Huber at 0.1 px, Gaussian noise of 0.3 px: RMS of error/std over 16 draws %.2f; std %.2f times "
              "least squares'\n", rms_z, std_ratio);
  EXPECT_GT(rms_z, 0.8);
  EXPECT_LT(rms_z, 1.25);
  // Gaussian noise costs the loss efficiency: its std are above least
  // squares' (by √(4/π) ≈ 1.13 for a 2-D spatial median), not below.
  EXPECT_GT(std_ratio, 1.0);
  EXPECT_LT(std_ratio, 1.3);
  // With heavy tails (a fifth of the tips at 1 px) the loss gains, and says
  // by how much.
  DrawsUnderHuber(0.2, &rms_z, &std_ratio);
  std::printf("with a fifth of the tips at 1 px: RMS of error/std %.2f; std %.2f times least squares'\n", rms_z,
              std_ratio);
  EXPECT_GT(rms_z, 0.8);
  EXPECT_LT(rms_z, 1.25);
  EXPECT_LT(std_ratio, 0.9);
}

}  // namespace
}  // namespace autocal::solver
