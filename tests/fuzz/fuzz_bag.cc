// libFuzzer target: the ROS 2 bag readers (bag/ros2.cc), on any bytes as an
// MCAP file and as rosbag2's SQLite file. Whatever they read is the topic's,
// whole, and every failure is one sentence naming the file; nothing crashes.
// (ROS 1 bags are read by Debian's rosbag_storage, not autocal's code.)
#include "bag/bag.h"
#include "tests/fuzz/fuzz_input.h"
#include "tracker/bag_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace autocal;
  for (const char* name : {"fuzz.mcap", "fuzz.db3"}) {
    const std::string path = fuzz::AsFile(data, size, name);
    std::string error;
    bag::Info info;
    if (bag::ReadInfo({path}, &info, &error)) {
      long counted = 0;
      for (const bag::TopicInfo& t : info.topics) counted += t.count;
      AUTOCAL_FUZZ_ASSERT(counted == info.messages, "topic counts");
    } else {
      AUTOCAL_FUZZ_ASSERT(error.rfind(path, 0) == 0, error);
    }
    for (const char* topic : {"/joint_states", "/stereo/left/image_raw", "/stereo/right/image_raw"}) {
      error.clear();
      auto reader = bag::OpenTopic({path}, topic, topic[1] == 'j' ? "joint_state" : "image", &error);
      if (!reader) {
        AUTOCAL_FUZZ_ASSERT(error.rfind(path, 0) == 0, error);
        continue;
      }
      bag::JointState js;
      bag::Image image;
      for (int k = 0; k < 1000; ++k) {
        if (topic[1] == 'j') {
          if (!reader->Next(&js)) break;
          AUTOCAL_FUZZ_ASSERT(js.name.size() == js.position.size(), "names and positions");
        } else if (!reader->Next(&image)) {
          break;
        }
      }
      if (!reader->Error().empty()) AUTOCAL_FUZZ_ASSERT(reader->Error().rfind(path, 0) == 0, reader->Error());
    }
    // The joint log made of it, for a two-joint rig.
    tracker::RecordingFiles::Bag b;
    b.files = {path};
    model::RigLayout layout;
    layout.arm.assign(3, model::Convention::kDH);
    tracker::Table log;
    if (tracker::ReadBagLog(b, {"t", "joint_1", "joint_2", "cam_right", "cam_left"}, layout, &log, &error)) {
      AUTOCAL_FUZZ_ASSERT(log.rows.size() >= 2, "log rows");
      for (size_t i = 1; i < log.rows.size(); ++i) AUTOCAL_FUZZ_ASSERT(log.rows[i][0] > log.rows[i - 1][0], "times");
    }
  }
  return 0;
}
