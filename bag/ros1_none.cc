// A build without rosbag_storage: bag.cc refuses ROS 1 bags before it gets here.
#include "bag/ros1.h"

namespace autocal::bag::ros1 {

const bool kBuilt = false;
bool ReadInfo(const std::vector<std::string>&, Info*, std::string* error) {
  *error = "built without ROS 1 bag support.";
  return false;
}
std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>&, const std::string&, const std::string&,
                                       std::string* error) {
  *error = "built without ROS 1 bag support.";
  return nullptr;
}
std::unique_ptr<Writer> CreateWriter(const std::string&, std::string* error) {
  *error = "built without ROS 1 bag support.";
  return nullptr;
}

}  // namespace autocal::bag::ros1
