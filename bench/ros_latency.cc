// The live loop's latency on a ROS robot: from an image message's arrival in
// this process to its frame being tracked (taken from the subscription's
// queue, decoded and pushed into the online tracker, which examines it for
// the tip), for both cameras at the recording's frame rate, as `autocal
// live --robot ros:///` does it (ros1/, live/capture.cc). Run it through
// bench/ros/latency.sh, which serves the simulated robot with `autocal
// sim-robot --ros` beside a roscore in a network namespace of its own.
//
// The arm visits the config's first planned configurations at its first
// head pose (a move, then 0.7 s still), so that the background learned over
// the first 6 s (tracker.learning_time) holds no tip, and then every frame
// the tracker wants (Wants: learned or examined) is examined as it comes.
// Printed: the median and 95th percentile, over the frames it wants after
// the first 8 s, of arrival → out of the queue, → decoded, → in the tracker
// (PushFrame returned); the target is ≤ 10 ms (median) against a frame
// period of 33 ms. PushFrame examines a frame once the joint log runs
// tracker.settle_margin + 25 ms past it (the stillness test; docs/TRACKER.md),
// else on the readings' thread when that log comes: that wait is the
// tracker's, the same whatever carries the frames, and is not counted.
//
// Usage: autocal_bench_ros_latency [CONFIG=samples/default.yaml] [SECONDS=25]
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "bench/experiment.h"
#include "robot/client.h"
#include "ros1/ros1.h"
#include "tracker/stream.h"
#include "tracker/tracker.h"

namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace autocal;
  const std::string path = argc > 1 ? argv[1] : std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml";
  const double seconds = argc > 2 ? std::atof(argv[2]) : 25;
  config::Experiment e;
  if (!bench::LoadSimulatedExperiment(argc, argv, 1, "default.yaml", &e)) return 2;
  std::string error;
  std::unique_ptr<live::Robot> robot = ros1::MakeRobot(e.live, e.rig.layout, &error);
  if (!robot) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  tracker::Options options = e.tracker;
  options.learning_time = 6.0;
  std::unique_ptr<tracker::StreamTracker> stream;
  std::mutex stream_mutex;
  robot->OnState([&](const robot::State& s) {
    std::lock_guard<std::mutex> lock(stream_mutex);
    if (!stream) return;
    std::vector<double> readings = s.joints;
    readings.insert(readings.end(), s.cameras.begin(), s.cameras.end());
    std::string why;
    stream->PushReadings(s.t, readings, &why);
  });
  robot->OnProblem([](const std::string& what) { std::fprintf(stderr, "robot: %s\n", what.c_str()); });
  if (!robot->Connect(e.rig.layout.NumJoints(), 2, 20, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  double offset = 0, uncertainty = 0;
  if (!robot->EstimateClockOffset(&offset, &uncertainty, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  options.log_offset = offset;
  {
    std::lock_guard<std::mutex> lock(stream_mutex);
    stream = std::make_unique<tracker::StreamTracker>(e.rig, options);
  }
  const double start = robot::HostNow();
  struct Latency {
    std::vector<double> queued, decoded, tracked;
  } latency[2];
  std::atomic<bool> failed{false};
  auto capture = [&](tracker::Camera camera, Latency* out) {
    std::string why;
    std::unique_ptr<tracker::FrameSource> source = robot->OpenCamera(camera, &why);
    if (!source) {
      std::fprintf(stderr, "%s\n", why.c_str());
      failed = true;
      return;
    }
    tracker::Frame frame;
    while (robot::HostNow() - start < seconds) {
      if (!source->Grab(&frame)) {
        std::fprintf(stderr, "%s\n", source->Error().c_str());
        failed = true;
        return;
      }
      const double queued = robot::HostNow();
      if (!source->Retrieve(&frame)) {
        std::fprintf(stderr, "%s\n", source->Error().c_str());
        failed = true;
        return;
      }
      const double decoded = robot::HostNow();
      frame.t -= offset;  // on the host's clock, as live's capture threads put it
      const double arrived = frame.arrived;
      const bool wanted = stream->Wants(camera, frame.t) != tracker::StreamTracker::Need::kNothing;
      stream->PushFrame(camera, frame);
      const double tracked = robot::HostNow();
      if (arrived - start < 8 || !wanted) continue;  // the background is being learned, or a moving arm's frame
      out->queued.push_back(1000 * (queued - arrived));
      out->decoded.push_back(1000 * (decoded - arrived));
      out->tracked.push_back(1000 * (tracked - arrived));
    }
  };
  std::thread left(capture, tracker::Camera::kLeft, &latency[0]);
  std::thread right(capture, tracker::Camera::kRight, &latency[1]);
  // The moves: the first head pose's configurations, in turn.
  const std::vector<Eigen::VectorXd>& configurations = e.simulation()->configurations;
  for (size_t k = 0; k < configurations.size() && robot::HostNow() - start < seconds - 3; ++k) {
    if (configurations[k].tail(2) != configurations[0].tail(2)) continue;
    const long id = robot->SendMove(configurations[k]);
    std::string reason;
    robot->WaitForMove(id, 15, 20, &reason, [] { return true; });
    robot->WaitForRobotTime(robot->LastStateTime() + 0.7, 5, [] { return true; });
  }
  left.join();
  right.join();
  robot->Close();
  if (failed) return 1;
  {
    std::lock_guard<std::mutex> lock(stream_mutex);
    stream->Finish();
  }
  const tracker::Stats stats = stream->GetStats();
  std::printf("ROS images on both cameras at %.0f fps (CompressedImage, %d × %d), %.0f s; the robot's clock %.2f ms "
              "ahead of this host's\n",
              e.simulation() ? e.simulation()->recording.fps : 0.0, e.rig.layout.left.width,
              e.rig.layout.left.height, seconds, offset * 1000);
  for (int c = 0; c < 2; ++c) {
    const Latency& l = latency[c];
    std::printf("%s: %zu frames wanted after the first 8 s; from arrival: out of the queue %.2f ms, decoded %.2f ms, "
                "in the tracker %.2f ms (median; 95 %%: %.2f ms) = %.3f of 33 ms; target ≤ 10 ms\n",
                c == 0 ? "left" : "right", l.tracked.size(), Percentile(l.queued, 0.5), Percentile(l.decoded, 0.5),
                Percentile(l.tracked, 0.5), Percentile(l.tracked, 0.95), Percentile(l.tracked, 0.5) / 33.3);
  }
  std::printf("(then examined once the joint log runs %.0f ms past the frame: tracker.settle_margin + 25 ms)\n%s",
              1000 * (options.settle_margin + 0.025), tracker::FormatStats(stats).c_str());
  return 0;
}
