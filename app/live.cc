#include "app/live.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <thread>

#include "app/commands.h"
#include "app/pipeline.h"
#include "base/numbers.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "live/acquire.h"
#include "live/tcp_robot.h"
#include "robot/sim_robot.h"
#include "ros1/ros1.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

// The session's settings: the config's live section with the command line's
// overrides.
live::LiveOptions LiveSettings(const config::Experiment& e, const LiveArgs& args) {
  live::LiveOptions o = e.live;
  if (!args.robot.empty()) o.robot = args.robot;
  if (!args.left.empty()) o.left = args.left;
  if (!args.right.empty()) o.right = args.right;
  if (args.max_configurations > 0) o.stop.max_configurations = args.max_configurations;
  if (args.max_time > 0) o.stop.max_time = args.max_time;
  return o;
}

// --watch: the config's rig (its joint limits, cameras' sizes) with the
// result's values and free set (a result holds no limits), its covariance
// and σ̂, into `job`.
Outcome LoadWatched(const std::string& path, const config::Experiment& e, live::LiveJob* job) {
  config::InputError error;
  model::Rig result;
  config::ResultExtras extras;
  if (!config::LoadResultRig(path, &result, &error, nullptr, &extras)) return Outcome::BadInput(error.Format());
  if (!extras.usable || extras.covariance.rows() == 0 || !std::isfinite(extras.image_sigma))
    return Outcome::BadInput(path + ": --watch needs a usable result with its covariance and image_sigma (what "
                                    "calibrate, run and live write).");
  bool same = result.params.size() == e.rig.params.size();
  for (int i = 0; same && i < result.params.size(); ++i) same = result.params[i].name == e.rig.params[i].name;
  if (!same) return Outcome::BadInput(path + ": this result is of another rig than " + e.path + ".");
  job->watched = e.rig;
  for (int i = 0; i < result.params.size(); ++i) {
    job->watched.params[i].value = result.params[i].value;
    job->watched.params[i].free = result.params[i].free;
  }
  job->watched_covariance = extras.covariance;
  job->watched_sigma = extras.image_sigma;
  job->watched_path = path;
  return Outcome::Ok();
}

}  // namespace

// LoadJob → AcquireLive → CalibrateAndReport, with the samples kept in the
// job's folder as they come (and resumed from there).
Outcome Live(const LiveArgs& args, const Console& console) {
  const Hooks hooks = console.StageHooks();
  Job job;
  JobArgs job_args(args.config);
  job_args.out_dir = args.out_dir;
  job_args.default_out_dir = true;
  job_args.command = args.watch.empty() ? "live" : "watch";
  job_args.plan_simulation = false;  // the loop plans its own configurations
  if (Outcome o = LoadJob(job_args, &job, hooks); !o.ok()) return o;
  const config::Experiment& e = job.experiment;
  live::LiveJob session;
  session.rig = e.rig, session.config = e.path, session.unit = e.unit;
  session.calibration = e.calibration, session.tracker = e.tracker, session.plan = e.plan;
  session.live = LiveSettings(e, args);
  std::string error;
  if (!session.live.IsValid(&error)) return Outcome::BadInput(e.path + ": live settings: " + error + ".");
  const model::RigLayout& layout = e.rig.layout;
  if (layout.left.dimensions != 2 || layout.right.dimensions != 2)
    return Outcome::BadInput(e.path + ": the live loop tracks a tip in two two-dimensional cameras (rig.cameras).");
  const bool watching = !args.watch.empty();
  if (watching)
    if (Outcome o = LoadWatched(args.watch, e, &session); !o.ok()) return o;

  // The samples so far, resumed; each new one appended and flushed at once.
  const fs::path out_dir(job.out_dir);
  const std::string samples_path = (out_dir / "samples.csv").string();
  session.kept_where = samples_path;
  config::SamplesCsvAppender appender;
  std::vector<std::string> extra{"t", "configuration", "detections", "spread_left", "spread_right",
                                 "quality_left", "quality_right", "recording"};
  const bool motion = e.tracker.motion.enabled;
  if (motion) extra.push_back("sigma"), extra.push_back("move");  // the moving arm's samples (docs/FORMATS.md)
  const bool resuming = fs::exists(samples_path);
  // Opened first: a file this job cannot append to is refused before it is
  // read as one to resume from.
  if (!appender.Open(samples_path, layout, extra, &error)) return Outcome::BadInput(error + ".");
  if (resuming) {
    config::InputError read_error;
    if (config::ReadSamplesCsv(samples_path, layout, &session.resumed, &read_error)) {
      hooks.Note("live: resuming from the " + std::to_string(session.resumed.size()) + " samples in " + samples_path);
      // Untimed: an earlier session's joint log is not this one's (their
      // readings are the tracker's, taken from that log at their time).
      for (model::Sample& s : session.resumed) s.t = std::numeric_limits<double>::quiet_NaN();
    } else {
      session.resumed.clear();
    }
  }
  session.keep = [&](const tracker::TrackedSample& t, int epoch, std::string* why) {
    std::vector<double> columns{t.t, static_cast<double>(t.configuration), static_cast<double>(t.detections),
                                t.spread_left, t.spread_right, t.quality_left, t.quality_right,
                                static_cast<double>(epoch)};
    if (motion) columns.push_back(t.sample.sigma), columns.push_back(t.sample.move);
    return appender.Append(t.sample, columns, why);
  };
  session.publish = [&](const solver::CalibrationResult& r) {
    const std::string path = (out_dir / "result.yaml").string();
    return WriteResultKeepingPrevious(path, r, e, nullptr, hooks).ok() ? path : std::string();
  };

  const StopScope catch_interrupt;
  std::unique_ptr<live::Robot> robot;
  if (session.live.IsRos()) {
    robot = ros1::MakeRobot(session.live, layout, &error);
    if (!robot) return Outcome::BadInput(e.path + ": live.robot is a ROS robot, but " + error + ".");
  } else {
    robot = live::MakeTcpRobot(session.live);
  }
  const Staged<tracker::SampleSet> acquired = live::AcquireLive(session, *robot, hooks);
  if (!acquired.outcome.ok() || watching) return acquired.outcome;

  // Then what `run` does with samples. A timed rig (solver.time_offset)
  // solves this session's samples of the moving arm against the joint log
  // taken, its offsets started at the robot's clock offset measured (the
  // samples' t is the host's clock, the log the robot's).
  SampleSet data{acquired.value, e};
  const int timed = static_cast<int>(std::count_if(data.samples.begin(), data.samples.end(),
                                                   [](const model::Sample& s) { return s.Timed(); }));
  if (e.rig.layout.timed && timed > 0) {
    for (const model::ClockParam name : {model::kLeftTimeOffset, model::kRightTimeOffset})
      data.work.rig.params[data.work.rig.params.Find(model::ClockParameterName(name))].value = data.clock_offset;
    hooks.Note("live: the " + std::to_string(timed) + " samples of the moving arm are solved against the joint log, "
               "the clock offsets started at the robot's clock measured at the start");
  } else {
    // Untimed rigs take the tracker's readings, as the loop did.
    for (model::Sample& s : data.samples) s.t = std::numeric_limits<double>::quiet_NaN(), s.log = nullptr;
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
  if (!args.ros && (args.raw_images || args.stamp_delay != 0))
    return Outcome::BadInput("sim-robot: --raw-images and --stamp-delay are for --ros.");
  robot::SimRobot robot(sim->truth, sim->recording, e.sim_robot);
  std::string error;
  std::unique_ptr<ros1::SimNode> node;
  if (args.ros) {
    ros1::SimServeOptions serve;
    serve.topics = e.live.ros, serve.raw_images = args.raw_images, serve.stamp_delay = args.stamp_delay;
    node = ros1::ServeSimRobot(robot, sim->truth.layout, serve, &error);
    if (!node) return Outcome::BadInput("sim-robot --ros: " + error + ".");
    const live::RosRobotOptions& t = e.live.ros;
    const std::string images = args.raw_images ? "" : "/compressed";
    console.Line("sim-robot: the true rig of " + args.config + " as a ROS robot: " + t.joint_states + ", " +
                 t.left_image + images + " and " + t.right_image + images + " published, moves taken on " +
                 t.command + (t.head_command.empty() || t.head_command == t.command ? "" : " and " + t.head_command) +
                 "; Ctrl-C stops it");
  } else {
    if (!robot.Start(args.port, &error)) return Outcome::BadInput(error + ".");
    console.Line("sim-robot: the true rig of " + args.config + " on tcp://127.0.0.1:" + std::to_string(robot.port()) +
                 ", its cameras on http://127.0.0.1:" + std::to_string(robot.camera_port()) +
                 "/left.mjpg and /right.mjpg; Ctrl-C stops it");
  }
  console.Line("sim-robot: its clock read " + FormatFixed(robot.RobotTime(0), 6) +
               " s at the simulation's start, from which the faults' times count");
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
  node.reset();
  robot.Stop();
  if (robot.Held() > 0.05)
    console.Line("sim-robot: the renders fell behind real time, and the simulation waited " + FormatNumber(robot.Held(), 3) +
                 " s for them in " + FormatNumber(robot.Elapsed(), 4) + " s of its own: its arm, its clock and its faults "
                 "waited too, so no frame was skipped");
  return Outcome::Ok();
}

}  // namespace autocal::app
