// The checkerboard baseline the benches hold target-free calibration against.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "model/rig.h"

namespace autocal::bench {

inline const char* kBoardIntrinsics[] = {"f", "aspect", "u_off", "v_off", "k1", "k2"};

// A camera's OpenCV intrinsics (K, distortion k1 k2 p1 p2 k3) and image size.
struct BoardCamera {
  cv::Matx33d K;
  cv::Mat dist;
  cv::Size size;
};

inline BoardCamera BoardCameraOf(const model::Rig& rig, const std::string& cam) {
  const Eigen::VectorXd v = rig.params.Values();
  const double* k = v.data() + rig.params.CameraIndex(cam, model::kF);
  const model::CameraLayout& cl = cam == "left" ? rig.layout.left : rig.layout.right;
  BoardCamera c;
  c.size = cv::Size(cl.width, cl.height);
  c.K = cv::Matx33d(k[model::kF], 0, -k[model::kUOff], 0, k[model::kF] * k[model::kAspect], -k[model::kVOff], 0, 0, 1);
  c.dist = (cv::Mat_<double>(1, 5) << k[model::kK1], k[model::kK2], k[model::kP1], k[model::kP2], k[model::kK3]);
  return c;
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
// middle 70 % of the image and every corner at least 10 px inside it.
inline std::vector<BoardView> BoardViews(const BoardCamera& c, std::mt19937_64& rng) {
  const std::vector<cv::Point3f> board = BoardCorners();
  std::uniform_real_distribution<double> u(-1, 1), d(0.45, 0.8);
  std::vector<BoardView> views;
  while (views.size() < 20) {
    BoardView view;
    view.rvec = cv::Vec3d(0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng));
    const double z = d(rng);
    const double px = 0.35 * c.size.width * u(rng), py = 0.35 * c.size.height * u(rng);
    view.tvec = cv::Vec3d(px * z / c.K(0, 0), py * z / c.K(1, 1), z);
    cv::projectPoints(board, view.rvec, view.tvec, c.K, c.dist, view.corners);
    bool inside = true;
    for (const auto& p : view.corners)
      inside = inside && p.x > 10 && p.y > 10 && p.x < c.size.width - 10 && p.y < c.size.height - 10;
    if (inside) views.push_back(view);
  }
  return views;
}

// OpenCV's calibrateCamera on a board's views (radial k1, k2; no tangential
// terms, no k3), in the order of kBoardIntrinsics; `std_out`, if given,
// receives OpenCV's own std of each.
inline std::vector<double> CalibrateOnBoard(const std::vector<std::vector<cv::Point2f>>& images, const cv::Size& size,
                                            std::vector<double>* std_out = nullptr) {
  const std::vector<std::vector<cv::Point3f>> objects(images.size(), BoardCorners());
  cv::Mat K, dist, deviations, extrinsic_deviations, per_view;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(objects, images, size, K, dist, rv, tv, deviations, extrinsic_deviations, per_view,
                      cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3);
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
  if (std_out) {
    // deviations: fx, fy, cx, cy, k1, k2, …; aspect = fy/fx to first order.
    const double sfx = deviations.at<double>(0), sfy = deviations.at<double>(1);
    *std_out = {sfx, std::hypot(sfy / fx, fy * sfx / (fx * fx)), deviations.at<double>(2), deviations.at<double>(3),
                deviations.at<double>(4), deviations.at<double>(5)};
  }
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
    const std::vector<double> values = CalibrateOnBoard(noisy, c.size);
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
