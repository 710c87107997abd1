// Rendering throughput of simulated recordings: stereo frame pairs per second
// at 640×480, including encoding, for the
// default experiment's recording settings; and, measured in the same run as the
// baseline, encoding alone (the same number of pre-rendered frame pairs written
// with the same codec, one thread per camera as in the simulator).
//
// Usage: autocal_bench_render [CONFIGURATIONS=12] [CONFIG=samples/default.yaml]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "bench/experiment.h"
#include "config/experiment.h"
#include "sim/recording.h"

namespace {
using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  using namespace autocal;
  const int count = argc > 1 ? std::atoi(argv[1]) : 12;
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(argc, argv, 2, "default.yaml", &e)) return 2;
  std::vector<Eigen::VectorXd> configs(e.simulation()->configurations.begin(),
                                       e.simulation()->configurations.begin() +
                                           std::min<size_t>(count, e.simulation()->configurations.size()));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "autocal_bench_render";
  std::filesystem::create_directories(dir);
  for (const std::string codec : {"MJPG", "FFV1"}) {
    for (bool blur : {true, false}) {
      sim::RecordingOptions o = e.simulation()->recording;
      o.codec = codec;
      o.motion_blur = blur;
      sim::RecordingSummary summary;
      std::string err;
      const auto t0 = Clock::now();
      if (!sim::WriteRecording(e.simulation()->truth, configs, o, dir.string(), &summary, &err)) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
      }
      const double render = Since(t0);
      // Baseline: encode the same number of pairs of one rendered-looking frame.
      cv::VideoCapture cap((dir / "left.avi").string());
      cv::Mat frame, grey;
      cap.read(frame);
      cv::extractChannel(frame, grey, 0);
      const int fourcc = codec == "FFV1" ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                                         : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
      const auto t1 = Clock::now();
      auto encode = [&](const std::string& name) {
        cv::VideoWriter w((dir / name).string(), fourcc, o.fps, grey.size(), false);
        for (int f = 0; f < summary.frames; ++f) w << grey;
      };
      std::thread other(encode, "enc_right.avi");
      encode("enc_left.avi");
      other.join();
      const double encode_only = Since(t1);
      std::printf("%s, motion blur %-3s: %5d frame pairs in %6.2f s = %6.1f pairs/s (encoding alone: %6.1f pairs/s; "
                  "rendering+encoding takes %.2fx the encoding time)\n",
                  codec.c_str(), blur ? "on" : "off", summary.frames, render, summary.frames / render,
                  summary.frames / encode_only, render / encode_only);
    }
  }
  std::filesystem::remove_all(dir);
  return 0;
}
