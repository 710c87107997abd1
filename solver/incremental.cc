#include "solver/incremental.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "base/check.h"

namespace autocal::solver {

IncrementalCalibration::IncrementalCalibration(const CalibrationResult& c) : rig_(c.rig), loop_(c.rig.layout) {
  AUTOCAL_CHECK(c.IsSolutionUsable(), "an incremental calibration starts from a usable one");
  free_ = c.free;
  column_of_.assign(rig_.params.size(), -1);
  for (size_t k = 0; k < free_.size(); ++k) column_of_[free_[k]] = static_cast<int>(k);
  const int n = static_cast<int>(free_.size());
  x0_.resize(n);
  for (int k = 0; k < n; ++k) x0_[k] = rig_.params[free_[k]].value;
  x_ = x0_;
  H_ = c.normal_matrix;
  g_ = Eigen::VectorXd::Zero(n);  // converged: the gradient vanished at x0
  c0_ = 2 * c.final_cost;
  residuals_ = c.num_residuals;
  widening_ = c.move_widening;
  Solve();
}

bool IncrementalCalibration::Add(const model::Sample& sample) {
  const int n = static_cast<int>(free_.size()), k = loop_.ResidualSize(model::ResidualKind::kImage);
  const Eigen::VectorXd values = rig_.params.Values();  // x0 in the full table
  Eigen::VectorXd r(k);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(k, n);
  if (loop_.Evaluate(model::ResidualKind::kImage, values.data(), sample, r.data(), J.data(), column_of_.data(), n) !=
          model::EvalStatus::kOk ||
      !r.allFinite() || !J.allFinite())
    return false;
  H_.noalias() += J.transpose() * J;
  g_.noalias() += J.transpose() * r;
  c0_ += r.squaredNorm();
  residuals_ += k;
  Solve();
  return true;
}

void IncrementalCalibration::Solve() {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(H_);
  const Eigen::VectorXd step = ldlt.solve(-g_);
  x_ = x0_ + step;
  // Σr² of the linear model at the solution: c0 + 2gᵀΔ + ΔᵀHΔ = c0 − gᵀH⁻¹g.
  const double cost = std::max(0.0, c0_ + g_.dot(step));
  const int n = static_cast<int>(free_.size());
  sigma_ = residuals_ > n ? std::sqrt(cost / (residuals_ - n)) : std::numeric_limits<double>::quiet_NaN();
  solver::Covariance(H_, sigma_ * sigma_ * widening_ * widening_, &covariance_);
}

model::Rig IncrementalCalibration::Estimate() const {
  model::Rig out = rig_;
  for (size_t k = 0; k < free_.size(); ++k) out.params[free_[k]].value = x_[k];
  return out;
}

double IncrementalCalibration::Sigma() const { return sigma_; }

double IncrementalCalibration::Moved() const {
  double worst = 0;
  for (int k = 0; k < x_.size(); ++k)
    worst = std::max(worst, std::abs(x_[k] - x0_[k]) * widening_ / std::sqrt(std::max(covariance_(k, k), 1e-300)));
  return worst;
}

}  // namespace autocal::solver
