// Drift: is a new sample explained by the calibrated model and its noise, and
// if not, which part of the rig moved (the live loop's --watch)?
//
// A sample's image residual r at the model has, under the model, covariance
// S = σ²I + J Σ Jᵀ (pixel noise plus the estimate's own uncertainty, J the
// residual's Jacobian over the free parameters, Σ their covariance), so
// χ² = rᵀS⁻¹r follows a χ² distribution with as many degrees of freedom as r
// has rows. A sample beyond the (1 − alarm_probability) quantile raises an
// alarm; a drift is an alarm the next sample confirms (DriftDetector), since
// one sample beyond the noise may be a glitch of the tracker. The samples from
// a drift on name the parameter group (a link of the
// arm or the head, or a camera's intrinsics) whose change explains them best:
// each group's least-squares shift, scored by the Bayesian information
// criterion so that a larger group must earn its parameters.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "model/rig.h"

namespace autocal::solver {

// P(χ²_k > x) for even k (2 or 4: one or two coordinates per camera), and its
// inverse.
double ChiSquareTail(double x, int dof);
double ChiSquareQuantile(double tail, int dof);

struct DriftTest {
  double chi2 = 0;
  double threshold = 0;
  bool alarm = false;
  bool evaluated = false;  // false: the model cannot project this sample
};

struct DriftExplanation {
  std::string group;                    // "arm.3", "head.2", "left", "right"
  std::vector<std::string> parameters;  // its free parameters
  Eigen::VectorXd shift;                // their least-squares change
  double chi2_before = 0, chi2_after = 0;
  double size = 0;                      // the shift's largest |component|, in its parameter's std
  // The next best group and how much worse it explains the samples (its
  // score minus the best's: the difference of the Bayesian information
  // criterion; below about 10 the samples hardly tell the two apart).
  std::string runner_up;
  double runner_up_margin = 0;
  // How many of the samples came before the change (0 or 1): they are left
  // out of the numbers above.
  int onset = 0;
};

class DriftMonitor {
 public:
  // `covariance` is free × free in the rig's free order (the calibration's);
  // `sigma` the image-space σ̂ (px).
  DriftMonitor(const model::Rig& model, const Eigen::MatrixXd& covariance, double sigma, double alarm_probability);

  DriftTest Check(const model::Sample& sample) const;
  // The group that best explains `samples` (taken after an alarm). With
  // `may_start_late` the first of them (the drift's first alarm) is left to
  // the model unchanged when that fits it better than the shift that
  // explains the rest: a sample whose frames straddle the change, or an
  // alarm just before it, then has onset 1.
  DriftExplanation Explain(const std::vector<model::Sample>& samples, bool may_start_late = false) const;

 private:
  DriftExplanation Fit(const std::vector<model::Sample>& samples) const;

  model::Rig model_;
  model::LoopModel loop_;
  Eigen::MatrixXd covariance_;
  double sigma_;
  double alarm_probability_;
  std::vector<int> free_, column_of_;
};

// A drift is a change that stays: an alarm is a drift when the next sample
// alarms too, and an outlier when it does not. Fed every sample's test in
// order.
class DriftDetector {
 public:
  enum class Verdict {
    kWithin,   // within the model's noise
    kSuspect,  // an alarm: the next sample decides
    kOutlier,  // within the noise, and the suspect before it was an outlier
    kDrift,    // an alarm after an alarm: the drift began at the suspect
  };
  Verdict Observe(const DriftTest& test);
  void Reset() { suspect_ = false; }

 private:
  bool suspect_ = false;
};

}  // namespace autocal::solver
