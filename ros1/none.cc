// ros1.h in a build without roscpp: each entry says how to get it.
#include "ros1/ros1.h"

namespace autocal::ros1 {
namespace {
const char* kWhy =
    "this autocal was built without ROS 1 (it needs Debian's libroscpp-dev, libsensor-msgs-dev and "
    "libtrajectory-msgs-dev: install them and build again, ./dev.sh does); a robot without ROS speaks "
    "tcp:// (docs/ROBOT_PROTOCOL.md)";
}

bool Available() { return false; }

std::unique_ptr<live::Robot> MakeRobot(const live::LiveOptions&, const model::RigLayout&, std::string* error) {
  *error = kWhy;
  return nullptr;
}

std::unique_ptr<SimNode> ServeSimRobot(robot::SimRobot&, const model::RigLayout&, const SimServeOptions&,
                                       std::string* error) {
  *error = kWhy;
  return nullptr;
}

}  // namespace autocal::ros1
