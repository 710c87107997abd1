// The settings of a live session (the config's `live:` section; docs/LIVE.md):
// where the robot and the cameras are, how long to dwell, when to stop, and
// how `--watch` tells drift from noise, with their option tables
// (base/options.h). The loop itself is live/acquire.h.
#pragma once

#include <string>

#include "base/options.h"

namespace autocal::live {

struct LiveStop {
  double tip_std = 0.002;        // stop when the predicted tip uncertainty (1σ, median) is this low (length units)
  int max_configurations = 100;  // … or after this many configurations
  double max_time = 1800;        // … or after this many seconds
};

struct WatchOptions {
  // A new sample whose residual exceeds what the model's noise explains with
  // this probability (a χ² test on its image residual) is a drift alarm.
  double alarm_probability = 1e-6;
  int explain_samples = 3;       // samples after the alarm used to name the parameter group that moved
  int recalibrate_after = 0;     // samples after the alarm before recalibrating (0: plan.count)
};

// A ROS 1 robot (live.robot: {ros: {…}}, or --robot ros:///; docs/LIVE.md):
// the topics it publishes and listens on, and when a move counts as
// reached. `autocal sim-robot --ros` serves the same topics.
struct RosRobotOptions {
  std::string joint_states = "/joint_states";             // sensor_msgs/JointState
  std::string left_image = "/stereo/left/image_raw";      // sensor_msgs/Image, or CompressedImage on …/compressed
  std::string right_image = "/stereo/right/image_raw";
  std::string command = "/arm_controller/command";        // trajectory_msgs/JointTrajectory, e.g. ros_control's
  std::string head_command;      // the camera axes' own JointTrajectory topic ("": on `command` with the arm's)
  double tolerance = 0.002;      // rad: a move is reached when every reading is this close to its target …
  double settle = 0.1;           // s (stamps): … in every joint state over this long
  double speed = 0.5;            // rad/s: a move's time_from_start is its largest travel at this speed (≥ 0.5 s)
  std::vector<std::pair<std::string, std::string>> joints;  // rig reading, JointState name (as data.recording.joints)

  bool IsValid(std::string* error) const {
    auto fail = [&](const char* what) {
      if (error) *error = what;
      return false;
    };
    for (const std::string* t : {&joint_states, &left_image, &right_image, &command})
      if (t->empty() || (*t)[0] != '/') return fail("the ROS topics must be absolute names, like /joint_states");
    if (!head_command.empty() && head_command[0] != '/') return fail("head_command must be an absolute topic name");
    if (!(tolerance > 0)) return fail("tolerance must be positive (rad)");
    if (!(settle >= 0)) return fail("settle must be ≥ 0 s");
    if (!(speed > 0)) return fail("speed must be positive (rad/s)");
    return true;
  }
};

struct LiveOptions {
  std::string robot = "tcp://127.0.0.1:7000";             // the robot protocol's address, or ros:/// (`ros`)
  std::string left = "http://127.0.0.1:7001/left.mjpg";   // camera:N, a URL, or a GStreamer pipeline
  std::string right = "http://127.0.0.1:7001/right.mjpg";
  double dwell = 0.7;            // s (robot clock) held still at each configuration
  double move_timeout = 15;      // s (robot clock) a move may take before it counts as not reached
  double connect_timeout = 10;   // s to reach the robot and the cameras
  int head_run = 0;              // configurations per head pose (0: plan.min_run)
  bool window = false;           // show the tracker's overlay in a window (needs a display)
  LiveStop stop;
  WatchOptions watch;
  RosRobotOptions ros;
  bool IsRos() const { return robot.rfind("ros:", 0) == 0; }

  // Returns true when valid; otherwise writes one sentence naming the option.
  bool IsValid(std::string* error) const {
    auto fail = [&](const char* what) {
      if (error) *error = what;
      return false;
    };
    if (robot.empty() || left.empty() || right.empty()) return fail("robot, left and right must name a robot and two cameras");
    if (!(dwell > 0 && dwell < 60)) return fail("dwell must lie in (0, 60) s");
    if (!(move_timeout > 0)) return fail("move_timeout must be positive");
    if (!(connect_timeout > 0)) return fail("connect_timeout must be positive");
    if (head_run < 0) return fail("head_run must be ≥ 0");
    if (!(stop.tip_std >= 0)) return fail("tip_std must be ≥ 0");
    if (stop.max_configurations < 1) return fail("max_configurations must be at least 1");
    if (!(stop.max_time > 0)) return fail("max_time must be positive");
    if (!(watch.alarm_probability > 0 && watch.alarm_probability < 0.5)) return fail("alarm_probability must lie in (0, 0.5)");
    if (watch.explain_samples < 1) return fail("explain_samples must be at least 1");
    if (watch.recalibrate_after < 0) return fail("recalibrate_after must be ≥ 0");
    if (robot.rfind("ros:", 0) == 0 && robot != "ros:///" && robot != "ros:")
      return fail("a ROS robot is robot: ros:/// (the master is ROS_MASTER_URI's); its topics go in robot: {ros: {…}}");
    return ros.IsValid(error);
  }
};

const OptionTable<LiveOptions>& LiveOptionTable();    // live: (but stop and watch)
const OptionTable<LiveStop>& LiveStopOptionTable();    // live.stop:
const OptionTable<WatchOptions>& WatchOptionTable();   // live.watch:
const OptionTable<RosRobotOptions>& RosRobotOptionTable();  // live.robot.ros: (but joints)

}  // namespace autocal::live
