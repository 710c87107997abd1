// Drift detection (solver/drift.h, the live loop's --watch) at the samples
// level, over many trials: the default rig calibrated from 60 planned
// configurations at σ = 0.05 px, then a stream of new configurations drawn
// from the planner's candidates.
//   false alarms  drifts (two alarms in a row, solver::DriftDetector) in 200
//                 undisturbed configurations per trial, and lone alarms;
//   delay         configurations until the drift is known (its second alarm)
//                 after a bump of 0.3° in the left camera's pan offset or of
//                 1 mm in a link length;
//   named         how often the 3 samples from the drift on name the right group;
//   recalibrated  after 60 samples following the bump, calibrated from the old
//                 estimate: the largest |estimate − new truth| over the
//                 parameters, in their std (≤ 3 expected).
// Usage: autocal_bench_drift [TRIALS=50]
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bench/experiment.h"
#include "plan/planner.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/drift.h"

// Longer than most: a benchmark's script, its measurements one after
// another, each printing its lines; nothing else calls its parts.
int main(int argc, char** argv) {
  using namespace autocal;
  const int trials = argc > 1 ? std::atoi(argv[1]) : 50;
  constexpr double kSigma = 0.05;
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(0, nullptr, 1, "default.yaml", &e)) return 2;
  const model::Rig& truth = e.simulation()->truth;
  plan::Options o = e.plan;
  o.candidates = 20000;
  plan::Planner planner(e.rig, o);
  const plan::Plan plan = planner.Batch();
  struct Bump {
    const char* parameter;
    double delta;
    const char* group;
    const char* label;
  };
  const Bump bumps[] = {{"head.2.theta_off", 0.3 * M_PI / 180, "head.2", "left pan offset +0.3°"},
                        {"arm.4.s", 0.001, "arm.4", "link length arm.4.s +1 mm"}};
  int false_alarms = 0, lone_alarms = 0, undisturbed = 0;
  std::vector<std::vector<int>> delays(2);
  int named[2] = {0, 0}, usable[2] = {0, 0}, within3[2] = {0, 0};
  double worst_z[2] = {0, 0};
  std::map<std::string, int> misnamed[2];
  for (int t = 0; t < trials; ++t) {
    const auto samples = sim::VisibleSamples(sim::SimulateSamples(truth, plan.configurations, {kSigma, 100u + t}));
    const solver::CalibrationResult c = solver::Calibrate(e.rig, samples, e.calibration);
    if (!c.IsSolutionUsable()) continue;
    const solver::DriftMonitor monitor(c.rig, c.covariance, c.image_sigma, e.live.watch.alarm_probability);
    solver::DriftDetector quiet;
    for (const model::Sample& s : sim::VisibleSamples(
             sim::SimulateSamples(truth, planner.RandomDesign(200, 1000u + t).configurations, {kSigma, 2000u + t}))) {
      ++undisturbed;
      const solver::DriftDetector::Verdict v = quiet.Observe(monitor.Check(s));
      false_alarms += v == solver::DriftDetector::Verdict::kDrift;
      lone_alarms += v == solver::DriftDetector::Verdict::kSuspect;
    }
    for (int b = 0; b < 2; ++b) {
      model::Rig bumped = truth;
      bumped.params[bumped.params.Find(bumps[b].parameter)].value += bumps[b].delta;
      const auto after = sim::VisibleSamples(
          sim::SimulateSamples(bumped, planner.RandomDesign(80, 3000u + t).configurations, {kSigma, 4000u + t}));
      // The drift begins at the first of two alarms in a row; it is known at
      // the second.
      int first = -1;
      solver::DriftDetector detector;
      for (int i = 0; i < static_cast<int>(after.size()) && first < 0; ++i)
        if (detector.Observe(monitor.Check(after[i])) == solver::DriftDetector::Verdict::kDrift) first = i - 1;
      delays[b].push_back(first < 0 ? 999 : first + 2);
      if (first < 0 || first + 3 > static_cast<int>(after.size())) continue;
      const std::string group = monitor.Explain({after.begin() + first, after.begin() + first + 3}).group;
      if (group == bumps[b].group) ++named[b];
      else ++misnamed[b][group];
      const solver::CalibrationResult r =
          solver::Calibrate(c.rig, std::vector<model::Sample>(after.begin() + first, after.begin() + first + 60),
                            e.calibration);
      if (!r.IsSolutionUsable()) continue;
      ++usable[b];
      double trial_worst = 0;
      for (int i : r.free)
        trial_worst = std::max(trial_worst, std::abs(r.rig.params[i].value - bumped.params[i].value) / r.std_dev[i]);
      worst_z[b] = std::max(worst_z[b], trial_worst);
      within3[b] += trial_worst <= 3;
    }
  }
  std::printf("%d trials; alarm probability %.0e per sample\n", trials, e.live.watch.alarm_probability);
  std::printf("false alarms: %d drifts in %d undisturbed configurations (%d lone alarms, taken for outliers)\n",
              false_alarms, undisturbed, lone_alarms);
  for (int b = 0; b < 2; ++b) {
    std::vector<int> d = delays[b];
    std::sort(d.begin(), d.end());
    std::printf("%s: alarm after median %d, worst %d configurations; the group named %s in %d of %zu (otherwise:",
                bumps[b].label, d[d.size() / 2], d.back(), bumps[b].group, named[b], d.size());
    for (const auto& [g, k] : misnamed[b]) std::printf(" %s %d", g.c_str(), k);
    std::printf("); recalibrated (usable %d of %zu): every one of the %d free parameters within 3 std of the new truth "
                "in %d trials, the largest |error| over all trials %.2f std (of %d·%d values; a normal sample that "
                "large reaches about 3.4)\n",
                usable[b], d.size(), e.rig.params.NumFree(), within3[b], worst_z[b], usable[b], e.rig.params.NumFree());
  }
  return 0;
}
