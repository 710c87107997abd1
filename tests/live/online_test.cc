// The live loop's parts that work on samples alone (live/online.h,
// live/drift_watch.h): no robot, no socket. The default experiment's rig,
// samples simulated at planned configurations.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config/experiment.h"
#include "live/drift_watch.h"
#include "live/online.h"
#include "plan/planner.h"
#include "sim/samples.h"

namespace autocal::live {
namespace {

constexpr double kSigma = 0.05;  // px, the tracker's noise

struct Session {
  config::Experiment e;
  model::Rig truth;
  std::vector<model::Sample> samples;  // at 60 planned configurations, in plan order
};

Session Default() {
  Session s;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml", &s.e, &error))
      << error.Format();
  s.truth = s.e.simulation()->truth;
  s.e.calibration.solver.loss = {};  // Gaussian samples: least squares
  plan::Options o = s.e.plan;
  o.candidates = 4000;
  const plan::Plan plan = plan::PlanConfigurations(s.e.rig, o);
  s.samples = sim::VisibleSamples(sim::SimulateSamples(s.truth, plan.configurations, {kSigma, 3}));
  return s;
}

// One sample at a time, the running solution reaches what a batch
// calibration of the same samples gives, and the stop target counts only
// once σ̂ is reliable.
TEST(OnlineCalibration, OneSampleAtATimeReachesTheBatchSolution) {
  const Session s = Default();
  LiveStop stop;
  stop.tip_std = 1;  // met as soon as the target may count
  OnlineCalibration online(s.e.rig, s.e.calibration, stop);
  const int n = s.e.rig.params.NumFree();
  for (size_t k = 0; k < s.samples.size(); ++k) {
    online.Add(s.samples[k], false);
    const long residuals = static_cast<long>(k + 1) * 4;
    if (residuals <= n) {
      EXPECT_FALSE(online.usable()) << k;
      EXPECT_NE(online.StatusLine(static_cast<int>(k + 1), 10, "m").find("too few samples"), std::string::npos);
    }
    if (online.usable()) {
      EXPECT_EQ(online.TargetMet(), online.Redundant()) << k;
    }
  }
  ASSERT_TRUE(online.usable());
  EXPECT_TRUE(online.TargetMet());
  EXPECT_EQ(online.samples().size(), s.samples.size());
  const solver::CalibrationResult batch = solver::Calibrate(s.e.rig, s.samples, s.e.calibration);
  ASSERT_TRUE(batch.IsSolutionUsable()) << batch.message;
  // The running solution is a Gauss–Newton step or a warm solve from the last
  // full one: within a tenth of a std of the batch minimum.
  for (int i : batch.free) {
    const double diff = std::abs(online.estimate().params[i].value - batch.rig.params[i].value);
    EXPECT_LT(diff, 0.1 * batch.std_dev[i]) << batch.rig.params[i].name;
  }
  const std::string line = online.StatusLine(60, 300, "m");
  EXPECT_NE(line.find("target reached"), std::string::npos) << line;
}

// Samples before a 0.3° bump of the left camera's pan offset are within the
// model's noise; after it, the drift is raised within five samples, put down
// to that camera's pan link (or it beside the camera's intrinsics), and the
// rig recalibrated on the samples since.
TEST(DriftWatch, ABumpIsRaisedNamedAndRecalibrated) {
  const Session s = Default();
  const solver::CalibrationResult r = solver::Calibrate(s.e.rig, s.samples, s.e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  WatchOptions o;
  o.explain_samples = 3;
  DriftWatch watch(r.rig, r.covariance, r.image_sigma, o, 20, s.e.calibration);
  std::vector<std::string> notes;
  Hooks hooks;
  hooks.note = [&](const std::string& line) { notes.push_back(line); };
  int published = 0;
  auto publish = [&](const solver::CalibrationResult&) {
    ++published;
    return std::string("result.yaml");
  };
  int index = 0;
  for (size_t k = 0; k < 20; ++k) {
    const DriftWatch::Seen seen = watch.Observe(s.samples[k], ++index, k, hooks, publish);
    EXPECT_NE(seen.line.find(" ≤ "), std::string::npos) << seen.line;
  }
  EXPECT_EQ(watch.epoch(), 0);
  model::Rig bumped = s.truth;
  bumped.params[bumped.params.Find("head.2.theta_off")].value += 0.3 * M_PI / 180;
  const auto after = sim::VisibleSamples(sim::SimulateSamples(bumped, [&] {
    std::vector<Eigen::VectorXd> q;
    for (const model::Sample& x : s.samples) q.push_back(x.readings);
    return q;
  }(), {kSigma, 9}));
  int raised_at = -1;
  for (size_t k = 0; k < after.size() && published == 0; ++k) {
    watch.Observe(after[k], ++index, 20 + k, hooks, publish);
    if (raised_at < 0 && watch.epoch() == 1) raised_at = static_cast<int>(k);
  }
  EXPECT_GE(raised_at, 0);
  EXPECT_LT(raised_at, 5);
  bool named = false, recalibrated = false;
  for (const std::string& n : notes) {
    // head.2 named first, or next to the left camera's intrinsics (a pan
    // offset and the same camera's principal point move its image alike
    // over a few samples: solver/drift.h's explanation says so).
    named = named || (n.find("the drift is best explained by") != std::string::npos &&
                      n.find("head.2") != std::string::npos);
    recalibrated = recalibrated || n.find("recalibrated on the 20 samples after the drift; new result in result.yaml") !=
                                       std::string::npos;
  }
  EXPECT_TRUE(named) << [&] {
    std::string all;
    for (const std::string& n : notes) all += n + "\n";
    return all;
  }();
  EXPECT_TRUE(recalibrated);
  EXPECT_EQ(published, 1);
  EXPECT_NE(watch.Summary(index).find("1 drift(s)"), std::string::npos) << watch.Summary(index);
}

}  // namespace
}  // namespace autocal::live
