// The ROS 2 backends of bag.h: rosbag2's SQLite files (.db3) through
// libsqlite3, and MCAP files (.mcap; chunks uncompressed, zstd or lz4)
// read from the format's public specification (ros2.cc) and written with
// zstd chunks (ros2_write.cc), each message CDR-encoded.
// Both need no ROS. bag.cc checks the files before it calls these.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bag/bag.h"

namespace autocal::bag::ros2 {

inline constexpr const char* kJointStateType = "sensor_msgs/msg/JointState";
inline constexpr const char* kImageType = "sensor_msgs/msg/Image";
inline constexpr const char* kCompressedType = "sensor_msgs/msg/CompressedImage";

bool ReadInfo(const std::vector<std::string>& files, Format format, Info* info, std::string* error);
std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, Format format,
                                       const std::string& topic, const std::string& kind, std::string* error);
// A .db3 or .mcap file at `path`, or, where `path` does not end so, a bag
// folder as rosbag2 lays one out (PATH/NAME_0.db3 or .mcap and metadata.yaml).
std::unique_ptr<Writer> CreateWriter(const std::string& path, Format format, std::string* error);

}  // namespace autocal::bag::ros2
