#include "sim/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

#include "model/camera.h"

namespace autocal::sim {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

using model::HitCapsule;
using model::HitSphere;

// Image-space bounding box of a ball of radius r around p (camera frame), with
// a margin: of the images of rays around the ball's outline, widened by a
// third; false when none of them is imaged.
bool BallBox(model::CameraModel m, const double* k, const Eigen::Vector3d& p, double r, int w, int h, cv::Rect* box) {
  const double d = p.norm();
  if (!(d > r)) return false;
  const Eigen::Vector3d c = p / d, e1 = c.unitOrthogonal(), e2 = c.cross(e1);
  const double spread = 1.34 * std::tan(std::asin(r / d));
  Eigen::Vector2d uv, lo(kInf, kInf), hi(-kInf, -kInf);
  constexpr int kRim = 12;
  for (int i = 0; i < kRim; ++i) {
    const double phi = 2 * 3.14159265358979323846 * i / kRim;
    if (!model::Project(m, k, c + spread * (std::cos(phi) * e1 + std::sin(phi) * e2), &uv)) continue;
    lo = lo.cwiseMin(uv), hi = hi.cwiseMax(uv);
  }
  if (!(lo.x() <= hi.x())) return false;
  const int x0 = std::max(0, static_cast<int>(std::floor(lo.x() - 3)));
  const int y0 = std::max(0, static_cast<int>(std::floor(lo.y() - 3)));
  const int x1 = std::min(w - 1, static_cast<int>(std::ceil(hi.x() + 3)));
  const int y1 = std::min(h - 1, static_cast<int>(std::ceil(hi.y() + 3)));
  if (x1 < x0 || y1 < y0) return false;
  *box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  return true;
}

}  // namespace

RayMap::RayMap(const double* k, int width, int height, model::CameraModel m, double image_circle)
    : width_(width), height_(height), model_(m), intrinsics_(k, k + model::NumCameraParameters(m)) {
  model::CameraLayout camera;
  camera.width = width, camera.height = height, camera.image_circle = image_circle;
  rays_.assign(static_cast<size_t>(width) * height, Eigen::Vector3f::Zero());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Eigen::Vector3d ray;
      if (camera.InImage(x, y) && model::Unproject(m, k, x, y, &ray)) rays_[y * width + x] = ray.cast<float>();
    }
}

Eigen::Vector3f RayMap::At(float u, float v) const {
  const float uc = std::clamp(u, 0.0f, static_cast<float>(width_ - 1) - 1e-3f);
  const float vc = std::clamp(v, 0.0f, static_cast<float>(height_ - 1) - 1e-3f);
  const int x = static_cast<int>(uc), y = static_cast<int>(vc);
  const float fx = uc - x, fy = vc - y;
  const Eigen::Vector3f r = (1 - fy) * ((1 - fx) * Pixel(x, y) + fx * Pixel(x + 1, y)) +
                            fy * ((1 - fx) * Pixel(x, y + 1) + fx * Pixel(x + 1, y + 1));
  return r.normalized();
}

Renderer::Renderer(const BackgroundOptions& options) : options_(options) {
  // Value noise in four octaves: smooth blotches with some fine grain, values
  // 0.15–0.6 so that the bright tip stays the brightest thing in view.
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<float> U(0.0f, 1.0f);
  const int size = 1024;
  texture_ = cv::Mat::zeros(size, size, CV_32F);
  float amplitude = 0.5f;
  for (int cells : {8, 32, 128, 512}) {
    cv::Mat coarse(cells, cells, CV_32F);
    for (int i = 0; i < cells * cells; ++i) coarse.at<float>(i) = U(rng);
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    texture_ += amplitude * fine;
    amplitude *= 0.5f;
  }
  cv::normalize(texture_, texture_, 0.15, 0.6, cv::NORM_MINMAX);
  // Mirror it into a tile of twice the size: seamless under wrapping.
  cv::Mat mirrored(2 * size, 2 * size, CV_32F);
  for (int y = 0; y < 2 * size; ++y)
    for (int x = 0; x < 2 * size; ++x)
      mirrored.at<float>(y, x) =
          texture_.at<float>(y < size ? y : 2 * size - 1 - y, x < size ? x : 2 * size - 1 - x);
  texture_ = mirrored;
}

namespace {

// The wall of the room a ray from `origin` meets first (0 +x … 5 −z via the
// axis and the sign of d) and where along the ray, or axis −1 for none.
int FirstWall(const Eigen::Vector3d& origin, const Eigen::Vector3f& d, double depth, float* t_out) {
  int axis = -1;
  float t = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-6f) continue;
    const double wall = d[k] > 0 ? depth : -depth;
    const float tk = static_cast<float>(wall - origin[k]) / d[k];
    if (tk > 0 && tk < t) t = tk, axis = k;
  }
  *t_out = t;
  return axis;
}

}  // namespace

double Renderer::FlatShare(const RayMap& rays, const Eigen::Isometry3d& base_from_camera) const {
  const Eigen::Matrix3f R = base_from_camera.linear().cast<float>();
  int flat = 0, all = 0;
  float t;
  for (int y = 0; y < rays.height(); y += 8)
    for (int x = 0; x < rays.width(); x += 8)
      if (rays.Imaged(x, y)) ++all, flat += FirstWall(base_from_camera.translation(), R * rays.Pixel(x, y), options_.depth, &t) < 0;
  return all ? static_cast<double>(flat) / all : 0.0;
}

float Renderer::Background(const Eigen::Vector3d& origin, const Eigen::Vector3f& d) const {
  // The room: six textured walls at ±depth on every base axis, so a camera
  // sees texture whichever way it looks. The wall a ray meets first is the
  // one it reaches at the smallest t; each wall's texture is shifted by its
  // own offset so that opposite walls differ. The +y wall is the one the
  // head of the sample rigs faces, exactly the plane y = depth of before.
  float t;
  const int axis = FirstWall(origin, d, options_.depth, &t);
  if (axis < 0) return 0.2f;  // no wall ahead (a camera beyond the walls, looking out)
  auto at = [&](int k) { return static_cast<float>(origin[k]) + t * d[k]; };
  // In-wall coordinates: for the ±y walls (x, −z), as the one plane was; for
  // ±x walls (y, −z); for the floor and ceiling (x, y).
  float a, b;
  if (axis == 1) a = at(0), b = -at(2);
  else if (axis == 0) a = at(1), b = -at(2);
  else a = at(0), b = at(1);
  const int wall = 2 * axis + (d[axis] > 0 ? 0 : 1);  // 0 +x, 1 −x, 2 +y, 3 −y, 4 +z, 5 −z
  const float s = static_cast<float>(1.0 / options_.texture_scale);
  // The texture is stored mirrored (period 2048, continuous everywhere), so a
  // bit mask wraps it; the offset keeps coordinates positive and puts the view
  // straight ahead inside one tile.
  const int size = texture_.cols, mask = size - 1;
  const float offset = 64.0f * size + 0.25f * size + (wall == 2 ? 0.0f : 0.37f * size * wall);
  const float u = a * s + offset;
  const float v = b * s + offset;
  if (!(u > 0 && v > 0 && u < 1e8f && v < 1e8f)) return 0.2f;
  const int xi = static_cast<int>(u), yi = static_cast<int>(v);
  const float fx = u - xi, fy = v - yi;
  const int x0 = xi & mask, x1 = (xi + 1) & mask, y0 = yi & mask, y1 = (yi + 1) & mask;
  const float* r0 = texture_.ptr<float>(y0);
  const float* r1 = texture_.ptr<float>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

void Renderer::RenderBackground(const RayMap& rays, const Eigen::Isometry3d& base_from_camera,
                                cv::Mat* radiance) const {
  const int w = rays.width(), h = rays.height();
  radiance->create(h, w, CV_32F);
  const Eigen::Matrix3f R = base_from_camera.linear().cast<float>();
  const Eigen::Vector3d c = base_from_camera.translation();
  for (int y = 0; y < h; ++y) {
    float* row = radiance->ptr<float>(y);
    for (int x = 0; x < w; ++x) row[x] = rays.Imaged(x, y) ? Background(c, R * rays.Pixel(x, y)) : 0.0f;
  }
}

// Longer than most: the background, each capsule and the tip write one
// radiance image through one depth buffer, and the capsules' drawing (a
// lambda) shares the per-row spans; kept together so that the depth test
// is in one place.
void Renderer::Render(const Scene& scene, const RayMap& rays, const Eigen::Isometry3d& base_from_camera,
                      cv::Mat* image, int tip_samples, BackgroundCache* cache) const {
  const int w = rays.width(), h = rays.height();
  const double* k = rays.intrinsics();
  const model::CameraModel m = rays.model();
  cv::Mat radiance;
  std::vector<float> depth(static_cast<size_t>(w) * h, kInf);
  const Eigen::Isometry3d camera_from_base = base_from_camera.inverse();
  if (!scene.draw_background) {
    radiance = cv::Mat(h, w, CV_32F, cv::Scalar(0.0f));
  } else if (cache) {
    // The background depends on the camera pose only: reuse it while the head is still.
    if (cache->image.empty() || !cache->pose.isApprox(base_from_camera, 1e-12)) {
      RenderBackground(rays, base_from_camera, &cache->image);
      cache->pose = base_from_camera;
    }
    cache->image.copyTo(radiance);
  } else {
    RenderBackground(rays, base_from_camera, &radiance);
  }
  // The scene is intersected in the camera frame, where the rays are.
  const Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  const Eigen::Vector3f light = Eigen::Vector3f(0.4f, 0.6f, 0.7f).normalized();
  std::vector<int> span_lo(h), span_hi(h);
  auto draw = [&](const Eigen::Vector3d& a_base, const Eigen::Vector3d& b_base, double radius,
                  float albedo) {
    const Eigen::Vector3d pa = camera_from_base * a_base, pb = camera_from_base * b_base;
    // The pixels to test: per row, the span covered by balls along the segment
    // (a distorted segment is a curve), so a slanted capsule costs its area,
    // not its bounding box.
    std::fill(span_lo.begin(), span_lo.end(), w);
    std::fill(span_hi.begin(), span_hi.end(), -1);
    const double length = (pb - pa).norm();
    const int steps = std::max(2, static_cast<int>(std::ceil(length / radius)));
    bool any = false;
    int y_lo = h, y_hi = -1;
    for (int i = 0; i <= steps; ++i) {
      cv::Rect b;
      if (!BallBox(m, k, pa + (pb - pa) * (static_cast<double>(i) / steps), radius, w, h, &b)) continue;
      any = true;
      for (int y = b.y; y < b.y + b.height; ++y) {
        span_lo[y] = std::min(span_lo[y], b.x);
        span_hi[y] = std::max(span_hi[y], b.x + b.width - 1);
      }
      y_lo = std::min(y_lo, b.y);
      y_hi = std::max(y_hi, b.y + b.height - 1);
    }
    if (!any) return;
    const Eigen::Vector3f a = pa.cast<float>(), b = pb.cast<float>();
    for (int y = y_lo; y <= y_hi; ++y) {
      float* row = radiance.ptr<float>(y);
      for (int x = span_lo[y]; x <= span_hi[y]; ++x) {
        Eigen::Vector3f n;
        const float t = HitCapsule(origin, rays.Pixel(x, y), a, b, static_cast<float>(radius), &n);
        float& z = depth[static_cast<size_t>(y) * w + x];
        if (t < z) {
          z = t;
          row[x] = albedo * (0.25f + 0.75f * std::max(0.0f, n.dot(light)));
        }
      }
    }
  };
  for (const Capsule& cap : scene.capsules) draw(cap.a, cap.b, cap.radius, cap.albedo);
  if (scene.distractor)
    draw(scene.distractor_centre, scene.distractor_centre, scene.distractor_radius, 0.9f);

  // The tip: an evenly bright (emissive) sphere, its coverage of each pixel
  // measured on an n×n grid of sub-pixel rays, hidden where a nearer surface is.
  cv::Rect box;
  const Eigen::Vector3d tip = camera_from_base * scene.tip;
  if (scene.draw_tip && BallBox(m, k, tip, scene.tip_radius, w, h, &box)) {
    const Eigen::Vector3f centre = tip.cast<float>();
    const float r = static_cast<float>(scene.tip_radius);
    const int n = std::max(1, tip_samples);
    for (int y = box.y; y < box.y + box.height; ++y) {
      float* row = radiance.ptr<float>(y);
      for (int x = box.x; x < box.x + box.width; ++x) {
        const float z = depth[static_cast<size_t>(y) * w + x];
        int covered = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const Eigen::Vector3f d = rays.At(x - 0.5f + (i + 0.5f) / n, y - 0.5f + (j + 0.5f) / n);
            covered += HitSphere(origin, d, centre, r) < z;
          }
        const float coverage = static_cast<float>(covered) / (n * n);
        row[x] = coverage * 1.0f + (1.0f - coverage) * row[x];
      }
    }
  }
  // What the lens does not image is black, whatever was drawn there.
  for (int y = 0; y < h; ++y) {
    float* row = radiance.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      if (!rays.Imaged(x, y)) row[x] = 0.0f;
  }
  radiance.convertTo(*image, CV_8U, 255.0 * scene.gain);
}

bool Renderer::TipOccluded(const Scene& scene, const Eigen::Isometry3d& base_from_camera) {
  model::ArmBody body;
  body.capsules = scene.capsules;
  body.tip = scene.tip;
  body.tip_radius = scene.tip_radius;
  std::vector<model::Ball> balls;
  if (scene.distractor) balls.push_back({scene.distractor_centre, scene.distractor_radius});
  return model::TipHidden(body, base_from_camera.translation(), balls);
}

}  // namespace autocal::sim
