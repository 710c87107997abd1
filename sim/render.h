// Rendering a simulated camera image through the rig's own camera model
// (any of model/camera.h's, docs/ARCHITECTURE.md §3): every pixel's line of sight
// is the inverse of model::Project, so what is drawn is exactly what the model
// predicts. The scene is a world-fixed textured room (six walls at finite
// depth, so a camera sees texture whichever way it looks; turning a camera
// shifts it with the parallax its focal-point offset implies), the arm as
// shaded capsules with a z-buffer (links occlude each
// other and the tip), the pointer tip as a small bright sphere anti-aliased by
// supersampling, and an optional distractor ball.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "model/body.h"
#include "model/rig.h"

namespace autocal::sim {

// Unit lines of sight (autocal camera frame; z < 0 ahead, a fisheye's may
// look back) of pixel centres and of a regular sub-pixel grid, for one
// camera's model and intrinsics. A pixel the lens does not image (outside
// the camera's image circle, or where its model has no inverse) has the
// zero ray and renders black.
class RayMap {
 public:
  RayMap() = default;
  RayMap(const double* intrinsics, int width, int height,
         model::CameraModel model = model::CameraModel::kPinholeOpenCv, double image_circle = 0);
  // A camera of a rig, by its layout and intrinsics.
  RayMap(const model::CameraLayout& camera, const double* intrinsics)
      : RayMap(intrinsics, camera.width, camera.height, camera.model, camera.image_circle) {}
  // Line of sight through image point (u, v), interpolated bilinearly.
  Eigen::Vector3f At(float u, float v) const;
  const Eigen::Vector3f& Pixel(int x, int y) const { return rays_[y * width_ + x]; }
  bool Imaged(int x, int y) const { return !Pixel(x, y).isZero(); }
  int width() const { return width_; }
  int height() const { return height_; }
  model::CameraModel model() const { return model_; }
  const double* intrinsics() const { return intrinsics_.data(); }

 private:
  int width_ = 0, height_ = 0;
  model::CameraModel model_ = model::CameraModel::kPinholeOpenCv;
  std::vector<Eigen::Vector3f> rays_;
  std::vector<double> intrinsics_;
};

using Capsule = model::Capsule;  // model/body.h

struct Scene {
  std::vector<Capsule> capsules;     // arm links and the pointer
  Eigen::Vector3d tip;               // tip centre, base frame
  double tip_radius = 0.008;
  bool draw_tip = true;
  bool draw_background = true;
  bool distractor = false;
  Eigen::Vector3d distractor_centre = Eigen::Vector3d::Zero();
  double distractor_radius = 0.03;
  float gain = 1.0f;                 // lighting (flicker multiplies it)
};

struct BackgroundOptions {
  double depth = 3.0;          // the room's walls at ±depth on every base axis; the head faces y = +depth
  double texture_scale = 0.004;  // metres per texel (the mirrored tile is 8 m wide)
  std::uint64_t seed = 1;
};

// The last background rendered for one camera and the pose it was rendered at.
struct BackgroundCache {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  cv::Mat image;
};

// A world-fixed background texture plane and the renderer.
class Renderer {
 public:
  explicit Renderer(const BackgroundOptions& options);

  // Renders the scene into an 8-bit grey image (size of `rays`) for a camera at
  // `base_from_camera`. `tip_samples` is the supersampling grid per axis.
  // `cache`, when given, keeps the background while the camera does not move.
  void Render(const Scene& scene, const RayMap& rays, const Eigen::Isometry3d& base_from_camera,
              cv::Mat* image, int tip_samples = 8, BackgroundCache* cache = nullptr) const;

  // The share of a camera's lines of sight (every 8th pixel) that meet no wall
  // of the room and so see flat grey: 0 inside the room, up to 1 for a camera
  // outside it looking away.
  double FlatShare(const RayMap& rays, const Eigen::Isometry3d& base_from_camera) const;

  // Whether the tip is hidden, wholly or in part, by an arm link or the
  // distractor nearer to the camera (model::TipHidden).
  static bool TipOccluded(const Scene& scene, const Eigen::Isometry3d& base_from_camera);

 private:
  float Background(const Eigen::Vector3d& origin, const Eigen::Vector3f& dir) const;
  void RenderBackground(const RayMap& rays, const Eigen::Isometry3d& base_from_camera, cv::Mat* radiance) const;
  BackgroundOptions options_;
  cv::Mat texture_;  // CV_32F, values 0..1
};

}  // namespace autocal::sim
