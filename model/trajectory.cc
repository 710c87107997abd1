#include "model/trajectory.h"

#include <algorithm>

#include "base/check.h"

namespace autocal::model {

JointTrajectory::JointTrajectory(std::vector<double> times, std::vector<Eigen::VectorXd> rows)
    : times_(std::move(times)), rows_(std::move(rows)) {
  AUTOCAL_CHECK(!times_.empty() && times_.size() == rows_.size(),
                "a joint trajectory of " << times_.size() << " times and " << rows_.size() << " rows");
  for (size_t k = 1; k < times_.size(); ++k) {
    AUTOCAL_CHECK(times_[k] > times_[k - 1], "joint log times must increase (row " << k << ")");
    AUTOCAL_CHECK(rows_[k].size() == rows_[0].size(), "joint log row " << k << " has another size");
  }
  tangents_.reserve(rows_.size());
  for (int k = 0; k < size(); ++k) tangents_.push_back(Tangent(k));
}

Eigen::VectorXd JointTrajectory::Tangent(int k) const {
  if (size() == 1) return Eigen::VectorXd::Zero(NumReadings());
  const int a = std::max(k - 1, 0), b = std::min(k + 1, size() - 1);
  return (rows_[b] - rows_[a]) / (times_[b] - times_[a]);
}

void JointTrajectory::At(double t, Eigen::VectorXd* q, Eigen::VectorXd* qdot) const {
  AUTOCAL_CHECK(!times_.empty(), "an empty joint trajectory");
  if (!(t > times_.front()) || !(t < times_.back())) {
    *q = t > times_.front() ? rows_.back() : rows_.front();  // NaN t: the first row
    if (qdot) qdot->setZero(NumReadings());
    return;
  }
  const int k = static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
  const double h = times_[k + 1] - times_[k];
  const double s = (t - times_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  // Hermite basis and its derivative with respect to s.
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  *q = h00 * rows_[k] + (h10 * h) * tangents_[k] + h01 * rows_[k + 1] + (h11 * h) * tangents_[k + 1];
  if (qdot) {
    const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
    *qdot = (d00 / h) * rows_[k] + d10 * tangents_[k] + (d01 / h) * rows_[k + 1] + d11 * tangents_[k + 1];
  }
}

}  // namespace autocal::model
