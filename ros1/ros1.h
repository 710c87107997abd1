// A ROS 1 robot for the live loop, and the simulated robot served as one
// (docs/LIVE.md, "A ROS robot"). A layer of its own beside the TCP robot
// (docs/ARCHITECTURE.md): above live/ and robot/, below app/. It is built
// with Debian's roscpp where the build finds it (ros1/CMakeLists.txt);
// without it these say, in one sentence, how to get it.
//
// ROS time is the shared clock: joint states and frames carry header.stamp,
// and the loop pairs them by it. The master is ROS_MASTER_URI's.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "live/options.h"
#include "live/robot.h"
#include "model/rig.h"
#include "robot/sim_robot.h"

namespace autocal::ros1 {

// Whether this build speaks ROS 1.
bool Available();

// The robot of options.ros: its joint states, its two cameras' image topics
// (sensor_msgs/Image, or CompressedImage on the topic's /compressed), and
// the JointTrajectory topic(s) that move it. A move is reached when every
// reading has stayed within options.ros.tolerance of its target over
// options.ros.settle seconds of stamps. nullptr with `error` where this
// build has no ROS.
std::unique_ptr<live::Robot> MakeRobot(const live::LiveOptions& options, const model::RigLayout& layout,
                                       std::string* error);

// `autocal sim-robot --ros`: the simulated robot (not yet started) started
// and served as a ROS robot on `topics`: its joint states at their rate,
// each camera's frames as a CompressedImage on the image topic's
// /compressed (or, with `raw_images`, an Image on the topic itself) stamped
// with the middle of its exposure plus `stamp_delay` s (a camera driver's
// stamp is rarely the exposure's middle), and moves taken from the command
// topics (the last point of each JointTrajectory; the readings it does not
// name keep their targets). Serves until the node is destroyed; nullptr with
// one sentence when it cannot start.
struct SimServeOptions {
  live::RosRobotOptions topics;
  bool raw_images = false;
  double stamp_delay = 0;
};
class SimNode {
 public:
  virtual ~SimNode() = default;
};
std::unique_ptr<SimNode> ServeSimRobot(robot::SimRobot& robot, const model::RigLayout& layout,
                                       const SimServeOptions& options, std::string* error);

}  // namespace autocal::ros1
