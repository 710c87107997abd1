// This process's ROS node, shared by the robot and the simulated robot
// (internal to ros1/).
#pragma once

#include <string>

namespace autocal::ros1 {

// Starts this process's node as `name` (once: a process has one node) and
// waits up to `timeout` s for the master at ROS_MASTER_URI; false with one
// sentence when ROS_MASTER_URI is unset or no master answers.
bool StartNode(const std::string& name, double timeout, std::string* error);

}  // namespace autocal::ros1
