// Rigs shared by the tests and benchmarks: the paper's Section 5 example as
// pinned in DESIGN.md §4, a 3-D rig for the Section 4 cases, random rigs.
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

// Parameter order of DESIGN.md §4.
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
  layout.left_dimensions = layout.right_dimensions = 1;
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
  for (const char* cam : {"left", "right"}) {
    const std::string c = cam;
    Set(rig, c + ".f", 600, true);
    Set(rig, c + ".aspect", 1.0, true);
    Set(rig, c + ".u_off", -320, true);
    Set(rig, c + ".v_off", -240, true);
  }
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
