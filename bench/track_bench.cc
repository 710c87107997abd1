// Tracker speed against decoding: both streams of a
// 640×480 MJPG recording, one thread per stream in both cases; the baseline
// merely decodes every frame (VideoCapture::read), the tracker does its whole
// job. Alternated `rounds` times in this one process; the medians are printed
// with their ratio (tracker rate over decoding rate; docs/PERFORMANCE.md asks ≥ 0.8).
//
// Usage: autocal_bench_track [ROUNDS=3] [CONFIG=samples/default.yaml]
// (the recording is simulated from CONFIG into a temporary folder first).
//
//        autocal_bench_track decode LEFT RIGHT
// decodes every frame of two videos grey through the tracker's own frame
// source, one thread per stream, both at once, and prints the wall time: what
// tracking costs in decoding when every frame is looked at (bench/track_vs_ffmpeg.sh).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "base/numbers.h"
#include "bench/experiment.h"
#include "config/experiment.h"
#include "sim/recording.h"
#include "tracker/source.h"
#include "tracker/tracker.h"

namespace {
using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

// Every frame of both videos, grey, through tracker::OpenSource.
int DecodeEveryFrame(const std::string& left, const std::string& right) {
  std::atomic<long> frames{0};
  std::atomic<bool> failed{false};
  auto read_all = [&](const std::string& video) {
    std::string error;
    auto source = autocal::tracker::OpenSource(video, "", &error, autocal::tracker::Pixels::kGrey);
    if (!source) {
      std::fprintf(stderr, "%s\n", error.c_str());
      failed = true;
      return;
    }
    autocal::tracker::Frame frame;
    while (source->Grab(&frame) && source->Retrieve(&frame)) ++frames;
    if (!source->Error().empty()) std::fprintf(stderr, "%s\n", source->Error().c_str()), failed = true;
  };
  const auto t0 = Clock::now();
  std::thread other(read_all, right);
  read_all(left);
  other.join();
  std::printf("%ld frames decoded grey in %.3f s\n", frames.load(), Since(t0));
  return failed ? 1 : 0;
}

int main(int argc, char** argv) {
  using namespace autocal;
  if (argc > 1 && std::string(argv[1]) == "decode") {
    if (argc != 4) {
      std::fprintf(stderr, "usage: autocal_bench_track decode LEFT RIGHT\n");
      return 2;
    }
    return DecodeEveryFrame(argv[2], argv[3]);
  }
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(argc, argv, 2, "default.yaml", &e)) return 2;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "autocal_bench_track";
  std::filesystem::create_directories(dir);
  sim::RecordingOptions ro = e.simulation()->recording;
  ro.codec = "MJPG";
  sim::RecordingSummary summary;
  std::string err;
  if (!sim::WriteRecording(e.simulation()->truth, e.simulation()->configurations, ro, dir.string(), &summary, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  const tracker::RecordingFiles files = tracker::RecordingFiles::InFolder(dir.string());
  std::vector<double> decode, track;
  size_t samples = 0;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = Clock::now();
    auto read_all = [](const std::string& video) {
      cv::VideoCapture cap(video);
      cv::Mat frame;
      while (cap.read(frame)) {
      }
    };
    std::thread other(read_all, files.right_video);
    read_all(files.left_video);
    other.join();
    decode.push_back(Since(t0));
    const auto t1 = Clock::now();
    tracker::TrackResult result;
    if (!tracker::Track(files, e.rig, e.tracker, &result, &err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    track.push_back(Since(t1));
    samples = result.samples.size();
  }
  const double d = Median(decode), t = Median(track);
  std::printf("recording: %d frame pairs, 640x480 MJPG, %zu configurations (%zu samples tracked)\n",
              summary.frames, summary.settled.size(), samples);
  std::printf("decode only: %.2f s (%.0f pairs/s); tracker: %.2f s (%.0f pairs/s); tracker/decode rate ratio %.2f "
              "(median of %d rounds)\n",
              d, summary.frames / d, t, summary.frames / t, d / t, rounds);
  std::filesystem::remove_all(dir);
  return 0;
}
