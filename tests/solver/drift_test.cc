// Drift detection (solver/drift.h) on the default experiment's rig at the
// samples level: no alarm in 200 undisturbed configurations, a 0.3° pan
// offset or a 1 mm link length change found within 5, the right group named,
// and after recalibration on the samples that follow, every parameter within
// 3 std of the new truth.
#include <gtest/gtest.h>

#include "config/experiment.h"
#include "plan/planner.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/drift.h"

namespace autocal::solver {
namespace {

constexpr double kSigma = 0.05;  // px, the tracker's noise

TEST(ChiSquare, TailAndQuantileAgree) {
  EXPECT_NEAR(ChiSquareTail(2.0, 2), std::exp(-1.0), 1e-15);
  EXPECT_NEAR(ChiSquareQuantile(0.05, 4), 9.4877, 1e-3);  // the textbook value
  for (double p : {1e-2, 1e-6, 1e-9}) EXPECT_NEAR(ChiSquareTail(ChiSquareQuantile(p, 4), 4) / p, 1.0, 1e-9);
}

struct DriftSetup {
  config::Experiment e;
  model::Rig truth;
  std::unique_ptr<plan::Planner> planner;
  CalibrationResult calibration;
};

// The default rig calibrated from 60 planned configurations.
DriftSetup Calibrated() {
  DriftSetup s;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml", &s.e, &error));
  s.truth = s.e.simulation()->truth;
  s.e.calibration.solver.loss = {};  // Gaussian samples: least squares, not the default's loss for tracked tips
  plan::Options o = s.e.plan;
  o.candidates = 4000;
  s.planner = std::make_unique<plan::Planner>(s.e.rig, o);
  const plan::Plan plan = s.planner->Batch();
  const auto samples = sim::VisibleSamples(sim::SimulateSamples(s.truth, plan.configurations, {kSigma, 1}));
  s.calibration = Calibrate(s.e.rig, samples, s.e.calibration);
  EXPECT_TRUE(s.calibration.IsSolutionUsable()) << s.calibration.message;
  return s;
}

// Samples at `count` random candidate configurations of the given rig.
std::vector<model::Sample> Stream(const DriftSetup& s, const model::Rig& rig, int count, std::uint64_t seed) {
  plan::Planner& p = *s.planner;
  return sim::VisibleSamples(sim::SimulateSamples(rig, p.RandomDesign(count, seed).configurations, {kSigma, seed}));
}

TEST(Drift, NoAlarmInTwoHundredUndisturbedConfigurations) {
  const DriftSetup s = Calibrated();
  const DriftMonitor monitor(s.calibration.rig, s.calibration.covariance, s.calibration.image_sigma, 1e-6);
  int alarms = 0, checked = 0;
  for (const model::Sample& x : Stream(s, s.truth, 200, 11)) {
    const DriftTest t = monitor.Check(x);
    checked += t.evaluated;
    alarms += t.alarm;
  }
  EXPECT_GE(checked, 190);
  EXPECT_EQ(alarms, 0);
}

void ExpectBumpFound(const std::string& parameter, double delta, const std::string& group) {
  const DriftSetup s = Calibrated();
  const DriftMonitor monitor(s.calibration.rig, s.calibration.covariance, s.calibration.image_sigma, 1e-6);
  model::Rig bumped = s.truth;
  bumped.params[bumped.params.Find(parameter)].value += delta;
  const std::vector<model::Sample> after = Stream(s, bumped, 80, 21);
  int known = -1;  // the drift is known at its second alarm in a row
  DriftDetector detector;
  for (int i = 0; i < 5 && known < 0; ++i)
    if (detector.Observe(monitor.Check(after[i])) == DriftDetector::Verdict::kDrift) known = i;
  EXPECT_GE(known, 0) << parameter << " +" << delta << " not found within 5 configurations";
  // The group that moved is named first, or — where another explains the
  // samples almost as well (a pan offset and the same camera's principal
  // point look alike from 1.3 m) — as the near runner-up the loop prints.
  const DriftExplanation x = monitor.Explain({after.begin(), after.begin() + 3});
  EXPECT_TRUE(x.group == group || (x.runner_up == group && x.runner_up_margin < 10))
      << parameter << ": named " << x.group << ", then " << x.runner_up << " by " << x.runner_up_margin;
  // Recalibrated on the 60 samples after the bump, from the old estimate.
  const CalibrationResult r =
      Calibrate(s.calibration.rig, std::vector<model::Sample>(after.begin(), after.begin() + 60), s.e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  for (int i : r.free)
    EXPECT_LT(std::abs(r.rig.params[i].value - bumped.params[i].value), 3 * r.std_dev[i]) << r.rig.params[i].name;
}

TEST(Drift, APanOffsetOfAThirdOfADegreeIsFoundAndNamed) { ExpectBumpFound("head.2.theta_off", 0.3 * M_PI / 180, "head.2"); }

TEST(Drift, AMillimetreInALinkLengthIsFoundAndNamed) { ExpectBumpFound("arm.4.s", 0.001, "arm.4"); }

// A drift's first alarm may come before the change: a sample whose frames
// straddle it (here 0.8 px off), then those after a 1° pan. One shift fitted
// to all of them leaves the first unexplained; the explanation leaves it to
// the model unchanged and names the group from the rest.
TEST(Drift, AnAlarmFromBeforeTheChangeIsLeftOutOfItsExplanation) {
  const DriftSetup s = Calibrated();
  const DriftMonitor monitor(s.calibration.rig, s.calibration.covariance, s.calibration.image_sigma, 1e-6);
  model::Rig bumped = s.truth;
  bumped.params[bumped.params.Find("head.2.theta_off")].value += M_PI / 180;
  model::Sample straddling = Stream(s, s.truth, 1, 31).front();
  straddling.u_left += 0.8;
  ASSERT_TRUE(monitor.Check(straddling).alarm);
  const std::vector<model::Sample> after = Stream(s, bumped, 8, 21);
  std::vector<model::Sample> drift = after;
  drift.insert(drift.begin(), straddling);
  const DriftExplanation x = monitor.Explain(drift, /*may_start_late=*/true);
  EXPECT_EQ(x.onset, 1);
  EXPECT_TRUE(x.group == "head.2" || (x.runner_up == "head.2" && x.runner_up_margin < 10))
      << "named " << x.group << ", then " << x.runner_up << " by " << x.runner_up_margin;
  EXPECT_LT(x.chi2_after, 1e-3 * x.chi2_before);
  // One shift for all of them leaves the first sample's χ² (it needs none).
  const DriftExplanation blind = monitor.Explain(drift);
  EXPECT_GT(blind.chi2_after, 100 * x.chi2_after);
  // Samples that all come after the change are all explained.
  EXPECT_EQ(monitor.Explain(after, /*may_start_late=*/true).onset, 0);
}

// One sample beyond the noise is an outlier (a glitch of the tracker); two in
// a row are a drift, which begins at the first.
TEST(DriftDetector, ALoneAlarmIsAnOutlierAndTwoInARowADrift) {
  using V = DriftDetector::Verdict;
  auto test = [](bool alarm) {
    DriftTest t;
    t.alarm = alarm;
    t.evaluated = true;
    return t;
  };
  DriftDetector d;
  EXPECT_EQ(d.Observe(test(false)), V::kWithin);
  EXPECT_EQ(d.Observe(test(true)), V::kSuspect);
  EXPECT_EQ(d.Observe(test(false)), V::kOutlier);
  EXPECT_EQ(d.Observe(test(false)), V::kWithin);
  EXPECT_EQ(d.Observe(test(true)), V::kSuspect);
  EXPECT_EQ(d.Observe(test(true)), V::kDrift);
  EXPECT_EQ(d.Observe(test(true)), V::kSuspect);  // a new pair is needed for the next drift
  d.Reset();
  EXPECT_EQ(d.Observe(test(false)), V::kWithin);
}

}  // namespace
}  // namespace autocal::solver
