// The frames a URDF's joints put their child links at, base_from[link], for
// readings q (app/export.h's UrdfJoints, composed as a URDF reader does):
// each joint's origin (xyz, roll-pitch-yaw) then its rotation about its
// axis by its reading.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "app/export.h"

namespace autocal::testing {

inline std::map<std::string, Eigen::Isometry3d> UrdfFrames(const std::vector<app::UrdfJoint>& joints,
                                                           const Eigen::VectorXd& q) {
  std::map<std::string, Eigen::Isometry3d> base_from;
  base_from["head_base"] = Eigen::Isometry3d::Identity();
  for (const app::UrdfJoint& j : joints) {
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.translation() = j.xyz;
    origin.linear() = (Eigen::AngleAxisd(j.rpy.z(), Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(j.rpy.y(), Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(j.rpy.x(), Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.type == "revolute") motion.linear() = Eigen::AngleAxisd(q[j.reading], j.axis).toRotationMatrix();
    if (!base_from.count(j.parent)) {
      ADD_FAILURE() << j.name << "'s parent " << j.parent << " does not come before it";
      return base_from;
    }
    base_from[j.child] = base_from[j.parent] * origin * motion;
  }
  return base_from;
}

}  // namespace autocal::testing
