#include "config/experiment.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <filesystem>
#include <sstream>
#include <tuple>

#include "config/samples_csv.h"
#include "config/rig_yaml.h"
#include "config/sections.h"
#include "config/simulate_yaml.h"
#include "tracker/source.h"

namespace autocal::config {

namespace fs = std::filesystem;

std::vector<std::pair<std::string, std::vector<std::string>>> OptionKeys() {
  return {{"solver", [] {
             auto names = SolverKeys().Names();
             names.push_back("time_offset");
             names.push_back("tip_shift");
             return names;
           }()},
          {"solver.time_offset", {"free", "start", "drift"}},
          {"tracker.motion", TrackerMotionKeys().Names()},
          {"data.simulate.motion", MotionKeys().Names()},
          {"check", IdentifiabilityKeys().Names()},
          {"tracker", [] {
             auto names = TrackerKeys().Names();
             names.push_back("motion");
             return names;
           }()},
          {"validation", ValidationKeys().Names()},
          {"data.simulate.recording", RecordingKeys().Names()},
          {"data.simulate.noise", NoiseKeys().Names()},
          {"plan", [] {
             auto names = PlanKeys().Names();
             names.push_back("exclude");
             return names;
           }()},
          {"live", [] {
             auto names = LiveKeys().Names();
             names.push_back("stop");
             names.push_back("watch");
             return names;
           }()},
          {"live.stop", LiveStopKeys().Names()},
          {"live.robot.ros", [] {
             auto names = RosRobotKeys().Names();
             names.push_back("joints");
             return names;
           }()},
          {"live.watch", WatchKeys().Names()},
          {"sim_robot", [] {
             auto names = SimRobotKeys().Names();
             names.push_back("faults");
             return names;
           }()}};
}

namespace {

// ---------------------------------------------------------------- reading


// A map of rig readings to sensor_msgs/JointState names (data.recording.joints,
// live.robot.ros.joints), each reading one of the rig's.
std::vector<std::pair<std::string, std::string>> JointStateNames(const YAML::Node& j, const std::string& where,
                                                                 const model::RigLayout& layout) {
  if (!j.IsMap()) Fail(j, where + " maps rig readings to JointState names, e.g. {joint_1: shoulder_pan_joint}.");
  const std::vector<std::string> readings = layout.ReadingNames();
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& kv : j) {
    const std::string reading = String(kv.first, where);
    if (std::find(readings.begin(), readings.end(), reading) == readings.end()) {
      std::string list;
      for (const std::string& x : readings) list += (list.empty() ? "" : ", ") + x;
      Fail(kv.first, where + ": '" + reading + "' is not one of the rig's readings (" + list + ").");
    }
    out.emplace_back(reading, String(kv.second, where + "." + reading));
  }
  return out;
}

// data.recording.bag: one file or a list, the topics, and the joints' names.
RecordingData ParseBagRecording(const YAML::Node& r, const std::string& config_path, Experiment* e) {
  CheckKeys(r, "data.recording", {"bag", "joint_states", "left_image", "right_image", "joints", "log_offset"});
  RecordingFiles files;
  const YAML::Node b = r["bag"];
  if (b.IsSequence()) {
    if (b.size() == 0) Fail(b, "data.recording.bag is an empty list; give the bag's files in order.");
    for (const YAML::Node& f : b) files.bag.files.push_back(ConfigPath(f, "data.recording.bag", config_path));
  } else {
    files.bag.files.push_back(ConfigPath(b, "data.recording.bag", config_path));
  }
  auto topic = [&](const char* key, std::string* out) {
    if (!r[key]) return;
    *out = String(r[key], std::string("data.recording.") + key);
    if (out->empty()) Fail(r[key], std::string("data.recording.") + key + " is empty; give the topic's name.");
  };
  topic("joint_states", &files.bag.joint_states);
  topic("left_image", &files.bag.left_image);
  topic("right_image", &files.bag.right_image);
  if (const YAML::Node j = r["joints"]) files.bag.joints = JointStateNames(j, "data.recording.joints", e->rig.layout);
  if (r["log_offset"]) e->tracker.log_offset = Number(r["log_offset"], "data.recording.log_offset");
  return {files};
}

RecordingData ParseRecording(const YAML::Node& r, const std::string& config_path, Experiment* e) {
  if (r["bag"]) {
    for (const char* k : {"left_video", "right_video", "left_timestamps", "right_timestamps", "joint_log"})
      if (r[k])
        Fail(r[k], std::string("data.recording has both a bag and ") + k +
                       "; a recording is a bag (its topics) or videos with a joint log, not both.");
    return ParseBagRecording(r, config_path, e);
  }
  CheckKeys(r, "data.recording",
            {"left_video", "right_video", "left_timestamps", "right_timestamps", "joint_log", "log_offset", "bag",
             "joint_states", "left_image", "right_image", "joints"});
  for (const char* k : {"joint_states", "left_image", "right_image", "joints"})
    if (r[k]) Fail(r[k], std::string("data.recording.") + k + " names a topic of a bag; give the bag too (data.recording.bag).");
  for (const std::string k : {"left_video", "right_video", "joint_log"})
    if (!r[k]) Fail(r, "data.recording needs '" + k + "'.");
  // A stream is a video file, an image folder, camera:N or a URL; only paths
  // are resolved against the config's folder.
  auto stream = [&](const char* key) {
    const std::string v = String(r[key], std::string("data.recording.") + key);
    return tracker::KindOf(v) == tracker::SourceKind::kLive ? v : ConfigPath(r[key], key, config_path);
  };
  auto optional = [&](const char* key) { return r[key] ? ConfigPath(r[key], key, config_path) : std::string(); };
  if (r["log_offset"]) e->tracker.log_offset = Number(r["log_offset"], "data.recording.log_offset");
  RecordingFiles files;
  files.left_video = stream("left_video"), files.right_video = stream("right_video");
  files.left_timestamps = optional("left_timestamps"), files.right_timestamps = optional("right_timestamps");
  files.joint_log = ConfigPath(r["joint_log"], "joint_log", config_path);
  return {files};
}

void ParseLive(const YAML::Node& node, Experiment* e) {
  // live.robot is an address, or {ros: {…}}: a ROS robot and its topics.
  const YAML::Node robot = node["robot"];
  if (robot && robot.IsMap()) {
    CheckKeys(robot, "live.robot", {"ros"});
    const YAML::Node ros = robot["ros"];
    if (!ros || !(ros.IsMap() || ros.IsNull()))
      Fail(robot, "live.robot is an address (tcp://HOST:PORT, ros:///) or {ros: {…}}, a ROS robot's topics.");
    if (ros.IsMap()) {
      CheckKeys(ros, "live.robot.ros", [] {
        auto names = RosRobotKeys().Names();
        names.push_back("joints");
        return names;
      }());
      RosRobotKeys().Read(ros, "live.robot.ros", &e->live.ros, {"joints"});
      if (ros["joints"]) e->live.ros.joints = JointStateNames(ros["joints"], "live.robot.ros.joints", e->rig.layout);
    }
    e->live.robot = "ros:///";
  }
  LiveKeys().Read(node, "live", &e->live, {"stop", "watch", "robot"});
  if (robot && !robot.IsMap()) e->live.robot = String(robot, "live.robot");
  if (node["stop"]) LiveStopKeys().Read(node["stop"], "live.stop", &e->live.stop);
  if (node["watch"]) WatchKeys().Read(node["watch"], "live.watch", &e->live.watch);
  std::string error;
  if (!e->live.IsValid(&error)) Fail(node, "live settings: " + error + ".");
}

void ParseSimRobot(const YAML::Node& node, Experiment* e) {
  SimRobotKeys().Read(node, "sim_robot", &e->sim_robot, {"faults"});
  if (node["faults"]) {
    const YAML::Node faults = node["faults"];
    if (!faults.IsSequence())
      Fail(faults, "sim_robot.faults must be a list such as [{kind: camera_outage, camera: left, at: 20, duration: 2}].");
    std::vector<std::string> names;
    for (const auto& p : e->rig.params.all()) names.push_back(p.name);
    for (const auto& f : faults) {
      CheckKeys(f, "a fault", {"kind", "at", "duration", "camera", "fraction", "move", "parameter", "delta"});
      if (!f["kind"]) Fail(f, "a fault needs a kind: drop_frames, camera_outage, joint_gap, refuse_move, never_reach or bump.");
      robot::Fault fault;
      const std::string kind = String(f["kind"], "fault.kind");
      const std::vector<std::string> kinds = robot::FaultKindNames().List();
      if (!robot::FaultKindNames().Parse(kind, &fault.kind))
        Fail(f["kind"], "unknown fault kind '" + kind + "'" + DidYouMean(kind, kinds) + "; kinds are " + Join(kinds) + ".");
      if (f["at"]) fault.at = Number(f["at"], "fault.at");
      if (f["duration"]) fault.duration = Number(f["duration"], "fault.duration");
      if (f["fraction"]) fault.fraction = Number(f["fraction"], "fault.fraction");
      if (f["move"]) fault.move = static_cast<long>(Integer(f["move"], "fault.move", 1, 1000000));
      if (f["delta"]) fault.delta = Number(f["delta"], "fault.delta");
      if (f["camera"]) {
        const std::string cam = String(f["camera"], "fault.camera");
        if (cam == "left") fault.camera = 0;
        else if (cam == "right") fault.camera = 1;
        else if (cam == "both") fault.camera = 2;
        else Fail(f["camera"], "fault.camera must be left, right or both.");
      }
      if (f["parameter"]) {
        fault.parameter = String(f["parameter"], "fault.parameter");
        if (e->rig.params.Find(fault.parameter) < 0)
          Fail(f["parameter"], "'" + fault.parameter + "' is not a parameter of this rig" +
                                   DidYouMean(fault.parameter, names) + ".");
      }
      if (fault.kind == robot::Fault::Kind::kBump && fault.parameter.empty())
        Fail(f, "a bump names the parameter it changes (parameter: head.2.theta_off) and by how much (delta).");
      e->sim_robot.faults.push_back(fault);
    }
  }
  std::string error;
  if (!e->sim_robot.IsValid(&error)) Fail(node, "sim_robot settings: " + error + ".");
}

// solver.time_offset: {free, start, drift}: the rig becomes timed
// (model/rig.h), each camera's offset to the joint log a parameter started at
// `start` (a number, or {left, right}; default the recording's log_offset),
// and with drift: true each camera's drift rate too, started at 0.
void ParseTimeOffset(const YAML::Node& node, const YAML::Node& root, Experiment* e) {
  if (!node.IsMap()) Fail(node, "solver.time_offset must be a mapping, e.g. {free: true, start: 0.013}.");
  CheckKeys(node, "solver.time_offset", {"free", "start", "drift"});
  model::RigLayout layout = e->rig.layout;
  layout.timed = true;
  e->rig = model::WithLayout(e->rig, layout);
  const bool free = node["free"] ? Boolean(node["free"], "solver.time_offset.free") : true;
  const bool recorded = root["data"] && root["data"]["recording"] && root["data"]["recording"]["log_offset"];
  double left = recorded ? Number(root["data"]["recording"]["log_offset"], "data.recording.log_offset") : 0.0;
  double right = left;
  if (const YAML::Node start = node["start"]; start) {
    if (start.IsMap()) {
      CheckKeys(start, "solver.time_offset.start", {"left", "right"});
      if (start["left"]) left = Number(start["left"], "solver.time_offset.start.left");
      if (start["right"]) right = Number(start["right"], "solver.time_offset.start.right");
    } else {
      left = right = Number(start, "solver.time_offset.start");
    }
    if (!(std::abs(left) <= 10 && std::abs(right) <= 10))
      Fail(start, "solver.time_offset.start is in seconds (joint-log clock minus camera clock), at most 10 s either way.");
  }
  const bool drift = node["drift"] && Boolean(node["drift"], "solver.time_offset.drift");
  if (drift && !free)
    Fail(node["drift"], "solver.time_offset.drift frees the clocks' drift rates, which needs their offsets free "
                        "too: drop 'free: false' or the drift.");
  using model::ClockParameterName;
  for (const auto& [offset, rate, v] : {std::tuple{model::kLeftTimeOffset, model::kLeftTimeDrift, left},
                                        std::tuple{model::kRightTimeOffset, model::kRightTimeDrift, right}}) {
    model::Parameter& p = e->rig.params[e->rig.params.Find(ClockParameterName(offset))];
    p.value = v;
    p.free = free;
    e->rig.params[e->rig.params.Find(ClockParameterName(rate))].free = drift;
  }
}

// solver.tip_shift: auto (the default), true or false. With true each
// camera's shift of the tracked tips along the pointer is a free parameter,
// left.tip_shift and right.tip_shift (model/rig.h), started at 0.
void ParseTipShift(const YAML::Node& node, Experiment* e) {
  if (node.IsScalar() && node.Scalar() == "auto") return;
  if (!node.IsScalar() || (node.Scalar() != "true" && node.Scalar() != "false"))
    Fail(node, "solver.tip_shift is auto (fitted when the tracker measures a soft lens), true or false.");
  e->tip_shift = Boolean(node, "solver.tip_shift");
  if (*e->tip_shift) e->rig = model::WithTipShift(e->rig);
}

void ParseDocument(const YAML::Node& root, Experiment* e) {
  if (!root || root.IsNull())
    Fail(root, "the config is empty; it needs at least 'rig' and 'data' (see docs/CONFIG.md).");
  CheckKeys(root, "the config",
            {"autocal", "name", "unit", "rig", "data", "solver", "check", "tracker", "validation", "plan", "live",
             "sim_robot"});
  if (root["autocal"]) Integer(root["autocal"], "autocal (the config format version; this autocal reads 1)", 1, 1);
  if (root["name"]) e->name = String(root["name"], "name");
  if (e->name.empty() || e->name.find_first_of("/\\") != std::string::npos || e->name == "." || e->name == "..")
    Fail(root["name"] ? root["name"] : root, "name must be a plain word (it names the output folder), not '" +
                                                 e->name + "'.");
  if (root["unit"]) e->unit = String(root["unit"], "unit");
  if (!root["rig"]) Fail(root, "the config needs a 'rig' section (arm, head, cameras).");
  e->rig = ParseRig(root["rig"]);
  // Without a data section the samples come from the command line
  // (`calibrate --samples`, `run --samples`): SamplesData with no path.
  const YAML::Node data = root["data"] ? root["data"] : YAML::Node(YAML::NodeType::Map);
  CheckKeys(data, "data", {"samples", "simulate", "recording", "joint_log"});
  if (data["joint_log"] && !data["samples"])
    Fail(data["joint_log"], "data.joint_log goes with data.samples (a recording names its joint_log itself).");
  if (root["data"] && static_cast<bool>(data["samples"]) + static_cast<bool>(data["simulate"]) +
                              static_cast<bool>(data["recording"]) != 1)
    Fail(data, "data needs exactly one of 'samples' (a CSV file), 'recording' (videos and a joint log) or 'simulate'.");
  // The option sections first: data.recording's log_offset lands in the
  // tracker's options.
  if (root["solver"]) SolverKeys().ReadValid(root["solver"], "solver", &e->calibration, {"time_offset", "tip_shift"});
  if (root["solver"] && root["solver"]["time_offset"]) ParseTimeOffset(root["solver"]["time_offset"], root, e);
  if (root["solver"] && root["solver"]["tip_shift"]) ParseTipShift(root["solver"]["tip_shift"], e);
  if (root["check"]) IdentifiabilityKeys().ReadValid(root["check"], "check", &e->identifiability);
  if (root["tracker"]) {
    if (root["tracker"]["motion"])
      TrackerMotionKeys().Read(root["tracker"]["motion"], "tracker.motion", &e->tracker.motion);
    TrackerKeys().ReadValid(root["tracker"], "tracker", &e->tracker, {"motion"});
  }
  if (root["validation"]) ValidationKeys().ReadValid(root["validation"], "validation", &e->validation);
  if (root["plan"]) ParsePlan(root["plan"], "plan", e->rig, &e->plan);
  if (root["live"]) ParseLive(root["live"], e);
  if (root["sim_robot"]) ParseSimRobot(root["sim_robot"], e);
  if (data["recording"]) e->data = ParseRecording(data["recording"], e->path, e);
  else if (data["samples"])
    e->data = SamplesData{ConfigPath(data["samples"], "data.samples", e->path),
                          data["joint_log"] ? ConfigPath(data["joint_log"], "data.joint_log", e->path) : std::string()};
  else if (data["simulate"]) e->data = ParseSimulate(data["simulate"], e->rig, e->path, &e->plan);
  else e->data = SamplesData{};
  if (e->rig.layout.timed && e->calibration.residual == model::ResidualKind::kTask)
    Fail(root["solver"]["time_offset"], "the time offsets are parameters of the image residual; with residual: "
                                        "task drop solver.time_offset.");
  if (e->rig.layout.tip_shift && e->calibration.residual == model::ResidualKind::kTask)
    Fail(root["solver"]["tip_shift"], "the tip shifts are parameters of the image residual; with residual: task "
                                      "drop solver.tip_shift.");
}

// ---------------------------------------------------------------- writing

// `path` relative to `folder` when it lies inside it; otherwise as it is.
std::string RelativeTo(const std::string& path, const std::string& folder) {
  if (folder.empty() || fs::path(path).is_relative() || tracker::KindOf(path) == tracker::SourceKind::kLive)
    return path;
  const fs::path rel = fs::path(path).lexically_normal().lexically_relative(fs::path(folder).lexically_normal());
  if (rel.empty() || *rel.begin() == "..") return path;
  return rel.string();
}

void EmitData(YAML::Emitter& out, const Experiment& e, const std::string& folder) {
  out << YAML::BeginMap;
  std::visit(
      [&](const auto& d) {
        using D = std::decay_t<decltype(d)>;
        if constexpr (std::is_same_v<D, SamplesData>) {
          out << YAML::Key << "samples" << YAML::Value << RelativeTo(d.path, folder);
          if (!d.joint_log.empty()) out << YAML::Key << "joint_log" << YAML::Value << RelativeTo(d.joint_log, folder);
        } else if constexpr (std::is_same_v<D, RecordingData>) {
          const RecordingFiles& f = d.files;
          out << YAML::Key << "recording" << YAML::Value << YAML::BeginMap;
          if (f.FromBag()) {
            out << YAML::Key << "bag" << YAML::Value;
            if (f.bag.files.size() == 1) {
              out << RelativeTo(f.bag.files.front(), folder);
            } else {
              out << YAML::BeginSeq;
              for (const std::string& b : f.bag.files) out << RelativeTo(b, folder);
              out << YAML::EndSeq;
            }
            out << YAML::Key << "joint_states" << YAML::Value << f.bag.joint_states;
            out << YAML::Key << "left_image" << YAML::Value << f.bag.left_image;
            out << YAML::Key << "right_image" << YAML::Value << f.bag.right_image;
            if (!f.bag.joints.empty()) {
              out << YAML::Key << "joints" << YAML::Value << YAML::Flow << YAML::BeginMap;
              for (const auto& [reading, name] : f.bag.joints) out << YAML::Key << reading << YAML::Value << name;
              out << YAML::EndMap;
            }
            out << YAML::Key << "log_offset" << YAML::Value << ShortestNumber(e.tracker.log_offset);
            out << YAML::EndMap;
            return;
          }
          out << YAML::Key << "left_video" << YAML::Value << RelativeTo(f.left_video, folder);
          out << YAML::Key << "right_video" << YAML::Value << RelativeTo(f.right_video, folder);
          if (!f.left_timestamps.empty())
            out << YAML::Key << "left_timestamps" << YAML::Value << RelativeTo(f.left_timestamps, folder);
          if (!f.right_timestamps.empty())
            out << YAML::Key << "right_timestamps" << YAML::Value << RelativeTo(f.right_timestamps, folder);
          out << YAML::Key << "joint_log" << YAML::Value << RelativeTo(f.joint_log, folder);
          out << YAML::Key << "log_offset" << YAML::Value << ShortestNumber(e.tracker.log_offset);
          out << YAML::EndMap;
        } else {
          static_assert(std::is_same_v<D, SimulateSpec>, "every data kind is written");
          out << YAML::Key << "simulate" << YAML::Value << YAML::BeginMap;
          out << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
          for (int i = 0; i < d.truth.params.size(); ++i)
            if (d.truth.params[i].value != e.rig.params[i].value)
              out << YAML::Key << d.truth.params[i].name << YAML::Value << ShortestNumber(d.truth.params[i].value);
          out << YAML::EndMap;
          if (d.planned && d.configurations.empty()) {
            // Not planned yet: the plan section's options say how.
            out << YAML::Key << "plan" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::EndMap;
          } else {
            out << YAML::Key << "configurations" << YAML::Value << YAML::BeginMap;
            out << YAML::Key << "columns" << YAML::Value << YAML::Flow << e.rig.layout.ReadingNames();
            out << YAML::Key << "rows" << YAML::Value << YAML::BeginSeq;
            for (const Eigen::VectorXd& q : d.configurations) {
              out << YAML::Flow << YAML::BeginSeq;
              for (int k = 0; k < q.size(); ++k) out << ShortestNumber(q[k]);
              out << YAML::EndSeq;
            }
            out << YAML::EndSeq << YAML::EndMap;
          }
          out << YAML::Key << "noise" << YAML::Value;
          NoiseKeys().Write(out, d.noise);
          if (d.render || d.motion) {
            out << YAML::Key << "recording" << YAML::Value;
            RecordingKeys().Write(out, d.recording);
          }
          if (d.motion) {
            out << YAML::Key << "motion" << YAML::Value;
            MotionKeys().Write(out, d.motion_options);
          }
          out << YAML::EndMap;
        }
      },
      e.data);
  out << YAML::EndMap;
}

}  // namespace

namespace {

// solver:, with the clocks' time_offset when the rig is timed, and tip_shift.
void EmitSolver(YAML::Emitter& out, const Experiment& e) {
  out << YAML::Key << "solver" << YAML::Value << YAML::BeginMap;
  SolverKeys().WriteKeys(out, e.calibration);
  if (e.rig.layout.timed) {
    const model::Parameter& l = e.rig.params[e.rig.params.Find(model::ClockParameterName(model::kLeftTimeOffset))];
    const model::Parameter& r = e.rig.params[e.rig.params.Find(model::ClockParameterName(model::kRightTimeOffset))];
    out << YAML::Key << "time_offset" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "free"
        << YAML::Value << l.free << YAML::Key << "start" << YAML::Value;
    if (l.value == r.value) {
      out << ShortestNumber(l.value);
    } else {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "left" << YAML::Value << ShortestNumber(l.value)
          << YAML::Key << "right" << YAML::Value << ShortestNumber(r.value) << YAML::EndMap;
    }
    out << YAML::Key << "drift" << YAML::Value << e.rig.params[e.rig.params.Find(model::ClockParameterName(model::kLeftTimeDrift))].free;
    out << YAML::EndMap;
  }
  out << YAML::Key << "tip_shift" << YAML::Value;
  if (e.rig.layout.tip_shift || e.tip_shift) out << (e.rig.layout.tip_shift || *e.tip_shift);
  else out << "auto";
  out << YAML::EndMap;
}

// plan.exclude: each exclusion as a box or as reading ranges.
void EmitExclusions(YAML::Emitter& out, const Experiment& e) {
  out << YAML::Key << "exclude" << YAML::Value << YAML::BeginSeq;
  const std::vector<std::string> readings = e.rig.layout.ReadingNames();
  for (const plan::Exclusion& x : e.plan.exclusions) {
    out << YAML::Flow << YAML::BeginMap;
    if (x.has_box) {
      auto corner = [&](const Eigen::Vector3d& c) {
        out << YAML::Flow << YAML::BeginSeq << ShortestNumber(c.x()) << ShortestNumber(c.y()) << ShortestNumber(c.z())
            << YAML::EndSeq;
      };
      out << YAML::Key << "box" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "min" << YAML::Value;
      corner(x.box_min);
      out << YAML::Key << "max" << YAML::Value;
      corner(x.box_max);
      out << YAML::EndMap;
    } else {
      out << YAML::Key << "readings" << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (size_t k = 0; k < x.readings.size() && k < readings.size(); ++k)
        if (!std::isnan(x.readings[k].first))
          out << YAML::Key << readings[k] << YAML::Value << YAML::Flow << YAML::BeginSeq
              << ShortestNumber(x.readings[k].first) << ShortestNumber(x.readings[k].second) << YAML::EndSeq;
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

// sim_robot.faults: each with the keys its kind has.
void EmitFaults(YAML::Emitter& out, const std::vector<robot::Fault>& faults) {
  out << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
  for (const robot::Fault& f : faults) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "kind" << YAML::Value << robot::FaultKindNames()(f.kind);
    using K = robot::Fault::Kind;
    if (f.kind != K::kRefuseMove && f.kind != K::kNeverReach) out << YAML::Key << "at" << YAML::Value << ShortestNumber(f.at);
    if (f.kind == K::kDropFrames || f.kind == K::kCameraOutage || f.kind == K::kJointGap)
      out << YAML::Key << "duration" << YAML::Value << ShortestNumber(f.duration);
    if (f.kind == K::kDropFrames || f.kind == K::kCameraOutage)
      out << YAML::Key << "camera" << YAML::Value << (f.camera == 0 ? "left" : f.camera == 1 ? "right" : "both");
    if (f.kind == K::kDropFrames) out << YAML::Key << "fraction" << YAML::Value << ShortestNumber(f.fraction);
    if (f.kind == K::kRefuseMove || f.kind == K::kNeverReach) out << YAML::Key << "move" << YAML::Value << f.move;
    if (f.kind == K::kBump)
      out << YAML::Key << "parameter" << YAML::Value << f.parameter << YAML::Key << "delta" << YAML::Value
          << ShortestNumber(f.delta);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

}  // namespace

std::string ExperimentYaml(const Experiment& e, const std::string& folder, const std::string& comment) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "autocal" << YAML::Value << 1;
  out << YAML::Key << "name" << YAML::Value << e.name;
  out << YAML::Key << "unit" << YAML::Value << e.unit;
  out << YAML::Key << "rig" << YAML::Value;
  EmitRig(out, e.rig);
  if (!e.samples_file() || !e.samples_file()->empty()) {  // no data section: samples from the command line
    out << YAML::Key << "data" << YAML::Value;
    EmitData(out, e, folder);
  }
  EmitSolver(out, e);
  out << YAML::Key << "check" << YAML::Value;
  IdentifiabilityKeys().Write(out, e.identifiability);
  out << YAML::Key << "tracker" << YAML::Value << YAML::BeginMap;
  TrackerKeys().WriteKeys(out, e.tracker);
  out << YAML::Key << "motion" << YAML::Value;
  TrackerMotionKeys().Write(out, e.tracker.motion);
  out << YAML::EndMap;
  out << YAML::Key << "validation" << YAML::Value;
  ValidationKeys().Write(out, e.validation);
  out << YAML::Key << "plan" << YAML::Value << YAML::BeginMap;
  PlanKeys().WriteKeys(out, e.plan);
  EmitExclusions(out, e);
  out << YAML::EndMap;
  out << YAML::Key << "live" << YAML::Value << YAML::BeginMap;
  LiveKeys().WriteKeys(out, e.live, {"robot"});
  out << YAML::Key << "robot" << YAML::Value;
  if (e.live.IsRos()) {
    out << YAML::BeginMap << YAML::Key << "ros" << YAML::Value << YAML::BeginMap;
    RosRobotKeys().WriteKeys(out, e.live.ros);
    if (!e.live.ros.joints.empty()) {
      out << YAML::Key << "joints" << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto& [reading, name] : e.live.ros.joints) out << YAML::Key << reading << YAML::Value << name;
      out << YAML::EndMap;
    }
    out << YAML::EndMap << YAML::EndMap;
  } else {
    out << e.live.robot;
  }
  out << YAML::Key << "stop" << YAML::Value;
  LiveStopKeys().Write(out, e.live.stop);
  out << YAML::Key << "watch" << YAML::Value;
  WatchKeys().Write(out, e.live.watch);
  out << YAML::EndMap;
  out << YAML::Key << "sim_robot" << YAML::Value << YAML::BeginMap;
  SimRobotKeys().WriteKeys(out, e.sim_robot);
  EmitFaults(out, e.sim_robot.faults);
  out << YAML::EndMap;
  out << YAML::EndMap;
  std::ostringstream text;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) text << "# " << line << "\n";
  text << out.c_str() << "\n";
  return text.str();
}

std::string RecordingConfigYaml(const Experiment& e, const RecordingFiles& files) {
  Experiment recording = e;
  recording.data = RecordingData{files};
  return ExperimentYaml(recording, "",
                        "A recording's config: the nominal rig, the files and every setting, as for a real\n"
                        "recording (written by autocal simulate; docs/RECORDING.md).");
}

bool LoadExperiment(const std::string& path, Experiment* e, InputError* error) {
  *e = Experiment();
  e->path = path;
  e->name = fs::path(path).stem().string();
  YAML::Node root;
  try {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      *error = {path, 0, 0, "no such config file; check the path."};
      return false;
    }
    if (fs::is_directory(path, ec)) {
      *error = {path, 0, 0, "this is a folder, not a config file; give the path of a .yaml file."};
      return false;
    }
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& ex) {
    *error = {path, ex.mark.line + 1, ex.mark.column + 1,
              "YAML syntax error: " + ex.msg + "; fix the indentation or quoting there."};
    return false;
  } catch (const YAML::Exception& ex) {
    *error = {path, 0, 0, std::string("cannot read the config: ") + ex.what()};
    return false;
  }
  return ParseReporting(path, "", error, [&] { ParseDocument(root, e); });
}

}  // namespace autocal::config
