// The live loop (`autocal live`, docs/LIVE.md): the robot calibrates itself.
// It plans the next configuration (the planner's incremental form, a run of
// them per head pose), commands it over the robot protocol, lets the arm and
// the image settle, and the online tracker (tracker/stream.h) turns the
// settled window into a sample, appended and flushed to samples.csv at once.
// After every sample it re-solves warm and prints a status line; it stops at
// the config's target and then validates, reports and exports through the
// stages `run` uses. With --watch it tests each sample against a calibrated
// model instead, names the parameter group that drifted, recalibrates on the
// samples after the drift and writes the new result (the previous kept).
// And `autocal sim-robot`, which serves the config's true rig over loopback.
#pragma once

#include <string>

#include "app/console.h"
#include "base/outcome.h"

namespace autocal::app {

struct LiveArgs {
  std::string config;
  std::string robot, left, right;  // override live.robot, live.left, live.right
  std::string out_dir;             // default autocal-out/<name>
  std::string watch;               // a result to watch instead of calibrating anew
  int max_configurations = 0;      // override live.stop.max_configurations
  double max_time = 0;             // override live.stop.max_time
};
Outcome Live(const LiveArgs& args, const Console& console);

struct SimRobotArgs {
  std::string config;
  int port = 7000;       // the robot protocol; the cameras on port + 1 (0: ports the OS picks)
  double duration = 0;   // s to serve; 0: until Ctrl-C
  bool ros = false;      // serve it as a ROS 1 robot on live.robot.ros's topics instead
  bool raw_images = false;   // --ros: sensor_msgs/Image rather than CompressedImage
  double stamp_delay = 0;    // --ros: s added to the exposure's middle in each image's stamp
};
Outcome SimRobotCommand(const SimRobotArgs& args, const Console& console);

}  // namespace autocal::app
