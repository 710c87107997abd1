// The checkerboard, rendered ("same camera, same noise"): the board of
// bench/board.h drawn through a config's true cameras (the default
// experiment's, or samples/fisheye_head.yaml's 185° fisheyes) as the
// recordings are drawn (each pixel's coverage on an 8×8 grid of rays
// through the lens's exact inverse, black outside a fisheye's image circle,
// the recording's sensor noise, 8 bits, written and read back through the
// same video codec), its corners found by OpenCV (findChessboardCorners,
// cornerSubPix) and calibrated by calibrateCamera, or for an equidistant
// fisheye cv::fisheye::calibrate. Each draw takes 20 new views (bench/
// board.h's) and new noise. Per intrinsic: the mean error and RMS error
// against the truth, the std over the draws, OpenCV's reported std (median;
// cv::fisheye reports none), and the board's std over its corners' error
// RMS — the figure bench/rendered_mc.sh scales by a σ̂.
//
// Usage: autocal_bench_board [DRAWS=40] [CONFIG=samples/default.yaml] [FRAMES=1] [OUT_PREFIX]
//   FRAMES: frames per view, averaged (to 8 bits) before the corners are
//   found: a board held still as a settled tip is (15 frames in a 0.5 s
//   dwell at 30 fps); calibration tools take one.
//   with OUT_PREFIX, one line per draw and intrinsic in OUT_PREFIX.txt:
//   "board_draw <draw> <camera>.<intrinsic> <error>".
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench/board.h"
#include "bench/experiment.h"

namespace {

using namespace autocal;

constexpr int kSub = 8;  // rays per pixel and axis, as the renderer's tip

// Each sub-pixel ray of the camera, row by row, in OpenCV's frame (z
// forward), through the model's exact inverse as the recordings are drawn
// (model/camera.h; OpenCV's frame is autocal's with y and z turned): zero
// where the lens images nothing (a pixel outside a fisheye's image circle).
std::vector<cv::Vec3f> Rays(const bench::BoardCamera& c) {
  std::vector<cv::Vec3f> rays;
  rays.reserve(static_cast<size_t>(c.size.area()) * kSub * kSub);
  double worst = 0;
  size_t imaged = 0;
  for (int y = 0; y < c.size.height; ++y)
    for (int j = 0; j < kSub; ++j)
      for (int x = 0; x < c.size.width; ++x)
        for (int i = 0; i < kSub; ++i) {
          const double u = x - 0.5 + (i + 0.5) / kSub, v = y - 0.5 + (j + 0.5) / kSub;
          Eigen::Vector3d ray;
          // A pixel is imaged or not as a whole, as the renderer has it (sim/render.cc).
          if (!c.layout.InImage(x, y) || !model::Unproject(c.layout.model, c.k.data(), u, v, &ray)) {
            rays.emplace_back(0.0f, 0.0f, 0.0f);
            continue;
          }
          rays.emplace_back(static_cast<float>(ray.x()), static_cast<float>(-ray.y()), static_cast<float>(-ray.z()));
          // How exactly they go back to their pixels (every 97th).
          if (++imaged % 97 == 0) {
            Eigen::Vector2d back;
            if (model::Project(c.layout.model, c.k.data(), ray, &back))
              worst = std::max(worst, std::hypot(back.x() - u, back.y() - v));
          }
        }
  std::printf("  rays: %zu (%zu imaged), reprojected within %.2g px\n", rays.size(), imaged, worst);
  return rays;
}

// The board's radiance where a ray (OpenCV's camera frame) meets its plane:
// squares of 30 mm, black and white, the 9×6 inner corners of
// bench::BoardCorners; a white margin of one square round them; a grey room
// beyond; black where the lens images nothing (a zero ray).
float Radiance(const cv::Matx33d& R, const cv::Vec3d& t, const cv::Vec3f& ray) {
  if (ray[0] == 0 && ray[1] == 0 && ray[2] == 0) return 0.0f;
  const cv::Vec3d d(ray[0], ray[1], ray[2]), n(R(0, 2), R(1, 2), R(2, 2));
  const double along = n.dot(d);
  if (!(std::abs(along) > 1e-12)) return 0.35f;
  const double lambda = n.dot(t) / along;
  if (!(lambda > 0)) return 0.35f;
  const cv::Vec3d p = R.t() * (lambda * d - t);  // on the board
  const double bx = p[0] + 0.15, by = p[1] + 0.105;  // from the squares' corner
  if (bx < -0.03 || by < -0.03 || bx > 0.33 || by > 0.24) return 0.35f;
  if (bx < 0 || by < 0 || bx > 0.30 || by > 0.21) return 0.85f;
  const int parity = static_cast<int>(std::floor(bx / 0.03)) + static_cast<int>(std::floor(by / 0.03));
  return parity % 2 ? 0.85f : 0.08f;
}

cv::Mat Render(const bench::BoardCamera& c, const std::vector<cv::Vec3f>& rays, const bench::BoardView& view,
               double sensor_noise, std::uint64_t seed) {
  cv::Matx33d R;
  cv::Rodrigues(view.rvec, R);
  cv::Mat image(c.size, CV_32F);
  const size_t row = static_cast<size_t>(c.size.width) * kSub;
  cv::parallel_for_(cv::Range(0, c.size.height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y)
      for (int x = 0; x < c.size.width; ++x) {
        double sum = 0;
        for (int j = 0; j < kSub; ++j)
          for (int i = 0; i < kSub; ++i) sum += Radiance(R, view.tvec, rays[(y * kSub + j) * row + x * kSub + i]);
        image.at<float>(y, x) = static_cast<float>(255.0 * sum / (kSub * kSub));
      }
  });
  cv::Mat noise(c.size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, sensor_noise);
  cv::Mat out, sum = image + noise;
  sum.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

// The frames written and read back through the recording's codec.
std::vector<cv::Mat> ThroughCodec(const std::vector<cv::Mat>& frames, const std::string& codec,
                                  const std::string& path) {
  const int fourcc = codec == "FFV1" ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                                     : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  {
    cv::VideoWriter writer(path, fourcc, 30, frames[0].size(), false);
    if (!writer.isOpened()) return {};
    for (const cv::Mat& f : frames) writer << f;
  }
  cv::VideoCapture reader(path);
  std::vector<cv::Mat> back;
  cv::Mat f, grey;
  while (reader.read(f)) {
    if (f.channels() == 3) cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
    else grey = f.clone();
    back.push_back(grey.clone());
  }
  std::filesystem::remove(path);
  return back;
}

}  // namespace

// Longer than most: a benchmark's script, its measurements one after
// another, each printing its lines; nothing else calls its parts.
int main(int argc, char** argv) {
  const int draws = argc > 1 ? std::atoi(argv[1]) : 40;
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(argc, argv, 2, "default.yaml", &e)) return 2;
  const int per_view = argc > 3 ? std::max(1, std::atoi(argv[3])) : 1;
  const std::string prefix = argc > 4 ? argv[4] : "";
  const sim::RecordingOptions& rec = e.simulation()->recording;
  const model::Rig& truth = e.simulation()->truth;
  std::ofstream per_draw;
  if (!prefix.empty()) per_draw.open(prefix + ".txt");
  const auto t0 = std::chrono::steady_clock::now();
  std::printf("the board rendered through %s's true cameras: sensor noise %.2f grey levels, codec %s, %d draws of 20 "
              "views, %d frame(s) a view\n",
              e.name.c_str(), rec.sensor_noise, rec.codec.c_str(), draws, per_view);
  for (const char* cam : {"left", "right"}) {
    const bench::BoardCamera c = bench::BoardCameraOf(truth, cam);
    if (!bench::BoardTakes(c.layout)) {
      std::fprintf(stderr, "the %s camera is %s; the board bench takes pinhole_opencv and equidistant cameras\n", cam,
                   model::CameraModelNames()(c.layout.model));
      return 2;
    }
    const std::vector<cv::Vec3f> rays = Rays(c);
    const double truth_values[] = {c.K(0, 0), c.K(1, 1) / c.K(0, 0), -c.K(0, 2), -c.K(1, 2), c.dist.at<double>(0),
                                   c.dist.at<double>(1)};
    std::vector<std::vector<double>> errors(6), reported(6);
    std::vector<double> corner_error2;
    int failed_views = 0;
    for (int d = 0; d < draws; ++d) {
      std::mt19937_64 rng(1000 + d);
      const std::vector<bench::BoardView> views = bench::BoardViews(c, rng);
      std::vector<cv::Mat> frames;
      for (size_t v = 0; v < views.size(); ++v)
        for (int k = 0; k < per_view; ++k) frames.push_back(Render(c, rays, views[v], rec.sensor_noise, rng()));
      const std::vector<cv::Mat> decoded = ThroughCodec(
          frames, rec.codec,
          (std::filesystem::temp_directory_path() / ("autocal_board_" + std::to_string(::getpid()) + ".avi")).string());
      if (decoded.size() != frames.size()) {
        std::fprintf(stderr, "the %s codec did not write and read back %zu frames\n", rec.codec.c_str(), frames.size());
        return 1;
      }
      // A view held still for several frames: their mean, as a settled tip's
      // detections are taken together.
      std::vector<cv::Mat> seen;
      for (size_t v = 0; v < views.size(); ++v) {
        cv::Mat mean = cv::Mat::zeros(c.size, CV_32F), f;
        for (int k = 0; k < per_view; ++k) {
          decoded[v * per_view + k].convertTo(f, CV_32F);
          mean += f;
        }
        mean.convertTo(f, CV_8U, 1.0 / per_view);
        seen.push_back(per_view == 1 ? decoded[v * per_view] : f);
      }
      std::vector<std::vector<cv::Point2f>> found;
      for (size_t v = 0; v < seen.size(); ++v) {
        std::vector<cv::Point2f> corners;
        if (!cv::findChessboardCorners(seen[v], cv::Size(9, 6), corners,
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
          ++failed_views;
          continue;
        }
        cv::cornerSubPix(seen[v], corners, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
        for (size_t k = 0; k < corners.size(); ++k) {
          const cv::Point2f diff = corners[k] - views[v].corners[k];
          corner_error2.push_back(0.5 * diff.dot(diff));  // per coordinate
        }
        found.push_back(corners);
      }
      if (found.size() < 10) {
        std::fprintf(stderr, "draw %d: only %zu of 20 views found\n", d, found.size());
        continue;
      }
      std::vector<double> sd;
      const std::vector<double> est = bench::CalibrateOnBoard(found, c, &sd);
      for (int i = 0; i < 6; ++i) {
        errors[i].push_back(est[i] - truth_values[i]);
        reported[i].push_back(sd[i]);
        if (per_draw)
          per_draw << "board_draw " << d + 1 << " " << cam << "." << bench::kBoardIntrinsics[i] << " " << errors[i].back()
                   << "\n";
      }
      std::fprintf(stderr, "\r%s: draw %d of %d", cam, d + 1, draws);
    }
    std::fprintf(stderr, "\n");
    double c2 = 0;
    for (double x : corner_error2) c2 += x;
    const double corner_rms = std::sqrt(c2 / std::max<size_t>(1, corner_error2.size()));
    std::printf("%s camera: %zu corners found (%d views not found); corner error RMS %.4f px per coordinate\n", cam,
                corner_error2.size(), failed_views, corner_rms);
    std::printf("  %-7s %12s %12s %12s %12s %12s %12s\n", "", "truth", "mean error", "RMS error", "std", "OpenCV std",
                "RMS / corner");
    for (int i = 0; i < 6; ++i) {
      double mean = 0, rms = 0, var = 0;
      for (double x : errors[i]) mean += x, rms += x * x;
      const double n = static_cast<double>(errors[i].size());
      mean /= n;
      for (double x : errors[i]) var += (x - mean) * (x - mean);
      std::printf("  %-7s %12.6g %12.4g %12.4g %12.4g %12.4g %12.4g\n", bench::kBoardIntrinsics[i], truth_values[i], mean,
                  std::sqrt(rms / n), std::sqrt(var / (n - 1)), Median(reported[i]), std::sqrt(rms / n) / corner_rms);
    }
  }
  std::printf("%.0f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
