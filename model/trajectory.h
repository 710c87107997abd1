// A logged joint trajectory, interpolated smoothly so that readings can be
// taken at any time, with their velocity (a sample from a moving
// arm gets its readings at its frame time plus the clock offset, inside the
// solver, and the offset's derivative is the tip's image velocity from these
// joint velocities).
//
// Interpolation: cubic Hermite between consecutive log rows with Catmull-Rom
// tangents (central differences on the non-uniform times; one-sided at the
// ends). It passes through every logged row, is C¹, and its velocity is the
// exact derivative of the position it returns, so the analytic Jacobian and
// central differences agree. Outside the log the first or last row is held
// with zero velocity.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace autocal::model {

class JointTrajectory {
 public:
  JointTrajectory() = default;
  // `times` strictly increasing (s, the log's clock); `rows` one reading
  // vector per time, all of one size.
  JointTrajectory(std::vector<double> times, std::vector<Eigen::VectorXd> rows);

  int size() const { return static_cast<int>(times_.size()); }
  int NumReadings() const { return rows_.empty() ? 0 : static_cast<int>(rows_[0].size()); }
  double begin() const { return times_.front(); }
  double end() const { return times_.back(); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<Eigen::VectorXd>& rows() const { return rows_; }

  // Readings at `t` (log clock) into `q` and, when not null, their time
  // derivative into `qdot`. Both are resized to NumReadings().
  void At(double t, Eigen::VectorXd* q, Eigen::VectorXd* qdot = nullptr) const;

 private:
  Eigen::VectorXd Tangent(int k) const;

  std::vector<double> times_;
  std::vector<Eigen::VectorXd> rows_;
  std::vector<Eigen::VectorXd> tangents_;  // dq/dt at each row
};

}  // namespace autocal::model
