// Every camera model against OpenCV's own projection functions, its
// Jacobians against central differences, and its inverse against its
// forward projection, over points to the edge of its field of view.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <opencv2/ccalib/omnidir.hpp>

#include "model/camera.h"

namespace autocal::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A point at angle θ off the optical axis (autocal's frame looks along −z),
// in azimuth φ, at distance d.
Eigen::Vector3d AtAngle(double theta, double phi, double d) {
  return d * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), -std::cos(theta));
}

// OpenCV's camera frame: x_cv = x, y_cv = −y, z_cv = −z.
cv::Point3d ToOpenCv(const Eigen::Vector3d& p) { return {p.x(), -p.y(), -p.z()}; }

// Random points up to `max_theta` off the axis, 0.3–3 m away.
std::vector<Eigen::Vector3d> Points(double max_theta, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> cos_theta(std::cos(max_theta), 1.0), phi(-kPi, kPi), d(0.3, 3.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(AtAngle(std::acos(cos_theta(rng)), phi(rng), d(rng)));
  // The rim itself, in several azimuths.
  for (int i = 0; i < 8; ++i) out.push_back(AtAngle(max_theta, i * kPi / 4 + 0.1, 1.0));
  return out;
}

cv::Matx33d K(const Eigen::Matrix3d& k) {
  cv::Matx33d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = k(r, c);
  return m;
}

// The largest distance between a model's projections of `points` and
// OpenCV's of the same points.
template <typename Model>
double WorstAgainst(const double* k, const std::vector<Eigen::Vector3d>& points, const std::vector<cv::Point2d>& cv_uv) {
  double worst = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d uv;
    EXPECT_TRUE(Model::Project(k, points[i], &uv)) << Model::Name() << " point " << i;
    worst = std::max(worst, std::hypot(uv[0] - cv_uv[i].x, uv[1] - cv_uv[i].y));
  }
  return worst;
}

// An Azure Kinect-like wide lens under OpenCV's rational model.
const double kRational[kNumRationalParams] = {505.0, 1.002, -322.0, -331.0, 0.61, -2.86, 4.1e-4, -2.3e-4,
                                              1.62, 0.48, -2.68, 1.53};
// A 185° fisheye lens.
const double kFisheye[kNumEquidistantParams] = {210.0, 1.001, -318.0, -242.0, 0.021, -0.007, 0.0016, -0.0002};
// A double sphere of a lens of about 195°.
const double kDoubleSphere[kNumDoubleSphereParams] = {313.0, 1.0, -638.0, -512.0, -0.18, 0.59};

TEST(ModelLens, RationalIsOpenCvsProjectPoints) {
  // To 65° off the axis: the rational model's lenses see up to about 90° across.
  const std::vector<Eigen::Vector3d> points = Points(65 * kPi / 180, 400, 1);
  std::vector<cv::Point3d> cv_points;
  for (const Eigen::Vector3d& p : points) cv_points.push_back(ToOpenCv(p));
  const Eigen::Matrix<double, 8, 1> d = RationalOpenCvCamera::OpenCvDistortion(kRational);
  std::vector<double> dist(d.data(), d.data() + 8);
  std::vector<cv::Point2d> cv_uv;
  cv::projectPoints(cv_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K(RationalOpenCvCamera::CameraMatrix(kRational)),
                    dist, cv_uv);
  EXPECT_LT(WorstAgainst<RationalOpenCvCamera>(kRational, points, cv_uv), 1e-9);
}

TEST(ModelLens, EquidistantIsOpenCvsFisheyeProjectPoints) {
  // cv::fisheye takes θ = atan(r) of the normalised point: in front of the
  // camera's plane only, to 89°.
  const std::vector<Eigen::Vector3d> points = Points(89 * kPi / 180, 400, 2);
  std::vector<cv::Point3d> cv_points;
  for (const Eigen::Vector3d& p : points) cv_points.push_back(ToOpenCv(p));
  const Eigen::Matrix<double, 4, 1> d = EquidistantCamera::OpenCvDistortion(kFisheye);
  std::vector<cv::Point2d> cv_uv;
  cv::fisheye::projectPoints(cv_points, cv_uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             K(EquidistantCamera::CameraMatrix(kFisheye)), cv::Vec4d(d[0], d[1], d[2], d[3]));
  EXPECT_LT(WorstAgainst<EquidistantCamera>(kFisheye, points, cv_uv), 1e-9);
}

TEST(ModelLens, EquidistantSeesBeyond180Degrees) {
  // 95° off the axis (a 190° field of view): behind the camera's plane, and
  // farther out in the image than 90° is.
  Eigen::Vector2d at90, at95;
  ASSERT_TRUE(EquidistantCamera::Project(kFisheye, AtAngle(kPi / 2, 0.3, 1.0), &at90));
  ASSERT_TRUE(EquidistantCamera::Project(kFisheye, AtAngle(95 * kPi / 180, 0.3, 1.0), &at95));
  const Eigen::Vector2d centre(-kFisheye[kUOff], -kFisheye[kVOff]);
  EXPECT_GT((at95 - centre).norm(), (at90 - centre).norm() + 10);
  const Eigen::Vector3d ray = EquidistantCamera::Unproject(kFisheye, at95[0], at95[1]);
  EXPECT_GT(ray.z(), 0);  // it looks backwards
  EXPECT_LT((ray - AtAngle(95 * kPi / 180, 0.3, 1.0)).norm(), 1e-12);
  // A lens whose image radius turns back before 180° images nothing past it.
  double turning[kNumEquidistantParams] = {210.0, 1.0, -318.0, -242.0, -0.2, 0, 0, 0};
  Eigen::Vector2d uv;
  EXPECT_FALSE(EquidistantCamera::Project(turning, AtAngle(80 * kPi / 180, 0, 1.0), &uv));
  EXPECT_TRUE(EquidistantCamera::Project(turning, AtAngle(40 * kPi / 180, 0, 1.0), &uv));
}

TEST(ModelLens, DoubleSphereIsItsGeometryAndOpenCvsOmnidirWithoutTheSecondSphere) {
  // The construction itself: onto the unit sphere, ξ along the axis, onto
  // the unit sphere again, then a pinhole α/(1 − α) behind its centre.
  const double xi = kDoubleSphere[kXi], alpha = kDoubleSphere[kAlpha], f = kDoubleSphere[kF];
  double worst = 0;
  for (const Eigen::Vector3d& p : Points(95 * kPi / 180, 400, 3)) {
    const Eigen::Vector3d c(p.x(), -p.y(), -p.z());
    const Eigen::Vector3d q = (c.normalized() + Eigen::Vector3d(0, 0, xi)).normalized();
    const double depth = q.z() + alpha / (1 - alpha);
    const double u = f / (1 - alpha) * q.x() / depth - kDoubleSphere[kUOff];
    const double v = f * kDoubleSphere[kAspect] / (1 - alpha) * q.y() / depth - kDoubleSphere[kVOff];
    Eigen::Vector2d uv;
    ASSERT_TRUE(DoubleSphereCamera::Project(kDoubleSphere, p, &uv));
    worst = std::max(worst, std::hypot(uv[0] - u, uv[1] - v));
  }
  EXPECT_LT(worst, 1e-9);

  // With ξ = 0 it is the unified model: cv::omnidir's, with its ξ = α/(1 − α)
  // and focal length f/(1 − α).
  double k[kNumDoubleSphereParams];
  std::copy(kDoubleSphere, kDoubleSphere + kNumDoubleSphereParams, k);
  k[kXi] = 0;
  const double xi_mei = alpha / (1 - alpha);
  const std::vector<Eigen::Vector3d> points = Points(80 * kPi / 180, 200, 4);
  std::vector<cv::Point3d> cv_points;
  for (const Eigen::Vector3d& p : points) cv_points.push_back(ToOpenCv(p));
  Eigen::Matrix3d km = DoubleSphereCamera::CameraMatrix(k);
  km(0, 0) /= 1 - alpha, km(1, 1) /= 1 - alpha;
  std::vector<cv::Point2d> cv_uv;
  cv::omnidir::projectPoints(cv_points, cv_uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K(km), xi_mei,
                             cv::Vec4d(0, 0, 0, 0));
  EXPECT_LT(WorstAgainst<DoubleSphereCamera>(k, points, cv_uv), 1e-9);
}

// Each model's Jacobians in the point and in every intrinsic against
// central differences, over its field of view.
template <typename Model>
void CheckJacobians(const double* k, double max_theta, unsigned seed) {
  constexpr int N = Model::kNumParameters;
  double worst_point = 0, worst_intrinsics = 0;
  for (const Eigen::Vector3d& p : Points(max_theta, 100, seed)) {
    Eigen::Vector2d uv;
    CameraJacobianPoint dp;
    typename Model::JacobianIntrinsics dk;
    ASSERT_TRUE(Model::Project(k, p, &uv, &dp, &dk));
    const double h = 1e-6 * p.norm();
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d plus = p, minus = p;
      plus[i] += h, minus[i] -= h;
      Eigen::Vector2d up, um;
      ASSERT_TRUE(Model::Project(k, plus, &up) && Model::Project(k, minus, &um));
      const Eigen::Vector2d numeric = (up - um) / (2 * h);
      worst_point = std::max(worst_point, (numeric - dp.col(i)).norm() / std::max(1.0, numeric.norm()));
    }
    for (int c = 0; c < N; ++c) {
      double plus[N], minus[N];
      std::copy(k, k + N, plus), std::copy(k, k + N, minus);
      const double step = 1e-6 * std::max(1.0, std::abs(k[c]));
      plus[c] += step, minus[c] -= step;
      Eigen::Vector2d up, um;
      ASSERT_TRUE(Model::Project(plus, p, &up) && Model::Project(minus, p, &um));
      const Eigen::Vector2d numeric = (up - um) / (2 * step);
      worst_intrinsics = std::max(worst_intrinsics, (numeric - dk.col(c)).norm() / std::max(1.0, numeric.norm()));
    }
  }
  EXPECT_LT(worst_point, 1e-6) << Model::Name();
  EXPECT_LT(worst_intrinsics, 1e-6) << Model::Name();
}

TEST(ModelLens, JacobiansAreCentralDifferences) {
  const double pinhole[kNumCameraParams] = {600, 1.02, -320, -240, -0.25, 0.1, 0.001, -0.002, 0.01};
  CheckJacobians<PinholeOpenCvCamera>(pinhole, 35 * kPi / 180, 5);
  CheckJacobians<RationalOpenCvCamera>(kRational, 65 * kPi / 180, 6);
  CheckJacobians<EquidistantCamera>(kFisheye, 95 * kPi / 180, 7);
  CheckJacobians<DoubleSphereCamera>(kDoubleSphere, 95 * kPi / 180, 8);
}

// Project(Unproject(u, v)) = (u, v) over the image (to its rim for the
// fisheye models), and Unproject(Project(p)) is p's direction.
template <typename Model, typename Inverse>
void CheckInverse(const double* k, double max_theta, Inverse unproject, unsigned seed) {
  double worst_px = 0, worst_ray = 0;
  for (const Eigen::Vector3d& p : Points(max_theta, 300, seed)) {
    Eigen::Vector2d uv, back;
    ASSERT_TRUE(Model::Project(k, p, &uv));
    const Eigen::Vector3d ray = unproject(k, uv[0], uv[1]);
    ASSERT_TRUE(Model::Project(k, ray, &back));
    worst_px = std::max(worst_px, (back - uv).norm());
    worst_ray = std::max(worst_ray, (ray - p.normalized()).norm());
  }
  EXPECT_LT(worst_px, 1e-9) << Model::Name();
  EXPECT_LT(worst_ray, 1e-11) << Model::Name();
}

TEST(ModelLens, InversesUndoTheProjection) {
  const double pinhole[kNumCameraParams] = {600, 1.02, -320, -240, -0.25, 0.1, 0.001, -0.002, 0.01};
  CheckInverse<PinholeOpenCvCamera>(pinhole, 35 * kPi / 180, &PinholeOpenCvCamera::Unproject, 9);
  CheckInverse<RationalOpenCvCamera>(kRational, 65 * kPi / 180, &RationalOpenCvCamera::Unproject, 10);
  CheckInverse<EquidistantCamera>(kFisheye, 95 * kPi / 180, &EquidistantCamera::Unproject, 11);
  CheckInverse<DoubleSphereCamera>(
      kDoubleSphere, 95 * kPi / 180,
      [](const double* k, double u, double v) {
        Eigen::Vector3d ray(0, 0, 0);
        EXPECT_TRUE(DoubleSphereCamera::Unproject(k, u, v, &ray));
        return ray;
      },
      12);
}

// The centroid of a ball's image by a numerical integral: over the disc
// that its cone cuts from the plane tangent to the unit sphere at its
// direction, Gauss–Legendre in the radius and the trapezoid rule (exact for
// a periodic integrand) around, weighting each point's image by the area
// scale |det ∂g/∂x| from the model's own Jacobian.
template <typename Model>
Eigen::Vector2d IntegratedCentroid(const double* k, const Eigen::Vector3d& p, double radius) {
  const Eigen::Vector3d c = p.normalized();
  const Eigen::Vector3d e1 = c.unitOrthogonal(), e2 = c.cross(e1);
  const double R = std::tan(std::asin(radius / p.norm()));
  // 20 Gauss–Legendre nodes on [0, 1] by Newton's method on P_20.
  const int n = 20;
  std::vector<double> nodes, weights;
  for (int i = 1; i <= n; ++i) {
    double x = std::cos(kPi * (i - 0.25) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;
      for (int m = 2; m <= n; ++m) {
        const double p2 = ((2 * m - 1) * x * p1 - (m - 1) * p0) / m;
        p0 = p1, p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1);
      const double step = p1 / dp;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    nodes.push_back(0.5 * (x + 1)), weights.push_back(1.0 / ((1 - x * x) * dp * dp));
  }
  Eigen::Vector2d sum(0, 0);
  double area = 0;
  const int around = 96;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < around; ++j) {
      const double r = R * nodes[i], phi = 2 * kPi * j / around;
      const Eigen::Vector3d w = c + r * std::cos(phi) * e1 + r * std::sin(phi) * e2;
      Eigen::Vector2d g;
      CameraJacobianPoint dg;
      EXPECT_TRUE(Model::Project(k, w, &g, &dg));
      Eigen::Matrix<double, 3, 2> dw;
      dw << e1, e2;
      const double J = std::abs((dg * dw).determinant());
      const double weight = weights[i] * r * J;  // r dr dφ
      sum += weight * g, area += weight;
    }
  return sum / area;
}

template <typename Model>
void CheckBallCentroid(const double* k, double theta, double distance, double tolerance) {
  const double radius = 0.008;  // the tip's ball
  const Eigen::Vector3d p = AtAngle(theta, 0.7, distance);
  Eigen::Vector2d centroid, point;
  ASSERT_TRUE(BallCentroid<Model>(k, p, radius, &centroid)) << Model::Name();
  ASSERT_TRUE(Model::Project(k, p, &point));
  const Eigen::Vector2d integral = IntegratedCentroid<Model>(k, p, radius);
  EXPECT_LT((centroid - integral).norm(), tolerance)
      << Model::Name() << " at " << theta * 180 / kPi << "°: the centre's image is " << (point - integral).norm()
      << " px off the centroid";
}

TEST(ModelLens, ABallsImageCentroidIsItsIntegral) {
  // At 0.3 m the tip's ball spans a few degrees; its image's centroid lies
  // off its centre's image by tenths of a pixel near a wide lens's rim.
  const double pinhole[kNumCameraParams] = {600, 1.02, -320, -240, -0.25, 0.1, 0.001, -0.002, 0.01};
  for (double theta : {0.1, 0.5}) {
    CheckBallCentroid<PinholeOpenCvCamera>(pinhole, theta, 0.3, 1e-6);
    // The pinhole's own ProjectBall (the outline's centre and the lens's share) agrees.
    const Eigen::Vector3d p = AtAngle(theta, 0.7, 0.3);
    Eigen::Vector2d ball;
    ASSERT_TRUE(PinholeOpenCvCamera::ProjectBall(pinhole, p, 0.008, &ball));
    EXPECT_LT((ball - IntegratedCentroid<PinholeOpenCvCamera>(pinhole, p, 0.008)).norm(), 1e-3);
  }
  for (double theta : {0.2, 0.7, 1.1}) CheckBallCentroid<RationalOpenCvCamera>(kRational, theta, 0.3, 1e-6);
  for (double degrees : {10, 45, 80, 92}) CheckBallCentroid<EquidistantCamera>(kFisheye, degrees * kPi / 180, 0.3, 1e-6);
  for (double degrees : {10, 45, 80, 95}) CheckBallCentroid<DoubleSphereCamera>(kDoubleSphere, degrees * kPi / 180, 0.3, 1e-6);
}

}  // namespace
}  // namespace autocal::model
