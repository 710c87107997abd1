#include "ros1/node.h"

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>

#include <ros/master.h>
#include <ros/ros.h>

#include "base/numbers.h"

namespace autocal::ros1 {

bool StartNode(const std::string& name, double timeout, std::string* error) {
  const char* master = std::getenv("ROS_MASTER_URI");
  if (master == nullptr || *master == '\0') {
    *error = "ROS_MASTER_URI is not set: source your ROS set-up, or `export ROS_MASTER_URI=http://127.0.0.1:11311` "
             "for a roscore on this host";
    return false;
  }
  static std::once_flag once;
  std::call_once(once, [&] {
    // Ctrl-C stays autocal's (it stops the loop cleanly), and nothing is
    // published on /rosout.
    ros::init(ros::M_string(), name,
              ros::init_options::AnonymousName | ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  });
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (!ros::master::check()) {
    if (std::chrono::steady_clock::now() > until) {
      *error = std::string("no ROS master answers at ") + master + " within " + FormatNumber(timeout, 3) +
               " s (is roscore running? ROS_MASTER_URI names it)";
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ros::start();
  return true;
}

}  // namespace autocal::ros1
