// BallCentroid (model/camera.h): the image centroid of a ball through any
// camera model.
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "model/camera.h"

namespace autocal::model {

template <typename Model>
bool BallCentroid(const double* k, const Eigen::Vector3d& p, double radius, Eigen::Vector2d* uv) {
  const double d = p.norm();
  if (!(d > radius)) return false;
  if (!Model::Project(k, p, uv)) return false;
  if (!(radius > 0)) return true;
  // Gnomonic coordinates x about p's direction c: the ray c + x1·e1 + x2·e2.
  const Eigen::Vector3d c = p / d;
  const Eigen::Vector3d e1 = c.unitOrthogonal(), e2 = c.cross(e1);
  Eigen::Matrix<double, 3, 2> dx;  // ∂ray/∂x
  dx << e1, e2;
  const double R = std::tan(std::asin(radius / d));
  // The disc's cubature: in s = (r/R)², Gauss–Legendre's three nodes (r dr
  // = R²·ds/2); around, eight equal steps, exact for what varies as
  // cos(mφ), m < 8.
  constexpr int kRings = 3, kSpokes = 8;
  const double s_nodes[kRings] = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
  const double s_weights[kRings] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
  constexpr double kPi = 3.14159265358979323846;
  Eigen::Vector2d sum(0.0, 0.0);
  double area = 0.0;
  for (int i = 0; i < kRings; ++i) {
    const double r = R * std::sqrt(s_nodes[i]);
    for (int j = 0; j < kSpokes; ++j) {
      const double phi = 2 * kPi * (j + 0.5 * i) / kSpokes;  // the rings' spokes staggered
      Eigen::Vector2d g;
      CameraJacobianPoint dg;
      if (!Model::Project(k, c + r * std::cos(phi) * e1 + r * std::sin(phi) * e2, &g, &dg)) return false;
      const double w = s_weights[i] * std::abs((dg * dx).determinant());  // the image's area scale
      sum += w * g, area += w;
    }
  }
  if (!(area > 0)) return false;
  *uv = sum / area;
  return true;
}

template bool BallCentroid<PinholeOpenCvCamera>(const double*, const Eigen::Vector3d&, double, Eigen::Vector2d*);
template bool BallCentroid<RationalOpenCvCamera>(const double*, const Eigen::Vector3d&, double, Eigen::Vector2d*);
template bool BallCentroid<EquidistantCamera>(const double*, const Eigen::Vector3d&, double, Eigen::Vector2d*);
template bool BallCentroid<DoubleSphereCamera>(const double*, const Eigen::Vector3d&, double, Eigen::Vector2d*);

}  // namespace autocal::model
