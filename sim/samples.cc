#include "sim/samples.h"

#include <random>

#include "model/check.h"

namespace autocal::sim {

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

std::vector<SimulatedSample> SimulateSamples(const model::Rig& truth,
                                             const std::vector<Eigen::VectorXd>& configurations,
                                             const NoiseOptions& noise) {
  const model::LoopModel model(truth.layout);
  const Eigen::VectorXd values = truth.params.Values();
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<SimulatedSample> out;
  out.reserve(configurations.size());
  for (const Eigen::VectorXd& q : configurations) {
    AUTOCAL_CHECK(q.size() == truth.layout.NumReadings(), "configuration of size " << q.size());
    const model::Prediction p = model.Predict(values.data(), q);
    SimulatedSample s;
    s.sample.readings = q;
    s.visible = p.in_front_left && p.in_front_right;
    // Draw noise for every coordinate, visible or not, so that a configuration's
    // noise does not depend on the visibility of the ones before it.
    double noise4[4];
    for (double& e : noise4) e = noise.sigma * gauss(rng);
    s.sample.u_left = p.uv_left[0] + noise4[0];
    s.sample.v_left = truth.layout.left_dimensions == 2 ? p.uv_left[1] + noise4[1] : 0.0;
    s.sample.u_right = p.uv_right[0] + noise4[2];
    s.sample.v_right = truth.layout.right_dimensions == 2 ? p.uv_right[1] + noise4[3] : 0.0;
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
