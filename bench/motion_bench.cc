// Samples from every frame, at the samples level: settled frames only
// against settled + moving frames along the same recording's path, and the
// clock offset between the joint log and the cameras as a parameter.
//
// The samples come from sim/motion.h: 30 fps frames along the path a
// recording of the config's configurations takes (its fps, dwell, speeds,
// 200 Hz joint log with encoder noise and quantisation), σ = 0.05 px per
// coordinate for a still tip in one frame (as the board's corners), growing
// with the blur over a 4 ms exposure; streaks over 8 px are dropped.
//
//   design   for the default rig (60 planned configurations) and 60 random
//            ones within stereo_arm6's ranges, the head still for runs of 20:
//            samples (one per settled configuration, one per moving frame), the worst ratio of a left
//            intrinsic's Cramér–Rao std to a 9×6 checkerboard's in 20 views
//            (same camera, same σ, OpenCV's calibrateCamera over 200 draws),
//            and the median predicted 1σ tip uncertainty over the samples;
//   offset   DRAWS noise draws, clock offsets spread over −50 … +50 ms, each
//            calibrated from the truth with both time offsets free and started
//            at 0 (readings interpolated at the frame times): the offsets'
//            error, its empirical std against the predicted one, and over
//            every free parameter the std of (estimate − truth)/predicted std
//            and the largest |mean| of it;
//   bias     a true offset of 10 ms, solved with the offsets fixed at 0 and
//            free: squared Mahalanobis distance of the estimate to the truth
//            and the largest error in std, median over the draws.
//
//   sphere   the tip a ball whose image is its outline, not its centre's
//            projection: a share of that shift added to every sample, and the
//            parameters' mean error over the draws with and without it;
//   outline  a rendered run's settled tips against the centre's projection and
//            the outline's centre (CONFIG: the run's config, RUN_DIR its --out);
//   moves    a rendered run's samples of the moving arm against the ball's
//            true image: the error the frames of a move share, and by image
//            speed the error against sigma, along the pointer, and on its
//            anchor's (the nearest settled sample's) own error; for the
//            frames under 100 px/s, the error by the distance from the
//            anchor's tip (along the motion and across it, speeding up and
//            slowing down) and by the sub-pixel phase (CONFIG, RUN_DIR as for
//            outline, with its plan.csv; SAMPLES another samples CSV of it;
//            PER_SAMPLE a CSV to write each moving sample's error to: camera,
//            move, t, image speed, distance from its anchor's tip, du, dv,
//            sigma);
//   need     the Cramér–Rao worst intrinsic over the board's, settled-only
//            and with the moving frames' independent noise at 1–6 times
//            Design's: what the moving frames must reach for the board;
//   ball     one ball rendered alone: its image's centroid against both, with
//            the camera's distortion and without;
//   drift    the clocks' drift rates free with their offsets: recovered over
//            DRAWS draws (default 100), and a 50 ppm drift held at 0 against
//            free.
//
// Usage: autocal_bench_motion [DRAWS=400] | time | board | sphere [DRAWS=40] [SHARE=0.4]
//        | outline CONFIG RUN_DIR [SAMPLES] | moves CONFIG RUN_DIR [SAMPLES [PER_SAMPLE]] | ball | need
//        | drift [DRAWS=100]
//   For a draw of bench/rendered_mc.sh: CONFIG DRAW/config.yaml, RUN_DIR DRAW,
//   SAMPLES DRAW/motion/samples.csv (or settled/).
//   time: only the solve at about 10⁵ timed samples against the same untimed.
//   board: only the checkerboard's std of each intrinsic of the default
//   rig's two cameras, per px of corner noise (σ 0.05 px, scaled), one line
//   "board <camera>.<intrinsic> <std>" each, for bench/rendered_mc.sh.
// DRAWS=400  (400: the spread of 54 empirical stds
// is then ±0.085 at 2.4σ, inside the 0.85–1.15 a correct covariance must meet)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench/board.h"
#include "bench/experiment.h"
#include "bench/motion_rendered.h"
#include "config/samples_csv.h"
#include "model/camera.h"
#include "model/loop.h"
#include "sim/motion.h"
#include "sim/render.h"
#include "solver/calibration.h"

namespace {

using namespace autocal;

constexpr double kSigma = 0.05;

// The truth on a timed layout, both offsets free and at `offset`.
struct Case {
  std::string name;
  model::Rig truth;
  std::vector<Eigen::VectorXd> configurations;
  sim::RecordingOptions recording;
  solver::CalibrationOptions calibration;
};

bool LoadCase(const char* config, int max_configurations, Case* c) {
  config::Experiment e;
  char* argv[] = {nullptr};
  if (!bench::LoadSimulatedExperiment(0, argv, 1, config, &e)) return false;
  c->name = config;
  c->truth = e.simulation()->truth;
  c->configurations = e.simulation()->configurations;
  if (static_cast<int>(c->configurations.size()) > max_configurations) c->configurations.resize(max_configurations);
  c->recording = e.simulation()->recording;
  c->calibration = e.calibration;
  c->calibration.reject_outliers = false;
  return true;
}

void Design(const Case& c) {
  const std::vector<double> board = bench::BoardStd(c.truth, "left", 200, kSigma);
  for (bool moving : {false, true}) {
    sim::MotionSampleOptions o;
    o.noise = kSigma;
    o.moving = moving;
    o.assumed_offset = c.recording.clock_offset;
    const model::Rig truth = model::WithTimeOffsets(c.truth, c.recording.clock_offset, moving);
    const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, c.configurations, c.recording, o);
    std::vector<double> sig;
    for (const auto& s : set.samples) sig.push_back(s.sigma);
    const double ref = Median(sig);
    const Eigen::MatrixXd cov = bench::CramerRaoCovariance(truth, set.samples, ref);
    const std::vector<int> free = truth.params.FreeIndices();
    double worst = 0;
    std::string worst_name;
    for (int i = 0; i < 6; ++i) {
      const int index = truth.params.Find(std::string("left.") + bench::kBoardIntrinsics[i]);
      const auto it = std::find(free.begin(), free.end(), index);
      if (it == free.end()) continue;
      const double ratio = std::sqrt(cov(it - free.begin(), it - free.begin())) / board[i];
      if (!(ratio <= worst)) worst = ratio, worst_name = bench::kBoardIntrinsics[i];  // NaN wins: unidentifiable
    }
    // The predicted tip σ, from a calibration at the truth.
    const solver::CalibrationResult r = solver::Calibrate(truth, set.samples, c.calibration);
    std::printf("%-18s %-16s %5d frames %5d samples (%4d moving, %4d settled; %4d blurred, %4d head moving)  "
                "worst intrinsic/board %6.2f (%s)  tip σ median %.3f mm  σ̂ %.3f  %s\n",
                c.name.c_str(), moving ? "settled + motion" : "settled only", set.frames,
                static_cast<int>(set.samples.size()), set.moving, set.settled, set.blurred, set.head_moving, worst,
                worst_name.c_str(), r.tip_uncertainty.median * 1000, r.sigma / ref * kSigma,
                r.IsSolutionUsable() ? "" : r.message.c_str());
  }
}

// What the moving frames must reach for the board: the
// Cramér–Rao std of every intrinsic of both cameras over a 20-view board's
// at the same noise, the settled samples at σ and each moving frame at
// `factor` times its σ of Design (hypot(σ, blur_noise · blur)), independent
// from frame to frame. The ratio depends on the factor only: the rendered
// recordings' settled σ̂ (about 0.021 px) is the board's there too.
int Need(const Case& c) {
  std::vector<double> board[2];
  for (int cam = 0; cam < 2; ++cam) board[cam] = bench::BoardStd(c.truth, cam ? "right" : "left", 200, kSigma);
  sim::MotionSampleOptions o;
  o.noise = kSigma;
  o.assumed_offset = c.recording.clock_offset;
  const model::Rig truth = model::WithTimeOffsets(c.truth, c.recording.clock_offset, true);
  const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, c.configurations, c.recording, o);
  const std::vector<int> free = truth.params.FreeIndices();
  std::printf("%s: %d settled samples at σ, %d moving frames; worst intrinsic std over the board's at σ, by the "
              "moving frames' σ over Design's (independent noise):\n",
              c.name.c_str(), set.settled, set.moving);
  for (double factor : {0.0, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0}) {
    std::vector<model::Sample> samples;
    for (model::Sample s : set.samples) {
      if (s.move >= 0) {
        if (factor == 0) continue;  // settled only
        s.sigma *= factor;
      }
      s.weight = kSigma / s.sigma;  // residuals in units of σ: the covariance below is absolute
      samples.push_back(s);
    }
    const Eigen::MatrixXd cov = bench::CramerRaoCovariance(truth, samples, kSigma);
    double worst = 0;
    std::string worst_name;
    for (int cam = 0; cam < 2; ++cam)
      for (int i = 0; i < 6; ++i) {
        const std::string name = std::string(cam ? "right." : "left.") + bench::kBoardIntrinsics[i];
        const auto it = std::find(free.begin(), free.end(), truth.params.Find(name));
        if (it == free.end()) continue;
        const double ratio = std::sqrt(cov(it - free.begin(), it - free.begin())) / board[cam][i];
        if (!(ratio <= worst)) worst = ratio, worst_name = name;
      }
    if (factor == 0) std::printf("  settled only: %.2f (%s)\n", worst, worst_name.c_str());
    else std::printf("  moving frames at %.1f× (a still tip's %.3f px at σ 0.021): %.2f (%s)\n", factor, factor * 0.021,
                     worst, worst_name.c_str());
  }
  return 0;
}

// The tip is a ball of radius r, and a camera sees its outline: an ellipse
// whose centre lies outward of the centre's projection, the normalised
// coordinates scaled by z²/(z² − r²) (z the depth in the camera frame). The
// model predicts the centre's projection. `share` of that shift added to
// every sample (the tracked settled tips of the rendered recordings carry
// 0.27–0.48 of it, the slope of their error on it), and the parameters'
// mean error over `draws` draws against the same draws without it.
int Sphere(const Case& c, int draws, double share) {
  const double radius = c.recording.tip_radius;
  // The model of a point (rig.tip_radius 0), which the shift is added to.
  model::RigLayout point = c.truth.layout;
  point.tip_radius = 0;
  const model::Rig point_truth = model::WithLayout(c.truth, point);
  const model::Rig truth = model::WithTimeOffsets(point_truth, c.recording.clock_offset, true);
  const model::LoopModel loop(truth.layout);
  const Eigen::VectorXd v = truth.params.Values();
  const int kl = truth.params.CameraIndex("left", model::kF), kr = truth.params.CameraIndex("right", model::kF);
  auto outline = [&](const Eigen::Vector3d& p, int k, const Eigen::Vector2d& at) {
    Eigen::Vector2d uv = at;
    model::Camera::Project(v.data() + k, model::OutlineCentre(p, radius), &uv);
    return uv;
  };
  for (bool moving : {false, true}) {
    std::vector<std::vector<double>> z[2];  // without, with the shift: per free parameter, over the draws
    std::vector<std::string> names;
    double shift_sum = 0;
    int shift_count = 0;
    for (int d = 0; d < draws; ++d) {
      sim::MotionSampleOptions o;
      o.noise = kSigma;
      o.moving = moving;
      o.assumed_offset = c.recording.clock_offset;
      o.seed = 7000 + d;
      std::vector<model::Sample> samples = sim::SimulateMotionSamples(truth, c.configurations, c.recording, o).samples;
      for (int with = 0; with < 2; ++with) {
        if (with)
          for (model::Sample& s : samples) {
            const model::Prediction p = loop.PredictSample(v.data(), s);
            const Eigen::Vector2d l = outline(p.tip_in_left, kl, p.uv_left) - p.uv_left,
                                  r = outline(p.tip_in_right, kr, p.uv_right) - p.uv_right;
            s.u_left += share * l.x(), s.v_left += share * l.y(), s.u_right += share * r.x(), s.v_right += share * r.y();
            shift_sum += l.norm() + r.norm(), shift_count += 2;
          }
        const solver::CalibrationResult r =
            solver::Calibrate(model::WithTimeOffsets(point_truth, moving ? 0.0 : c.recording.clock_offset, moving),
                              samples, c.calibration);  // the clocks are not identifiable without motion
        if (!r.IsSolutionUsable()) continue;
        z[with].resize(r.free.size());
        names.resize(r.free.size());
        for (size_t k = 0; k < r.free.size(); ++k) {
          const int i = r.free[k];
          z[with][k].push_back((r.rig.params[i].value - truth.params[i].value) / r.std_dev[i]);
          names[k] = r.rig.params[i].name;
        }
      }
    }
    std::printf("%s, %d draws, ball radius %.1f mm, %.2f of its outline's shift (%.4f px on average) added:\n",
                moving ? "settled + motion" : "settled only", draws, radius * 1e3, share,
                shift_count ? shift_sum / shift_count : 0.0);
    for (int with = 0; with < 2; ++with) {
      double rms = 0, largest = 0;
      std::string largest_name;
      for (size_t k = 0; k < z[with].size(); ++k) {
        double mean = 0;
        for (double x : z[with][k]) mean += x / z[with][k].size();
        rms += mean * mean / z[with].size();
        if (std::abs(mean) > std::abs(largest)) largest = mean, largest_name = names[k];
      }
      std::printf("  %-14s mean error/std RMS over %zu parameters %.2f (%.2f expected unbiased), largest %+.2f (%s);",
                  with ? "with the shift" : "without", z[with].size(), std::sqrt(rms), 1 / std::sqrt(draws), largest,
                  largest_name.c_str());
      for (size_t k = 0; k < z[with].size(); ++k)
        if (names[k] == "head.3.s" || names[k] == "head.0.s" || names[k] == "left.f" || names[k] == "right.f") {
          double mean = 0;
          for (double x : z[with][k]) mean += x / z[with][k].size();
          std::printf(" %s %+.2f", names[k].c_str(), mean);
        }
      std::printf("\n");
    }
  }
  return 0;
}

// One ball rendered alone (sim/render.h, 16×16 rays a pixel, no background)
// in front of the default rig's left camera, with its distortion and
// without: the image's intensity centroid against the centre's projection
// and the outline's centre, at depths 0.3–1 m, x/z 0.26 and 0.48 (y/z 0.3 of that).
int Ball(const Case& c) {
  const Eigen::VectorXd v = c.truth.params.Values();
  const int kl = c.truth.params.CameraIndex("left", model::kF);
  const double radius = c.recording.tip_radius;
  sim::Renderer renderer{sim::BackgroundOptions{}};
  for (bool distorted : {true, false}) {
    std::vector<double> k(v.data() + kl, v.data() + kl + model::kNumCameraParams);
    if (!distorted) std::fill(k.begin() + model::kK1, k.end(), 0.0);
    const sim::RayMap rays(k.data(), 640, 480);
    if (distorted)
      std::printf("the left camera, distorted (k1 %.3f, k2 %.3f), a ball of radius %.1f mm:\n", k[model::kK1],
                  k[model::kK2], radius * 1e3);
    else
      std::printf("the same without distortion:\n");
    for (double depth : {0.3, 0.6, 1.0})
      for (double angle : {0.25, 0.45}) {
        sim::Scene scene;
        scene.draw_background = false;
        scene.tip_radius = radius;
        scene.tip = Eigen::Vector3d(depth * std::tan(angle), 0.3 * depth * std::tan(angle), -depth);
        cv::Mat image;
        renderer.Render(scene, rays, Eigen::Isometry3d::Identity(), &image, 16);
        double sw = 0, su = 0, sv = 0;
        for (int y = 0; y < image.rows; ++y)
          for (int x = 0; x < image.cols; ++x) {
            const double w = image.at<uchar>(y, x);
            sw += w, su += w * x, sv += w * y;
          }
        const Eigen::Vector3d& p = scene.tip;
        Eigen::Vector2d centre, outline;
        model::Camera::Project(k.data(), p, &centre);
        model::Camera::Project(k.data(), model::OutlineCentre(p, radius), &outline);
        const Eigen::Vector2d centroid(su / sw, sv / sw);
        Eigen::Vector2d ball;
        model::Camera::ProjectBall(k.data(), p, radius, &ball);
        std::printf("  depth %.1f m, x/z %.2f: outline's centre %.3f px outward of the centre's projection; the "
                    "image's centroid %.3f px (%.2f of it); ProjectBall %.4f px from the centroid\n",
                    depth, std::tan(angle), (outline - centre).norm(), (centroid - centre).norm(),
                    (centroid - centre).dot(outline - centre) / (outline - centre).squaredNorm(),
                    (ball - centroid).norm());
      }
  }
  return 0;
}

}  // namespace

// The solve at about 10⁵ timed, weighted samples (random configurations of
// the default rig, the head still for runs of 20), against the same samples
// untimed and unweighted (their readings at the frame times, weight 1): the
// cost of interpolating the log and weighting, as a ratio in one process;
// and the timed solve's cost of its covariance widened for the moves
// (the delete-one-cluster jackknife), against the
// same samples without their moves.
int SolveTime(const Case& c) {
  const auto configs = sim::RandomVisibleConfigurations(
      c.truth, sim::ReadingRanges(c.configurations), 2600, 11, 20.0, 20, true);
  sim::MotionSampleOptions o;
  o.noise = kSigma;
  o.assumed_offset = c.recording.clock_offset;
  const model::Rig truth = model::WithTimeOffsets(c.truth, c.recording.clock_offset, true);
  const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, configs, c.recording, o);
  std::vector<model::Sample> plain = set.samples;
  for (auto& s : plain) s.log = nullptr, s.weight = 1, s.sigma = 0;
  model::RigLayout untimed_layout = truth.layout;
  untimed_layout.timed = false;
  const model::Rig untimed = model::WithLayout(truth, untimed_layout);
  solver::CalibrationOptions options = c.calibration;
  options.reject_outliers = false;
  auto time = [&](const model::Rig& start, const std::vector<model::Sample>& samples, solver::CalibrationResult* r) {
    const auto t0 = std::chrono::steady_clock::now();
    *r = solver::Calibrate(start, samples, options);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // The baseline without moves: σ̂²A⁻¹, not widened.
  for (auto& s : plain) s.move = -1;
  std::vector<model::Sample> unclustered = set.samples;
  for (auto& s : unclustered) s.move = -1;
  solver::CalibrationResult a, b, u;
  const double timed = time(model::WithTimeOffsets(c.truth, 0.0, true), set.samples, &a);
  const double base = time(untimed, plain, &b);
  const double independent = time(model::WithTimeOffsets(c.truth, 0.0, true), unclustered, &u);
  std::printf("the timed solve with its covariance widened over %d moves: %.2f s, against %.2f s with "
              "σ̂²A⁻¹ (the moves forgotten): ratio %.2f\n",
              a.moves, timed, independent, timed / independent);
  std::printf("solve at %zu samples: timed and weighted %.2f s (%d iterations, %s), untimed %.2f s (%d iterations); "
              "ratio %.2f; per iteration %.3f s against %.3f s\n",
              set.samples.size(), timed, a.iterations, a.IsSolutionUsable() ? "converged" : a.message.c_str(), base,
              b.iterations, timed / base, timed / std::max(1, a.iterations), base / std::max(1, b.iterations));
  return 0;
}

// The mean and the sample std of v.
void MeanStd(const std::vector<double>& v, double* mean, double* sd) {
  *mean = 0;
  for (double x : v) *mean += x;
  *mean /= v.size();
  double var = 0;
  for (double x : v) var += (x - *mean) * (x - *mean);
  *sd = std::sqrt(var / (v.size() - 1));
}

// A Monte Carlo's line over every free parameter: z[c] their errors over
// their reported std, one per usable draw.
void PrintEveryParameter(const std::vector<std::vector<double>>& z, int failed, int draws, double seconds) {
  double lo = 1e9, hi = 0, worst_mean = 0, m, sd;
  for (const auto& v : z) {
    MeanStd(v, &m, &sd);
    lo = std::min(lo, sd), hi = std::max(hi, sd), worst_mean = std::max(worst_mean, std::abs(m));
  }
  std::printf("every free parameter (%zu): empirical/predicted std %.2f … %.2f, largest |mean error| %.2f std; "
              "%d of %d draws unusable; %.2f s per draw\n",
              z.size(), lo, hi, worst_mean, failed, draws, seconds / draws);
}

// The clocks' drift rates (model/rig.h): DRAWS draws on the default design,
// offsets spread over −50 … +50 ms and drift rates over −100 … +100 ppm, each
// solved from offsets and rates 0 with both free. Then, at 50 ppm, the rig's
// squared Mahalanobis distance to the truth (its own parameters, the clocks'
// left out, against the free solve's covariance) with the rates held at 0
// and free.
//
// Longer than most: a benchmark's script, its measurements one after
// another, each printing its lines; nothing else calls its parts.
int ClockDrift(const Case& def, int draws) {
  auto rig_with = [&](double offset, double drift, bool free_drift) {
    model::Rig rig = model::WithTimeOffsets(def.truth, offset, true);
    for (const char* name : {"left.time_drift", "right.time_drift"}) {
      model::Parameter& p = rig.params[rig.params.Find(name)];
      p.value = drift, p.free = free_drift;
    }
    return rig;
  };
  std::printf("== clock drift, %d draws on %s: offsets −50 … +50 ms, drift rates −100 … +100 ppm\n", draws,
              def.name.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string>& clocks = model::ClockParameterNames();
  std::vector<std::vector<double>> err(4), pred(4);
  std::vector<std::vector<double>> z;
  int failed = 0;
  for (int d = 0; d < draws; ++d) {
    const double u = draws > 1 ? d / (draws - 1.0) : 0.5;
    sim::RecordingOptions rec = def.recording;
    rec.clock_offset = -0.05 + 0.1 * u;
    rec.clock_drift = 1e-4 * std::cos(7.0 * d);  // spread over ±100 ppm, not in step with the offset
    sim::MotionSampleOptions o;
    o.noise = kSigma;
    o.seed = 9000 + d;
    const model::Rig truth = rig_with(rec.clock_offset, rec.clock_drift, true);
    const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, def.configurations, rec, o);
    const solver::CalibrationResult r = solver::Calibrate(rig_with(0, 0, true), set.samples, def.calibration);
    if (!r.IsSolutionUsable()) {
      ++failed;
      continue;
    }
    for (int k = 0; k < 4; ++k) {
      const int i = r.rig.params.Find(clocks[k]);
      err[k].push_back(r.rig.params[i].value - truth.params[i].value), pred[k].push_back(r.std_dev[i]);
    }
    z.resize(r.free.size());
    for (size_t c = 0; c < r.free.size(); ++c) {
      const int i = r.free[c];
      z[c].push_back((r.rig.params[i].value - truth.params[i].value) / r.std_dev[i]);
    }
    if ((d + 1) % 10 == 0) std::fprintf(stderr, "  %d/%d draws\n", d + 1, draws);
  }
  double m, sd;
  for (int k = 0; k < 4; ++k) {
    MeanStd(err[k], &m, &sd);
    const double unit = k < 2 ? 1e3 : 1e6;
    std::printf("%-18s error mean %+.4f %s, std %.4f, predicted %.4f (median), ratio %.2f\n", clocks[k].c_str(),
                m * unit, k < 2 ? "ms" : "ppm", sd * unit, Median(pred[k]) * unit, sd / Median(pred[k]));
  }
  PrintEveryParameter(z, failed, draws, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  const int biased = std::max(10, draws / 10);
  std::vector<double> held, freed;
  for (int d = 0; d < biased; ++d) {
    sim::RecordingOptions rec = def.recording;
    rec.clock_drift = 5e-5;
    sim::MotionSampleOptions o;
    o.noise = kSigma;
    o.seed = 9500 + d;
    o.assumed_offset = rec.clock_offset;
    const model::Rig truth = rig_with(rec.clock_offset, rec.clock_drift, true);
    const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, def.configurations, rec, o);
    const solver::CalibrationResult free = solver::Calibrate(rig_with(0, 0, true), set.samples, def.calibration);
    const solver::CalibrationResult fixed = solver::Calibrate(rig_with(0, 0, false), set.samples, def.calibration);
    if (!free.IsSolutionUsable() || !fixed.IsSolutionUsable()) continue;
    std::vector<int> rows;
    for (size_t c = 0; c < free.free.size(); ++c)
      if (free.rig.params[free.free[c]].name.find(".time_") == std::string::npos) rows.push_back(static_cast<int>(c));
    Eigen::MatrixXd cov(rows.size(), rows.size());
    for (size_t a = 0; a < rows.size(); ++a)
      for (size_t b = 0; b < rows.size(); ++b) cov(a, b) = free.covariance(rows[a], rows[b]);
    const auto ldlt = cov.ldlt();
    auto distance = [&](const solver::CalibrationResult& r) {
      Eigen::VectorXd e(rows.size());
      for (size_t a = 0; a < rows.size(); ++a) {
        const int i = free.free[rows[a]];
        e[a] = r.rig.params[i].value - truth.params[i].value;
      }
      return e.dot(ldlt.solve(e));
    };
    held.push_back(distance(fixed)), freed.push_back(distance(free));
  }
  std::printf("a 50 ppm drift (6.5 ms over the recording), %zu draws: the rig's squared Mahalanobis distance to the "
              "truth (%zu parameters, median) %.0f with the rates held at 0, %.0f with them free\n",
              held.size(), z.empty() ? 0 : z.size() - 4, Median(held), Median(freed));
  return 0;
}

// Longer than most: a benchmark's script, its measurements one after
// another, each printing its lines; nothing else calls its parts.
int main(int argc, char** argv) {
  const bool solve_time = argc > 1 && std::string(argv[1]) == "time";
  const int draws = argc > 1 && !solve_time ? std::atoi(argv[1]) : 400;
  Case def, arm6;
  if (!LoadCase("default.yaml", 60, &def) || !LoadCase("stereo_arm6.yaml", 60, &arm6)) return 2;
  if (solve_time) return SolveTime(def);
  if (argc > 3 && std::string(argv[1]) == "outline")
    return bench::Outline(argv[2], argv[3], argc > 4 ? argv[4] : std::string(argv[3]) + "/samples.csv");
  if (argc > 3 && std::string(argv[1]) == "moves")
    return bench::Moves(argv[2], argv[3], argc > 4 ? argv[4] : std::string(argv[3]) + "/samples.csv", argc > 5 ? argv[5] : "");
  if (argc > 1 && std::string(argv[1]) == "ball") return Ball(def);
  if (argc > 1 && std::string(argv[1]) == "need") return Need(def);
  if (argc > 1 && std::string(argv[1]) == "drift") return ClockDrift(def, argc > 2 ? std::atoi(argv[2]) : 100);
  if (argc > 1 && std::string(argv[1]) == "sphere")
    return Sphere(def, argc > 2 ? std::atoi(argv[2]) : 40, argc > 3 ? std::atof(argv[3]) : 0.4);
  if (argc > 1 && std::string(argv[1]) == "board") {
    for (const char* cam : {"left", "right"}) {
      const std::vector<double> board = bench::BoardStd(def.truth, cam, 200, kSigma);
      for (size_t i = 0; i < board.size(); ++i)
        std::printf("board %s.%s %.9g\n", cam, bench::kBoardIntrinsics[i], board[i] / kSigma);
    }
    return 0;
  }
  // stereo_arm6 has no recording section: the default's timing; and its
  // random configurations turn the head every time, so 60 are drawn within
  // the same ranges with the head held still for runs of 20 (its axes need
  // the head to move at all to be identifiable).
  arm6.recording = def.recording;
  arm6.configurations =
      sim::RandomVisibleConfigurations(arm6.truth, sim::ReadingRanges(arm6.configurations), 60, 7, 20.0, 20, true);

  std::printf("== design (σ %.2f px per frame)\n", kSigma);
  Design(def);
  Design(arm6);

  std::printf("\n== time offset, %d draws on %s, offsets −50 … +50 ms\n", draws, def.name.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> err_l, err_r, pred_l, pred_r;
  std::vector<std::vector<double>> z;  // per free parameter, (estimate − truth)/std
  int failed = 0;
  for (int d = 0; d < draws; ++d) {
    const double offset = -0.05 + 0.1 * (draws > 1 ? d / (draws - 1.0) : 0.5);
    sim::RecordingOptions rec = def.recording;
    rec.clock_offset = offset;
    sim::MotionSampleOptions o;
    o.noise = kSigma;
    o.seed = 1000 + d;
    const model::Rig truth = model::WithTimeOffsets(def.truth, offset, true);
    const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, def.configurations, rec, o);
    const solver::CalibrationResult r =
        solver::Calibrate(model::WithTimeOffsets(def.truth, 0.0, true), set.samples, def.calibration);
    if (!r.IsSolutionUsable()) {
      ++failed;
      continue;
    }
    const int il = r.rig.params.Find("left.time_offset"), ir = r.rig.params.Find("right.time_offset");
    err_l.push_back(r.rig.params[il].value - offset), pred_l.push_back(r.std_dev[il]);
    err_r.push_back(r.rig.params[ir].value - offset), pred_r.push_back(r.std_dev[ir]);
    z.resize(r.free.size());
    for (size_t c = 0; c < r.free.size(); ++c) {
      const int i = r.free[c];
      z[c].push_back((r.rig.params[i].value - truth.params[i].value) / r.std_dev[i]);
    }
    if ((d + 1) % 10 == 0) std::fprintf(stderr, "  %d/%d draws\n", d + 1, draws);
  }
  double m, s;
  MeanStd(err_l, &m, &s);
  std::printf("left.time_offset:  error mean %+.3f ms, std %.3f ms, predicted %.3f ms (median), ratio %.2f\n", m * 1e3,
              s * 1e3, Median(pred_l) * 1e3, s / Median(pred_l));
  MeanStd(err_r, &m, &s);
  std::printf("right.time_offset: error mean %+.3f ms, std %.3f ms, predicted %.3f ms (median), ratio %.2f\n", m * 1e3,
              s * 1e3, Median(pred_r) * 1e3, s / Median(pred_r));
  PrintEveryParameter(z, failed, draws, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  std::printf("\n== a 10 ms clock offset, offsets fixed at 0 against free (%d draws)\n", std::max(10, draws / 10));
  // Measured against σ̂²A⁻¹ (the samples' moves forgotten: their noise is
  // independent here, so that is the right covariance). With the moves, the
  // covariance widens for what the residuals of one move share, and a wrong
  // clock makes them share a lot: the widening is printed too.
  std::vector<double> maha_fixed, maha_free, worst_fixed, worst_free, widen_fixed, widen_free;
  for (int d = 0; d < std::max(10, draws / 10); ++d) {
    sim::RecordingOptions rec = def.recording;
    rec.clock_offset = 0.010;
    sim::MotionSampleOptions o;
    o.noise = kSigma;
    o.seed = 5000 + d;
    const model::Rig truth = model::WithTimeOffsets(def.truth, 0.010, true);
    const sim::MotionSampleSet set = sim::SimulateMotionSamples(truth, def.configurations, rec, o);
    std::vector<model::Sample> independent = set.samples;
    for (model::Sample& s : independent) s.move = -1;
    for (bool free : {false, true}) {
      const model::Rig start = model::WithTimeOffsets(def.truth, 0.0, free);
      const solver::CalibrationResult r = solver::Calibrate(start, independent, def.calibration);
      if (!r.IsSolutionUsable()) continue;
      (free ? widen_free : widen_fixed).push_back(solver::Calibrate(start, set.samples, def.calibration).move_widening);
      Eigen::VectorXd e(r.free.size());
      for (size_t c = 0; c < r.free.size(); ++c)
        e[c] = r.rig.params[r.free[c]].value - truth.params[r.free[c]].value;
      const double maha = e.dot(r.covariance.ldlt().solve(e));
      double worst = 0;
      for (size_t c = 0; c < r.free.size(); ++c) worst = std::max(worst, std::abs(e[c]) / r.std_dev[r.free[c]]);
      (free ? maha_free : maha_fixed).push_back(maha);
      (free ? worst_free : worst_fixed).push_back(worst);
    }
  }
  std::printf("offsets fixed at 0: squared Mahalanobis distance to the truth %.0f (median), worst parameter %.1f std; "
              "with the moves the std widen %.2fx (median)\n",
              Median(maha_fixed), Median(worst_fixed), Median(widen_fixed));
  std::printf("offsets free:       squared Mahalanobis distance to the truth %.0f (median), worst parameter %.1f std; "
              "with the moves the std widen %.2fx (median)\n",
              Median(maha_free), Median(worst_free), Median(widen_free));
  return 0;
}
