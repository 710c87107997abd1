#include "model/camera.h"

namespace autocal::model {

bool Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
             CameraJacobianPoint* d_point, CameraJacobianIntrinsics* d_intrinsics) {
  const double z = p.z();
  if (!(z < 0.0)) return false;
  const double f = k[kF], aspect = k[kAspect];
  const double k1 = k[kK1], k2 = k[kK2], p1 = k[kP1], p2 = k[kP2], k3 = k[kK3];
  // OpenCV normalised coordinates: x_cv = x, y_cv = −y, z_cv = −z.
  const double xn = -p.x() / z, yn = p.y() / z;
  const double r2 = xn * xn + yn * yn;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn);
  const double yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn;
  const double fy = f * aspect;
  (*uv) << f * xd - k[kUOff], fy * yd - k[kVOff];

  if (d_point) {
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // ∂radial/∂r2
    Eigen::Matrix2d d_dist;  // ∂(xd, yd)/∂(xn, yn)
    d_dist(0, 0) = radial + 2.0 * xn * xn * dradial + 2.0 * p1 * yn + 6.0 * p2 * xn;
    d_dist(0, 1) = 2.0 * xn * yn * dradial + 2.0 * p1 * xn + 2.0 * p2 * yn;
    d_dist(1, 0) = 2.0 * xn * yn * dradial + 2.0 * p1 * xn + 2.0 * p2 * yn;
    d_dist(1, 1) = radial + 2.0 * yn * yn * dradial + 6.0 * p1 * yn + 2.0 * p2 * xn;
    Eigen::Matrix<double, 2, 3> d_norm;  // ∂(xn, yn)/∂p
    const double iz = 1.0 / z;
    d_norm << -iz, 0.0, p.x() * iz * iz,  //
        0.0, iz, -p.y() * iz * iz;
    Eigen::Matrix2d scale;
    scale << f, 0.0, 0.0, fy;
    *d_point = scale * d_dist * d_norm;
  }
  if (d_intrinsics) {
    CameraJacobianIntrinsics& J = *d_intrinsics;
    J.setZero();
    J(0, kF) = xd;
    J(1, kF) = aspect * yd;
    J(1, kAspect) = f * yd;
    J(0, kUOff) = -1.0;
    J(1, kVOff) = -1.0;
    const double r4 = r2 * r2, r6 = r4 * r2;
    J(0, kK1) = f * xn * r2;
    J(0, kK2) = f * xn * r4;
    J(0, kK3) = f * xn * r6;
    J(1, kK1) = fy * yn * r2;
    J(1, kK2) = fy * yn * r4;
    J(1, kK3) = fy * yn * r6;
    J(0, kP1) = f * 2.0 * xn * yn;
    J(0, kP2) = f * (r2 + 2.0 * xn * xn);
    J(1, kP1) = fy * (r2 + 2.0 * yn * yn);
    J(1, kP2) = fy * 2.0 * xn * yn;
  }
  return true;
}

Eigen::Vector3d LineOfSight(const double* k, double u, double v,
                            Eigen::Matrix<double, 3, kNumCameraParams>* d_intrinsics) {
  const double aspect = k[kAspect];
  const double vv = v + k[kVOff];
  if (d_intrinsics) {
    d_intrinsics->setZero();
    (*d_intrinsics)(0, kUOff) = 1.0;
    (*d_intrinsics)(1, kVOff) = -1.0 / aspect;
    (*d_intrinsics)(1, kAspect) = vv / (aspect * aspect);
    (*d_intrinsics)(2, kF) = -1.0;
  }
  return {u + k[kUOff], -vv / aspect, -k[kF]};
}

bool HasDistortion(const double* k) {
  return k[kK1] != 0.0 || k[kK2] != 0.0 || k[kP1] != 0.0 || k[kP2] != 0.0 || k[kK3] != 0.0;
}

}  // namespace autocal::model
