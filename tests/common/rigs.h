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
