// samples/stereo_arm6.yaml end to end: the six-joint arm with 2-D distorted
// cameras converges from the nominal rig to the truth within its reported
// uncertainty; `check` catches a sabotaged rig; outliers are rejected.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "config/experiment.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/identifiability.h"
#include "tests/common/sample_config.h"

namespace autocal {
namespace {

config::Experiment Load() { return testing::LoadSample("stereo_arm6.yaml"); }
std::vector<model::Sample> Samples(const config::Experiment& e) { return testing::SimulatedSamples(e); }

TEST(StereoArm6, ConvergesFromNominalToTheTruthWithinItsUncertainty) {
  const config::Experiment e = Load();
  const auto samples = Samples(e);
  ASSERT_EQ(samples.size(), 200u);
  const solver::CalibrationResult r = solver::Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  // Image RMS within 10 % of the 0.3 px noise.
  EXPECT_NEAR(r.rms, 0.3, 0.03);
  int within2 = 0;
  for (int i : r.free) {
    const double z = std::abs(r.rig.params[i].value - e.simulation()->truth.params[i].value) / r.std_dev[i];
    EXPECT_LT(z, 4.0) << r.rig.params[i].name;
    within2 += z < 2.0;
  }
  EXPECT_GE(within2, 0.9 * r.free.size()) << within2 << " of " << r.free.size() << " within 2σ";
  EXPECT_TRUE(r.tip_uncertainty.valid);
  EXPECT_FALSE(r.correlations.empty());  // this rig has pairs above 0.9 (e.g. k1~k2)
  for (const auto& c : r.correlations) EXPECT_GT(std::abs(c.rho), 0.9);
}

TEST(StereoArm6, CheckPassesAndCatchesATipOnTheLastAxis) {
  config::Experiment e = Load();
  auto nominal = sim::VisibleSamples(sim::SimulateSamples(e.rig, e.simulation()->configurations, {}));
  const auto ok = solver::AnalyzeIdentifiability(e.rig, nominal, model::ResidualKind::kImage);
  EXPECT_TRUE(ok.Identifiable()) << ok.message;
  // Sabotage: the pointer tip on joint 6's axis (a6 = 0): joint 6 moves nothing.
  model::Rig bad = e.rig;
  bad.params[bad.params.Find("arm.6.a")].value = 0.0;
  bad.params[bad.params.Find("arm.6.a")].free = false;
  nominal = sim::VisibleSamples(sim::SimulateSamples(bad, e.simulation()->configurations, {}));
  const auto report = solver::AnalyzeIdentifiability(bad, nominal, model::ResidualKind::kImage);
  EXPECT_FALSE(report.Identifiable());
  // With s6 ≈ 0 the tip then sits on the wrist centre, which joints 4 and 5 do
  // not move either: all three offsets change no residual.
  const std::set<std::string> zero(report.zero_columns.begin(), report.zero_columns.end());
  EXPECT_TRUE(zero.count("arm.6.theta_off")) << report.message;
  EXPECT_TRUE(zero.count("arm.5.theta_off")) << report.message;
  EXPECT_TRUE(zero.count("arm.4.theta_off")) << report.message;
}

TEST(StereoArm6, GrossOutliersAreRejectedAndTheEstimateMatchesCleanData) {
  const config::Experiment e = Load();
  const auto clean = Samples(e);
  solver::CalibrationOptions options = e.calibration;
  const solver::CalibrationResult reference = solver::Calibrate(e.rig, clean, options);
  ASSERT_TRUE(reference.IsSolutionUsable());

  // 5 % of the samples get a gross error of 10–50 px on one coordinate.
  std::vector<model::Sample> dirty = clean;
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> size(10.0, 50.0);
  std::uniform_int_distribution<int> which(0, 3), sign(0, 1);
  std::set<int> corrupted;
  while (corrupted.size() < dirty.size() / 20) corrupted.insert(static_cast<int>(rng() % dirty.size()));
  for (int i : corrupted) {
    const double err = size(rng) * (sign(rng) ? 1 : -1);
    double* coords[4] = {&dirty[i].u_left, &dirty[i].v_left, &dirty[i].u_right, &dirty[i].v_right};
    *coords[which(rng)] += err;
  }
  options.reject_outliers = true;
  options.solver.loss = {solver::LossKind::kHuber, 1.0};
  const solver::CalibrationResult r = solver::Calibrate(e.rig, dirty, options);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  std::set<int> rejected;
  for (const auto& rej : r.rejected) rejected.insert(rej.sample);
  for (int i : corrupted) EXPECT_TRUE(rejected.count(i)) << "corrupted sample " << i << " kept";
  EXPECT_LE(rejected.size(), corrupted.size() + 2);  // at most a couple of clean ones
  for (int i : r.free) {
    const double diff = std::abs(r.rig.params[i].value - reference.rig.params[i].value);
    EXPECT_LT(diff, 3 * reference.std_dev[i]) << r.rig.params[i].name;
  }
  // Without any robustness the same data pulls the estimate far away.
  const solver::CalibrationResult naive = solver::Calibrate(e.rig, dirty, e.calibration);
  EXPECT_GT(naive.rms, 1.0);
}

TEST(StereoArm6, HuberAndCauchyLossesAloneResistTheOutliers) {
  const config::Experiment e = Load();
  auto samples = Samples(e);
  const solver::CalibrationResult reference = solver::Calibrate(e.rig, samples, e.calibration);
  for (size_t i = 0; i < samples.size(); i += 20) samples[i].u_left += 30.0;  // 5 %
  for (solver::LossKind kind : {solver::LossKind::kHuber, solver::LossKind::kCauchy}) {
    solver::CalibrationOptions o = e.calibration;
    o.solver.loss = {kind, 1.0};
    const solver::CalibrationResult r = solver::Calibrate(e.rig, samples, o);
    ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
    int within = 0;
    for (int i : r.free)
      within += std::abs(r.rig.params[i].value - reference.rig.params[i].value) < 3 * reference.std_dev[i];
    // Cauchy is redescending and ignores them almost completely; Huber still
    // gives each outlier a linear pull.
    EXPECT_GE(within, kind == solver::LossKind::kCauchy ? static_cast<int>(r.free.size())
                                                         : static_cast<int>(0.9 * r.free.size()))
        << solver::LossKindNames()(kind);
  }
}

}  // namespace
}  // namespace autocal
