#include "sim/samples.h"

#include "model/body.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "base/check.h"

namespace autocal::sim {

bool NoiseOptions::IsValid(std::string* error) const {
  if (sigma >= 0 && std::isfinite(sigma)) return true;
  if (error) *error = "sigma must be ≥ 0 (image units)";
  return false;
}

std::vector<Eigen::VectorXd> GridConfigurations(const std::vector<std::vector<double>>& axes) {
  std::vector<Eigen::VectorXd> out;
  if (axes.empty()) return out;
  for (const auto& a : axes)
    if (a.empty()) return out;
  std::vector<size_t> idx(axes.size(), 0);
  while (true) {
    Eigen::VectorXd q(axes.size());
    for (size_t k = 0; k < axes.size(); ++k) q[k] = axes[k][idx[k]];
    out.push_back(q);
    int k = static_cast<int>(axes.size()) - 1;
    while (k >= 0 && ++idx[k] == axes[k].size()) idx[k--] = 0;
    if (k < 0) break;
  }
  return out;
}

std::vector<Eigen::VectorXd> RandomVisibleConfigurations(
    const model::Rig& truth, const std::vector<std::pair<double, double>>& ranges, int count,
    std::uint64_t seed, double margin, int head_hold, bool reject_collisions) {
  AUTOCAL_CHECK(static_cast<int>(ranges.size()) == truth.layout.NumReadings(),
                ranges.size() << " ranges for " << truth.layout.NumReadings() << " readings");
  AUTOCAL_CHECK(head_hold >= 1, "head_hold " << head_hold);
  const model::LoopModel model(truth.layout);
  const Eigen::VectorXd values = truth.params.Values();
  const int n = truth.layout.NumJoints();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto draw = [&](int k) { return ranges[k].first + (ranges[k].second - ranges[k].first) * unit(rng); };
  // Kept: the tip in view of both cameras, and not run into the arm itself
  // (a configuration no robot reaches; its tip a link would cut in every view).
  const model::BodyOptions body;
  // With several arms (rig.arms), a configuration any arm shows so is kept.
  auto visible = [&](const Eigen::VectorXd& q) {
    for (int a = 0; a < truth.layout.NumArms(); ++a) {
      const model::Prediction p = model.Predict(values.data(), q, truth.layout.ArmTip(a));
      if (reject_collisions && model::TipInsideLink(model::ArmBodyAt(truth, q, body, a)) >= 0) continue;
      if (p.in_front_left && p.in_front_right && truth.layout.left.InImage(p.uv_left[0], p.uv_left[1], margin) &&
          truth.layout.right.InImage(p.uv_right[0], p.uv_right[1], margin))
        return true;
    }
    return false;
  };
  std::vector<Eigen::VectorXd> out;
  // Enough draws for ranges that keep 1 % of the configurations in view, and
  // never so many that a mistaken count makes it run for minutes.
  const long max_draws = std::min(std::max(100000L, 100L * count), 20000000L);
  long draws = 0;
  if (head_hold == 1) {  // every reading drawn afresh for each configuration
    for (; draws < max_draws && static_cast<int>(out.size()) < count; ++draws) {
      Eigen::VectorXd q(ranges.size());
      for (size_t k = 0; k < ranges.size(); ++k) q[k] = draw(static_cast<int>(k));
      if (visible(q)) out.push_back(q);
    }
    return out;
  }
  while (draws < max_draws && static_cast<int>(out.size()) < count) {
    const double cam_right = draw(n), cam_left = draw(n + 1);
    // Fill a run of head_hold configurations at these head angles; a head pose
    // that sees too little of the workspace is given up after 200 draws.
    for (int in_run = 0, misses = 0;
         in_run < head_hold && misses < 200 && draws < max_draws && static_cast<int>(out.size()) < count;
         ++draws) {
      Eigen::VectorXd q(ranges.size());
      for (int k = 0; k < n; ++k) q[k] = draw(k);
      q[n] = cam_right;
      q[n + 1] = cam_left;
      if (visible(q)) {
        out.push_back(q);
        ++in_run;
        misses = 0;
      } else {
        ++misses;
      }
    }
  }
  return out;
}

std::vector<std::pair<double, double>> ReadingRanges(const std::vector<Eigen::VectorXd>& configurations) {
  std::vector<std::pair<double, double>> ranges;
  if (configurations.empty()) return ranges;
  for (int k = 0; k < configurations[0].size(); ++k) {
    double lo = configurations[0][k], hi = lo;
    for (const auto& q : configurations) lo = std::min(lo, q[k]), hi = std::max(hi, q[k]);
    ranges.emplace_back(lo, hi);
  }
  return ranges;
}

std::vector<SimulatedSample> SimulateSamples(const model::Rig& truth,
                                             const std::vector<Eigen::VectorXd>& configurations,
                                             const NoiseOptions& noise) {
  const model::LoopModel model(truth.layout);
  const Eigen::VectorXd values = truth.params.Values();
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<SimulatedSample> out;
  out.reserve(configurations.size() * truth.layout.NumTargets());
  for (const Eigen::VectorXd& q : configurations)
  for (int point = 0; point < truth.layout.NumTargets(); ++point) {
    AUTOCAL_CHECK(q.size() == truth.layout.NumReadings(), "configuration of size " << q.size());
    const model::Prediction p = model.Predict(values.data(), q, point);
    SimulatedSample s;
    s.sample.readings = q;
    s.sample.point = point;
    s.visible = p.in_front_left && p.in_front_right &&
                truth.layout.left.InImage(p.uv_left[0], p.uv_left[1]) &&
                truth.layout.right.InImage(p.uv_right[0], p.uv_right[1]);
    // Draw noise for every coordinate, visible or not, so that a configuration's
    // noise does not depend on the visibility of the ones before it.
    double noise4[4];
    for (double& e : noise4) e = noise.sigma * gauss(rng);
    s.sample.u_left = p.uv_left[0] + noise4[0];
    s.sample.v_left = truth.layout.left.dimensions == 2 ? p.uv_left[1] + noise4[1] : 0.0;
    s.sample.u_right = p.uv_right[0] + noise4[2];
    s.sample.v_right = truth.layout.right.dimensions == 2 ? p.uv_right[1] + noise4[3] : 0.0;
    out.push_back(s);
  }
  return out;
}

std::vector<model::Sample> VisibleSamples(const std::vector<SimulatedSample>& simulated) {
  std::vector<model::Sample> out;
  for (const auto& s : simulated)
    if (s.visible) out.push_back(s.sample);
  return out;
}

}  // namespace autocal::sim
