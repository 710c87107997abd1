// Cameras fixed by pose (eye-to-hand), in the terms users have, mapped onto
// the head's minimal parameters.
//
// With no camera axes (RigLayout::fixed_cameras, readings 0) the head chains
// of paper eqs. 5–6 are constant:
//   base_from_left  = Ã2·Ã3 = DH(θ̃2, s̃2, ã2, α̃2)·DH(θ̃3, s̃3, 0, 0)
//   right_from_base = Ã0·Ã1 = DH(θ̃0, s̃0, ã0, α̃0)·DH(θ̃1, s̃1, 0, 0)
// Each is Rot(z)·Rot(x)·Rot(z) — Euler ZXZ — with three translations along
// directions that span space unless the camera's z axis (its optical axis)
// is parallel to the base's z: six parameters for six degrees of freedom,
// exact for every pose, ill-conditioned for a camera looking straight along
// the base's z (PoseConditioning).
//
// OpenCV's extrinsics are base in camera: x_cv = R(rvec)·x_base + tvec, with
// OpenCV's camera frame (z forward, y down), which is autocal's turned by π
// about x (docs/ARCHITECTURE.md §3).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/rig.h"

namespace autocal::model {

// OpenCV's camera frame from autocal's: x_cv = x, y_cv = −y, z_cv = −z.
Eigen::Isometry3d CvFromAutocal();

// autocal's base_from_camera of OpenCV extrinsics (rvec, tvec: base in camera).
Eigen::Isometry3d BaseFromCameraOfExtrinsics(const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec);
// And back: rvec (Rodrigues, |rvec| ≤ π) and tvec of base_from_camera.
void ExtrinsicsOfBaseFromCamera(const Eigen::Isometry3d& base_from_camera, Eigen::Vector3d* rvec,
                                Eigen::Vector3d* tvec);
// A camera at `position` looking at `look_at` with `up` (all base frame)
// pointing up in its image. False when the camera would look along `up` or
// at its own position.
bool BaseFromCameraLookingAt(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at,
                             const Eigen::Vector3d& up, Eigen::Isometry3d* base_from_camera);

// The six pose parameters of a fixed camera, "left" or "right", in table
// order: left head.2.{theta_off, s, a, alpha}, head.3.{theta_off, s}; right
// head.0.{…}, head.1.{theta_off, s}.
const std::vector<std::string>& PoseParameterNames(const std::string& camera);

// Sets the camera's six pose parameters so that its frame sits at
// base_from_camera (autocal's camera frame). The rig's head links must be D-H
// (a fixed-camera layout's are).
void SetCameraPose(const Eigen::Isometry3d& base_from_camera, const std::string& camera, Rig* rig);

// m = Rot(z,θ)·Trans(z,s)·Trans(x,a)·Rot(x,α)·Rot(z,φ)·Trans(z,s') solved for
// (θ, s, a, α, φ, s'): a D-H link followed by DH(φ, s', 0, 0), the form of
// both constant head chains above. Exact for every rigid motion; with the
// last z parallel to the first (α = 0 or π) θ points x at the offset and s' = 0.
// Every pose has two such forms, (θ, s, a, α, φ, s') and (θ+π, s, −a, −α, φ+π, s');
// without `near` the one with α in [0, π], with it the one whose angles are
// closest to near's (θ, α, φ at indices 0, 3, 4), each angle taken within π of it.
std::array<double, 6> DecomposeZxzPose(const Eigen::Isometry3d& m, const std::array<double, 6>* near = nullptr);

// base_from_camera of a rig at readings `readings` (zero for fixed cameras).
Eigen::Isometry3d CameraPose(const Rig& rig, const std::string& camera, const Eigen::VectorXd& readings);

// |sin| of the angle between the camera's optical axis and the base's z: the
// pose parameters' conditioning (1 best, 0 singular).
double PoseConditioning(const Eigen::Isometry3d& base_from_camera);

}  // namespace autocal::model
