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

// One session of the loop, in the order it runs: Connect, Track, Plan, then
// Visit until a stop, then Finish. Its members are what the steps share; the
// destructor takes them down in the order the threads need (the cameras,
// then the tracker, then the robot, whose thread calls into the sink).
class Session {
 public:
  Session(const LiveJob& job, Robot& robot, const Hooks& hooks)
      : job_(job), live_(job.live), layout_(job.rig.layout), robot_(robot), hooks_(hooks), sink_(hooks),
        watching_(job.watching()), started_(std::chrono::steady_clock::now()) {}
  ~Session() {
    window_.reset();
    left_.reset(), right_.reset();
    sink_.Attach(nullptr);
    stream_.reset();
    robot_.Close();
  }

  // The robot first: nothing is planned before it answers.
  Outcome Connect();
  // The tracker, on the robot's clock, and a capture thread per camera.
  void Track();
  // The planner, the online calibration and, with --watch, the drift watch.
  Outcome Plan();
  // Configurations (a run of them per head pose) visited until a stop.
  StopReason Visit();
  // The last windows closed, the summary said, the samples handed back.
  Staged<tracker::SampleSet> Finish(StopReason stop);

 private:
  double Elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count(); }
  // A reason to stop before the next move, if there is one.
  bool ShouldStop(StopReason* stop) const;
  // Moves to candidate c and dwells; false with the stop it meets.
  bool MoveTo(int c, StopReason* stop);
  // The samples the tracker has closed, each kept, solved or watched.
  void TakeSamples();
  void TakeMoving(const tracker::TrackedSample& t);
  void TakeSettled(const tracker::TrackedSample& t);

  const LiveJob& job_;
  const LiveOptions& live_;
  const model::RigLayout& layout_;
  Robot& robot_;
  const Hooks& hooks_;
  StateSink sink_;
  const bool watching_;
  const std::chrono::steady_clock::time_point started_;
  std::atomic<int> problems_{0};
  tracker::SampleSet value_;

  std::unique_ptr<tracker::StreamTracker> stream_;
  std::unique_ptr<CaptureThread> left_, right_;
  std::unique_ptr<LiveWindow> window_;
  std::unique_ptr<plan::Planner> planner_;
  std::unique_ptr<OnlineCalibration> online_;
  std::unique_ptr<DriftWatch> drift_;

  // This session's moves are numbered after the resumed ones: each move's
  // samples are one cluster of the covariance (model::Sample::move).
  int move_base_ = 0;
  std::vector<std::pair<size_t, double>> timed_;  // this session's moving samples: index and frame time
  int configurations_ = 0, refused_ = 0, refused_in_a_row_ = 0, new_samples_ = 0, moving_samples_ = 0;
  int head_ = -1, run_left_ = 0, head_run_ = 0;
};

Outcome Session::Connect() {
  // The robot's thread calls into these: the destructor closes it first.
  robot_.OnState([this](const robot::State& s) { sink_.Take(s); });
  robot_.OnProblem([this](const std::string& what) {
    if (problems_++ < 5) hooks_.Note("live: the robot sent " + what);
  });
  hooks_.Note("live: connecting to the robot at " + robot_.Address() + " (for up to " +
              FormatNumber(live_.connect_timeout, 3) + " s, live.connect_timeout)…");
  std::string error;
  if (!robot_.Connect(layout_.NumJoints(), 2, live_.connect_timeout, &error)) return Outcome::BadInput(error + ".");
  double offset = 0, uncertainty = 0;
  if (!robot_.EstimateClockOffset(&offset, &uncertainty, &error))
    return Outcome::Failed(robot_.Address() + ": " + error + ".");
  hooks_.Note("live: connected to " + robot_.Name() + " at " + robot_.Address() + "; its clock runs " +
              ClockDifference(offset) + " this host's (±" + FormatNumber(uncertainty * 1000, 2) + " ms)");
  value_.clock_offset = offset;
  return Outcome::Ok();
}

void Session::Track() {
  // Frames stamped by the host at grab, or by the camera at exposure (then
  // on the robot's clock).
  tracker::Options track_options = job_.tracker;
  track_options.log_offset = value_.clock_offset;
  // Frames of the moving arm are placed by their exposure time: only frames
  // a camera stamped with it are used; a host's time at grab places a moving
  // tip too late and too unevenly (docs/LIVE.md).
  if (track_options.motion.enabled)
    hooks_.Note("live: tracker.motion: frames of the moving arm are used from cameras that stamp each frame with "
                "its exposure time (docs/ROBOT_PROTOCOL.md); the summary at the end says how many came");
  stream_ = std::make_unique<tracker::StreamTracker>(job_.rig, track_options);
  sink_.Attach(stream_.get());
  left_ = std::make_unique<CaptureThread>(tracker::Camera::kLeft, stream_.get(), robot_, value_.clock_offset, hooks_);
  right_ = std::make_unique<CaptureThread>(tracker::Camera::kRight, stream_.get(), robot_, value_.clock_offset, hooks_);
  if (!live_.window) return;
  if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
    hooks_.Note("live: live.window is on, but there is no display (DISPLAY is not set); running headless");
    return;
  }
  left_->KeepLatest(true), right_->KeepLatest(true);
  window_ = std::make_unique<LiveWindow>(*left_, *right_);
}

Outcome Session::Plan() {
  // Candidates at the nominal rig (or the watched model); configurations
  // already visited count.
  planner_ = std::make_unique<plan::Planner>(watching_ ? job_.watched : job_.rig, job_.plan);
  if (!planner_->ok()) return Outcome::Failed(job_.config + ": " + planner_->message());
  for (const model::Sample& s : job_.resumed) planner_->AddVisited(s.readings);
  head_run_ = live_.head_run > 0 ? live_.head_run : job_.plan.min_run;
  online_ = std::make_unique<OnlineCalibration>(job_.rig, job_.calibration, live_.stop);
  online_->Resume(job_.resumed);
  for (const model::Sample& s : job_.resumed) move_base_ = std::max(move_base_, s.move + 1);
  if (watching_) {
    drift_ = std::make_unique<DriftWatch>(
        job_.watched, job_.watched_covariance, job_.watched_sigma, live_.watch,
        live_.watch.recalibrate_after > 0 ? live_.watch.recalibrate_after : job_.plan.count, job_.calibration);
    hooks_.Note("live: watching " + job_.watched_path + ": " +
                drift_->Introduction(layout_.left.dimensions + layout_.right.dimensions, live_.stop));
  }
  return Outcome::Ok();
}

void Session::TakeSamples() {
  for (tracker::TrackedSample& t : stream_->TakeSamples()) {
    if (t.sample.move >= 0) t.sample.move += move_base_;
    std::string error;
    if (!job_.keep(t, drift_ ? drift_->epoch() : 0, &error)) hooks_.Note("live: " + error);
    const bool moving = t.configuration < 0;
    if (moving) timed_.emplace_back(online_->samples().size(), t.sample.t);
    // The loop solves them untimed: the tracker took their readings from
    // the log at their time.
    t.sample.t = std::numeric_limits<double>::quiet_NaN();
    ++new_samples_;
    if (moving) TakeMoving(t);
    else TakeSettled(t);
  }
}

// Many to a move: into the running solution without a line each, and not
// tested for drift (the watched model's noise is the settled samples'). The
// next settled sample's line counts them.
void Session::TakeMoving(const tracker::TrackedSample& t) {
  ++moving_samples_;
  if (watching_) online_->Resume({t.sample});
  else online_->Add(t.sample, /*moving=*/true);
}

void Session::TakeSettled(const tracker::TrackedSample& t) {
  if (window_) window_->Tips(t.sample);
  if (!t.thumb_left.empty() && !t.thumb_right.empty())
    value_.thumbnails.push_back({t.configuration, t.thumb_left, t.thumb_right});
  std::ostringstream line;
  line << "live: sample " << online_->samples().size() + 1 << " (" << configurations_ << " configurations visited";
  if (moving_samples_ > 0) line << "; " << moving_samples_ << " from the moving arm";
  line << ")";
  if (watching_) {
    online_->Resume({t.sample});  // kept, not solved: the watched model is tested instead
    const DriftWatch::Seen seen =
        drift_->Observe(t.sample, static_cast<int>(online_->samples().size()), Elapsed(), hooks_, job_.publish);
    if (seen.recalibrated) planner_->Reset();
    hooks_.Note(line.str() + seen.line);
    return;
  }
  online_->Add(t.sample, false);
  hooks_.Note(line.str() + online_->StatusLine(configurations_, Elapsed(), job_.unit));
}

bool Session::ShouldStop(StopReason* stop) const {
  if (hooks_.StopRequested()) *stop = StopReason::kStopped;
  else if (!watching_ && online_->TargetMet()) *stop = StopReason::kTargetMet;
  else if (configurations_ >= live_.stop.max_configurations) *stop = StopReason::kMaxConfigurations;
  else if (Elapsed() >= live_.stop.max_time) *stop = StopReason::kMaxTime;
  else if (!robot_.connected()) *stop = StopReason::kDisconnected;
  else return false;
  return true;
}

bool Session::MoveTo(int c, StopReason* stop) {
  auto keep_going = [this] { return !hooks_.StopRequested(); };
  const long id = robot_.SendMove(planner_->Candidate(c));
  if (id < 0) {
    *stop = StopReason::kDisconnected;
    return false;
  }
  std::string reason;
  const Robot::MoveEnd end = robot_.WaitForMove(id, live_.move_timeout, live_.move_timeout * 3 + 10, &reason, keep_going);
  if (end == Robot::MoveEnd::kStopped) return true;  // Ctrl-C: the loop's next check stops
  if (end == Robot::MoveEnd::kDisconnected) {
    *stop = StopReason::kDisconnected;
    return false;
  }
  if (end != Robot::MoveEnd::kReached) {
    ++refused_;
    hooks_.Note("live: move " + std::to_string(id) +
                (end == Robot::MoveEnd::kRefused ? " refused (" + reason + ")"
                                                 : " not reached within " + FormatNumber(live_.move_timeout, 3) + " s") +
                "; that configuration is skipped");
    planner_->Exclude(c);
    run_left_ = 0;  // the next run starts afresh
    if (++refused_in_a_row_ == kMaxRefusedInARow) {
      *stop = StopReason::kRefusedInARow;
      return false;
    }
    return true;
  }
  refused_in_a_row_ = 0;
  planner_->AddCandidate(c);
  ++configurations_;
  --run_left_;
  robot_.WaitForRobotTime(robot_.LastStateTime() + live_.dwell, live_.dwell * 3 + 10, keep_going);
  return true;
}

StopReason Session::Visit() {
  StopReason stop = StopReason::kStopped;
  while (true) {
    TakeSamples();
    if (ShouldStop(&stop)) return stop;
    int c = run_left_ > 0 && head_ >= 0 ? planner_->NextBest(head_) : -1;
    if (c < 0) {
      c = planner_->NextBest();
      if (c < 0) return StopReason::kPlannerExhausted;
      head_ = planner_->HeadPoseOf(c);
      run_left_ = head_run_;
    }
    if (!MoveTo(c, &stop)) return stop;
  }
}

Staged<tracker::SampleSet> Session::Finish(StopReason stop) {
  // The last windows close with the streams, once both cameras' frames have
  // caught up with the robot's last state (frames a loaded host has yet to
  // decode are not lost), within 10 s; a camera that is away is not waited
  // for.
  const double until = robot_.LastStateTime();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto behind = [&](const CaptureThread& c) { return c.delivering() && c.latest_robot_time() < until; };
  while ((behind(*left_) || behind(*right_)) && !hooks_.StopRequested() && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  window_.reset();
  left_->Stop();
  right_->Stop();
  robot_.Close();
  stream_->Finish();
  TakeSamples();
  hooks_.Note("live: " + std::string(StopReasonNames()(stop)) + " after " + std::to_string(configurations_) +
              " configurations (" + std::to_string(refused_) + " skipped), " + std::to_string(new_samples_) +
              " new samples, " + std::to_string(online_->samples().size()) + " in " + job_.kept_where + "; " +
              FormatNumber(Elapsed(), 4) + " s");
  if (sink_.refused() > kStatesToSay)
    hooks_.Note("live: " + std::to_string(sink_.refused()) + " robot states were not taken in all");
  Staged<tracker::SampleSet> out;
  out.value = std::move(value_);
  const std::string tracking = tracker::FormatStats(stream_->GetStats());
  if (!tracking.empty()) hooks_.Note(tracking.substr(0, tracking.size() - 1));  // what the frames gave, as `run` says it
  out.value.tracking = tracking;
  out.value.samples = online_->samples();
  out.value.origin = out.value.file = job_.kept_where;
  // This session's samples of the moving arm keep their time on the joint
  // log taken, for a timed rig's final solve; resumed ones stay untimed.
  if (!timed_.empty()) {
    const std::shared_ptr<const model::JointTrajectory> log = sink_.Log();
    for (const auto& [index, t] : timed_) out.value.samples[index].t = t, out.value.samples[index].log = log;
  }
  if (stop == StopReason::kStopped)
    out.outcome = Outcome::Failed("stopped by Ctrl-C; the " + std::to_string(online_->samples().size()) +
                                  " samples are in " + job_.kept_where + ", and `autocal live` again resumes from them.");
  else if (watching_)
    hooks_.Note("live: " + drift_->Summary(new_samples_));
  else if (out.value.samples.empty())
    out.outcome = Outcome::Failed("no configuration gave a sample; the tracker says:\n" + tracking);
  return out;
}

}  // namespace

Staged<tracker::SampleSet> AcquireLive(const LiveJob& job, Robot& robot, const Hooks& hooks) {
  Session session(job, robot, hooks);
  Staged<tracker::SampleSet> out;
  if (out.outcome = session.Connect(); !out.outcome.ok()) return out;
  session.Track();
  if (out.outcome = session.Plan(); !out.outcome.ok()) return out;
  return session.Finish(session.Visit());
}

}  // namespace autocal::live
