// The renderer draws through the model's own camera: the rendered tip's
// intensity centroid is the model's projection of its centre, everywhere in
// the image including the corners, with distortion.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "model/camera.h"
#include "sim/recording.h"
#include "sim/render.h"
#include "tests/common/rigs.h"

namespace autocal::sim {
namespace {

// 640×480, f 600, strong barrel distortion as in samples/stereo_arm6.yaml.
const double kIntrinsics[model::kNumCameraParams] = {598, 1.001, -325, -243, -0.25, 0.1, 0.0005, -0.0003, 0};

// An 8-bit image's intensity centroid (OpenCV pixel centres); false if it is black.
bool Centroid(const cv::Mat& image, Eigen::Vector2d* at) {
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const double i = image.at<uchar>(y, x);
      sum += i, sx += i * x, sy += i * y;
    }
  if (!(sum > 0)) return false;
  *at = Eigen::Vector2d(sx / sum, sy / sum);
  return true;
}

TEST(SimRayMap, RaysProjectBackToTheirPixels) {
  const RayMap rays(kIntrinsics, 640, 480);
  double worst = 0;
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 7) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(model::Camera::Project(kIntrinsics, rays.Pixel(x, y).cast<double>(), &uv));
      worst = std::max(worst, (uv - Eigen::Vector2d(x, y)).norm());
    }
  EXPECT_LT(worst, 1e-3);  // float rays: ~1e-7 relative, i.e. ~1e-4 px
}

TEST(SimRender, TipCentroidMatchesTheProjectionEverywhere) {
  const RayMap rays(kIntrinsics, 640, 480);
  const Renderer renderer({});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0;
  int count = 0;
  // Positions over the whole image, corners included, 0.8–2 m away.
  for (int k = 0; k < 120; ++k) {
    const double u = k < 4 ? (k % 2 ? 620.0 : 20.0) : 15 + 610 * U(rng);
    const double v = k < 4 ? (k / 2 ? 460.0 : 20.0) : 15 + 450 * U(rng);
    const double distance = 0.8 + 1.2 * U(rng);
    const Eigen::Vector3d tip = rays.At(static_cast<float>(u), static_cast<float>(v)).cast<double>() * distance;
    Eigen::Vector2d uv;
    ASSERT_TRUE(model::Camera::Project(kIntrinsics, tip, &uv));
    if (uv[0] < 12 || uv[0] > 627 || uv[1] < 12 || uv[1] > 467) continue;
    Scene scene;
    scene.tip = tip;  // camera frame = base frame here
    scene.draw_background = false;
    cv::Mat image;
    renderer.Render(scene, rays, Eigen::Isometry3d::Identity(), &image);
    Eigen::Vector2d centroid;
    ASSERT_TRUE(Centroid(image, &centroid));
    worst = std::max(worst, (centroid - uv).norm());
    ++count;
  }
  EXPECT_GT(count, 100);
  EXPECT_LE(worst, 0.05) << "over " << count << " positions";
  std::printf("tip centroid vs projection: max %.4f px over %d positions\n", worst, count);
}

// Near the camera the tip's image is not centred on its centre's projection:
// its outline lies outward, and the distortion moves the centroid of what it
// images back in. ProjectBall (rig.tip_radius) gives the centroid to what
// the 8-bit, 8×8-ray render resolves; Project misses it by several times that.
TEST(SimRender, ANearBallsCentroidIsProjectBalls) {
  const RayMap rays(kIntrinsics, 640, 480);
  const Renderer renderer({});
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst_ball = 0, worst_point = 0;
  int count = 0;
  for (int k = 0; k < 60; ++k) {
    const double u = 30 + 580 * U(rng), v = 30 + 420 * U(rng), distance = 0.3 + 0.3 * U(rng);
    const Eigen::Vector3d tip = rays.At(static_cast<float>(u), static_cast<float>(v)).cast<double>() * distance;
    Scene scene;
    scene.tip = tip;
    scene.draw_background = false;
    Eigen::Vector2d point, ball;
    ASSERT_TRUE(model::Camera::Project(kIntrinsics, tip, &point));
    ASSERT_TRUE(model::Camera::ProjectBall(kIntrinsics, tip, scene.tip_radius, &ball));
    if (ball[0] < 25 || ball[0] > 614 || ball[1] < 25 || ball[1] > 454) continue;
    cv::Mat image;
    renderer.Render(scene, rays, Eigen::Isometry3d::Identity(), &image);
    Eigen::Vector2d centroid;
    ASSERT_TRUE(Centroid(image, &centroid));
    worst_ball = std::max(worst_ball, (centroid - ball).norm());
    worst_point = std::max(worst_point, (centroid - point).norm());
    ++count;
  }
  std::printf("a ball 0.3–0.6 m away: centroid vs ProjectBall max %.4f px, vs Project max %.4f px, over %d positions\n",
              worst_ball, worst_point, count);
  EXPECT_GT(count, 40);
  EXPECT_LE(worst_ball, 0.01);
  EXPECT_GT(worst_point, 3 * worst_ball);
}

// Through the wide lenses too (the 185° fisheye of samples/fisheye_head.yaml
// and a double sphere), out to the image circle's rim, where the ball is
// seen past 90° off the axis and its image is squashed along the radius:
// the rendered centroid is ProjectBall's.
void CheckWideBall(model::CameraModel m, const std::vector<double>& k, double max_angle, std::uint64_t seed) {
  const RayMap rays(k.data(), 800, 800, m, 390);
  const Renderer renderer({});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0, widest = 0;
  int count = 0;
  for (int n = 0; n < 60; ++n) {
    const double theta = max_angle * std::sqrt(U(rng)), phi = 2 * M_PI * U(rng), distance = 0.3 + 0.4 * U(rng);
    const Eigen::Vector3d tip =
        distance * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), -std::cos(theta));
    Scene scene;
    scene.tip = tip;
    scene.draw_background = false;
    Eigen::Vector2d ball;
    ASSERT_TRUE(model::ProjectBall(m, k.data(), tip, scene.tip_radius, &ball));
    if (std::hypot(ball[0] - 400, ball[1] - 400) > 380) continue;  // the whole ball inside the circle
    cv::Mat image;
    renderer.Render(scene, rays, Eigen::Isometry3d::Identity(), &image);
    Eigen::Vector2d centroid;
    ASSERT_TRUE(Centroid(image, &centroid));
    worst = std::max(worst, (centroid - ball).norm());
    widest = std::max(widest, theta);
    ++count;
  }
  std::printf("%s: centroid vs ProjectBall max %.4f px over %d positions, out to %.1f° off the axis\n",
              model::CameraModelNames()(m), worst, count, widest * 180 / M_PI);
  EXPECT_GT(count, 40);
  // 0.014 px measured: the 8-bit render of a ball 2–6 px in radius (the
  // pinhole's test above has 5–9 px).
  EXPECT_LE(worst, 0.02);
}

TEST(SimRender, WideLensesImageTheBallWhereProjectBallSays) {
  CheckWideBall(model::CameraModel::kEquidistant, {237, 1, -400, -400, 0.02, -0.005, 0, 0}, 92 * M_PI / 180, 3);
  CheckWideBall(model::CameraModel::kDoubleSphere, {150, 1, -400, -400, -0.2, 0.6}, 95 * M_PI / 180, 4);
}

// The room: whichever way a camera looks from inside it, it sees texture;
// from outside, flat grey (what the recording warns about).
TEST(SimRender, TheRoomIsTexturedEveryWay) {
  const RayMap rays(kIntrinsics, 160, 120);
  const Renderer renderer({});
  Scene scene;
  scene.draw_tip = false;
  auto contrast = [&](const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation) {
    Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
    base_from_camera.linear() = rotation;
    base_from_camera.translation() = position;
    cv::Mat image;
    renderer.Render(scene, rays, base_from_camera, &image);
    cv::Scalar mean, stddev;
    cv::meanStdDev(image, mean, stddev);
    return stddev[0];
  };
  // autocal's cameras look along their −z: turn −z onto each base axis.
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                  -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  for (const Eigen::Vector3d& look : axes) {
    const Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(-Eigen::Vector3d::UnitZ(), look).toRotationMatrix();
    EXPECT_GT(contrast(Eigen::Vector3d(0.3, -0.2, 0.1), r), 10.0) << look.transpose();
    Eigen::Isometry3d inside = Eigen::Isometry3d::Identity();
    inside.linear() = r;
    EXPECT_EQ(renderer.FlatShare(rays, inside), 0.0);
  }
  // Beyond the walls on every axis, looking further out: nothing but grey.
  const Eigen::Vector3d out = Eigen::Vector3d(1, 1, 1).normalized();
  const Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(-Eigen::Vector3d::UnitZ(), out).toRotationMatrix();
  EXPECT_LT(contrast(10 * out, r), 1.0);
  Eigen::Isometry3d outside = Eigen::Isometry3d::Identity();
  outside.linear() = r;
  outside.translation() = 10 * out;
  EXPECT_EQ(renderer.FlatShare(rays, outside), 1.0);
}

TEST(SimRender, NearerCapsuleHidesTheTip) {
  Scene scene;
  scene.tip = Eigen::Vector3d(0, 0, -1.5);
  scene.capsules.push_back({Eigen::Vector3d(-0.2, 0, -1.0), Eigen::Vector3d(0.2, 0, -1.0), 0.02, 0.5f});
  EXPECT_TRUE(Renderer::TipOccluded(scene, Eigen::Isometry3d::Identity()));
  scene.capsules[0].a.y() = scene.capsules[0].b.y() = 0.2;  // moved aside
  EXPECT_FALSE(Renderer::TipOccluded(scene, Eigen::Isometry3d::Identity()));
  scene.capsules[0].a.z() = scene.capsules[0].b.z() = -2.0;  // behind the tip
  scene.capsules[0].a.y() = scene.capsules[0].b.y() = 0.0;
  EXPECT_FALSE(Renderer::TipOccluded(scene, Eigen::Isometry3d::Identity()));
}

// A soft lens (defocus) is a Gaussian point-spread function over the
// light that reaches the sensor: the frame is the sharp one blurred, before
// any sensor noise, and the tip's edges are visibly softer.
TEST(SimRender, DefocusBlursTheSharpFrame) {
  model::Rig rig = testing::Spatial3DRig(false);
  testing::SetFreeVgaCameras(rig);
  for (model::CameraLayout* c : {&rig.layout.left, &rig.layout.right}) c->width = 640, c->height = 480;
  const auto readings = [&](double) { return Eigen::VectorXd::Constant(rig.layout.NumReadings(), 0.2); };
  RecordingOptions o;
  BackgroundCache cache;
  cv::Mat sharp, soft;
  CameraFrames(rig, o).Render(true, readings, 1.0, /*moving=*/false, 1, &cache, &sharp);
  o.defocus = 1.5;
  std::string error;
  ASSERT_TRUE(o.IsValid(&error)) << error;
  CameraFrames(rig, o).Render(true, readings, 1.0, /*moving=*/false, 1, &cache, &soft);
  cv::Mat expected, diff;
  cv::GaussianBlur(sharp, expected, cv::Size(), 1.5, 1.5, cv::BORDER_REPLICATE);
  cv::absdiff(soft, expected, diff);
  double worst = 0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 1.0);  // 8-bit rounding
  cv::absdiff(soft, sharp, diff);
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_GT(worst, 20.0);
  o.defocus = -1;
  EXPECT_FALSE(o.IsValid(&error));
}

// What a real camera adds to the light (docs/RECORDING.md): vignetting
// darkens the corners by its share and leaves the centre; photon noise grows
// with the pixel's level (its variance in proportion); the camera's JPEG
// changes the frame; an exposure step brightens everything from its time on,
// and an auto-exposure loop takes it back.
TEST(SimRender, ACamerasVignettingNoiseJpegAndExposureStep) {
  model::Rig rig = testing::Spatial3DRig(false);
  testing::SetFreeVgaCameras(rig);
  for (model::CameraLayout* c : {&rig.layout.left, &rig.layout.right}) c->width = 640, c->height = 480;
  const auto readings = [&](double) { return Eigen::VectorXd::Constant(rig.layout.NumReadings(), 0.2); };
  BackgroundCache cache;
  auto render = [&](const RecordingOptions& o, double t, std::uint64_t seed = 1) {
    std::string error;
    EXPECT_TRUE(o.IsValid(&error)) << error;
    cv::Mat image, wide;
    CameraFrames(rig, o).Render(true, readings, t, /*moving=*/false, seed, &cache, &image);
    image.convertTo(wide, CV_32F);
    return wide;
  };
  const RecordingOptions plain;
  const cv::Mat sharp = render(plain, 1.0);
  RecordingOptions o = plain;
  o.vignetting = 0.3;
  const cv::Mat vignetted = render(o, 1.0);
  const cv::Rect centre(310, 230, 20, 20), corner(0, 0, 20, 20);
  EXPECT_NEAR(cv::mean(vignetted(centre))[0] / cv::mean(sharp(centre))[0], 1.0, 0.01);
  EXPECT_NEAR(cv::mean(vignetted(corner))[0] / cv::mean(sharp(corner))[0], 0.7, 0.03);
  // Photon noise: the variance of two draws' difference, in the dark and
  // the bright pixels, against 2 · shot² · L/255.
  o = plain;
  o.shot_noise = 8;
  const cv::Mat a = render(o, 1.0, 11), b = render(o, 1.0, 12);
  double dark = 0, bright = 0, dark_level = 0, bright_level = 0;
  int n_dark = 0, n_bright = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const double l = sharp.at<float>(y, x), d = a.at<float>(y, x) - b.at<float>(y, x);
      if (l > 20 && l < 70) dark += d * d, dark_level += l, ++n_dark;
      if (l > 130 && l < 230) bright += d * d, bright_level += l, ++n_bright;
    }
  ASSERT_GT(n_dark, 1000);
  ASSERT_GT(n_bright, 1000);
  EXPECT_NEAR(dark / n_dark, 2 * 64 * dark_level / n_dark / 255, 0.15 * 2 * 64 * dark_level / n_dark / 255);
  EXPECT_NEAR(bright / n_bright, 2 * 64 * bright_level / n_bright / 255, 0.15 * 2 * 64 * bright_level / n_bright / 255);
  o = plain;
  o.jpeg_quality = 30;
  cv::Mat diff;
  cv::absdiff(render(o, 1.0), sharp, diff);
  double worst = 0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_GT(worst, 5.0);
  o = plain;
  o.exposure_step = 0.2, o.exposure_step_at = 2.0;
  EXPECT_NEAR(cv::mean(render(o, 1.9)(centre))[0] / cv::mean(sharp(centre))[0], 1.0, 0.01);
  EXPECT_NEAR(cv::mean(render(o, 2.1)(centre))[0] / cv::mean(sharp(centre))[0], 1.2, 0.02);
  o.auto_exposure = 0.5;
  EXPECT_NEAR(o.ExposureGain(2.5), 1 + 0.2 * std::exp(-1.0), 1e-12);
  o.vignetting = 1;
  EXPECT_FALSE(o.IsValid(nullptr));
}

// A moving arm is drawn at the times its exposure and readout span: the
// blur's sub-frames evenly over `exposure` centred on the frame time, and
// with a rolling shutter each band of rows at its own time (first row to
// last over `rolling_shutter`); a still arm once, at the frame time.
TEST(SimRender, MotionIsDrawnAtTheTimesOfItsExposureAndReadout) {
  model::Rig rig = testing::Spatial3DRig(false);
  testing::SetFreeVgaCameras(rig);
  for (model::CameraLayout* c : {&rig.layout.left, &rig.layout.right}) c->width = 640, c->height = 480;
  RecordingOptions o;
  o.exposure = 0.01;
  o.blur_subframes = 5;
  BackgroundCache cache;
  cv::Mat image;
  std::vector<double> asked;
  const auto readings = [&](double t) {
    asked.push_back(t);
    return Eigen::VectorXd::Constant(rig.layout.NumReadings(), 0.1 * t);
  };
  const double t = 2.0;
  auto span = [&] {
    std::vector<double> v(asked.begin() + 1, asked.end());  // the first call is the camera's pose at t
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
  };
  {
    const CameraFrames frames(rig, o);
    asked.clear();
    frames.Render(true, readings, t, /*moving=*/false, 1, &cache, &image);
    EXPECT_EQ(span(), std::vector<double>{t});
    asked.clear();
    frames.Render(true, readings, t, /*moving=*/true, 1, &cache, &image);
    const std::vector<double> times = span();
    ASSERT_EQ(times.size(), 5u);
    EXPECT_NEAR(times.front(), t - 0.005, 1e-12);
    EXPECT_NEAR(times.back(), t + 0.005, 1e-12);
    EXPECT_NEAR(times[2], t, 1e-12);
  }
  o.rolling_shutter = 0.02;
  const CameraFrames rolling(rig, o);
  asked.clear();
  rolling.Render(true, readings, t, /*moving=*/true, 1, &cache, &image);
  const std::vector<double> times = span();
  // 24 bands × 5 sub-frames, the band centres from t − 0.01 + 0.01/24 to
  // t + 0.01 − 0.01/24, each blurred over ±0.005.
  EXPECT_EQ(asked.size(), 1u + 24u * 5u);
  EXPECT_NEAR(times.front(), t - 0.01 + 0.02 / 48 - 0.005, 1e-12);
  EXPECT_NEAR(times.back(), t + 0.01 - 0.02 / 48 + 0.005, 1e-12);
  EXPECT_EQ(image.rows, 480);
}

}  // namespace
}  // namespace autocal::sim
