// Random rigs for derivative and kinematics tests: any number of joints, either
// convention on every link, cameras with or without distortion, and readings
// for which the tip lies well in front of both cameras.
#pragma once

#include <random>

#include "model/loop.h"
#include "model/rig.h"

namespace autocal::testing {

struct RandomCase {
  model::Rig rig;
  model::Sample sample;  // readings and (noisy) measurements
};

// Draws rigs until one has the tip at least 0.3 focal units in front of both
// cameras (so derivatives are well scaled); every parameter is set free.
inline RandomCase DrawRandomCase(std::mt19937_64& rng, bool distortion) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::uniform_int_distribution<int> joints(1, 6), coin(0, 1), dims(1, 2);
  while (true) {
    model::RigLayout layout;
    const int n = joints(rng);
    for (int j = 0; j <= n; ++j)
      layout.arm.push_back(coin(rng) ? model::Convention::kDH : model::Convention::kHayati);
    for (auto& h : layout.head) h = coin(rng) ? model::Convention::kDH : model::Convention::kHayati;
    layout.left.dimensions = dims(rng);
    layout.right.dimensions = dims(rng);
    model::Rig rig(layout);
    for (int i = 0; i < rig.params.size(); ++i) {
      model::Parameter& p = rig.params[i];
      p.free = true;
      const std::string& name = p.name;
      auto ends = [&](const char* s) {
        const std::string suf = s;
        return name.size() >= suf.size() && name.compare(name.size() - suf.size(), suf.size(), suf) == 0;
      };
      if (ends(".f")) p.value = 500 + 200 * U(rng);
      else if (ends(".aspect")) p.value = 1 + 0.05 * U(rng);
      else if (ends(".u_off")) p.value = -320 + 20 * U(rng);
      else if (ends(".v_off")) p.value = -240 + 20 * U(rng);
      else if (ends(".k1") || ends(".k2") || ends(".k3") || ends(".p1") || ends(".p2"))
        p.value = distortion ? 0.1 * U(rng) : 0.0;
      else if (p.is_length) p.value = 0.5 * U(rng);
      else p.value = M_PI * U(rng);  // angles
    }
    model::Sample s;
    s.readings.resize(layout.NumReadings());
    for (int k = 0; k < s.readings.size(); ++k) s.readings[k] = M_PI * U(rng);
    const model::LoopModel loop(layout);
    const Eigen::VectorXd v = rig.params.Values();
    const model::Prediction p = loop.Predict(v.data(), s.readings);
    // Well in front: z < −0.3·|p| in both cameras.
    if (!(p.tip_in_left.z() < -0.3 * p.tip_in_left.norm()) ||
        !(p.tip_in_right.z() < -0.3 * p.tip_in_right.norm()))
      continue;
    // Measurements near (not at) the prediction, so residuals are non-zero.
    s.u_left = p.uv_left[0] + 5 * U(rng);
    s.v_left = p.uv_left[1] + 5 * U(rng);
    s.u_right = p.uv_right[0] + 5 * U(rng);
    s.v_right = p.uv_right[1] + 5 * U(rng);
    return {rig, s};
  }
}

}  // namespace autocal::testing
