// Exports of a calibrated rig in the formats other tools read:
//  * per camera, an OpenCV cv::FileStorage YAML (camera_matrix,
//    distortion_coefficients, image_width, image_height) and a ROS camera_info
//    YAML (plumb_bob);
//  * the arm and head link tables (D-H or Hayati per link) as CSV;
//  * a URDF fragment of both chains, joint origins as xyz/rpy with the joint
//    offsets applied;
//  * the camera poses at given head readings: base_from_camera (autocal's
//    camera frame) and OpenCV's rvec/tvec (camera_cv from base), so that
//    cv::projectPoints(tip_in_base, rvec, tvec, K, dist) reproduces `predict`.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/rig.h"

namespace autocal::app {


// One joint of the URDF fragment: T_parent_child = Trans(xyz)·RPY(rpy)·Rot(axis, q).
struct UrdfJoint {
  std::string name, parent, child;
  std::string type;  // "revolute" or "fixed"
  Eigen::Vector3d xyz, rpy, axis;
  int reading = -1;  // index of the sample reading that drives it (revolute)
  double lower = -M_PI, upper = M_PI;  // rad, the rig's limits for the reading (rig.limits), ±π without
};
std::vector<UrdfJoint> UrdfJoints(const model::Rig& rig);
// URDF roll-pitch-yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll)) of a rotation.
Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& r);

// The stereo pair rectified for a head held at `head_angles` (cam_right,
// cam_left) by OpenCV's stereoRectify, as the ROS calibrator does it
// (CALIB_ZERO_DISPARITY, alpha 0): the left camera is the first, so
// P_right(0, 3) = −f′·baseline. False with `error` for cameras it cannot
// rectify (1-D, no image size, sizes that differ).
struct StereoRectification {
  Eigen::Matrix3d R_left, R_right;
  Eigen::Matrix<double, 3, 4> P_left, P_right;
  double baseline = 0;  // m, between the optical centres
};
bool RectifyStereo(const model::Rig& rig, const Eigen::Vector2d& head_angles, StereoRectification* out,
                   std::string* error);

// Writes every export into `dir` (created if needed). `head_angles` (cam_right,
// cam_left), when given, adds camera_poses.yaml and makes left_camera_info.yaml
// and right_camera_info.yaml the rectified pair's (RectifyStereo; without
// them, or for cameras it cannot rectify, they are the mono ones, which
// *_mono_camera_info.yaml always are); a rig with fixed cameras always has
// them (at readings 0), its rvec/tvec the form rig.cameras.*.pose takes.
// Returns false with `error`.
// `parent`, when not empty, is a link of the user's robot that head_base
// (autocal's base) hangs off, with an identity origin (NAME.urdf then has it
// as its root).
bool WriteExports(const model::Rig& rig, const std::string& dir, const std::string& name,
                  const Eigen::Vector2d* head_angles, std::vector<std::string>* written,
                  std::string* error, const std::string& parent = "");

}  // namespace autocal::app
