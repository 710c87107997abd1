#include "model/camera_pose.h"

#include <array>
#include <cmath>
#include <limits>

#include "base/check.h"
#include "model/loop.h"

namespace autocal::model {

Eigen::Isometry3d CvFromAutocal() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return t;
}

Eigen::Isometry3d BaseFromCameraOfExtrinsics(const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec) {
  Eigen::Isometry3d cv_from_base = Eigen::Isometry3d::Identity();
  const double angle = rvec.norm();
  if (angle > 0) cv_from_base.linear() = Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix();
  cv_from_base.translation() = tvec;
  return (CvFromAutocal().inverse() * cv_from_base).inverse();
}

void ExtrinsicsOfBaseFromCamera(const Eigen::Isometry3d& base_from_camera, Eigen::Vector3d* rvec,
                                Eigen::Vector3d* tvec) {
  const Eigen::Isometry3d cv_from_base = CvFromAutocal() * base_from_camera.inverse();
  const Eigen::AngleAxisd aa(cv_from_base.linear());
  *rvec = aa.angle() * aa.axis();
  *tvec = cv_from_base.translation();
}

bool BaseFromCameraLookingAt(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at,
                             const Eigen::Vector3d& up, Eigen::Isometry3d* base_from_camera) {
  const Eigen::Vector3d forward = look_at - position;  // OpenCV's z
  if (forward.norm() < 1e-12 || up.norm() < 1e-12) return false;
  const Eigen::Vector3d z_cv = forward.normalized();
  Eigen::Vector3d down = -(up - up.dot(z_cv) * z_cv);  // OpenCV's y: down in the image
  if (down.norm() < 1e-9 * up.norm()) return false;
  const Eigen::Vector3d y_cv = down.normalized();
  const Eigen::Vector3d x_cv = y_cv.cross(z_cv);
  Eigen::Isometry3d base_from_cv = Eigen::Isometry3d::Identity();
  base_from_cv.linear() << x_cv, y_cv, z_cv;
  base_from_cv.translation() = position;
  *base_from_camera = base_from_cv * CvFromAutocal();
  return true;
}

const std::vector<std::string>& PoseParameterNames(const std::string& camera) {
  static const std::vector<std::string> left{"head.2.theta_off", "head.2.s", "head.2.a",
                                             "head.2.alpha",     "head.3.theta_off", "head.3.s"};
  static const std::vector<std::string> right{"head.0.theta_off", "head.0.s", "head.0.a",
                                              "head.0.alpha",     "head.1.theta_off", "head.1.s"};
  return camera == "left" ? left : right;
}

std::array<double, 6> DecomposeZxzPose(const Eigen::Isometry3d& m, const std::array<double, 6>* near) {
  const Eigen::Matrix3d r = m.linear();
  const Eigen::Vector3d p = m.translation();
  const double sin_alpha = std::hypot(r(0, 2), r(1, 2));
  double theta, alpha, phi, s2;
  if (sin_alpha > 1e-12) {
    theta = std::atan2(r(0, 2), -r(1, 2));
    alpha = std::atan2(sin_alpha, r(2, 2));
    phi = std::atan2(r(2, 0), r(2, 1));
    const Eigen::Vector3d v(-std::sin(theta), std::cos(theta), 0);  // Rot(z,θ)·y
    s2 = -p.dot(v) / sin_alpha;
  } else {
    theta = std::hypot(p.x(), p.y()) > 1e-12 ? std::atan2(p.y(), p.x()) : 0.0;
    alpha = r(2, 2) > 0 ? 0.0 : M_PI;
    // r = Rot(z,θ)·Rot(x,α)·Rot(z,φ): with α = 0 that is Rot(z, θ+φ); with
    // α = π, Rot(z,θ)·Rot(x,π)·Rot(z,φ) = Rot(z, θ−φ)·Rot(x,π).
    const double angle = std::atan2(r(1, 0), r(0, 0));
    phi = alpha == 0.0 ? angle - theta : theta - angle;
    s2 = 0;
  }
  const Eigen::Vector3d u(std::cos(theta), std::sin(theta), 0);  // Rot(z,θ)·x
  const double a = p.dot(u);
  const double s = p.z() - s2 * r(2, 2);
  std::array<double, 6> out{theta, s, a, alpha, phi, s2};
  if (!near) return out;
  auto wrap = [](double x, double ref) { return ref + std::remainder(x - ref, 2 * M_PI); };
  const std::array<double, 6> other{theta + M_PI, s, -a, -alpha, phi + M_PI, s2};
  double best = std::numeric_limits<double>::infinity();
  std::array<double, 6> chosen = out;
  for (std::array<double, 6> c : {out, other}) {
    double d = 0;
    for (int k : {0, 3, 4}) {
      c[k] = wrap(c[k], (*near)[k]);
      d += std::abs(c[k] - (*near)[k]);
    }
    if (d < best) best = d, chosen = c;
  }
  return chosen;
}

void SetCameraPose(const Eigen::Isometry3d& base_from_camera, const std::string& camera, Rig* rig) {
  const bool left = camera == "left";
  const int first = left ? 2 : 0;
  AUTOCAL_CHECK(rig->layout.head[first] == Convention::kDH && rig->layout.head[first + 1] == Convention::kDH,
                "a camera set by pose has D-H head links");
  const std::array<double, 6> v = DecomposeZxzPose(left ? base_from_camera : base_from_camera.inverse());
  const std::vector<std::string>& names = PoseParameterNames(camera);
  for (int k = 0; k < 6; ++k) rig->params[rig->params.Find(names[k])].value = v[k];
  const std::string second = "head." + std::to_string(first + 1) + ".";
  rig->params[rig->params.Find(second + "a")].value = 0;
  rig->params[rig->params.Find(second + "alpha")].value = 0;
}

Eigen::Isometry3d CameraPose(const Rig& rig, const std::string& camera, const Eigen::VectorXd& readings) {
  const LoopModel loop(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  return camera == "left" ? loop.BaseFromLeft(v.data(), readings.data()) : loop.BaseFromRight(v.data(), readings.data());
}

double PoseConditioning(const Eigen::Isometry3d& base_from_camera) {
  return base_from_camera.linear().col(2).cross(Eigen::Vector3d::UnitZ()).norm();
}

}  // namespace autocal::model
