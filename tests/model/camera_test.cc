// The camera model of eqs. (3)–(4) and (9): projection, the in-front rule and
// the line of sight, and OpenCV's distortion formula written out independently.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "model/camera.h"

namespace autocal::model {
namespace {

double K[kNumCameraParams] = {600, 1.02, -320, -240, 0, 0, 0, 0, 0};

TEST(ModelCamera, PinholeFollowsTheSignConventions) {
  Eigen::Vector2d uv;
  // On the optical axis: the principal point (u = −u_off, v = −v_off).
  ASSERT_TRUE(Camera::Project(K, Eigen::Vector3d(0, 0, -2), &uv));
  EXPECT_NEAR(uv[0], 320, 1e-12);
  EXPECT_NEAR(uv[1], 240, 1e-12);
  // x to the right shows right in the image; y up shows up (smaller v: v runs down).
  ASSERT_TRUE(Camera::Project(K, Eigen::Vector3d(0.1, 0.2, -2), &uv));
  EXPECT_NEAR(uv[0], 320 + 600 * 0.1 / 2, 1e-12);
  EXPECT_NEAR(uv[1], 240 - 600 * 1.02 * 0.2 / 2, 1e-12);
  // Behind the camera, or on its focal plane: no projection.
  EXPECT_FALSE(Camera::Project(K, Eigen::Vector3d(0, 0, 1), &uv));
  EXPECT_FALSE(Camera::Project(K, Eigen::Vector3d(1, 0, 0), &uv));
}

TEST(ModelCamera, LineOfSightPassesThroughThePoint) {
  const Eigen::Vector3d p(0.3, -0.2, -1.7);
  Eigen::Vector2d uv;
  ASSERT_TRUE(Camera::Project(K, p, &uv));
  const Eigen::Vector3d m = Camera::UndistortedRay(K, uv[0], uv[1]);
  EXPECT_LT(m.normalized().cross(p.normalized()).norm(), 1e-12);
  EXPECT_GT(m.dot(p), 0);  // m points towards the point; eq. (9)'s u = −R·m away
}

TEST(ModelCamera, DistortionIsOpenCvs) {
  double k[kNumCameraParams] = {610, 0.98, -315, -245, -0.25, 0.1, 0.001, -0.002, 0.01};
  const Eigen::Vector3d p(0.4, 0.25, -1.5);
  Eigen::Vector2d uv;
  ASSERT_TRUE(Camera::Project(k, p, &uv));
  // OpenCV camera frame: x_cv = x, y_cv = −y, z_cv = −z; cv::projectPoints' formula.
  const double x = p.x() / -p.z(), y = -p.y() / -p.z();
  const double r2 = x * x + y * y;
  const double radial = 1 + k[kK1] * r2 + k[kK2] * r2 * r2 + k[kK3] * r2 * r2 * r2;
  const double xd = x * radial + 2 * k[kP1] * x * y + k[kP2] * (r2 + 2 * x * x);
  const double yd = y * radial + k[kP1] * (r2 + 2 * y * y) + 2 * k[kP2] * x * y;
  const double fx = k[kF], fy = k[kF] * k[kAspect], cx = -k[kUOff], cy = -k[kVOff];
  EXPECT_NEAR(uv[0], fx * xd + cx, 1e-10);
  EXPECT_NEAR(uv[1], fy * yd + cy, 1e-10);
}

// A ball's image: without distortion the centre of its outline, the
// centre's normalised coordinates scaled by z²/(z² − r²) (the tangent cone's
// section: its extreme rays at θ ± ρ meet the image plane at tan(θ ± ρ));
// of radius 0, the point.
TEST(ModelCamera, ABallIsSeenByItsOutline) {
  const Eigen::Vector3d p(0.35, -0.12, -0.4);
  const double r = 0.01;
  Eigen::Vector2d point, ball, none;
  ASSERT_TRUE(Camera::Project(K, p, &point));
  ASSERT_TRUE(Camera::ProjectBall(K, p, 0.0, &none));
  EXPECT_EQ(none, point);
  ASSERT_TRUE(Camera::ProjectBall(K, p, r, &ball));
  // The extreme rays in the plane of the axis and the centre.
  const double theta = std::atan(std::hypot(p.x(), p.y()) / -p.z()), rho = std::asin(r / p.norm());
  const double centre = 0.5 * (std::tan(theta + rho) + std::tan(theta - rho));  // normalised, from the axis
  const Eigen::Vector2d axis(320, 240);
  EXPECT_NEAR((ball - axis).norm() / (point - axis).norm(), centre / std::tan(theta), 1e-12);
  EXPECT_GT((ball - point).norm(), 0.1);  // px, at 0.4 m
  // Its Jacobian against central differences.
  CameraJacobianPoint d;
  ASSERT_TRUE(Camera::ProjectBall(K, p, r, &ball, &d));
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d plus = p, minus = p;
    plus[i] += 1e-6, minus[i] -= 1e-6;
    Eigen::Vector2d a, b;
    ASSERT_TRUE(Camera::ProjectBall(K, plus, r, &a));
    ASSERT_TRUE(Camera::ProjectBall(K, minus, r, &b));
    EXPECT_LT(((a - b) / 2e-6 - d.col(i)).norm(), 1e-6 * d.norm()) << "column " << i;
  }
  // Nearer than its radius there is no image to speak of.
  EXPECT_FALSE(Camera::ProjectBall(K, Eigen::Vector3d(0, 0, -0.005), r, &ball));
}

}  // namespace
}  // namespace autocal::model
