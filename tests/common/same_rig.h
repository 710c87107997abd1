// Whether a rig written out and read back is the rig it was (the config round
// trip): shared by the config tests and the config
// fuzz target.
#pragma once

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "model/camera_pose.h"
#include "model/rig.h"

namespace autocal::testing {

inline std::string Exact(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

// Empty when `back` is `want`; else what differs first. Every parameter's
// free flag and value must be the same, bit for bit, but for a fixed camera's
// six pose parameters (model/camera_pose.h): those are written as OpenCV
// extrinsics and come back as the same pose, to rounding (1e-12, relative to
// the camera's distance from the base), not as the same six numbers. Those
// are not unique: θ = π and θ = −π are one pose, and rounding picks either.
inline std::string RigDifference(const model::Rig& want, const model::Rig& back) {
  if (back.params.size() != want.params.size())
    return std::to_string(back.params.size()) + " parameters, not " + std::to_string(want.params.size());
  if (back.layout.fixed_cameras != want.layout.fixed_cameras) return "fixed_cameras differs";
  for (const std::string cam : {"left", "right"}) {
    const model::CameraLayout &a = want.layout.CameraOf(cam), &b = back.layout.CameraOf(cam);
    if (b.model != a.model) return cam + " camera's model differs";
    if (b.image_circle != a.image_circle) return cam + " camera's image_circle differs";
  }
  std::set<std::string> pose;
  if (want.layout.fixed_cameras)
    for (const std::string cam : {"left", "right"})
      for (const std::string& name : model::PoseParameterNames(cam)) pose.insert(name);
  for (int i = 0; i < want.params.size(); ++i) {
    const model::Parameter &a = want.params[i], &b = back.params[i];
    if (b.name != a.name) return "parameter " + std::to_string(i) + " is " + b.name + ", not " + a.name;
    if (b.free != a.free) return a.name + ": free differs";
    if (!pose.count(a.name) && !(b.value == a.value || (std::isnan(a.value) && std::isnan(b.value))))
      return a.name + ": " + Exact(b.value) + ", not " + Exact(a.value);
  }
  if (!want.layout.fixed_cameras) return "";
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(want.layout.NumReadings());
  for (const std::string cam : {"left", "right"}) {
    const Eigen::Isometry3d a = model::CameraPose(want, cam, zero), b = model::CameraPose(back, cam, zero);
    const double turn = (b.linear() - a.linear()).cwiseAbs().maxCoeff();
    const double shift = (b.translation() - a.translation()).norm() / std::max(1.0, a.translation().norm());
    if (!(turn <= 1e-12 && shift <= 1e-12))
      return cam + " camera's pose: rotation " + Exact(turn) + " off, position " + Exact(shift) + " (relative) off";
  }
  return "";
}

}  // namespace autocal::testing
