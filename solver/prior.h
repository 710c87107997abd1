// What a prior (rig `prior:`, model::Parameter::prior_sigma) does in a
// calibration: for each parameter that has one, its std from the prior
// alone against its std in the MAP estimate's covariance. Near 1 the prior
// holds the parameter (the data barely know it, and it stays near nominal);
// well below 1 the data determine it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/rig.h"

namespace autocal::solver {

struct PriorHold {
  std::string name;
  double prior_std = 0;      // the prior's sigma
  double posterior_std = 0;  // from the covariance (NaN when it has none)
  double Ratio() const { return posterior_std / prior_std; }
  // The prior holds it when the data take less than half its variance away.
  bool Held() const { return Ratio() >= kHeld; }
  bool Determined() const { return Ratio() < kDetermined; }
  static constexpr double kHeld = 0.7, kDetermined = 0.3;
};

// One entry per free parameter with a prior, in table order, from a
// covariance over `free` (NaN std where it has none).
std::vector<PriorHold> PriorHolds(const model::ParameterTable& table, const std::vector<int>& free,
                                  const Eigen::MatrixXd& covariance);

// The information the priors add to JᵀJ (over `free`) for data of noise
// `sigma`: (σ/σ_p)² on each prior's diagonal entry, so that
// σ²(JᵀJ + W)⁻¹ is the MAP covariance. Returns how many it added.
int AddPriorInformation(const model::ParameterTable& table, const std::vector<int>& free, double sigma,
                        Eigen::MatrixXd* jtj);

// In a line or two for a person ("" without priors): how many the data
// determine, and which the prior holds, with both stds in their units.
std::string PriorSentence(const std::vector<PriorHold>& holds, const model::RigLayout& layout,
                          const std::string& length_unit);

}  // namespace autocal::solver
