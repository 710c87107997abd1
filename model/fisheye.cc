// The wide-angle camera models of model/camera.h: the equidistant fisheye
// and the double sphere. Both work in OpenCV's camera frame (x_cv = x,
// y_cv = −y, z_cv = −z: z forward) and map to pixels as the pinhole does,
// u = f·x_d − u_off, v = f·aspect·y_d − v_off.
#include <cmath>

#include "model/camera.h"

namespace autocal::model {
namespace {

// ∂uv/∂p from ∂(x_d, y_d)/∂(x_cv, y_cv, z_cv): each row scaled to pixels,
// and through ∂(x_cv, y_cv, z_cv)/∂p = diag(1, −1, −1) into autocal's frame.
CameraJacobianPoint PointJacobian(const double* k, const Eigen::Matrix<double, 2, 3>& d_cv) {
  CameraJacobianPoint d = d_cv;
  d.row(0) *= k[kF], d.row(1) *= k[kF] * k[kAspect];
  d.col(1) = -d.col(1);
  d.col(2) = -d.col(2);
  return d;
}

// The columns of ∂uv/∂k that every model shares (f aspect u_off v_off), the
// lens's left at 0 for the model to fill.
template <int N>
void PinholeColumns(const double* k, double xd, double yd, Eigen::Matrix<double, 2, N>* J) {
  J->setZero();
  (*J)(0, kF) = xd, (*J)(1, kF) = k[kAspect] * yd, (*J)(1, kAspect) = k[kF] * yd;
  (*J)(0, kUOff) = -1.0, (*J)(1, kVOff) = -1.0;
}

// θ_d(θ) = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸) and its slope.
void FisheyeRadius(const double* k, double theta, double* theta_d, double* slope) {
  const double t2 = theta * theta;
  const double k1 = k[kFisheyeK1], k2 = k[kFisheyeK2], k3 = k[kFisheyeK3], k4 = k[kFisheyeK4];
  *theta_d = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
  *slope = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
}

}  // namespace

bool EquidistantCamera::Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                                CameraJacobianPoint* d_point, JacobianIntrinsics* d_intrinsics) {
  const double x = p.x(), y = -p.y(), z = -p.z();  // OpenCV's frame
  const double rho2 = x * x + y * y, rho = std::sqrt(rho2), n2 = rho2 + z * z;
  if (!(n2 > 0.0)) return false;
  const double theta = std::atan2(rho, z);
  double theta_d, slope;
  FisheyeRadius(k, theta, &theta_d, &slope);
  if (!(slope > 0.0)) return false;  // past where the image radius turns back
  // s = θ_d/ρ, the scale from the point's (x, y) to the image's; on the
  // axis its limit, 1/z (θ ≈ ρ/z there), where z > 0 must hold.
  const bool on_axis = rho <= 1e-12 * std::sqrt(n2);
  if (on_axis && !(z > 0.0)) return false;
  const double s = on_axis ? 1.0 / z : theta_d / rho;
  const double xd = s * x, yd = s * y;
  const double f = k[kF], fy = f * k[kAspect];
  (*uv) << f * xd - k[kUOff], fy * yd - k[kVOff];
  if (d_point) {
    // ∂s/∂(x, y, z): s' = θ_d'(θ)·∂θ/∂· /ρ − θ_d·∂ρ/∂· /ρ², with
    // ∂θ/∂x = z·x/(ρ·n²), ∂θ/∂z = −ρ/n²; on the axis, (0, 0, −1/z²).
    Eigen::Vector3d ds(0.0, 0.0, -1.0 / (z * z));
    if (!on_axis) {
      const double a = slope * z / (rho2 * n2) - theta_d / (rho2 * rho);
      ds << a * x, a * y, -slope / n2;
    }
    Eigen::Matrix<double, 2, 3> d_cv;
    d_cv.row(0) = x * ds.transpose();
    d_cv.row(1) = y * ds.transpose();
    d_cv(0, 0) += s, d_cv(1, 1) += s;
    *d_point = PointJacobian(k, d_cv);
  }
  if (d_intrinsics) {
    JacobianIntrinsics& J = *d_intrinsics;
    PinholeColumns(k, xd, yd, &J);
    // ∂θ_d/∂k_i = θ^(2i+1); the image point is θ_d times the azimuth (x, y)/ρ.
    const double ux = on_axis ? 0.0 : x / rho, uy = on_axis ? 0.0 : y / rho;
    const double t2 = theta * theta;
    double power = theta * t2;
    for (int c = kFisheyeK1; c <= kFisheyeK4; ++c, power *= t2) J(0, c) = f * power * ux, J(1, c) = fy * power * uy;
  }
  return true;
}

Eigen::Vector3d EquidistantCamera::Unproject(const double* k, double u, double v) {
  const double xd = (u + k[kUOff]) / k[kF], yd = (v + k[kVOff]) / (k[kF] * k[kAspect]);
  const double r = std::hypot(xd, yd);
  // θ from θ_d = r by Newton's method, from θ = r (the lens without distortion).
  double theta = r;
  for (int it = 0; it < 50; ++it) {
    double theta_d, slope;
    FisheyeRadius(k, theta, &theta_d, &slope);
    if (!(slope > 0.0)) break;
    const double step = (theta_d - r) / slope;
    theta -= step;
    if (std::abs(step) < 1e-15) break;
  }
  const double sin_t = std::sin(theta), cos_t = std::cos(theta);
  const double ax = r > 0.0 ? xd / r : 0.0, ay = r > 0.0 ? yd / r : 0.0;
  return Eigen::Vector3d(sin_t * ax, -sin_t * ay, -cos_t);  // back into autocal's frame
}

const std::vector<std::string>& EquidistantCamera::ParameterNames() {
  static const std::vector<std::string> names{"f", "aspect", "u_off", "v_off", "k1", "k2", "k3", "k4"};
  return names;
}

Eigen::Matrix<double, 4, 1> EquidistantCamera::OpenCvDistortion(const double* k) {
  return Eigen::Matrix<double, 4, 1>(k[kFisheyeK1], k[kFisheyeK2], k[kFisheyeK3], k[kFisheyeK4]);
}

bool DoubleSphereCamera::Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                                 CameraJacobianPoint* d_point, JacobianIntrinsics* d_intrinsics) {
  const double x = p.x(), y = -p.y(), z = -p.z();  // OpenCV's frame
  const double xi = k[kXi], alpha = k[kAlpha];
  const double d1 = p.norm();
  if (!(d1 > 0.0)) return false;
  // The points the model images: z > −w2·d1.
  const double w1 = alpha <= 0.5 ? alpha / (1.0 - alpha) : (1.0 - alpha) / alpha;
  const double w2 = (w1 + xi) / std::sqrt(2.0 * w1 * xi + xi * xi + 1.0);
  if (!(z > -w2 * d1)) return false;
  const double t = xi * d1 + z;
  const double d2 = std::sqrt(x * x + y * y + t * t);
  const double den = alpha * d2 + (1.0 - alpha) * t;
  if (!(den > 0.0)) return false;
  const double xd = x / den, yd = y / den;
  const double f = k[kF], fy = f * k[kAspect];
  (*uv) << f * xd - k[kUOff], fy * yd - k[kVOff];
  if (d_point) {
    const Eigen::Vector3d q(x, y, z);
    const Eigen::Vector3d dd1 = q / d1;
    const Eigen::Vector3d dt = xi * dd1 + Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d dd2 = (Eigen::Vector3d(x, y, 0.0) + t * dt) / d2;
    const Eigen::Vector3d dden = alpha * dd2 + (1.0 - alpha) * dt;
    Eigen::Matrix<double, 2, 3> d_cv;
    d_cv.row(0) = -xd / den * dden.transpose();
    d_cv.row(1) = -yd / den * dden.transpose();
    d_cv(0, 0) += 1.0 / den, d_cv(1, 1) += 1.0 / den;
    *d_point = PointJacobian(k, d_cv);
  }
  if (d_intrinsics) {
    JacobianIntrinsics& J = *d_intrinsics;
    PinholeColumns(k, xd, yd, &J);
    const double dden_xi = alpha * t * d1 / d2 + (1.0 - alpha) * d1, dden_alpha = d2 - t;
    J(0, kXi) = -f * xd / den * dden_xi, J(1, kXi) = -fy * yd / den * dden_xi;
    J(0, kAlpha) = -f * xd / den * dden_alpha, J(1, kAlpha) = -fy * yd / den * dden_alpha;
  }
  return true;
}

bool DoubleSphereCamera::Unproject(const double* k, double u, double v, Eigen::Vector3d* ray) {
  const double xi = k[kXi], alpha = k[kAlpha];
  const double mx = (u + k[kUOff]) / k[kF], my = (v + k[kVOff]) / (k[kF] * k[kAspect]);
  const double r2 = mx * mx + my * my;
  if (alpha > 0.5 && !(r2 <= 1.0 / (2.0 * alpha - 1.0))) return false;
  const double mz = (1.0 - alpha * alpha * r2) / (alpha * std::sqrt(1.0 - (2.0 * alpha - 1.0) * r2) + 1.0 - alpha);
  const double under = mz * mz + (1.0 - xi * xi) * r2;
  if (!(under >= 0.0)) return false;
  const double scale = (mz * xi + std::sqrt(under)) / (mz * mz + r2);
  const Eigen::Vector3d cv(scale * mx, scale * my, scale * mz - xi);
  *ray = Eigen::Vector3d(cv.x(), -cv.y(), -cv.z()).normalized();
  return true;
}

const std::vector<std::string>& DoubleSphereCamera::ParameterNames() {
  static const std::vector<std::string> names{"f", "aspect", "u_off", "v_off", "xi", "alpha"};
  return names;
}

}  // namespace autocal::model
