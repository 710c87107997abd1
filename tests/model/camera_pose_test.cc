// Fixed cameras by pose (model/camera_pose.h): every pose maps onto the six
// head parameters and back exactly, OpenCV extrinsics round-trip, and
// look_at points the camera where it says.
#include <gtest/gtest.h>

#include <random>

#include "model/camera_pose.h"

namespace autocal::model {
namespace {

Rig FixedRig() {
  RigLayout layout;
  layout.arm = {Convention::kHayati, Convention::kDH, Convention::kDH};
  layout.fixed_cameras = true;
  return Rig(layout);
}

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(2 * u(rng), 2 * u(rng), 2 * u(rng));
  return t;
}

TEST(CameraPose, EveryPoseMapsOntoTheSixHeadParametersAndBack) {
  std::mt19937_64 rng(5);
  Rig rig = FixedRig();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(rig.layout.NumReadings());
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 500; ++k) poses.push_back(RandomPose(rng));
  // Optical axis straight along ±z (the singular case) and 1e-6 rad from it.
  for (double tilt : {0.0, 1e-6, M_PI, M_PI - 1e-6}) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(0.4, -0.2, 1.1);
    poses.push_back(t);
  }
  for (const Eigen::Isometry3d& want : poses) {
    for (const std::string cam : {"left", "right"}) {
      SetCameraPose(want, cam, &rig);
      const Eigen::Isometry3d got = CameraPose(rig, cam, zero);
      // 1e-6 rad from singular, s' ≈ 1e6 m cancels against s: ~1e-9 left.
      EXPECT_LT((got.matrix() - want.matrix()).norm(), PoseConditioning(want) > 1e-3 ? 1e-12 : 1e-8) << cam;
    }
  }
}

TEST(CameraPose, OpenCvExtrinsicsRoundTrip) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 500; ++k) {
    Eigen::Vector3d rvec(u(rng), u(rng), u(rng)), tvec(u(rng), u(rng), 3 * u(rng));
    rvec *= 3.0 * std::abs(u(rng)) / rvec.norm();  // |rvec| < π
    const Eigen::Isometry3d base_from_camera = BaseFromCameraOfExtrinsics(rvec, tvec);
    Eigen::Vector3d r2, t2;
    ExtrinsicsOfBaseFromCamera(base_from_camera, &r2, &t2);
    EXPECT_LT((r2 - rvec).norm(), 1e-12);
    EXPECT_LT((t2 - tvec).norm(), 1e-12);
    // OpenCV's meaning: a base point p lands at R·p + t in OpenCV's camera,
    // which is autocal's camera frame turned by π about x.
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector3d in_cv = Eigen::AngleAxisd(rvec.norm(), rvec.normalized()) * p + tvec;
    const Eigen::Vector3d in_autocal = base_from_camera.inverse() * p;
    EXPECT_LT((in_cv - Eigen::Vector3d(in_autocal.x(), -in_autocal.y(), -in_autocal.z())).norm(), 1e-12);
  }
}

TEST(CameraPose, LookAtLooksThereWithUpUp) {
  Eigen::Isometry3d t;
  ASSERT_TRUE(BaseFromCameraLookingAt({1.6, 0.3, 0.8}, {0.35, 0, 0.3}, Eigen::Vector3d::UnitZ(), &t));
  const Eigen::Vector3d target(0.35, 0, 0.3);
  const Eigen::Vector3d in_camera = t.inverse() * target;
  EXPECT_NEAR(in_camera.x(), 0, 1e-12);  // on the optical axis …
  EXPECT_NEAR(in_camera.y(), 0, 1e-12);
  EXPECT_LT(in_camera.z(), 0);           // … in front (autocal's cameras look along −z)
  const Eigen::Vector3d above = t.inverse() * Eigen::Vector3d(0.35, 0, 0.4);
  EXPECT_GT(above.y(), 0);  // higher in the world is up in the image: +y in autocal's frame (v down is −y)
  EXPECT_FALSE(BaseFromCameraLookingAt({0, 0, 1}, {0, 0, 0}, Eigen::Vector3d::UnitZ(), &t));  // looks along up
  EXPECT_FALSE(BaseFromCameraLookingAt({0, 0, 1}, {0, 0, 1}, Eigen::Vector3d::UnitZ(), &t));  // at itself
}

}  // namespace
}  // namespace autocal::model
