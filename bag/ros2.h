// The ROS 2 backends of bag.h: rosbag2's SQLite files (.db3) through
// libsqlite3, and MCAP files (.mcap; chunks uncompressed, zstd or lz4)
// read from the format's public specification, each message CDR-encoded.
// Both need no ROS. bag.cc checks the files before it calls these.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bag/bag.h"

namespace autocal::bag::ros2 {

bool ReadInfo(const std::vector<std::string>& files, Format format, Info* info, std::string* error);
std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, Format format,
                                       const std::string& topic, const std::string& kind, std::string* error);

}  // namespace autocal::bag::ros2
