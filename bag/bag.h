// Robot recordings as bags: the messages autocal reads from a ROS bag and
// writes into one, whatever the bag's format. A layer of its own below the
// tracker (docs/ARCHITECTURE.md): it knows topics, stamps and the messages
// sensor_msgs/JointState, sensor_msgs/Image and sensor_msgs/CompressedImage,
// and nothing of the calibration.
//
// Formats: a ROS 1 bag (.bag, version 2.0), read and written with Debian's
// rosbag_storage library where the build found it; without it, opening one
// says how to get it. ROS 2 bags, read and written without ROS (ros2.h):
// rosbag2's SQLite files (.db3) and MCAP files (.mcap, chunks uncompressed,
// zstd or lz4), their messages CDR-encoded.
//
// A recording may be split over several files (rosbag record --split): the
// files are read as one, in stamp order.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace autocal::bag {

enum class Format { kRos1, kDb3, kMcap };
// The format a file's name says (".bag": ROS 1; ".db3": ROS 2's SQLite;
// ".mcap": MCAP); false with `error` for any other.
bool FormatOf(const std::string& path, Format* format, std::string* error);
// A bag as a user names it: its files, or a ROS 2 bag's folder (the .db3 or
// .mcap files in it, in the order of the number that ends their names, as
// rosbag2 splits them), into the files in order, all of one format.
bool ExpandFiles(const std::vector<std::string>& given, std::vector<std::string>* files, Format* format,
                 std::string* error);
// Whether this build reads and writes the format.
bool Supported(Format format);

// A ROS time (sec, nsec) as seconds: the double nearest the decimal
// "sec.nsec", so that a stamp and a CSV holding the same time with nine
// decimals read as the same number.
double StampSeconds(uint32_t sec, uint32_t nsec);
// The stamp nearest t (t ≥ 0).
void SecondsToStamp(double t, uint32_t* sec, uint32_t* nsec);

struct TopicInfo {
  std::string topic, type;
  long count = 0;
  double first = 0, last = 0;  // s: the first and last message's time as recorded (the bag's index)
};
struct Info {
  std::vector<std::string> files;
  std::string format;  // e.g. "ROS 1 bag 2.0"
  std::vector<TopicInfo> topics;
  double begin = 0, end = 0;  // s, record time
  long messages = 0;
  uint64_t bytes = 0;  // of all the files
  std::string damage;  // what was found damaged, and what it cost; "" for sound files
};
bool ReadInfo(const std::vector<std::string>& files, Info* info, std::string* error);

// sensor_msgs/JointState as autocal uses it: the stamp, the names and the positions.
struct JointState {
  double t = 0;  // header.stamp (s)
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position;
};

// sensor_msgs/Image (raw) or sensor_msgs/CompressedImage.
struct Image {
  double t = 0;             // header.stamp (s)
  std::string frame_id;
  bool compressed = false;
  std::string encoding;     // raw: "mono8", "bgr8", "rgb8", "bayer_rggb8", …; compressed: its format ("jpeg", "png", …)
  uint32_t width = 0, height = 0, step = 0;  // raw only
  std::vector<uint8_t> data;
  // When a live subscription received it (s, the system clock), else NaN.
  double arrived = std::numeric_limits<double>::quiet_NaN();
};

// The messages of one topic, one at a time in stamp order (never the whole
// topic in memory). A topic that the bag does not hold but holds with
// "/compressed" after it (image_transport's name) is read from there.
class TopicReader {
 public:
  virtual ~TopicReader() = default;
  // The next message; false at the end or on an error (then Error() is not empty).
  virtual bool Next(JointState* message) = 0;
  virtual bool Next(Image* message) = 0;
  virtual long Count() const = 0;  // messages on the topic
  virtual double Rate() const = 0;  // messages per second as recorded (the index's times), 0 when unknown
  const std::string& Error() const { return error_; }
  // What damage to the files cost, once read to the end: "" or a sentence
  // ("x.mcap: the chunk at byte 4120 fails its CRC, 12 messages on /t lost
  // with it"). Reading goes on after a damaged chunk where the format allows.
  virtual std::string Damage() const { return ""; }
  const std::string& Topic() const { return topic_; }  // as read (with /compressed where it was added)
  const std::string& Type() const { return type_; }

 protected:
  std::string error_, topic_, type_;
};

// Opens `topic` of the files for messages of the kind wanted: "joint_state"
// for sensor_msgs/JointState, "image" for Image or CompressedImage. nullptr
// with `error` (one sentence naming file and topic, the topics there are,
// and the fix) when it is missing or of another type.
std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, const std::string& topic,
                                       const std::string& kind, std::string* error);

// Writes a bag: messages in any order; the bag's record time is each
// message's stamp.
class Writer {
 public:
  virtual ~Writer() = default;
  virtual bool Write(const std::string& topic, const JointState& message) = 0;
  virtual bool Write(const std::string& topic, const Image& message) = 0;
  // Finishes the file; false with Error() on a failure.
  virtual bool Close() = 0;
  const std::string& Error() const { return error_; }

 protected:
  std::string error_;
};
// The format of a bag to be written at `path`: `name` ("ros1", "db3" or
// "mcap") where given, else the one its extension says. A ROS 2 bag may be a
// folder (any path without .db3 or .mcap). False with one sentence when
// neither says one, or they disagree.
bool WriteFormat(const std::string& path, const std::string& name, Format* format, std::string* error);
// A ROS 1 bag at `path`; a ROS 2 one at a .db3 or .mcap `path`, or, where
// `path` does not end so, a bag folder as `ros2 bag record -o PATH` lays
// one out (PATH/NAME_0.db3 or .mcap, and metadata.yaml). MCAP is written
// with zstd chunks of about 1 MiB, each indexed in the file's summary.
std::unique_ptr<Writer> CreateWriter(const std::string& path, Format format, std::string* error);

}  // namespace autocal::bag
