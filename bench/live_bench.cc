// The live loop's latencies, each against the budget
// of one frame period at 30 fps (33 ms):
//   tracker   the detection work per stereo frame of 640×480 (both cameras'
//             Detect against a learned background, on frames of the default
//             recording where the tip is), median over the frames;
//   re-solve  the warm re-solve after one new sample at m = 10³ and 10⁴
//             configurations of stereo_arm6 (52 free parameters, σ = 0.05 px)
//             as the live loop does it: the sample's block added to the normal
//             equations of the m − 1 before (solver/incremental.h), median of
//             20; and, for comparison, a full Calibrate warm from the estimate
//             of the m − 1, median of 5.
// Printed as milliseconds and as the ratio to the budget (target: tracker
// ≤ 10 ms, re-solve ≤ 33 ms).
//
// Usage: autocal_bench_live [FRAMES=200]  (frames examined, spread over the recording)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench/experiment.h"
#include "plan/planner.h"
#include "sim/recording.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/incremental.h"
#include "tracker/background.h"
#include "tracker/detect.h"

namespace {
using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

// Longer than most: a benchmark's script, its measurements one after
// another, each printing its lines; nothing else calls its parts.
int main(int argc, char** argv) {
  using namespace autocal;
  const int frames_wanted = argc > 1 ? std::atoi(argv[1]) : 200;
  // Tracker: a short default recording, its first still head's frames.
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(0, nullptr, 1, "default.yaml", &e)) return 2;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "autocal_bench_live";
  std::filesystem::create_directories(dir);
  std::vector<Eigen::VectorXd> configs(e.simulation()->configurations.begin(),
                                       e.simulation()->configurations.begin() + 6);
  sim::RecordingSummary summary;
  std::string err;
  if (!sim::WriteRecording(e.simulation()->truth, configs, e.simulation()->recording, dir.string(), &summary, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  std::vector<double> per_pair;
  {
    std::vector<cv::Mat> grey[2];
    for (int c = 0; c < 2; ++c) {
      cv::VideoCapture cap((dir / (c ? "right.avi" : "left.avi")).string());
      for (cv::Mat f; cap.read(f);) {
        cv::Mat g;  // a buffer of its own for every frame
        cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
        grey[c].push_back(g);
      }
    }
    const tracker::Options o;
    cv::Mat background[2];
    for (int c = 0; c < 2; ++c) {
      auto b = tracker::MakeBackground(o.background, o.background_frames);
      for (int k = 0; k < o.background_frames; ++k)
        b->Learn(grey[c][k * (grey[c].size() - 1) / (o.background_frames - 1)]);
      b->Finish();
      background[c] = b->Image().clone();
    }
    const std::unique_ptr<tracker::TipDetector> detector[2] = {tracker::MakeTipDetector(o), tracker::MakeTipDetector(o)};
    // The frames examined: spread over the recording (its first head pose's
    // configurations, where the arm stands still and moves).
    const size_t all = std::min(grey[0].size(), grey[1].size());
    for (int c = 0; c < 2; ++c) {
      std::vector<cv::Mat> spread;
      for (int k = 0; k < frames_wanted; ++k) spread.push_back(grey[c][k * (all - 1) / (frames_wanted - 1)]);
      grey[c] = spread;
    }
    const size_t n = grey[0].size();
    // Timed from the decoded colour frame: the grey conversion, then the
    // detection (what the tracker does per frame it examines).
    std::vector<cv::Mat> colour[2];
    for (int c = 0; c < 2; ++c)
      for (const cv::Mat& g : grey[c]) {
        cv::Mat bgr;
        cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
        colour[c].push_back(bgr);
      }
    cv::Mat work[2];
    int found = 0;
    for (size_t k = 0; k < n; ++k) {
      const auto t0 = Clock::now();
      for (int c = 0; c < 2; ++c) {
        cv::cvtColor(colour[c][k], work[c], cv::COLOR_BGR2GRAY);
        found += detector[c]->Detect(colour[c][k], work[c], background[c]).verdict ==
                 tracker::Verdict::kFound;
      }
      per_pair.push_back(1000 * Since(t0));
    }
    std::printf("(%d of %zu detections found a tip)\n", found, 2 * n);

  }
  const double tracker_ms = Median(per_pair);
  std::printf("tracker: %.2f ms per stereo frame (640×480, %zu frames; median) = %.2f of 33 ms; target ≤ 10 ms\n",
              tracker_ms, per_pair.size(), tracker_ms / 33.3);
  // Warm re-solve.
  config::Experiment arm6;
  if (!bench::LoadSimulatedExperiment(0, nullptr, 1, "stereo_arm6.yaml", &arm6)) return 2;
  const model::Rig& truth = arm6.simulation()->truth;
  const auto ranges = sim::ReadingRanges(arm6.simulation()->configurations);
  for (int m : {1000, 10000}) {
    const auto configs_m = sim::RandomVisibleConfigurations(truth, ranges, m + 20, 5, 20.0);
    const auto samples = sim::VisibleSamples(sim::SimulateSamples(truth, configs_m, {0.05, 3}));
    std::vector<model::Sample> before(samples.begin(), samples.begin() + m - 1);
    const solver::CalibrationResult first = solver::Calibrate(arm6.rig, before, arm6.calibration);
    if (!first.IsSolutionUsable()) {
      std::fprintf(stderr, "the calibration of %d samples is not usable: %s\n", m - 1, first.message.c_str());
      return 1;
    }
    // Incremental: each of 20 new samples added to a fresh copy.
    std::vector<double> incremental;
    for (int k = 0; k < 20; ++k) {
      solver::IncrementalCalibration inc(first);
      const auto t0 = Clock::now();
      inc.Add(samples[m - 1 + k]);
      const solver::TipUncertainty tip =
          solver::TipUncertaintyOf(inc.Estimate(), first.free, inc.Covariance(), before, 256);
      incremental.push_back(1000 * Since(t0));
      if (!tip.valid) return 1;
    }
    std::vector<model::Sample> after = before;
    after.push_back(samples[m - 1]);
    std::vector<double> full;
    int iterations = 0;
    for (int k = 0; k < 5; ++k) {
      const auto t0 = Clock::now();
      const solver::CalibrationResult warm = solver::Calibrate(first.rig, after, arm6.calibration);
      full.push_back(1000 * Since(t0));
      iterations = warm.iterations;
    }
    std::printf("re-solve at m = %d after one new sample: incremental %.2f ms (with the tip uncertainty; median of "
                "20) = %.3f of 33 ms; a full warm calibration %.1f ms (%d iterations) = %.2f of 33 ms\n",
                m, Median(incremental), Median(incremental) / 33.3, Median(full), iterations, Median(full) / 33.3);
  }
  return 0;
}
