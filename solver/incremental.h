// The live loop's warm re-solve after one new sample: the normal equations of
// a calibration kept at its estimate x0, a new sample's block added in O(n²),
// and the Gauss–Newton solution x0 − (JᵀJ)⁻¹Jᵀr of the accumulated
// equations in O(n³) — independent of how many samples came before. While
// the solution stays within a fraction of a std of x0, the linearisation
// holds; beyond (Moved() > 1) a full calibration should re-linearise.
// Samples of the moving arm share part of their error within a move: the
// covariance keeps the full calibration's widening for that
// (CalibrationResult::move_widening), which the next full one renews.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "model/rig.h"
#include "solver/calibration.h"

namespace autocal::solver {

class IncrementalCalibration {
 public:
  // From a usable calibration: its estimate, normal matrix and cost.
  explicit IncrementalCalibration(const CalibrationResult& calibration);

  // Adds a sample's residual and Jacobian at x0; false when the model cannot
  // evaluate it (it is then left out).
  bool Add(const model::Sample& sample);

  // The current solution: the rig, σ̂ and the covariance σ̂²(JᵀJ)⁻¹, widened
  // as the full calibration's was.
  model::Rig Estimate() const;
  double Sigma() const;
  const Eigen::MatrixXd& Covariance() const { return covariance_; }
  int residuals() const { return residuals_; }
  // The largest |x − x0| in the parameters' std (σ̂²(JᵀJ)⁻¹'s, not widened):
  // beyond 1, re-linearise.
  double Moved() const;

 private:
  void Solve();
  model::Rig rig_;
  model::LoopModel loop_;
  std::vector<int> free_, column_of_;
  Eigen::VectorXd x0_, x_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  double c0_ = 0;  // Σr² at x0
  int residuals_ = 0;
  double sigma_ = 0;
  double widening_ = 1;  // CalibrationResult::move_widening
  Eigen::MatrixXd covariance_;
};

}  // namespace autocal::solver
