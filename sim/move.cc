#include "sim/move.h"

#include <algorithm>
#include <cmath>

namespace autocal::sim {

double MinimumJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 + s * (-15 + 6 * s));
}

double MoveDuration(const Eigen::VectorXd& from, const Eigen::VectorXd& to, int num_joints, double joint_speed,
                    double head_speed, double at_least, double joint_accel, double head_accel) {
  double duration = at_least;
  for (int i = 0; i < to.size(); ++i) {
    const double d = std::abs(to[i] - from[i]);
    const double speed = i < num_joints ? joint_speed : head_speed;
    const double accel = i < num_joints ? joint_accel : head_accel;
    duration = std::max({duration, d / speed * 1.875, std::sqrt(5.774 * d / accel)});
  }
  return duration;
}

}  // namespace autocal::sim
