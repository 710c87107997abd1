// The ROS 1 backend of bag.h, on Debian's rosbag_storage (ros1.cc), or its
// stand-in where the build did not find it (ros1_none.cc). bag.cc checks
// the files before it calls these.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bag/bag.h"

namespace autocal::bag::ros1 {

extern const bool kBuilt;
bool ReadInfo(const std::vector<std::string>& files, Info* info, std::string* error);
std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, const std::string& topic,
                                       const std::string& kind, std::string* error);
std::unique_ptr<Writer> CreateWriter(const std::string& path, std::string* error);

}  // namespace autocal::bag::ros1
