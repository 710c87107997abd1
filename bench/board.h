// The checkerboard baseline the benches hold target-free calibration against.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "model/camera.h"

#include "model/rig.h"

namespace autocal::bench {

inline const char* kBoardIntrinsics[] = {"f", "aspect", "u_off", "v_off", "k1", "k2"};

// A camera's OpenCV intrinsics (K, and the distortion vector of its model's
// OpenCV function: k1 k2 p1 p2 k3 for the pinhole, cv::fisheye's k1–k4 for
// the equidistant fisheye), its layout (model, image size and circle) and
// its intrinsics in autocal's order.
struct BoardCamera {
  cv::Matx33d K;
  cv::Mat dist;
  cv::Size size;
  model::CameraLayout layout;
  std::vector<double> k;
  bool Fisheye() const { return layout.model == model::CameraModel::kEquidistant; }
};

// The board benches take the pinhole and the equidistant fisheye (OpenCV's
// calibrateCamera and cv::fisheye::calibrate, radial k1 k2 free in both).
inline bool BoardTakes(const model::CameraLayout& layout) {
  return layout.model == model::CameraModel::kPinholeOpenCv || layout.model == model::CameraModel::kEquidistant;
}

inline BoardCamera BoardCameraOf(const model::Rig& rig, const std::string& cam) {
  const Eigen::VectorXd v = rig.params.Values();
  BoardCamera c;
  c.layout = rig.layout.CameraOf(cam);
  const double* k = v.data() + rig.params.CameraIndex(cam, model::kF);
  c.k.assign(k, k + model::NumCameraParameters(c.layout.model));
  c.size = cv::Size(c.layout.width, c.layout.height);
  c.K = cv::Matx33d(k[model::kF], 0, -k[model::kUOff], 0, k[model::kF] * k[model::kAspect], -k[model::kVOff], 0, 0, 1);
  const std::vector<double> d = model::OpenCvDistortion(c.layout.model, k);
  c.dist = cv::Mat(d, true).reshape(1, 1);
  return c;
}

// The images of `points` (the board's frame) with the board at rvec, tvec in
// the camera (OpenCV's frame), through the camera's model's OpenCV function.
inline void ProjectBoard(const BoardCamera& c, const std::vector<cv::Point3f>& points, const cv::Vec3d& rvec,
                         const cv::Vec3d& tvec, std::vector<cv::Point2f>* images) {
  if (c.Fisheye()) {
    cv::fisheye::projectPoints(points, *images, rvec, tvec, c.K, c.dist);
  } else {
    cv::projectPoints(points, rvec, tvec, c.K, c.dist, *images);
  }
}

// The board: 9×6 inner corners of 30 mm squares, in its own plane z = 0.
inline std::vector<cv::Point3f> BoardCorners() {
  std::vector<cv::Point3f> board;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x) board.emplace_back(0.03f * (x - 4), 0.03f * (y - 2.5f), 0.0f);
  return board;
}

struct BoardView {
  cv::Vec3d rvec, tvec;             // board in the camera (OpenCV's frame)
  std::vector<cv::Point2f> corners;  // their exact images
};

// 20 views of the board at 0.45–0.8 m, tilted up to 35°, its centre in the
// middle 70 % of the image and every corner at least 10 px inside it (and
// inside a fisheye's image circle). Through a fisheye the board is nearer,
// by f/600 px: its squares image as large at the centre as they do through
// the pinhole of f ≈ 600 px (22–40 px), as one holds a board close to a
// fisheye; at 0.45–0.8 m its 9-px squares lose their corners.
inline std::vector<BoardView> BoardViews(const BoardCamera& c, std::mt19937_64& rng) {
  const std::vector<cv::Point3f> board = BoardCorners();
  const double near = c.Fisheye() ? c.K(0, 0) / 600 : 1.0;
  std::uniform_real_distribution<double> u(-1, 1), d(0.45 * near, 0.8 * near);
  std::vector<BoardView> views;
  while (views.size() < 20) {
    BoardView view;
    view.rvec = cv::Vec3d(0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng));
    const double z = d(rng);
    const double px = 0.35 * c.size.width * u(rng), py = 0.35 * c.size.height * u(rng);
    view.tvec = cv::Vec3d(px * z / c.K(0, 0), py * z / c.K(1, 1), z);
    ProjectBoard(c, board, view.rvec, view.tvec, &view.corners);
    bool inside = true;
    for (const auto& p : view.corners) inside = inside && c.layout.InImage(p.x, p.y, 10);
    if (inside) views.push_back(view);
  }
  return views;
}

// OpenCV's calibration of a camera from a board's views, in the order of
// kBoardIntrinsics: calibrateCamera for the pinhole (radial k1, k2; no
// tangential terms, no k3), cv::fisheye::calibrate for the equidistant
// fisheye (k1, k2; k3, k4 fixed at 0, no skew). `std_out`, if given,
// receives OpenCV's own std of each (NaN from cv::fisheye, which gives none).
inline std::vector<double> CalibrateOnBoard(const std::vector<std::vector<cv::Point2f>>& images, const BoardCamera& c,
                                            std::vector<double>* std_out = nullptr) {
  const std::vector<std::vector<cv::Point3f>> objects(images.size(), BoardCorners());
  cv::Mat K, dist;
  std::vector<cv::Mat> rv, tv;
  if (c.Fisheye()) {
    cv::fisheye::calibrate(objects, images, c.size, K, dist, rv, tv,
                           cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW |
                               cv::fisheye::CALIB_FIX_K3 | cv::fisheye::CALIB_FIX_K4,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
    if (std_out) std_out->assign(6, NAN);
  } else {
    cv::Mat deviations, extrinsic_deviations, per_view;
    cv::calibrateCamera(objects, images, c.size, K, dist, rv, tv, deviations, extrinsic_deviations, per_view,
                        cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3);
    if (std_out) {
      // deviations: fx, fy, cx, cy, k1, k2, …; aspect = fy/fx to first order.
      const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
      const double sfx = deviations.at<double>(0), sfy = deviations.at<double>(1);
      *std_out = {sfx, std::hypot(sfy / fx, fy * sfx / (fx * fx)), deviations.at<double>(2), deviations.at<double>(3),
                  deviations.at<double>(4), deviations.at<double>(5)};
    }
  }
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
  return {fx, fy / fx, -K.at<double>(0, 2), -K.at<double>(1, 2), dist.at<double>(0), dist.at<double>(1)};
}

// The empirical std of OpenCV's calibrateCamera for a camera with the given
// intrinsics: the board in 20 fixed views (BoardViews), `draws` noise draws
// of σ px on its corners. In the order of kBoardIntrinsics.
inline std::vector<double> BoardStd(const model::Rig& rig, const std::string& cam, int draws, double sigma) {
  const BoardCamera c = BoardCameraOf(rig, cam);
  std::mt19937_64 rng(11);
  const std::vector<BoardView> fixed = BoardViews(c, rng);
  std::vector<std::vector<cv::Point2f>> views;
  for (const BoardView& v : fixed) views.push_back(v.corners);
  std::normal_distribution<double> noise(0, sigma);
  std::vector<std::vector<double>> estimates(6);
  for (int t = 0; t < draws; ++t) {
    std::vector<std::vector<cv::Point2f>> noisy = views;
    for (auto& view : noisy)
      for (auto& p : view) p += cv::Point2f(static_cast<float>(noise(rng)), static_cast<float>(noise(rng)));
    const std::vector<double> values = CalibrateOnBoard(noisy, c);
    for (int i = 0; i < 6; ++i) estimates[i].push_back(values[i]);
  }
  std::vector<double> out;
  for (const auto& e : estimates) {
    double mean = 0, var = 0;
    for (double x : e) mean += x;
    mean /= e.size();
    for (double x : e) var += (x - mean) * (x - mean);
    out.push_back(std::sqrt(var / (e.size() - 1)));
  }
  return out;
}

}  // namespace autocal::bench
