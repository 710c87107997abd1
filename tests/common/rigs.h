// Rigs shared by the tests and benchmarks: the paper's Section 5 example as
// pinned in docs/ARCHITECTURE.md §6, a 3-D rig for the Section 4 cases, random rigs.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "model/rig.h"
#include "sim/samples.h"

namespace autocal::testing {

inline void Set(model::Rig& rig, const std::string& name, double value, bool free) {
  const int i = rig.params.Find(name);
  if (i < 0) throw std::runtime_error("no parameter " + name);
  rig.params[i].value = value;
  rig.params[i].free = free;
}

// Both cameras 640×480 with f = 600 px, centred principal point; f, aspect and
// the principal point free.
inline void SetFreeVgaCameras(model::Rig& rig) {
  for (const std::string c : {"left", "right"}) {
    Set(rig, c + ".f", 600, true);
    Set(rig, c + ".aspect", 1.0, true);
    Set(rig, c + ".u_off", -320, true);
    Set(rig, c + ".v_off", -240, true);
  }
}

// Parameter order of docs/ARCHITECTURE.md §6.
inline const std::vector<std::string>& PaperOrder() {
  static const std::vector<std::string> names{
      "arm.0.a",        "arm.1.a",          "arm.2.a",  "arm.0.theta_off", "arm.1.theta_off",
      "arm.2.theta_off", "head.0.s",        "head.1.a", "head.3.s",        "head.1.theta_off",
      "head.2.theta_off", "left.f",         "right.f"};
  return names;
}

// The Section 5 rig with the given values (in PaperOrder) and head.0.s fixed.
inline model::Rig PaperRig(const std::vector<double>& values) {
  model::RigLayout layout;
  layout.arm = {model::Convention::kDH, model::Convention::kDH, model::Convention::kDH};
  layout.left.dimensions = layout.right.dimensions = 1;
  model::Rig rig(layout);
  Set(rig, "head.0.alpha", M_PI / 2, false);
  Set(rig, "head.2.alpha", -M_PI / 2, false);
  for (size_t i = 0; i < PaperOrder().size(); ++i)
    Set(rig, PaperOrder()[i], values[i], PaperOrder()[i] != "head.0.s");
  return rig;
}

inline const std::vector<double>& PaperTruth() {
  static const std::vector<double> v{1, 1, 1, -0.8, 0, 0, 0.1, 0.36, 0.1, 0, 0, 0.05, 0.05};
  return v;
}
inline const std::vector<double>& PaperStart() {
  static const std::vector<double> v{1.1, 1.1, 1.1, -0.9, 0.1, 0.1, 0.1,
                                     0.4, 0.11, 0.1, 0.1, 0.06, 0.06};
  return v;
}

// θ1, θ2, θ_R, θ_L each in {0, 0.1, 0.2}: 81 configurations.
inline std::vector<Eigen::VectorXd> PaperConfigurations() {
  const std::vector<double> axis{0.0, 0.1, 0.2};
  return sim::GridConfigurations({axis, axis, axis, axis});
}

inline std::vector<model::Sample> PaperSamples() {
  return sim::VisibleSamples(
      sim::SimulateSamples(PaperRig(PaperTruth()), PaperConfigurations(), {}));
}

}  // namespace autocal::testing

namespace autocal::testing {

// A 3-D rig for the Section 4 cases: a spatial three-joint D-H arm, the paper's
// head with parallel camera axes (α̃1 = 0) and two 2-D cameras (f in pixels).
// `hayati_head1` makes head.1 a Hayati link (the paper's remedy). All
// parameters that can be identified in general are free, except head.0.s,
// which sets the unit.
inline model::Rig Spatial3DRig(bool hayati_head1) {
  model::RigLayout layout;
  layout.arm = {model::Convention::kDH, model::Convention::kDH, model::Convention::kDH,
                model::Convention::kDH};
  layout.head[1] = hayati_head1 ? model::Convention::kHayati : model::Convention::kDH;
  model::Rig rig(layout);
  // Arm: base link, then three joints; the tip leaves the base plane.
  Set(rig, "arm.0.theta_off", -0.8, true);
  Set(rig, "arm.0.s", 0.05, true);
  Set(rig, "arm.0.a", 1.0, true);
  Set(rig, "arm.0.alpha", 0.1, true);
  Set(rig, "arm.1.theta_off", 0.05, true);
  Set(rig, "arm.1.s", 0.02, true);
  Set(rig, "arm.1.a", 0.6, true);
  Set(rig, "arm.1.alpha", 0.6, true);
  Set(rig, "arm.2.theta_off", -0.1, true);
  Set(rig, "arm.2.s", 0.1, true);
  Set(rig, "arm.2.a", 0.5, true);
  Set(rig, "arm.2.alpha", -0.4, true);
  Set(rig, "arm.3.theta_off", 0.2, true);
  Set(rig, "arm.3.s", 0.05, true);
  Set(rig, "arm.3.a", 0.3, true);
  // Head (paper eqs. 5–6) with parallel axes z̃0 ∥ z̃1.
  Set(rig, "head.0.s", 0.1, false);
  Set(rig, "head.0.alpha", M_PI / 2, true);
  Set(rig, "head.0.theta_off", 0.01, true);
  Set(rig, "head.0.a", 0.01, true);
  Set(rig, "head.1.theta_off", 0.02, true);
  Set(rig, "head.1.a", 0.36, true);
  if (!hayati_head1) Set(rig, "head.1.s", 0.0, true);
  Set(rig, "head.1.alpha", 0.0, true);
  Set(rig, "head.2.theta_off", 0.03, true);
  Set(rig, "head.2.s", 0.0, true);
  Set(rig, "head.2.a", 0.01, true);
  Set(rig, "head.2.alpha", -M_PI / 2, true);
  Set(rig, "head.3.theta_off", 0.01, true);
  Set(rig, "head.3.s", 0.1, true);
  SetFreeVgaCameras(rig);
  return rig;
}

// Joint angles and head angles on a grid (4 × 4 × 3 × 3 × 3 = 432).
inline std::vector<Eigen::VectorXd> Spatial3DConfigurations() {
  return sim::GridConfigurations({{-0.3, -0.1, 0.1, 0.3},
                                  {-0.4, -0.1, 0.2, 0.5},
                                  {-0.3, 0.0, 0.3},
                                  {0.0, 0.1, 0.2},
                                  {0.0, 0.1, 0.2}});
}

}  // namespace autocal::testing

namespace autocal::testing {

// A six-joint arm with the published PUMA 560 nominal D-H table and a stereo
// head with parallel pan axes, as a user would configure it: Hayati links where
// consecutive axes are parallel (arm.0: head pan axis ∥ joint 1; arm.2: joints
// 2 ∥ 3; head.1: the two pan axes), a pointer tip 0.1 m off the last axis, and
// two 640×480 cameras (f = 600 px) 0.25 m apart, 1.3 m from the robot base.
// head.0.s is fixed and sets the unit (metres).
inline model::Rig StereoArm6Rig() {
  using model::Convention;
  model::RigLayout layout;
  layout.arm = {Convention::kHayati, Convention::kDH, Convention::kHayati, Convention::kDH,
                Convention::kDH,     Convention::kDH, Convention::kDH};
  layout.head = {Convention::kDH, Convention::kHayati, Convention::kDH, Convention::kDH};
  model::Rig rig(layout);
  // A0: from the head base (left pan axis, z up, y towards the robot) to the
  // robot's joint-1 frame, 1.3 m ahead; the robot base is 0.97 m below the head,
  // so joint 1's s (PUMA d1 = 0.672) becomes 0.672 − 0.97.
  Set(rig, "arm.0.theta_off", M_PI / 2, true);
  Set(rig, "arm.0.a", 1.3, true);
  Set(rig, "arm.0.alpha", 0.0, true);
  Set(rig, "arm.0.beta", 0.0, true);
  const double d[6] = {0.672 - 0.97, 0, 0.15005, 0.4318, 0, 0};
  const double a[6] = {0, 0.4318, 0.0203, 0, 0, 0.1};  // a6: the pointer tip, 0.1 m off axis 6
  const double alpha[6] = {M_PI / 2, 0, -M_PI / 2, M_PI / 2, -M_PI / 2, 0};
  for (int j = 1; j <= 6; ++j) {
    const std::string p = "arm." + std::to_string(j) + ".";
    Set(rig, p + "theta_off", 0.0, true);
    Set(rig, p + "a", a[j - 1], true);
    if (layout.arm[j] == Convention::kDH) Set(rig, p + "s", d[j - 1], true);
    else Set(rig, p + "beta", 0.0, true);
    Set(rig, p + "alpha", alpha[j - 1], j < 6);  // α6 moves nothing: P is frame 6's origin
  }
  // Head: right camera frame → frame 0 (right pan axis, z up) → base.
  Set(rig, "head.0.s", 0.03, false);  // focal point 3 cm ahead of the pan axis; sets the unit
  Set(rig, "head.0.alpha", -M_PI / 2, true);
  Set(rig, "head.0.theta_off", 0.0, true);
  Set(rig, "head.0.a", 0.0, true);
  Set(rig, "head.1.theta_off", 0.0, true);
  Set(rig, "head.1.a", -0.25, true);  // baseline: the right camera 0.25 m to the right
  Set(rig, "head.1.alpha", 0.0, true);
  Set(rig, "head.1.beta", 0.0, true);
  Set(rig, "head.2.theta_off", 0.0, true);
  Set(rig, "head.2.s", 0.0, true);
  Set(rig, "head.2.a", 0.0, true);
  Set(rig, "head.2.alpha", M_PI / 2, true);
  Set(rig, "head.3.theta_off", 0.0, true);
  Set(rig, "head.3.s", -0.03, true);
  SetFreeVgaCameras(rig);
  return rig;
}

// Random configurations of StereoArm6Rig with the tip inside both 640×480
// images (20 px margin) and the head verging by up to ±0.1 rad.
inline std::vector<Eigen::VectorXd> StereoArm6Configurations(const model::Rig& rig, int count,
                                                             std::uint64_t seed) {
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Eigen::VectorXd> out;
  while (static_cast<int>(out.size()) < count) {
    Eigen::VectorXd q(8);
    q << M_PI + 0.6 * U(rng), -M_PI / 2 + 0.8 * U(rng), M_PI / 2 + 0.8 * U(rng), 1.5 * U(rng),
        1.2 * U(rng), M_PI * U(rng), 0.1 * U(rng) + 0.1, 0.1 * U(rng) - 0.1;
    const model::Prediction p = loop.Predict(v.data(), q);
    auto inside = [](const Eigen::Vector2d& uv) {
      return uv[0] > 20 && uv[0] < 620 && uv[1] > 20 && uv[1] < 460;
    };
    if (p.in_front_left && p.in_front_right && inside(p.uv_left) && inside(p.uv_right))
      out.push_back(q);
  }
  return out;
}

}  // namespace autocal::testing
