// Several markers against one (rig.points) on samples/stereo_arm6.yaml.
//
// The rig's pointer tip (arm.6) plus two LEDs on the same last link, 6–7 cm
// off joint 6's axis on either side. For N configurations (the first N of the
// config's 200) and D noise draws, the rig is calibrated from its nominal
// values twice: from the tip's samples only, and from all three points' (up
// to 3N samples, every configuration seeing all three). Printed per N:
//   - the median over the shared free parameters of std(3 points)/std(1 point),
//     and the same ratio for the worst one and for the intrinsics;
//   - the predicted tip uncertainty (1σ, base frame, median over the workspace);
//   - the held-out tip error: RMS over 500 fresh configurations of the distance
//     between the tip the estimate predicts and the true one (mm).
//
// Usage: autocal_bench_points [DRAWS=40]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "base/numbers.h"
#include "config/experiment.h"
#include "model/loop.h"
#include "sim/samples.h"
#include "solver/calibration.h"

namespace {

using namespace autocal;

// The same rig with two more points, values copied by name.
model::Rig WithPoints(const model::Rig& rig, const double (*points)[3]) {
  model::RigLayout layout = rig.layout;
  layout.points = {"led1", "led2"};
  model::Rig out = model::WithLayout(rig, layout);
  for (int k = 1; k <= 2; ++k) {
    const std::string p = "point." + std::to_string(k) + ".";
    const char* names[] = {"theta_off", "s", "a"};
    for (int j = 0; j < 3; ++j) {
      model::Parameter& param = out.params[out.params.Find(p + names[j])];
      param.value = points[k - 1][j];
      param.free = true;
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int draws = argc > 1 ? std::atoi(argv[1]) : 40;
  config::Experiment e;
  config::InputError error;
  if (!config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/stereo_arm6.yaml", &e, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return 2;
  }
  const auto& sim = *e.simulation();
  // theta_off, s, a of each LED on joint 6's link (nominal, then true).
  const double nominal_points[2][3] = {{2.1, 0.04, 0.07}, {-2.1, -0.03, 0.06}};
  const double true_points[2][3] = {{2.1013, 0.0409, 0.0694}, {-2.0991, -0.0296, 0.0607}};
  const model::Rig nominal3 = WithPoints(e.rig, nominal_points);
  const model::Rig truth3 = WithPoints(sim.truth, true_points);

  std::mt19937_64 rng(9);
  std::vector<Eigen::VectorXd> heldout;
  {
    std::vector<std::pair<double, double>> ranges = sim::ReadingRanges(sim.configurations);
    heldout = sim::RandomVisibleConfigurations(sim.truth, ranges, 500, 77, 20);
  }
  const model::LoopModel loop(sim.truth.layout);
  const Eigen::VectorXd true_values = sim.truth.params.Values();

  std::printf("stereo_arm6, %d noise draws (σ = %.2f px); ratios are std(3 points)/std(1 point)\n", draws,
              sim.noise.sigma);
  std::printf("%5s %8s %8s | %9s %9s %9s | %13s %13s | %15s %15s\n", "N", "samples1", "samples3", "median", "worst",
              "intrinsic", "tip σ 1 (mm)", "tip σ 3 (mm)", "held-out 1 (mm)", "held-out 3 (mm)");
  for (int n : {30, 60, 100, 200}) {
    const std::vector<Eigen::VectorXd> configs(sim.configurations.begin(), sim.configurations.begin() + n);
    std::vector<double> median_ratio, worst_ratio, intrinsic_ratio, tip1, tip3, held1, held3;
    int count1 = 0, count3 = 0, failed = 0;
    for (int d = 0; d < draws; ++d) {
      const sim::NoiseOptions noise{sim.noise.sigma, static_cast<std::uint64_t>(100 + d)};
      const auto all = sim::VisibleSamples(sim::SimulateSamples(truth3, configs, noise));
      std::vector<model::Sample> tip_only;
      for (const auto& s : all)
        if (s.point == 0) tip_only.push_back(s);
      count1 = static_cast<int>(tip_only.size()), count3 = static_cast<int>(all.size());
      const solver::CalibrationResult r1 = solver::Calibrate(e.rig, tip_only, e.calibration);
      const solver::CalibrationResult r3 = solver::Calibrate(nominal3, all, e.calibration);
      if (!r1.IsSolutionUsable() || !r3.IsSolutionUsable()) {
        ++failed;
        continue;
      }
      std::vector<double> ratios, intrinsics;
      for (int i : r1.free) {
        const int j = r3.rig.params.Find(r1.rig.params[i].name);
        const double ratio = r3.std_dev[j] / r1.std_dev[i];
        ratios.push_back(ratio);
        const std::string& name = r1.rig.params[i].name;
        if (name.rfind("left.", 0) == 0 || name.rfind("right.", 0) == 0) intrinsics.push_back(ratio);
      }
      median_ratio.push_back(Median(ratios));
      worst_ratio.push_back(*std::max_element(ratios.begin(), ratios.end()));
      intrinsic_ratio.push_back(Median(intrinsics));
      tip1.push_back(r1.tip_uncertainty.median * 1000);
      tip3.push_back(r3.tip_uncertainty.median * 1000);
      // Held out: the tip (point 0) the estimate predicts against the true one.
      const model::LoopModel loop3(nominal3.layout);
      const Eigen::VectorXd v1 = r1.rig.params.Values(), v3 = r3.rig.params.Values();
      double s1 = 0, s3 = 0;
      for (const Eigen::VectorXd& q : heldout) {
        const Eigen::Vector3d want = loop.Tip(true_values.data(), q.data());
        s1 += (loop.Tip(v1.data(), q.data()) - want).squaredNorm();
        s3 += (loop3.Tip(v3.data(), q.data()) - want).squaredNorm();
      }
      held1.push_back(std::sqrt(s1 / heldout.size()) * 1000);
      held3.push_back(std::sqrt(s3 / heldout.size()) * 1000);
    }
    std::printf("%5d %8d %8d | %9.3f %9.3f %9.3f | %13.3f %13.3f | %15.3f %15.3f%s\n", n, count1, count3,
                Median(median_ratio), Median(worst_ratio), Median(intrinsic_ratio), Median(tip1), Median(tip3),
                Median(held1), Median(held3), failed ? " (some draws failed)" : "");
  }
  return 0;
}
