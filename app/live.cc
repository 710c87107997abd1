#include "app/live.h"

#include "base/numbers.h"

#include <array>
#include <atomic>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands.h"
#include "app/pipeline.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "model/trajectory.h"
#include "plan/planner.h"
#include "robot/client.h"
#include "robot/sim_robot.h"
#include "solver/calibration.h"
#include "solver/drift.h"
#include "solver/incremental.h"
#include "tracker/source.h"
#include "tracker/stream.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

// How far one clock runs from another, for a person: "13 ms ahead of",
// "17.8 s behind".
std::string ClockDifference(double seconds) {
  const double a = std::abs(seconds);
  const std::string size = a < 1 ? FormatNumber(a * 1000, 3) + " ms" : a < 3600 ? FormatNumber(a, 4) + " s" : FormatNumber(a / 3600, 4) + " h";
  return size + (seconds < 0 ? " behind" : " ahead of");
}

// One camera's frames into the tracker, on a thread of its own. A camera that
// stops delivering is logged once and reopened until it comes back.
class CaptureThread {
 public:
  // The tracker takes frames on the host's clock and puts them on the
  // robot's with its log_offset, `robot_offset`: how far the robot's clock
  // ran ahead of the host's when it was measured. A frame stamped with its
  // exposure on the robot's clock (kExposureMarker) is put on the host's
  // with that offset. A frame stamped by the host at grab is first put on the
  // robot's clock by the states received around then (RobotTimeAt), which
  // follow a robot clock that drifts from the host's or waits (a simulated
  // robot on a loaded host) since the offset was measured.
  CaptureThread(std::string name, std::string url, tracker::Camera camera, tracker::StreamTracker* stream,
                const robot::RobotClient& robot, double robot_offset, const Hooks& hooks)
      : name_(std::move(name)), url_(std::move(url)), camera_(camera), stream_(stream), robot_(robot),
        robot_offset_(robot_offset), hooks_(hooks), thread_([this] { Loop(); }) {}
  ~CaptureThread() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  long frames() const { return frames_; }
  bool delivering() const { return delivering_; }
  // The robot's clock at the latest frame's exposure (or grab); −∞ before one.
  double latest_robot_time() const { return latest_robot_time_; }
  // A copy of the latest frame (for the window).
  cv::Mat Latest() const {
    std::lock_guard<std::mutex> lock(latest_mutex_);
    return latest_.clone();
  }
  void KeepLatest(bool keep) { keep_latest_ = keep; }

 private:
  void Loop() {
    std::unique_ptr<tracker::FrameSource> source;
    tracker::Frame frame;
    bool lost = false;
    while (!stop_) {
      if (!source) {
        std::string error;
        source = tracker::OpenSource(url_, "", &error);
        if (!source) {
          if (!lost) hooks_.Note("live: the " + name_ + " camera cannot be opened (" + error + "); retrying");
          lost = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(300));
          continue;
        }
        if (lost) hooks_.Note("live: the " + name_ + " camera is back");
        lost = false;
      }
      if (!source->Grab(&frame) || !source->Retrieve(&frame)) {
        hooks_.Note("live: the " + name_ + " camera stopped delivering frames; reconnecting");
        source.reset();
        lost = true;
        delivering_ = false;
        continue;
      }
      delivering_ = true;
      ++frames_;
      if (!frame.exposure_time) {
        const double t = robot_.RobotTimeAt(frame.t);
        frame.t = std::isfinite(t) ? t : frame.t + robot_offset_;
      }
      latest_robot_time_ = frame.t;
      frame.t -= robot_offset_;
      if (keep_latest_) {
        std::lock_guard<std::mutex> lock(latest_mutex_);
        frame.image.copyTo(latest_);
      }
      stream_->PushFrame(camera_, frame);
    }
  }

  std::string name_, url_;
  tracker::Camera camera_;
  tracker::StreamTracker* stream_;
  const robot::RobotClient& robot_;
  double robot_offset_;
  std::atomic<double> latest_robot_time_{-std::numeric_limits<double>::infinity()};
  const Hooks& hooks_;
  std::atomic<bool> stop_{false}, delivering_{false}, keep_latest_{false};
  std::atomic<long> frames_{0};
  mutable std::mutex latest_mutex_;
  cv::Mat latest_;
  std::thread thread_;
};

// live.window: both cameras side by side, the last sample's tips ringed, in
// a window of its own thread (HighGUI wants one). Needs a display.
class LiveWindow {
 public:
  LiveWindow(const CaptureThread& left, const CaptureThread& right) : left_(left), right_(right) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~LiveWindow() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void Tips(const model::Sample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    tips_ = {s.u_left, s.v_left, s.u_right, s.v_right};
  }

 private:
  void Loop() {
    const std::string title = "autocal live";
    cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
    while (!stop_) {
      cv::Mat l = left_.Latest(), r = right_.Latest();
      if (!l.empty() && !r.empty() && l.rows == r.rows && l.type() == r.type()) {
        std::array<double, 4> tips;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          tips = tips_;
        }
        cv::circle(l, cv::Point(static_cast<int>(tips[0]), static_cast<int>(tips[1])), 10, cv::Scalar(0, 255, 0), 1);
        cv::circle(r, cv::Point(static_cast<int>(tips[2]), static_cast<int>(tips[3])), 10, cv::Scalar(0, 255, 0), 1);
        cv::Mat both;
        cv::hconcat(l, r, both);
        cv::imshow(title, both);
      }
      cv::waitKey(100);
    }
    cv::destroyWindow(title);
  }
  const CaptureThread& left_;
  const CaptureThread& right_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::array<double, 4> tips_{-100, -100, -100, -100};
  std::thread thread_;
};

struct LiveState {
  // Weighted by their sigma as `calibrate` weighs them (σ_ref/σ): σ_ref the
  // median of the samples' at the latest full re-solve, which the running
  // solution's normal equations were weighted with.
  std::vector<model::Sample> samples;
  double sigma_ref = 0;
  bool usable = false;            // the latest re-solve is
  model::Rig estimate;
  Eigen::MatrixXd covariance;     // free × free
  double sigma = 0;               // image-space σ̂
  solver::TipUncertainty tip;
  std::unique_ptr<solver::IncrementalCalibration> incremental;
};

}  // namespace

Outcome Live(const LiveArgs& args, const Console& console) {
  const Hooks hooks = console.StageHooks();
  Job job;
  JobArgs job_args(args.config);
  job_args.out_dir = args.out_dir;
  job_args.default_out_dir = true;
  job_args.command = args.watch.empty() ? "live" : "watch";
  job_args.plan_simulation = false;  // the loop plans its own configurations
  if (Outcome o = LoadJob(job_args, &job, hooks); !o.ok()) return o;
  config::Experiment& e = job.experiment;
  robot::LiveOptions live = e.live;
  if (!args.robot.empty()) live.robot = args.robot;
  if (!args.left.empty()) live.left = args.left;
  if (!args.right.empty()) live.right = args.right;
  if (args.max_configurations > 0) live.stop.max_configurations = args.max_configurations;
  if (args.max_time > 0) live.stop.max_time = args.max_time;
  std::string error;
  if (!live.IsValid(&error)) return Outcome::BadInput(e.path + ": live settings: " + error + ".");
  const model::RigLayout& layout = e.rig.layout;
  if (layout.left.dimensions != 2 || layout.right.dimensions != 2)
    return Outcome::BadInput(e.path + ": the live loop tracks a tip in two two-dimensional cameras (rig.cameras).");

  // --watch: the model to test new samples against.
  const bool watching = !args.watch.empty();
  // The config's rig (its joint limits, cameras' sizes) with the result's
  // values and free set: a result holds no limits.
  model::Rig watched = e.rig;
  config::ResultExtras extras;
  if (watching) {
    config::InputError load_error;
    model::Rig result;
    if (!config::LoadResultRig(args.watch, &result, &load_error, nullptr, &extras))
      return Outcome::BadInput(load_error.Format());
    if (!extras.usable || extras.covariance.rows() == 0 || !std::isfinite(extras.image_sigma))
      return Outcome::BadInput(args.watch + ": --watch needs a usable result with its covariance and image_sigma "
                                            "(what calibrate, run and live write).");
    bool same = result.params.size() == e.rig.params.size();
    for (int i = 0; same && i < result.params.size(); ++i) same = result.params[i].name == e.rig.params[i].name;
    if (!same) return Outcome::BadInput(args.watch + ": this result is of another rig than " + e.path + ".");
    for (int i = 0; i < result.params.size(); ++i) {
      watched.params[i].value = result.params[i].value;
      watched.params[i].free = result.params[i].free;
    }
  }

  const StopScope catch_interrupt;
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };

  // The samples so far: a restart resumes from them.
  const fs::path out_dir(job.out_dir);
  const std::string samples_path = (out_dir / "samples.csv").string();
  LiveState state;
  // This session's moves are numbered after the resumed ones: each move's
  // samples are one cluster of the covariance (model::Sample::move).
  int move_base = 0;
  config::SamplesCsvAppender appender;
  std::vector<std::string> extra{"t", "configuration", "detections", "spread_left", "spread_right",
                                 "quality_left", "quality_right", "recording"};
  if (e.tracker.motion.enabled) extra.push_back("sigma"), extra.push_back("move");  // the moving arm's samples (docs/FORMATS.md)
  const bool resuming = fs::exists(samples_path);
  // Opened first: a file this job cannot append to is refused before it is
  // read as one to resume from.
  if (!appender.Open(samples_path, layout, extra, &error)) return Outcome::BadInput(error + ".");
  if (resuming) {
    config::InputError read_error;
    if (config::ReadSamplesCsv(samples_path, layout, &state.samples, &read_error)) {
      hooks.Note("live: resuming from the " + std::to_string(state.samples.size()) + " samples in " + samples_path);
      // Untimed: an earlier session's joint log is not this one's (their
      // readings are the tracker's, taken from that log at their time).
      for (model::Sample& s : state.samples) {
        s.t = std::numeric_limits<double>::quiet_NaN();
        move_base = std::max(move_base, s.move + 1);
      }
    } else {
      state.samples.clear();
    }
  }

  // The robot: its states feed the tracker's log (the robot's clock).
  std::atomic<tracker::StreamTracker*> stream_ptr{nullptr};
  std::mutex log_mutex;
  // The joint log as taken, for the final solve of a timed rig.
  std::vector<double> log_times;
  std::vector<Eigen::VectorXd> log_rows;
  // States the tracker refuses: the first few said, the rest counted.
  constexpr int kStatesToSay = 5;
  int refused_states = 0;
  std::atomic<int> malformed_reported{0};
  // Declared after what its callbacks use, so that it (and its reader
  // thread) is gone before they are.
  robot::RobotClient client;
  client.OnState([&](const robot::State& s) {
    // Under the lock, which the tracker's end takes too (below): a state
    // that comes as the tracker goes is dropped, never given to it gone.
    std::lock_guard<std::mutex> lock(log_mutex);
    tracker::StreamTracker* st = stream_ptr.load();
    if (!st) return;
    std::vector<double> readings = s.joints;
    readings.insert(readings.end(), s.cameras.begin(), s.cameras.end());
    std::string why;
    if (!st->PushReadings(s.t, readings, &why)) {
      if (++refused_states <= kStatesToSay)
        hooks.Note("live: a robot state was not taken (" + why + ")" +
                   (refused_states == kStatesToSay ? "; further ones are counted, not shown" : ""));
      return;
    }
    log_times.push_back(s.t);
    log_rows.push_back(Eigen::Map<const Eigen::VectorXd>(readings.data(), static_cast<Eigen::Index>(readings.size())));
  });
  client.OnMalformed([&](const std::string& what) {
    if (malformed_reported++ < 5) hooks.Note("live: the robot sent a line autocal does not take: " + what);
  });
  hooks.Note("live: connecting to the robot at " + live.robot + " (for up to " + FormatNumber(live.connect_timeout, 3) +
             " s, live.connect_timeout)…");
  if (!client.Connect(live.robot, layout.NumJoints(), 2, live.connect_timeout, &error))
    return Outcome::BadInput(error + ".");
  double offset = 0, rtt = 0;
  if (!client.EstimateClockOffset(10, &offset, &rtt, &error)) return Outcome::Failed(live.robot + ": " + error + ".");
  hooks.Note("live: connected to " + client.hello().robot + " at " + live.robot + "; its clock runs " +
             ClockDifference(offset) + " this host's (±" + FormatNumber(rtt * 500, 2) + " ms)");

  // The tracker, on the robot's clock: frames stamped by the host at grab,
  // or by the camera at exposure (then on the robot's clock).
  tracker::Options track_options = e.tracker;
  track_options.log_offset = offset;
  // Frames of the moving arm are placed by their exposure time: only frames
  // a camera stamped with it are used (a host's time at grab came out 1.76 px
  // RMS against 0.006 px from the settled samples on a loopback run).
  const bool motion = track_options.motion.enabled;
  if (motion)
    hooks.Note("live: tracker.motion: frames of the moving arm are used from cameras that stamp each frame with "
               "its exposure time (docs/ROBOT_PROTOCOL.md); the summary at the end says how many came");
  tracker::StreamTracker stream(layout, track_options);
  stream_ptr = &stream;
  // Before the tracker goes (on every return from here), the robot's states
  // stop reaching it.
  struct Unhook {
    std::mutex& mutex;
    std::atomic<tracker::StreamTracker*>& stream;
    ~Unhook() {
      std::lock_guard<std::mutex> lock(mutex);
      stream = nullptr;
    }
  } unhook{log_mutex, stream_ptr};
  CaptureThread left("left", live.left, tracker::Camera::kLeft, &stream, client, offset, hooks);
  CaptureThread right("right", live.right, tracker::Camera::kRight, &stream, client, offset, hooks);
  std::unique_ptr<LiveWindow> window;
  if (live.window) {
    if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
      hooks.Note("live: live.window is on, but there is no display (DISPLAY is not set); running headless");
    } else {
      left.KeepLatest(true), right.KeepLatest(true);
      window = std::make_unique<LiveWindow>(left, right);
    }
  }

  // The planner: candidates at the nominal rig (or the watched model).
  const model::Rig& planning_rig = watching ? watched : e.rig;
  plan::Planner planner(planning_rig, e.plan);
  if (!planner.ok()) return Outcome::Failed(e.path + ": " + planner.message());
  for (const model::Sample& s : state.samples) planner.AddVisited(s.readings);
  const int head_run = live.head_run > 0 ? live.head_run : e.plan.min_run;

  // Watching: the drift monitor and what came after an alarm.
  auto recalibrate_after_of = [](const robot::LiveOptions& l, const config::Experiment& x) {
    return l.watch.recalibrate_after > 0 ? l.watch.recalibrate_after : x.plan.count;
  };
  std::unique_ptr<solver::DriftMonitor> monitor;
  if (watching)
    monitor = std::make_unique<solver::DriftMonitor>(watched, extras.covariance, extras.image_sigma,
                                                     live.watch.alarm_probability);
  if (watching) {
    const int dof = layout.left.dimensions + layout.right.dimensions;
    hooks.Note("live: watching " + args.watch + ": each new sample's χ² (its image residual against the result's noise "
               "and uncertainty, " + std::to_string(dof) + " degrees of freedom) is tested against " +
               FormatNumber(solver::ChiSquareQuantile(live.watch.alarm_probability, dof), 3) + " (p < " +
               FormatNumber(live.watch.alarm_probability, 2) + ", live.watch.alarm_probability); two in a row beyond it are a "
               "drift, named after " + std::to_string(live.watch.explain_samples) + " samples and recalibrated after " +
               std::to_string(recalibrate_after_of(live, e)) + ". The watch ends after " +
               std::to_string(live.stop.max_configurations) + " configurations (live.stop.max_configurations, "
               "--max-configurations) or " + FormatNumber(live.stop.max_time, 4) + " s (max_time, --max-time), or at Ctrl-C");
  }
  model::Rig watched_now = watched;
  std::vector<model::Sample> since_alarm;
  solver::DriftDetector detector;
  model::Sample suspect;
  double suspect_chi2 = 0;
  bool explained = false;
  int epoch = 0, alarms = 0, outliers = 0, undisturbed = 0;
  const int recalibrate_after = recalibrate_after_of(live, e);

  solver::CalibrationOptions calibration = e.calibration;
  calibration.reject_outliers = false;
  model::Rig start = e.rig;
  int configurations = 0, refused = 0, refused_in_a_row = 0, new_samples = 0;
  constexpr int kMaxRefusedInARow = 20;
  const int n = e.rig.params.NumFree();
  const int rows = layout.left.dimensions + layout.right.dimensions;

  // σ̂ scales every std; with few residuals beyond the free parameters it is
  // itself uncertain (its relative std is sqrt(2/(N − n))), so the target
  // only counts once there are at least twice as many residuals as free
  // parameters (and 50 more).
  auto redundant = [&] {
    const long residuals = static_cast<long>(state.samples.size()) * rows;
    return residuals >= 2 * n && residuals - n >= 50;
  };
  // This session's samples of the moving arm: their index in state.samples
  // and frame time, for a timed rig's final solve (the loop solves them
  // untimed: the tracker took their readings from the log at that time).
  std::vector<std::pair<size_t, double>> timed;
  int moving_samples = 0;
  std::vector<Thumbnail> thumbnails;  // a detection crop per settled sample, for the report
  auto take_samples = [&]() {
    for (tracker::TrackedSample& t : stream.TakeSamples()) {
      if (t.sample.move >= 0) t.sample.move += move_base;
      std::vector<double> columns{t.t, static_cast<double>(t.configuration), static_cast<double>(t.detections),
                                  t.spread_left, t.spread_right, t.quality_left, t.quality_right,
                                  static_cast<double>(epoch)};
      if (motion) columns.push_back(t.sample.sigma), columns.push_back(t.sample.move);
      if (!appender.Append(t.sample, columns, &error)) hooks.Note("live: " + error);
      const bool moving = t.configuration < 0;
      if (moving) timed.emplace_back(state.samples.size(), t.sample.t);
      t.sample.t = std::numeric_limits<double>::quiet_NaN();
      t.sample.weight = model::WeightOf(t.sample, state.sigma_ref);
      state.samples.push_back(t.sample);
      ++new_samples;
      if (moving) {
        // Many to a move: into the running solution without a line each,
        // and not tested for drift (the monitor's noise is the settled
        // samples'). The next settled sample's line counts them.
        ++moving_samples;
        if (!watching && state.incremental && state.incremental->Moved() <= 1) state.incremental->Add(t.sample);
        continue;
      }
      if (window) window->Tips(t.sample);
      if (!t.thumb_left.empty() && !t.thumb_right.empty())
        thumbnails.push_back({t.configuration, t.thumb_left, t.thumb_right});
      std::ostringstream line;
      line << "live: sample " << state.samples.size() << " (" << configurations << " configurations visited";
      if (moving_samples > 0) line << "; " << moving_samples << " from the moving arm";
      line << ")";
      if (watching) {
        const solver::DriftTest test = monitor->Check(t.sample);
        const int index = static_cast<int>(state.samples.size());
        if (since_alarm.empty()) {
          switch (detector.Observe(test)) {
            case solver::DriftDetector::Verdict::kWithin: ++undisturbed; break;
            case solver::DriftDetector::Verdict::kSuspect: suspect = t.sample; break;
            case solver::DriftDetector::Verdict::kOutlier:
              ++undisturbed, ++outliers;
              hooks.Note("live: sample " + std::to_string(index - 1) +
                         " was an outlier: the sample after it is within the model's noise again");
              break;
            case solver::DriftDetector::Verdict::kDrift:
              ++alarms;
              hooks.Note("live: DRIFT at " + FormatNumber(elapsed(), 4) + " s: samples " + std::to_string(index - 1) + " and " +
                         std::to_string(index) + " are beyond the model's noise (χ² " + FormatNumber(suspect_chi2, 4) +
                         " and " + FormatNumber(test.chi2, 4) + " against " + FormatNumber(test.threshold, 3) + ", p < " +
                         FormatNumber(live.watch.alarm_probability, 2) + " each)");
              ++epoch;
              since_alarm = {suspect, t.sample};
              break;
          }
          suspect_chi2 = test.chi2;
        } else {
          since_alarm.push_back(t.sample);
        }
        if (!since_alarm.empty()) {
          if (!explained && static_cast<int>(since_alarm.size()) >= live.watch.explain_samples) {
            explained = true;
            const solver::DriftExplanation x = monitor->Explain(since_alarm);
            std::ostringstream m;
            m << "live: the drift is best explained by " << x.group << " (";
            for (size_t k = 0; k < x.parameters.size(); ++k)
              m << (k ? ", " : "") << x.parameters[k] << " " << std::showpos << FormatNumber(x.shift[k], 3) << std::noshowpos;
            m << "; χ² " << FormatNumber(x.chi2_before, 4) << " → " << FormatNumber(x.chi2_after, 4) << ", " << FormatNumber(x.size, 3)
              << " std)";
            if (!x.runner_up.empty())
              m << (x.runner_up_margin < 10 ? "; nearly as well by " : "; next best ") << x.runner_up << " (by "
                << FormatNumber(x.runner_up_margin, 3) << " in the information criterion)";
            hooks.Note(m.str());
          }
          if (static_cast<int>(since_alarm.size()) >= recalibrate_after) {
            model::Rig from = watched_now;
            const solver::CalibrationResult r = solver::Calibrate(from, since_alarm, calibration);
            if (r.IsSolutionUsable()) {
              const std::string path = (out_dir / "result.yaml").string();
              if (WriteResultKeepingPrevious(path, r, e, nullptr, hooks).ok())
                hooks.Note("live: recalibrated on the " + std::to_string(since_alarm.size()) +
                           " samples after the drift; new result in " + path);
              watched_now = r.rig;
              monitor = std::make_unique<solver::DriftMonitor>(r.rig, r.covariance, r.image_sigma,
                                                               live.watch.alarm_probability);
              since_alarm.clear();
              explained = false;
              detector.Reset();
              planner.Reset();
            } else {
              hooks.Note("live: recalibration after the drift is not usable yet (" + r.message + "); continuing");
            }
          }
        }
        line << ": χ² " << FormatNumber(test.chi2, 3) << (test.alarm ? " > " : " ≤ ") << FormatNumber(test.threshold, 3)
             << (test.alarm ? " ALARM" : "");
        hooks.Note(line.str());
        continue;
      }
      // Calibrating: a warm re-solve. Incremental — the new sample's block
      // added to the normal equations, O(n²) however many came before —
      // while the estimate stays within a std of where they were linearised;
      // a full warm calibration from the latest estimate otherwise.
      const std::vector<int> free = e.rig.params.FreeIndices();
      if (state.incremental && state.incremental->Moved() <= 1 && state.incremental->Add(t.sample)) {
        state.estimate = state.incremental->Estimate();
        state.covariance = state.incremental->Covariance();
        state.sigma = state.incremental->Sigma();
        state.usable = state.covariance.allFinite();
        state.tip = solver::TipUncertaintyOf(state.estimate, free, state.covariance, state.samples, 256);
      } else if (static_cast<long>(state.samples.size()) * rows > n) {
        state.sigma_ref = model::WeightBySigma(&state.samples);
        const solver::CalibrationResult r = solver::Calibrate(start, state.samples, calibration);
        state.usable = r.IsSolutionUsable();
        state.incremental.reset();
        if (state.usable) {
          start = r.rig;
          state.estimate = r.rig, state.covariance = r.covariance, state.sigma = r.image_sigma;
          state.tip = r.tip_uncertainty;
          state.incremental = std::make_unique<solver::IncrementalCalibration>(r);
        }
      }
      if (state.usable) {
        double worst = 0;
        std::string worst_name;
        for (size_t c = 0; c < free.size(); ++c)
          if (std::sqrt(state.covariance(c, c)) > worst)
            worst = std::sqrt(state.covariance(c, c)), worst_name = state.estimate.params[free[c]].name;
        const double tip = state.tip.median;
        const double per_config = elapsed() / std::max(1, configurations);
        const double needed = tip > live.stop.tip_std && live.stop.tip_std > 0
                                  ? state.samples.size() * (tip / live.stop.tip_std) * (tip / live.stop.tip_std)
                                  : state.samples.size();
        const double left_configs =
            std::min<double>(live.stop.max_configurations - configurations, std::max(0.0, needed - state.samples.size()));
        const double scale = e.unit == "m" ? 1000 : 1;
        const std::string u = e.unit == "m" ? "mm" : e.unit;
        const double m = static_cast<double>(state.samples.size()) * rows;
        const double rms = state.sigma * std::sqrt(std::max(0.0, m - n) / m);  // σ̂ = sqrt(Σr²/(m − n))
        line << ": RMS " << FormatNumber(rms, 3) << " px, σ̂ " << FormatNumber(state.sigma, 3) << " px, worst std " << FormatNumber(worst, 3) << " ("
             << worst_name
             << "), tip σ " << FormatNumber(tip * scale, 3) << " " << u << " (target " << FormatNumber(live.stop.tip_std * scale, 3) << " "
             << u << ")";
        if (!redundant()) {
          line << ", σ̂ not yet reliable (" << state.samples.size() * rows << " residuals for " << n << " parameters)";
        } else if (tip <= live.stop.tip_std) {
          line << ", target reached";
        } else if (configurations >= live.stop.max_configurations) {
          line << ", all " << live.stop.max_configurations << " configurations (max_configurations) visited";
        } else {
          // By the tip σ's 1/√N, at this session's pace, within max_time.
          const double to_go = std::min(left_configs * per_config, live.stop.max_time - elapsed());
          line << ", about " << (to_go >= 120 ? FormatNumber(to_go / 60, 2) + " min" : FormatNumber(std::max(1.0, std::ceil(to_go)), 3) + " s")
               << " to go";
        }
      } else {
        line << ": " << (static_cast<long>(state.samples.size()) * rows > n ? "not yet identifiable"
                                                                            : "too few samples to solve yet");
      }
      hooks.Note(line.str());
    }
  };
  auto target_met = [&] {
    if (watching) return false;
    return state.usable && redundant() && state.tip.valid && state.tip.median <= live.stop.tip_std;
  };
  auto keep_going = [&] { return !hooks.StopRequested(); };

  // The loop: the next configuration (a run of them per head pose), the move,
  // the dwell; samples come out of the tracker as settled windows close.
  int head = -1, run_left = 0;
  std::string stop_reason;
  while (true) {
    take_samples();
    if (hooks.StopRequested()) {
      stop_reason = "stopped by Ctrl-C";
      break;
    }
    if (target_met()) {
      stop_reason = "the predicted tip uncertainty reached its target";
      break;
    }
    if (configurations >= live.stop.max_configurations) {
      stop_reason = "max_configurations reached";
      break;
    }
    if (elapsed() >= live.stop.max_time) {
      stop_reason = "max_time reached";
      break;
    }
    if (!client.connected()) {
      stop_reason = "the robot disconnected";
      break;
    }
    int c = run_left > 0 && head >= 0 ? planner.NextBest(head) : -1;
    if (c < 0) {
      c = planner.NextBest();
      if (c < 0) {
        stop_reason = "the planner has no configuration left";
        break;
      }
      head = planner.HeadPoseOf(c);
      run_left = head_run;
    }
    const Eigen::VectorXd& q = planner.Candidate(c);
    const int nj = layout.NumJoints();
    const long id = client.SendMove(std::vector<double>(q.data(), q.data() + nj),
                                    std::vector<double>(q.data() + nj, q.data() + nj + 2));
    if (id < 0) {
      stop_reason = "the robot disconnected";
      break;
    }
    std::string reason;
    const auto end = client.WaitForMove(id, live.move_timeout, live.move_timeout * 3 + 10, &reason, keep_going);
    if (end == robot::RobotClient::MoveEnd::kStopped) continue;  // Ctrl-C: the loop's top stops
    if (end == robot::RobotClient::MoveEnd::kDisconnected) {
      stop_reason = "the robot disconnected";
      break;
    }
    if (end != robot::RobotClient::MoveEnd::kReached) {
      ++refused;
      hooks.Note(std::string("live: move ") + std::to_string(id) +
                 (end == robot::RobotClient::MoveEnd::kRefused ? " refused (" + reason + ")"
                                                               : " not reached within " + FormatNumber(live.move_timeout, 3) +
                                                                     " s") +
                 "; that configuration is skipped");
      planner.Exclude(c);
      run_left = 0;  // the next run starts afresh
      if (++refused_in_a_row == kMaxRefusedInARow) {
        stop_reason = "the robot refused or did not reach " + std::to_string(kMaxRefusedInARow) +
                      " moves in a row (are the rig's joint limits the robot's?)";
        break;
      }
      continue;
    }
    refused_in_a_row = 0;
    planner.AddCandidate(c);
    ++configurations;
    --run_left;
    const double reached = client.LastState().t;
    client.WaitForRobotTime(reached + live.dwell, live.dwell * 3 + 10, keep_going);
  }

  // The end: the last windows close with the streams, once both cameras'
  // frames have caught up with the robot's last state (frames a loaded host
  // has yet to decode are not lost), within 10 s; a camera that is away is
  // not waited for.
  {
    const double until = client.LastState().t;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    auto behind = [&](const CaptureThread& c) { return c.delivering() && c.latest_robot_time() < until; };
    while ((behind(left) || behind(right)) && !hooks.StopRequested() && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  window.reset();
  left.Stop();
  right.Stop();
  client.Close();
  stream.Finish();
  take_samples();
  hooks.Note("live: " + stop_reason + " after " + std::to_string(configurations) + " configurations (" +
             std::to_string(refused) + " skipped), " + std::to_string(new_samples) + " new samples, " +
             std::to_string(state.samples.size()) + " in " + samples_path + "; " + FormatNumber(elapsed(), 4) + " s");
  {
    std::lock_guard<std::mutex> lock(log_mutex);
    if (refused_states > kStatesToSay)
      hooks.Note("live: " + std::to_string(refused_states) + " robot states were not taken in all");
  }
  const tracker::Stats stats = stream.GetStats();
  const std::string tracking = tracker::FormatStats(stats);
  if (!tracking.empty()) hooks.Note(tracking.substr(0, tracking.size() - 1));  // what the frames gave, as `run` says it
  if (stop_reason == "stopped by Ctrl-C")
    return Outcome::Failed("stopped by Ctrl-C; the " + std::to_string(state.samples.size()) + " samples are in " +
                           samples_path + ", and `autocal live` again resumes from them.");
  if (watching) {
    hooks.Note("live: watched " + std::to_string(new_samples) + " samples: " + std::to_string(alarms) +
               " drift(s), " + std::to_string(outliers) + " lone outlier(s), " + std::to_string(undisturbed) +
               " samples within the model's noise");
    return Outcome::Ok();
  }
  if (state.samples.empty()) return Outcome::Failed("no configuration gave a sample; the tracker says:\n" + tracking);
  // Then what `run` does with samples. A timed rig (solver.time_offset)
  // solves this session's samples of the moving arm against the joint log
  // taken, its offsets started at the clock offset measured (the samples' t
  // is the host's clock, the log the robot's); samples resumed from an
  // earlier session stay untimed.
  SampleSet data;
  data.samples = state.samples;
  data.origin = samples_path;
  data.work = e;
  data.tracking = tracking;
  data.thumbnails = thumbnails;
  if (e.rig.layout.timed && !timed.empty()) {
    std::shared_ptr<const model::JointTrajectory> log;
    {
      std::lock_guard<std::mutex> lock(log_mutex);
      log = std::make_shared<model::JointTrajectory>(log_times, log_rows);
    }
    for (const auto& [index, t] : timed) data.samples[index].t = t, data.samples[index].log = log;
    for (const model::ClockParam name : {model::kLeftTimeOffset, model::kRightTimeOffset})
      data.work.rig.params[data.work.rig.params.Find(model::ClockParameterName(name))].value = offset;
    hooks.Note("live: the " + std::to_string(timed.size()) + " samples of the moving arm are solved against the "
               "joint log, the clock offsets started at the robot's clock measured at the start (" +
               ClockDifference(offset) + " this host's)");
  }
  return CalibrateAndReport(job, data, console);
}

Outcome SimRobotCommand(const SimRobotArgs& args, const Console& console) {
  const Hooks hooks = console.StageHooks();
  Job job;
  JobArgs job_args(args.config);
  job_args.plan_simulation = false;  // the robot serves the truth wherever it is sent
  if (Outcome o = LoadJob(job_args, &job, hooks); !o.ok()) return o;
  const config::Experiment& e = job.experiment;
  const config::SimulateSpec* sim = e.simulation();
  if (!sim)
    return Outcome::BadInput(args.config + ": sim-robot simulates the rig of a data.simulate section (its truth and "
                                           "recording settings).");
  robot::SimRobot robot(sim->truth, sim->recording, e.sim_robot);
  std::string error;
  if (!robot.Start(args.port, &error)) return Outcome::BadInput(error + ".");
  console.Line("sim-robot: the true rig of " + args.config + " on tcp://127.0.0.1:" + std::to_string(robot.port()) +
               ", its cameras on http://127.0.0.1:" + std::to_string(robot.camera_port()) +
               "/left.mjpg and /right.mjpg; Ctrl-C stops it");
  const StopScope catch_interrupt;
  size_t shown = 0;
  bool behind = false;
  while (!hooks.StopRequested() && (args.duration <= 0 || robot.Elapsed() < args.duration)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::vector<std::string> events = robot.Events();
    for (; shown < events.size(); ++shown) console.Line("sim-robot: " + events[shown]);
    if (!behind && robot.Held() > 0.5) {
      behind = true;
      console.Line("sim-robot: the renders fall behind real time (a busy host, or more frames a second than it "
                   "renders): the simulation waits for them, and its clock with it, which then runs behind this "
                   "host's");
    }
  }
  robot.Stop();
  if (robot.Held() > 0.05)
    console.Line("sim-robot: the renders fell behind real time, and the simulation waited " + FormatNumber(robot.Held(), 3) +
                 " s for them in " + FormatNumber(robot.Elapsed(), 4) + " s of its own: its arm, its clock and its faults "
                 "waited too, so no frame was skipped");
  return Outcome::Ok();
}

}  // namespace autocal::app
