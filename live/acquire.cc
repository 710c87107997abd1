#include "live/acquire.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "base/numbers.h"
#include "live/capture.h"
#include "live/drift_watch.h"
#include "live/online.h"
#include "model/trajectory.h"
#include "plan/planner.h"
#include "tracker/stream.h"

namespace autocal::live {

const Names<StopReason>& StopReasonNames() {
  using S = StopReason;
  static const Names<S> names{{S::kTargetMet, "the predicted tip uncertainty reached its target"},
                              {S::kMaxConfigurations, "max_configurations reached"},
                              {S::kMaxTime, "max_time reached"},
                              {S::kStopped, "stopped by Ctrl-C"},
                              {S::kDisconnected, "the robot disconnected"},
                              {S::kPlannerExhausted, "the planner has no configuration left"},
                              {S::kRefusedInARow,
                               "the robot refused or did not reach 20 moves in a row (are the rig's joint limits the "
                               "robot's?)"}};
  return names;
}

namespace {

// How far one clock runs from another, for a person: "13 ms ahead of",
// "17.8 s behind".
std::string ClockDifference(double seconds) {
  const double a = std::abs(seconds);
  const std::string size = a < 1 ? FormatNumber(a * 1000, 3) + " ms"
                           : a < 3600 ? FormatNumber(a, 4) + " s"
                                      : FormatNumber(a / 3600, 4) + " h";
  return size + (seconds < 0 ? " behind" : " ahead of");
}

constexpr int kMaxRefusedInARow = 20;  // StopReason::kRefusedInARow's
constexpr int kStatesToSay = 5;        // refused states said; the rest counted

// The robot's states into the tracker's joint log, and the log as taken (for
// a timed rig's final solve). A state that comes as the tracker goes is
// dropped, never given to it gone: the tracker is attached and detached
// under the lock every state takes.
class StateSink {
 public:
  explicit StateSink(const Hooks& hooks) : hooks_(hooks) {}
  void Attach(tracker::StreamTracker* stream) {
    std::lock_guard<std::mutex> lock(mutex_);
    stream_ = stream;
  }
  void Take(const robot::State& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stream_) return;
    std::vector<double> readings = s.joints;
    readings.insert(readings.end(), s.cameras.begin(), s.cameras.end());
    std::string why;
    if (!stream_->PushReadings(s.t, readings, &why)) {
      if (++refused_ <= kStatesToSay)
        hooks_.Note("live: a robot state was not taken (" + why + ")" +
                    (refused_ == kStatesToSay ? "; further ones are counted, not shown" : ""));
      return;
    }
    times_.push_back(s.t);
    rows_.push_back(Eigen::Map<const Eigen::VectorXd>(readings.data(), static_cast<Eigen::Index>(readings.size())));
  }
  int refused() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return refused_;
  }
  std::shared_ptr<const model::JointTrajectory> Log() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::make_shared<model::JointTrajectory>(times_, rows_);
  }

 private:
  const Hooks& hooks_;
  mutable std::mutex mutex_;
  tracker::StreamTracker* stream_ = nullptr;
  int refused_ = 0;
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> rows_;
};

// Detaches the tracker from the states before it goes (on every return).
struct Detach {
  StateSink& sink;
  ~Detach() { sink.Attach(nullptr); }
};

}  // namespace

Staged<tracker::SampleSet> AcquireLive(const LiveJob& job, Robot& robot, const Hooks& hooks) {
  Staged<tracker::SampleSet> out;
  const LiveOptions& live = job.live;
  const model::RigLayout& layout = job.rig.layout;
  const bool watching = job.watching();
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  auto keep_going = [&] { return !hooks.StopRequested(); };

  // The robot first: nothing is planned before it answers.
  StateSink sink(hooks);
  std::atomic<int> problems{0};
  // The robot's thread calls into these: it is closed before they go, on
  // every return.
  struct Closer {
    Robot& robot;
    ~Closer() { robot.Close(); }
  } closer{robot};
  robot.OnState([&sink](const robot::State& s) { sink.Take(s); });
  robot.OnProblem([&](const std::string& what) {
    if (problems++ < 5) hooks.Note("live: the robot sent " + what);
  });
  hooks.Note("live: connecting to the robot at " + robot.Address() + " (for up to " +
             FormatNumber(live.connect_timeout, 3) + " s, live.connect_timeout)…");
  std::string error;
  if (!robot.Connect(layout.NumJoints(), 2, live.connect_timeout, &error)) {
    out.outcome = Outcome::BadInput(error + ".");
    return out;
  }
  double offset = 0, uncertainty = 0;
  if (!robot.EstimateClockOffset(&offset, &uncertainty, &error)) {
    out.outcome = Outcome::Failed(robot.Address() + ": " + error + ".");
    return out;
  }
  hooks.Note("live: connected to " + robot.Name() + " at " + robot.Address() + "; its clock runs " +
             ClockDifference(offset) + " this host's (±" + FormatNumber(uncertainty * 1000, 2) + " ms)");
  out.value.clock_offset = offset;

  // The tracker, on the robot's clock: frames stamped by the host at grab,
  // or by the camera at exposure (then on the robot's clock).
  tracker::Options track_options = job.tracker;
  track_options.log_offset = offset;
  // Frames of the moving arm are placed by their exposure time: only frames
  // a camera stamped with it are used; a host's time at grab places a moving
  // tip too late and too unevenly (docs/LIVE.md).
  const bool motion = track_options.motion.enabled;
  if (motion)
    hooks.Note("live: tracker.motion: frames of the moving arm are used from cameras that stamp each frame with "
               "its exposure time (docs/ROBOT_PROTOCOL.md); the summary at the end says how many came");
  tracker::StreamTracker stream(layout, track_options);
  sink.Attach(&stream);
  const Detach detach{sink};
  CaptureThread left(tracker::Camera::kLeft, &stream, robot, offset, hooks);
  CaptureThread right(tracker::Camera::kRight, &stream, robot, offset, hooks);
  std::unique_ptr<LiveWindow> window;
  if (live.window) {
    if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
      hooks.Note("live: live.window is on, but there is no display (DISPLAY is not set); running headless");
    } else {
      left.KeepLatest(true), right.KeepLatest(true);
      window = std::make_unique<LiveWindow>(left, right);
    }
  }

  // The planner: candidates at the nominal rig (or the watched model);
  // configurations already visited count.
  plan::Planner planner(watching ? job.watched : job.rig, job.plan);
  if (!planner.ok()) {
    out.outcome = Outcome::Failed(job.config + ": " + planner.message());
    return out;
  }
  for (const model::Sample& s : job.resumed) planner.AddVisited(s.readings);
  const int head_run = live.head_run > 0 ? live.head_run : job.plan.min_run;

  OnlineCalibration online(job.rig, job.calibration, live.stop);
  online.Resume(job.resumed);
  std::unique_ptr<DriftWatch> drift;
  if (watching) {
    drift = std::make_unique<DriftWatch>(job.watched, job.watched_covariance, job.watched_sigma, live.watch,
                                         live.watch.recalibrate_after > 0 ? live.watch.recalibrate_after : job.plan.count,
                                         job.calibration);
    hooks.Note("live: watching " + job.watched_path + ": " +
               drift->Introduction(layout.left.dimensions + layout.right.dimensions, live.stop));
  }

  // The samples as they come. This session's moves are numbered after the
  // resumed ones: each move's samples are one cluster of the covariance
  // (model::Sample::move).
  int move_base = 0;
  for (const model::Sample& s : job.resumed) move_base = std::max(move_base, s.move + 1);
  std::vector<std::pair<size_t, double>> timed;  // this session's moving samples: index and frame time
  int configurations = 0, refused = 0, refused_in_a_row = 0, new_samples = 0, moving_samples = 0;
  auto take_samples = [&]() {
    for (tracker::TrackedSample& t : stream.TakeSamples()) {
      if (t.sample.move >= 0) t.sample.move += move_base;
      if (!job.keep(t, drift ? drift->epoch() : 0, &error)) hooks.Note("live: " + error);
      const bool moving = t.configuration < 0;
      if (moving) timed.emplace_back(online.samples().size(), t.sample.t);
      // The loop solves them untimed: the tracker took their readings from
      // the log at their time.
      t.sample.t = std::numeric_limits<double>::quiet_NaN();
      ++new_samples;
      if (moving) {
        // Many to a move: into the running solution without a line each,
        // and not tested for drift (the watched model's noise is the
        // settled samples'). The next settled sample's line counts them.
        ++moving_samples;
        if (watching) online.Resume({t.sample});
        else online.Add(t.sample, /*moving=*/true);
        continue;
      }
      if (window) window->Tips(t.sample);
      if (!t.thumb_left.empty() && !t.thumb_right.empty())
        out.value.thumbnails.push_back({t.configuration, t.thumb_left, t.thumb_right});
      std::ostringstream line;
      line << "live: sample " << online.samples().size() + 1 << " (" << configurations << " configurations visited";
      if (moving_samples > 0) line << "; " << moving_samples << " from the moving arm";
      line << ")";
      if (watching) {
        online.Resume({t.sample});  // kept, not solved: the watched model is tested instead
        const DriftWatch::Seen seen =
            drift->Observe(t.sample, static_cast<int>(online.samples().size()), elapsed(), hooks, job.publish);
        if (seen.recalibrated) planner.Reset();
        hooks.Note(line.str() + seen.line);
        continue;
      }
      online.Add(t.sample, false);
      hooks.Note(line.str() + online.StatusLine(configurations, elapsed(), job.unit));
    }
  };

  // The loop: the next configuration (a run of them per head pose), the move,
  // the dwell; samples come out of the tracker as settled windows close.
  int head = -1, run_left = 0;
  StopReason stop = StopReason::kStopped;
  while (true) {
    take_samples();
    if (hooks.StopRequested()) {
      stop = StopReason::kStopped;
      break;
    }
    if (!watching && online.TargetMet()) {
      stop = StopReason::kTargetMet;
      break;
    }
    if (configurations >= live.stop.max_configurations) {
      stop = StopReason::kMaxConfigurations;
      break;
    }
    if (elapsed() >= live.stop.max_time) {
      stop = StopReason::kMaxTime;
      break;
    }
    if (!robot.connected()) {
      stop = StopReason::kDisconnected;
      break;
    }
    int c = run_left > 0 && head >= 0 ? planner.NextBest(head) : -1;
    if (c < 0) {
      c = planner.NextBest();
      if (c < 0) {
        stop = StopReason::kPlannerExhausted;
        break;
      }
      head = planner.HeadPoseOf(c);
      run_left = head_run;
    }
    const long id = robot.SendMove(planner.Candidate(c));
    if (id < 0) {
      stop = StopReason::kDisconnected;
      break;
    }
    std::string reason;
    const Robot::MoveEnd end = robot.WaitForMove(id, live.move_timeout, live.move_timeout * 3 + 10, &reason, keep_going);
    if (end == Robot::MoveEnd::kStopped) continue;  // Ctrl-C: the loop's top stops
    if (end == Robot::MoveEnd::kDisconnected) {
      stop = StopReason::kDisconnected;
      break;
    }
    if (end != Robot::MoveEnd::kReached) {
      ++refused;
      hooks.Note("live: move " + std::to_string(id) +
                 (end == Robot::MoveEnd::kRefused ? " refused (" + reason + ")"
                                                  : " not reached within " + FormatNumber(live.move_timeout, 3) + " s") +
                 "; that configuration is skipped");
      planner.Exclude(c);
      run_left = 0;  // the next run starts afresh
      if (++refused_in_a_row == kMaxRefusedInARow) {
        stop = StopReason::kRefusedInARow;
        break;
      }
      continue;
    }
    refused_in_a_row = 0;
    planner.AddCandidate(c);
    ++configurations;
    --run_left;
    robot.WaitForRobotTime(robot.LastStateTime() + live.dwell, live.dwell * 3 + 10, keep_going);
  }

  // The end: the last windows close with the streams, once both cameras'
  // frames have caught up with the robot's last state (frames a loaded host
  // has yet to decode are not lost), within 10 s; a camera that is away is
  // not waited for.
  {
    const double until = robot.LastStateTime();
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    auto behind = [&](const CaptureThread& c) { return c.delivering() && c.latest_robot_time() < until; };
    while ((behind(left) || behind(right)) && !hooks.StopRequested() && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  window.reset();
  left.Stop();
  right.Stop();
  robot.Close();
  stream.Finish();
  take_samples();
  hooks.Note("live: " + std::string(StopReasonNames()(stop)) + " after " + std::to_string(configurations) +
             " configurations (" + std::to_string(refused) + " skipped), " + std::to_string(new_samples) +
             " new samples, " + std::to_string(online.samples().size()) + " in " + job.kept_where + "; " +
             FormatNumber(elapsed(), 4) + " s");
  if (sink.refused() > kStatesToSay)
    hooks.Note("live: " + std::to_string(sink.refused()) + " robot states were not taken in all");
  const std::string tracking = tracker::FormatStats(stream.GetStats());
  if (!tracking.empty()) hooks.Note(tracking.substr(0, tracking.size() - 1));  // what the frames gave, as `run` says it
  out.value.tracking = tracking;
  out.value.samples = online.samples();
  out.value.origin = out.value.file = job.kept_where;
  // This session's samples of the moving arm keep their time on the joint
  // log taken, for a timed rig's final solve; resumed ones stay untimed.
  if (!timed.empty()) {
    const std::shared_ptr<const model::JointTrajectory> log = sink.Log();
    for (const auto& [index, t] : timed) out.value.samples[index].t = t, out.value.samples[index].log = log;
  }
  if (stop == StopReason::kStopped)
    out.outcome = Outcome::Failed("stopped by Ctrl-C; the " + std::to_string(online.samples().size()) +
                                  " samples are in " + job.kept_where + ", and `autocal live` again resumes from them.");
  else if (watching)
    hooks.Note("live: " + drift->Summary(new_samples));
  else if (out.value.samples.empty())
    out.outcome = Outcome::Failed("no configuration gave a sample; the tracker says:\n" + tracking);
  return out;
}

}  // namespace autocal::live
