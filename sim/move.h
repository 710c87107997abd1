// How a simulated arm and head move between configurations: every reading on
// the minimum-jerk profile s³(10 − 15s + 6s²), all starting and ending
// together. A reading that moves d in time T peaks at 1.875·d/T in speed and
// 5.774·d/T² in acceleration. The rendered recordings' paths and the
// simulated robot's moves are both made of these.
#pragma once

#include <limits>

#include <Eigen/Core>

namespace autocal::sim {

// The profile on [0, 1] (clamped), from 0 to 1.
double MinimumJerk(double s);

struct Move {
  double start = 0, duration = 0;  // s
  Eigen::VectorXd from, to;        // readings
  // The readings at t, clamped to the move.
  Eigen::VectorXd At(double t) const { return from + MinimumJerk((t - start) / duration) * (to - from); }
  double end() const { return start + duration; }
};

// The shortest time a move from `from` to `to` may take when no reading
// exceeds its peak speed (rad/s: the first `num_joints` readings the joints',
// the rest the head's) nor, when given, its peak acceleration; at least
// `at_least`.
double MoveDuration(const Eigen::VectorXd& from, const Eigen::VectorXd& to, int num_joints, double joint_speed,
                    double head_speed, double at_least = 0,
                    double joint_accel = std::numeric_limits<double>::infinity(),
                    double head_accel = std::numeric_limits<double>::infinity());

}  // namespace autocal::sim
