// The ROS 2 backends of bag.h: rosbag2's SQLite files (.db3) through
// libsqlite3, and MCAP files (.mcap; chunks uncompressed, zstd or lz4)
// read from the format's public specification (ros2.cc) and written with
// zstd chunks (ros2_write.cc), each message CDR-encoded.
// Both need no ROS. bag.cc checks the files before it calls these.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bag/bag.h"

namespace autocal::bag::ros2 {

inline constexpr const char* kJointStateType = "sensor_msgs/msg/JointState";
inline constexpr const char* kImageType = "sensor_msgs/msg/Image";
inline constexpr const char* kCompressedType = "sensor_msgs/msg/CompressedImage";

// MCAP's magic bytes (at both ends of a file) and the record opcodes autocal reads and writes.
inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F
};

bool ReadInfo(const std::vector<std::string>& files, Format format, Info* info, std::string* error);
std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, Format format,
                                       const std::string& topic, const std::string& kind, std::string* error);
// A .db3 or .mcap file at `path`, or, where `path` does not end so, a bag
// folder as rosbag2 lays one out (PATH/NAME_0.db3 or .mcap and metadata.yaml).
std::unique_ptr<Writer> CreateWriter(const std::string& path, Format format, std::string* error);

}  // namespace autocal::bag::ros2
