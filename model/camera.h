// A camera as a type: its intrinsics by name, its projection (paper eqs.
// 3–4) with Jacobians from the same arithmetic, the exact inverse, and its
// OpenCV and ROS forms, in one place (COLMAP's camera models are the
// pattern: a struct of static functions per model, the parameters a plain
// array). One model exists, pinhole with OpenCV's radial-tangential
// distortion; Camera names the one every rig's cameras use.
//
// The camera frame is the paper's: it looks along −z and x runs with u. Image
// coordinates are OpenCV pixels (u right, v down), so (docs/ARCHITECTURE.md)
//   u + u_off = −f·x/z,    v + v_off = +f·aspect·y/z,
// i.e. f = f_x, aspect = f_y/f_x, u_off = −c_x, v_off = −c_y. Distortion
// k1 k2 p1 p2 k3 acts in OpenCV's normalised coordinates (x/−z, y/z) exactly as in
// cv::projectPoints. A point is in front of the camera when z < 0.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace autocal::model {

// Index of each intrinsic inside a camera's block of the parameter table.
enum CameraParam { kF = 0, kAspect, kUOff, kVOff, kK1, kK2, kP1, kP2, kK3, kNumCameraParams };

using CameraJacobianPoint = Eigen::Matrix<double, 2, 3>;
using CameraJacobianIntrinsics = Eigen::Matrix<double, 2, kNumCameraParams>;

// A point on the ray through the centre of the outline of a ball of
// `radius` centred at p (camera frame, z < 0, z² > radius²): the cone from
// the focal point tangent to the ball meets the normalised plane in an
// ellipse centred on p's normalised coordinates scaled by z²/(z² − r²).
inline Eigen::Vector3d OutlineCentre(const Eigen::Vector3d& p, double radius) {
  const double z2 = p.z() * p.z(), s = z2 / (z2 - radius * radius);
  return Eigen::Vector3d(s * p.x(), s * p.y(), p.z());
}

struct PinholeOpenCvCamera {
  static constexpr int kNumParameters = kNumCameraParams;
  static const char* Name() { return "pinhole_opencv"; }
  // The intrinsics' names in table order: f aspect u_off v_off k1 k2 p1 p2 k3.
  static const std::vector<std::string>& ParameterNames();

  // Projects p (camera frame) with intrinsics `k` (kNumParameters values, in
  // CameraParam order). Returns false, leaving the outputs untouched, when p
  // is not in front of the camera. Jacobians are optional.
  static bool Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                      CameraJacobianPoint* d_point = nullptr, CameraJacobianIntrinsics* d_intrinsics = nullptr);

  // The centroid of the image of a ball of `radius` centred at p (camera
  // frame), which Project gives for a point (radius 0): its outline lies
  // outward of the centre's projection (by 0.01–0.2 px for an 8 mm ball at
  // 1–0.3 m), and a distorting lens moves the centroid of what it images back
  // in (docs/ACCURACY.md, "The ball's outline"). The Jacobians are analytic
  // for the outline's centre; the lens's share (second order in the ball's
  // size) is differentiated by forward differences, in the distortion
  // coefficients only where bit c of `lens_columns` is set (c one of kK1 …
  // kK3; the others' columns of d_intrinsics then leave out the share: pass
  // the free ones).
  static constexpr unsigned kAllLensColumns = (1u << kK1) | (1u << kK2) | (1u << kP1) | (1u << kP2) | (1u << kK3);
  static bool ProjectBall(const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv,
                          CameraJacobianPoint* d_point = nullptr, CameraJacobianIntrinsics* d_intrinsics = nullptr,
                          unsigned lens_columns = kAllLensColumns);

  // The exact inverse of Project: the unit ray (camera frame, z < 0) whose
  // projection is (u, v), through the distortion (Newton on Project, to
  // 1e-10 px). What the renderer draws along and what a pixel sees.
  static Eigen::Vector3d Unproject(const double* k, double u, double v);

  // The undistorted line of sight of eq. (9) in the camera frame,
  //   m = (u + u_off, −(v + v_off)/aspect, −f),
  // so that the paper's u_L = −R_L·m; the task-space residual's, which
  // requires no distortion. For a one-dimensional camera pass v = 0 (v_off is
  // fixed at 0 there, so the ray lies in the camera's x–z plane).
  // d_intrinsics receives ∂m/∂k.
  static Eigen::Vector3d UndistortedRay(const double* k, double u, double v,
                                        Eigen::Matrix<double, 3, kNumParameters>* d_intrinsics = nullptr);

  static bool HasDistortion(const double* k);

  // OpenCV's form: K and the distortion vector (k1 k2 p1 p2 k3), so that
  // cv::projectPoints with them and the pose reproduces Project.
  static Eigen::Matrix3d CameraMatrix(const double* k);
  static Eigen::Matrix<double, 5, 1> OpenCvDistortion(const double* k);
  // ROS camera_info's distortion_model.
  static const char* RosDistortionModel() { return "plumb_bob"; }
};

// The model of every rig's cameras.
using Camera = PinholeOpenCvCamera;

}  // namespace autocal::model
