#include "model/camera.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace autocal::model {

namespace {

// OpenCV's distortion of normalised coordinates (xn, yn): (xd, yd) and, if
// asked, ∂(xd, yd)/∂(xn, yn). `rational`: k holds k4 k5 k6 too (the
// rational model's denominator); else the denominator is 1.
void Distort(const double* k, double xn, double yn, double* xd, double* yd, Eigen::Matrix2d* d_dist,
             bool rational = false) {
  const double k1 = k[kK1], k2 = k[kK2], p1 = k[kP1], p2 = k[kP2], k3 = k[kK3];
  const double r2 = xn * xn + yn * yn;
  double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  double dradial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // ∂radial/∂r2
  if (rational) {
    const double k4 = k[kK4], k5 = k[kK5], k6 = k[kK6];
    const double b = 1.0 + r2 * (k4 + r2 * (k5 + r2 * k6)), db = k4 + r2 * (2.0 * k5 + 3.0 * r2 * k6);
    dradial = (dradial * b - radial * db) / (b * b);
    radial /= b;
  }
  *xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn);
  *yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn;
  if (!d_dist) return;
  Eigen::Matrix2d& d = *d_dist;
  d(0, 0) = radial + 2.0 * xn * xn * dradial + 2.0 * p1 * yn + 6.0 * p2 * xn;
  d(0, 1) = 2.0 * xn * yn * dradial + 2.0 * p1 * xn + 2.0 * p2 * yn;
  d(1, 0) = 2.0 * xn * yn * dradial + 2.0 * p1 * xn + 2.0 * p2 * yn;
  d(1, 1) = radial + 2.0 * yn * yn * dradial + 6.0 * p1 * yn + 2.0 * p2 * xn;
}

// Through a distorting lens the image of a ball's outline, a small ellipse
// of the normalised plane, is not centred on its distorted centre: the
// centroid ∫D·J / ∫J of what is imaged (D the distortion map, J its area
// scale det ∇D) lies off it by ½ D_ij C_ij + D_i C_ij J_j / J to second
// order in the ellipse's size, C its second moments. The offset, in
// distorted normalised coordinates, for a ball of `radius` at p.
Eigen::Vector2d LensShift(const double* k, const Eigen::Vector3d& p, double radius) {
  const double z = p.z(), z2 = z * z, r2 = radius * radius;
  const Eigen::Vector3d c = OutlineCentre(p, radius);
  const double xn = -c.x() / z, yn = c.y() / z;  // the outline's centre
  const double norm = std::hypot(xn, yn);
  // The semi-axes, ½(tan(θ + ρ) − tan(θ − ρ)) along the radius and
  // sin ρ / √(cos²θ − sin²ρ) across it (θ the centre's angle off the axis, ρ
  // the ball's angular radius), without trigonometry: t = tan θ, u = tan ρ.
  const double t2 = (p.x() * p.x() + p.y() * p.y()) / z2, u2 = r2 / std::max(1e-300, p.squaredNorm() - r2);
  const double a = std::sqrt(u2) * (1 + t2) / std::max(1e-300, 1 - t2 * u2);
  const double b = radius / std::sqrt(z2 - r2);
  Eigen::Vector2d er(1.0, 0.0);
  if (norm > 0) er = Eigen::Vector2d(xn, yn) / norm;
  const Eigen::Vector2d et(-er.y(), er.x());
  const Eigen::Matrix2d C = 0.25 * (a * a * er * er.transpose() + b * b * et * et.transpose());
  const double h = std::max(1e-6, 0.5 * b);  // a step within the ellipse
  double xd, yd;
  Eigen::Matrix2d d0, dxp, dxm, dyp, dym;  // ∇D at the centre and a step either way
  Distort(k, xn, yn, &xd, &yd, &d0);
  Distort(k, xn + h, yn, &xd, &yd, &dxp);
  Distort(k, xn - h, yn, &xd, &yd, &dxm);
  Distort(k, xn, yn + h, &xd, &yd, &dyp);
  Distort(k, xn, yn - h, &xd, &yd, &dym);
  const Eigen::Matrix2d d_x = (dxp - dxm) / (2 * h), d_y = (dyp - dym) / (2 * h);
  const Eigen::Vector2d d_xx = d_x.col(0), d_xy = d_x.col(1), d_yy = d_y.col(1);
  const double J = d0.determinant();
  const Eigen::Vector2d grad_J((dxp.determinant() - dxm.determinant()) / (2 * h),
                               (dyp.determinant() - dym.determinant()) / (2 * h));
  Eigen::Vector2d shift = 0.5 * (C(0, 0) * d_xx + 2 * C(0, 1) * d_xy + C(1, 1) * d_yy);
  if (J > 0) shift += d0 * (C * grad_J) / J;
  return shift;
}

// The pinhole through OpenCV's distortion, N its parameters: the plain
// model's nine, or the rational model's twelve.
template <int N>
bool ProjectRadialTangential(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                             CameraJacobianPoint* d_point, Eigen::Matrix<double, 2, N>* d_intrinsics) {
  constexpr bool rational = N == kNumRationalParams;
  const double z = p.z();
  if (!(z < 0.0)) return false;
  const double f = k[kF], aspect = k[kAspect];
  // OpenCV normalised coordinates: x_cv = x, y_cv = −y, z_cv = −z.
  const double xn = -p.x() / z, yn = p.y() / z;
  const double r2 = xn * xn + yn * yn;
  const double r4 = r2 * r2, r6 = r4 * r2;
  double below = 1.0;  // the rational model's denominator
  if (rational) {
    below = 1.0 + k[kK4] * r2 + k[kK5] * r4 + k[kK6] * r6;
    if (!(below > 0.0)) return false;
  }
  double xd, yd;
  Eigen::Matrix2d d_dist;  // ∂(xd, yd)/∂(xn, yn)
  Distort(k, xn, yn, &xd, &yd, d_point ? &d_dist : nullptr, rational);
  const double fy = f * aspect;
  (*uv) << f * xd - k[kUOff], fy * yd - k[kVOff];

  if (d_point) {
    Eigen::Matrix<double, 2, 3> d_norm;  // ∂(xn, yn)/∂p
    const double iz = 1.0 / z;
    d_norm << -iz, 0.0, p.x() * iz * iz,  //
        0.0, iz, -p.y() * iz * iz;
    Eigen::Matrix2d scale;
    scale << f, 0.0, 0.0, fy;
    *d_point = scale * d_dist * d_norm;
  }
  if (d_intrinsics) {
    Eigen::Matrix<double, 2, N>& J = *d_intrinsics;
    J.setZero();
    J(0, kF) = xd;
    J(1, kF) = aspect * yd;
    J(1, kAspect) = f * yd;
    J(0, kUOff) = -1.0;
    J(1, kVOff) = -1.0;
    const double fxb = f * xn / below, fyb = fy * yn / below;
    J(0, kK1) = fxb * r2;
    J(0, kK2) = fxb * r4;
    J(0, kK3) = fxb * r6;
    J(1, kK1) = fyb * r2;
    J(1, kK2) = fyb * r4;
    J(1, kK3) = fyb * r6;
    const double p_xy = 2.0 * xn * yn;
    J(0, kP1) = f * p_xy;
    J(0, kP2) = f * (r2 + 2.0 * xn * xn);
    J(1, kP1) = fy * (r2 + 2.0 * yn * yn);
    J(1, kP2) = fy * p_xy;
    if constexpr (rational) {
      // ∂(above/below)/∂k = −(above/below)/below · ∂below/∂k.
      const double ratio = (1.0 + k[kK1] * r2 + k[kK2] * r4 + k[kK3] * r6) / below;
      const double fxr = -fxb * ratio, fyr = -fyb * ratio;
      J(0, kK4) = fxr * r2, J(0, kK5) = fxr * r4, J(0, kK6) = fxr * r6;
      J(1, kK4) = fyr * r2, J(1, kK5) = fyr * r4, J(1, kK6) = fyr * r6;
    }
  }
  return true;
}

// The exact inverse of a lens model that is a pinhole distorted in the
// normalised plane: Newton's method on Model::Project from the undistorted
// point (not OpenCV's fixed-iteration undistortPoints), to 1e-10 px.
template <typename Model>
Eigen::Vector3d UnprojectByNewton(const double* k, double u, double v) {
  // The camera-frame point at depth 1 for OpenCV normalised coordinates.
  auto from_normalised = [](double xn, double yn) { return Eigen::Vector3d(xn, -yn, -1.0); };
  const double fx = k[kF], fy = k[kF] * k[kAspect];
  double xn = (u + k[kUOff]) / fx, yn = (v + k[kVOff]) / fy;
  for (int it = 0; it < 20; ++it) {
    Eigen::Vector2d uv;
    CameraJacobianPoint J;
    if (!Model::Project(k, from_normalised(xn, yn), &uv, &J)) break;
    const Eigen::Vector2d err(uv[0] - u, uv[1] - v);
    if (err.norm() < 1e-10) break;
    Eigen::Matrix2d Jn;  // ∂uv/∂(xn, yn)
    Jn.col(0) = J.col(0);
    Jn.col(1) = -J.col(1);
    const Eigen::Vector2d step = Jn.partialPivLu().solve(err);
    xn -= step[0];
    yn -= step[1];
  }
  return from_normalised(xn, yn).normalized();
}

}  // namespace

bool PinholeOpenCvCamera::Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                                  CameraJacobianPoint* d_point, CameraJacobianIntrinsics* d_intrinsics) {
  return ProjectRadialTangential<kNumCameraParams>(k, p, uv, d_point, d_intrinsics);
}

bool PinholeOpenCvCamera::ProjectBall(const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv,
                 CameraJacobianPoint* d_point, CameraJacobianIntrinsics* d_intrinsics, unsigned lens_columns) {
  if (!(radius > 0)) return Project(k, p, uv, d_point, d_intrinsics);
  const double z = p.z(), z2 = z * z, r2 = radius * radius;
  if (!(z < 0.0) || !(z2 > r2)) return false;
  const double s = z2 / (z2 - r2);  // OutlineCentre's scale
  const Eigen::Vector3d q = OutlineCentre(p, radius);
  CameraJacobianPoint d_q;
  if (!Project(k, q, uv, d_point ? &d_q : nullptr, d_intrinsics)) return false;
  if (d_point) {
    const double ds = -2.0 * z * r2 / ((z2 - r2) * (z2 - r2));  // ∂s/∂z
    Eigen::Matrix3d d_qp;
    d_qp << s, 0.0, ds * p.x(),  //
        0.0, s, ds * p.y(),      //
        0.0, 0.0, 1.0;
    *d_point = d_q * d_qp;
  }
  // Without distortion the lens's share is 0, and so are its derivatives in
  // p; not those in the distortion's coefficients.
  const bool distorted = HasDistortion(k);
  if (!distorted && (!d_intrinsics || lens_columns == 0)) return true;
  const Eigen::Vector2d shift = LensShift(k, p, radius);
  const double f = k[kF], fy = k[kF] * k[kAspect];
  (*uv) += Eigen::Vector2d(f * shift.x(), fy * shift.y());
  // The lens's share is small and smooth: its derivatives by forward
  // differences, with steps far inside its stencil's (ModelJacobian checks
  // the whole row against central differences to 10⁻⁴).
  if (d_point && distorted) {
    const double step = 1e-7 * p.norm();
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d plus = p;
      plus[i] += step;
      const Eigen::Vector2d d = (LensShift(k, plus, radius) - shift) / step;
      (*d_point)(0, i) += f * d.x(), (*d_point)(1, i) += fy * d.y();
    }
  }
  if (d_intrinsics) {
    CameraJacobianIntrinsics& J = *d_intrinsics;
    J(0, kF) += shift.x(), J(1, kF) += k[kAspect] * shift.y(), J(1, kAspect) += f * shift.y();
    double plus[kNumCameraParams];
    std::copy(k, k + kNumCameraParams, plus);
    for (int c : {kK1, kK2, kP1, kP2, kK3}) {
      if (!(lens_columns & (1u << c))) continue;
      const double step = 1e-7;
      plus[c] = k[c] + step;
      const Eigen::Vector2d d = (LensShift(plus, p, radius) - shift) / step;
      plus[c] = k[c];
      J(0, c) += f * d.x(), J(1, c) += fy * d.y();
    }
  }
  return true;
}

Eigen::Vector3d PinholeOpenCvCamera::UndistortedRay(const double* k, double u, double v,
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

bool PinholeOpenCvCamera::HasDistortion(const double* k) {
  return k[kK1] != 0.0 || k[kK2] != 0.0 || k[kP1] != 0.0 || k[kP2] != 0.0 || k[kK3] != 0.0;
}

const std::vector<std::string>& PinholeOpenCvCamera::ParameterNames() {
  static const std::vector<std::string> names{"f",  "aspect", "u_off", "v_off", "k1",
                                              "k2", "p1",     "p2",    "k3"};
  return names;
}

Eigen::Vector3d PinholeOpenCvCamera::Unproject(const double* k, double u, double v) {
  return UnprojectByNewton<PinholeOpenCvCamera>(k, u, v);
}

Eigen::Matrix3d PinholeOpenCvCamera::CameraMatrix(const double* k) {
  Eigen::Matrix3d K;
  K << k[kF], 0, -k[kUOff], 0, k[kF] * k[kAspect], -k[kVOff], 0, 0, 1;
  return K;
}

Eigen::Matrix<double, 5, 1> PinholeOpenCvCamera::OpenCvDistortion(const double* k) {
  Eigen::Matrix<double, 5, 1> d;
  d << k[kK1], k[kK2], k[kP1], k[kP2], k[kK3];
  return d;
}

bool RationalOpenCvCamera::Project(const double* k, const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                                   CameraJacobianPoint* d_point, JacobianIntrinsics* d_intrinsics) {
  return ProjectRadialTangential<kNumRationalParams>(k, p, uv, d_point, d_intrinsics);
}

Eigen::Vector3d RationalOpenCvCamera::Unproject(const double* k, double u, double v) {
  return UnprojectByNewton<RationalOpenCvCamera>(k, u, v);
}

const std::vector<std::string>& RationalOpenCvCamera::ParameterNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = PinholeOpenCvCamera::ParameterNames();
    n.insert(n.end(), {"k4", "k5", "k6"});
    return n;
  }();
  return names;
}

Eigen::Matrix<double, 8, 1> RationalOpenCvCamera::OpenCvDistortion(const double* k) {
  Eigen::Matrix<double, 8, 1> d;
  d << k[kK1], k[kK2], k[kP1], k[kP2], k[kK3], k[kK4], k[kK5], k[kK6];
  return d;
}

}  // namespace autocal::model
