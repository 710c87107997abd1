// A camera as a type: its intrinsics by name, its projection (paper eqs.
// 3–4) with Jacobians from the same arithmetic, the exact inverse, and its
// OpenCV and ROS forms, in one place (COLMAP's camera models are the
// pattern: a struct of static functions per model, the parameters a plain
// array). The models: pinhole with OpenCV's radial-tangential distortion
// (PinholeOpenCvCamera, what every rig's cameras use: Camera names it), the
// same with OpenCV's rational radial term (RationalOpenCvCamera), the
// equidistant fisheye of Kannala and Brandt as cv::fisheye has it
// (EquidistantCamera) and Usenko et al.'s double sphere (DoubleSphereCamera).
// Each begins with f aspect u_off v_off, and its lens's coefficients follow.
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

#include "base/names.h"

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
  using JacobianIntrinsics = CameraJacobianIntrinsics;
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

// OpenCV's rational model (CALIB_RATIONAL_MODEL): the radial term
// (1 + k1·r² + k2·r⁴ + k3·r⁶)/(1 + k4·r² + k5·r⁴ + k6·r⁶), the tangential
// p1 p2 as the pinhole's; its first nine parameters are the pinhole's, in
// their order, and k4 k5 k6 follow, as in OpenCV's distortion vector.
enum RationalParam { kK4 = kNumCameraParams, kK5, kK6, kNumRationalParams };
struct RationalOpenCvCamera {
  static constexpr int kNumParameters = kNumRationalParams;
  using JacobianIntrinsics = Eigen::Matrix<double, 2, kNumParameters>;
  static const char* Name() { return "rational_opencv"; }
  // f aspect u_off v_off k1 k2 p1 p2 k3 k4 k5 k6.
  static const std::vector<std::string>& ParameterNames();
  // As PinholeOpenCvCamera::Project; false also where the radial term's
  // denominator is not positive (no lens images there).
  static bool Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                      CameraJacobianPoint* d_point = nullptr, JacobianIntrinsics* d_intrinsics = nullptr);
  // The exact inverse of Project (Newton, to 1e-10 px): a unit ray, z < 0.
  static Eigen::Vector3d Unproject(const double* k, double u, double v);
  static Eigen::Matrix3d CameraMatrix(const double* k) { return PinholeOpenCvCamera::CameraMatrix(k); }
  // k1 k2 p1 p2 k3 k4 k5 k6: cv::projectPoints takes these eight as they are.
  static Eigen::Matrix<double, 8, 1> OpenCvDistortion(const double* k);
  static const char* RosDistortionModel() { return "rational_polynomial"; }
};

// The equidistant fisheye (Kannala & Brandt 2006, cv::fisheye's model): a
// ray at θ off the optical axis images at distance
//   θ_d = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸)
// from the principal point in normalised units, in the ray's azimuth. θ is
// measured from the axis whatever side of the camera's plane the point lies,
// so a lens of more than 180° is modelled (cv::fisheye takes θ = atan(r) of
// the normalised point, the same for θ < 90°).
enum EquidistantParam { kFisheyeK1 = kK1, kFisheyeK2, kFisheyeK3, kFisheyeK4, kNumEquidistantParams };
struct EquidistantCamera {
  static constexpr int kNumParameters = kNumEquidistantParams;
  using JacobianIntrinsics = Eigen::Matrix<double, 2, kNumParameters>;
  static const char* Name() { return "equidistant"; }
  // f aspect u_off v_off k1 k2 k3 k4.
  static const std::vector<std::string>& ParameterNames();
  // False where the point is at the focal point, or where θ_d no longer
  // grows with θ (beyond the lens's field of view).
  static bool Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                      CameraJacobianPoint* d_point = nullptr, JacobianIntrinsics* d_intrinsics = nullptr);
  // The exact inverse (Newton on θ_d(θ), to 1e-12 rad): a unit ray, which
  // may look backwards (z > 0) beyond 90°.
  static Eigen::Vector3d Unproject(const double* k, double u, double v);
  static Eigen::Matrix3d CameraMatrix(const double* k) { return PinholeOpenCvCamera::CameraMatrix(k); }
  // k1 k2 k3 k4, cv::fisheye's D.
  static Eigen::Matrix<double, 4, 1> OpenCvDistortion(const double* k);
  static const char* RosDistortionModel() { return "equidistant"; }
};

// The double sphere (Usenko, Demmel & Cremers 2018): a point is
// put on a unit sphere, moved by ξ along the axis onto a second, and imaged
// through a pinhole set α/(1 − α) behind it:
//   d1 = |p|,  d2 = |p + ξ·d1·e_z|,  den = α·d2 + (1 − α)·(ξ·d1 + z)
// (OpenCV's camera frame, z forward), u = f·x/den − u_off, v = f·aspect·y/den − v_off.
// With ξ = 0 it is the unified model (cv::omnidir's with its ξ = α/(1 − α)
// and f/(1 − α)).
enum DoubleSphereParam { kXi = kK1, kAlpha, kNumDoubleSphereParams };
struct DoubleSphereCamera {
  static constexpr int kNumParameters = kNumDoubleSphereParams;
  using JacobianIntrinsics = Eigen::Matrix<double, 2, kNumParameters>;
  static const char* Name() { return "double_sphere"; }
  // f aspect u_off v_off xi alpha.
  static const std::vector<std::string>& ParameterNames();
  // False outside the points the model projects (z > −w2·d1, the paper's w2).
  static bool Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                      CameraJacobianPoint* d_point = nullptr, JacobianIntrinsics* d_intrinsics = nullptr);
  // The closed-form inverse: a unit ray; false outside the
  // image's valid disc (r² > 1/(2α − 1) for α > ½).
  static bool Unproject(const double* k, double u, double v, Eigen::Vector3d* ray);
  static Eigen::Matrix3d CameraMatrix(const double* k) { return PinholeOpenCvCamera::CameraMatrix(k); }
};

// The centroid of the image of a ball of `radius` centred at p (camera
// frame), for any of the models above: what a tracker that finds the
// middle of the tip's bright image measures. The ball fills a cone about
// p's direction; on the plane tangent to the unit sphere there (gnomonic
// coordinates x) that cone is a disc of radius tan ρ, ρ its angular
// radius, and the image is g(x), the model's projection, with area scale
// J = |det ∂g/∂x| (from the model's own Jacobian). The centroid ∫g·J / ∫J
// is taken by a 24-point cubature of the disc: within 1e-6 px of a fine
// integral for the tip's ball at 0.3 m through every model, even where the
// centroid lies 3.7 px off the centre's image (tests/model/lens_test.cc).
// False where the model does not image the whole ball, or p is inside it.
template <typename Model>
bool BallCentroid(const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv);

// The pinhole, by its old name (what the benches and tests that mean it call it).
using Camera = PinholeOpenCvCamera;

// A rig's camera's model, by the `model:` key of its config
// ("pinhole_opencv", the default, "rational_opencv", "equidistant",
// "double_sphere"), and the functions the loop, the renderer and the exports
// call on it: each calls the model's own.
enum class CameraModel { kPinholeOpenCv, kRationalOpenCv, kEquidistant, kDoubleSphere };
const Names<CameraModel>& CameraModelNames();

// Calls fn with a value of the model's struct (fn(EquidistantCamera{})).
template <typename Fn>
decltype(auto) WithModel(CameraModel m, Fn&& fn) {
  switch (m) {
    case CameraModel::kRationalOpenCv:
      return fn(RationalOpenCvCamera{});
    case CameraModel::kEquidistant:
      return fn(EquidistantCamera{});
    case CameraModel::kDoubleSphere:
      return fn(DoubleSphereCamera{});
    case CameraModel::kPinholeOpenCv:
      break;
  }
  return fn(PinholeOpenCvCamera{});
}

// The most intrinsics a model has (the rational's twelve).
constexpr int kMaxCameraParams = kNumRationalParams;
using CameraJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxCameraParams>;

int NumCameraParameters(CameraModel m);
const std::vector<std::string>& CameraParameterNames(CameraModel m);

// The model's Project (d_intrinsics gets NumCameraParameters(m) columns).
bool Project(CameraModel m, const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
             CameraJacobianPoint* d_point = nullptr, CameraJacobian* d_intrinsics = nullptr);
// The centroid of a ball's image and its Jacobians, as
// PinholeOpenCvCamera::ProjectBall has them, for any model: the pinhole's
// own; for the others Project at p plus the centroid's offset from it
// (BallCentroid), whose derivatives are exact in f and aspect (the offset
// scales with them) and forward differences in p and in the lens
// coefficients c ≥ kK1 whose bit is set in lens_columns.
bool ProjectBall(CameraModel m, const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv,
                 CameraJacobianPoint* d_point = nullptr, CameraJacobian* d_intrinsics = nullptr,
                 unsigned lens_columns = ~0u);
// The model's exact inverse: the unit ray whose projection is (u, v); false
// where no ray is (outside a double sphere's valid disc).
bool Unproject(CameraModel m, const double* k, double u, double v, Eigen::Vector3d* ray);
// OpenCV's distortion vector for the model's OpenCV function
// (cv::projectPoints for the pinhole and the rational model, cv::fisheye for
// the equidistant); empty for the double sphere, which OpenCV lacks.
std::vector<double> OpenCvDistortion(CameraModel m, const double* k);
// ROS camera_info's distortion_model, "" for the double sphere (ROS has none).
std::string RosDistortionModel(CameraModel m);

}  // namespace autocal::model
