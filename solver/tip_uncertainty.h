// How well a calibration knows the tip in base coordinates (paper eq. 2's
// P), from its covariance: the spread over the sampled configurations, and
// the one direction in which it is worst known, with the parameters that
// trade against each other along it and what would pin it.
//
// Identifiability (solver/identifiability.h) judges the Jacobian with its
// columns scaled to unit norm, so a direction that moves the tip by
// centimetres can pass as "identifiable" when its scaled singular value is
// only small; the tip's own covariance says it in the rig's length unit.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "model/rig.h"

namespace autocal::solver {

// The direction in which the calibration knows the tip worst against what
// one stereo view of it says: over the sampled configurations, the largest
// λ of C e = λ V e, C = J_P Σ J_Pᵀ the tip's covariance from the
// calibration and V that of the tip triangulated from the configuration's
// two images alone at σ̂. A calibration from many views should know P better
// than any one of them (λ < 1); a direction it knows worse is one the data
// leaves loose, whatever the scaled rank test says.
struct WeakTipDirection {
  double std = 0;                                    // 1σ along `direction` (the rig's length unit)
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, base frame, largest component positive
  int sample = -1;                                   // the configuration where ratio is largest
  double view_std = 0;   // 1σ along it of P triangulated from that configuration's images alone (at σ̂)
  double ratio = 0;      // std / view_std: how much worse the calibration knows P there than one view
  bool weak = false;     // ratio ≥ the threshold it was judged with
  // The free parameters most correlated with the tip along `direction`
  // (|ρ| ≥ 0.5, strongest first, at most 6): what moves it without moving
  // the images.
  std::vector<std::pair<std::string, double>> members;
  // The arm's (or a point's) parameter most correlated with it, whatever |ρ|:
  // the one to fix (empty when none is free).
  std::string fix;
  double fix_rho = 0;
  // The remedy by configurations: the joint (from 1) whose turning by
  // ±0.3 rad (within its limits) at as many of the samples' configurations,
  // added to the data, shrinks the std along `direction` most, and the std
  // then (image-space fits only; −1 when none was tried).
  int joint = -1;
  double std_after = 0;
  bool valid = false;
};

// Predicted 1σ uncertainty of P in base coordinates over the sampled
// configurations: sqrt(trace(J_P Σ J_Pᵀ)) per configuration (length units);
// beyond max_samples, over that many evenly spaced ones.
struct TipUncertainty {
  double median = 0, p95 = 0, max = 0;
  bool valid = false;
  WeakTipDirection weakest;
};

// The tip uncertainty of a covariance (free × free) over the samples'
// configurations (at most max_samples, evenly spaced). With image_sigma > 0
// (the σ̂ the covariance was scaled by, an image-space fit) the weakest
// direction too, weak when its ratio is at least weak_ratio, and then its
// remedy.
TipUncertainty TipUncertaintyOf(const model::Rig& rig, const std::vector<int>& free, const Eigen::MatrixXd& covariance,
                                const std::vector<model::Sample>& samples, int max_samples, double image_sigma = 0,
                                double weak_ratio = 10);

// A tip length for a person, to 3 significant digits: in mm when the rig's
// unit is m, otherwise in that unit ("0.105 mm").
std::string TipLength(double length, const std::string& unit);

// The weak direction in a sentence ("" unless weak): "the tip is known only
// to 36 mm (1σ) along (0.12, -0.98, 0.15) … at sample 17, 90 times worse
// than one stereo view of it there (0.4 mm): arm.6.s (ρ +0.99), head.2.s
// (ρ -0.98) … trade against each other along it; fix arm.6.s, or visit
// configurations that turn joint 6 (…)."
std::string WeakTipSentence(const TipUncertainty& tip, const std::string& unit);

}  // namespace autocal::solver
