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

// The empirical std of OpenCV's calibrateCamera for a camera with the given
// intrinsics: a 9×6 board of 30 mm squares in 20 fixed views at 0.45–0.8 m,
// tilted up to 35°, wholly inside the image; `draws` noise draws of σ px.
// In the order of kBoardIntrinsics.
inline std::vector<double> BoardStd(const model::Rig& rig, const std::string& cam, int draws, double sigma) {
  const double* k = nullptr;
  const Eigen::VectorXd v = rig.params.Values();
  k = v.data() + rig.params.CameraIndex(cam, model::kF);
  const model::CameraLayout& cl = cam == "left" ? rig.layout.left : rig.layout.right;
  const cv::Size size(cl.width, cl.height);
  const cv::Matx33d K(k[model::kF], 0, -k[model::kUOff], 0, k[model::kF] * k[model::kAspect], -k[model::kVOff], 0, 0,
                      1);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << k[model::kK1], k[model::kK2], k[model::kP1], k[model::kP2],
                        k[model::kK3]);
  std::vector<cv::Point3f> board;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x) board.emplace_back(0.03f * (x - 4), 0.03f * (y - 2.5f), 0.0f);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1), d(0.45, 0.8);
  std::vector<std::vector<cv::Point2f>> views;
  std::vector<std::vector<cv::Point3f>> objects;
  while (views.size() < 20) {
    const cv::Vec3d rvec(0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng));
    const double z = d(rng);
    // The board's centre somewhere in the middle 70 % of the image.
    const double px = 0.35 * size.width * u(rng), py = 0.35 * size.height * u(rng);
    const cv::Vec3d tvec(px * z / K(0, 0), py * z / K(1, 1), z);
    std::vector<cv::Point2f> image;
    cv::projectPoints(board, rvec, tvec, K, dist, image);
    bool inside = true;
    for (const auto& p : image) inside = inside && p.x > 10 && p.y > 10 && p.x < size.width - 10 && p.y < size.height - 10;
    if (!inside) continue;
    views.push_back(image);
    objects.push_back(board);
  }
  std::normal_distribution<double> noise(0, sigma);
  std::vector<std::vector<double>> estimates(6);
  for (int t = 0; t < draws; ++t) {
    std::vector<std::vector<cv::Point2f>> noisy = views;
    for (auto& view : noisy)
      for (auto& p : view) p += cv::Point2f(static_cast<float>(noise(rng)), static_cast<float>(noise(rng)));
    cv::Mat Kest, dest;
    std::vector<cv::Mat> rv, tv;
    cv::calibrateCamera(objects, noisy, size, Kest, dest, rv, tv, cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3);
    const double fx = Kest.at<double>(0, 0), fy = Kest.at<double>(1, 1);
    const double values[] = {fx, fy / fx, -Kest.at<double>(0, 2), -Kest.at<double>(1, 2), dest.at<double>(0),
                             dest.at<double>(1)};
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
