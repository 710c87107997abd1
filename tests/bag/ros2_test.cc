// ROS 2 bags read and written without ROS (bag/ros2.cc, ros2_write.cc). The
// readers are tested against files that other people's writers made: MCAP by @mcap/core (chunks uncompressed, zstd, lz4),
// rosbag2's SQLite by Python's sqlite3, every message CDR-encoded by
// @foxglove/rosmsg2-serialization (tests/bag/gen/generate.mjs, which also
// wrote expected.json, the messages as they were given to the writers).
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bag/bag.h"
#include "tracker/bag_source.h"
#include "tests/common/sample_config.h"

namespace autocal {
namespace {

const std::string kData = std::string(AUTOCAL_SOURCE_DIR) + "/tests/bag/data/";

nlohmann::json Expected(const std::string& topic) {
  std::ifstream in(kData + "expected.json");
  nlohmann::json all = nlohmann::json::parse(in), out = nlohmann::json::array();
  for (const auto& m : all)
    if (m["topic"] == topic) out.push_back(m);
  return out;
}

double Stamp(const nlohmann::json& m) { return bag::StampSeconds(m["sec"], m["nanosec"]); }

// The fixture's messages, every field, as expected.json has them.
void ExpectTheFixturesMessages(const std::vector<std::string>& files) {
  std::string error;
  bag::Info info;
  ASSERT_TRUE(bag::ReadInfo(files, &info, &error)) << error;
  EXPECT_EQ(info.messages, 68);
  EXPECT_TRUE(info.damage.empty()) << info.damage;
  ASSERT_EQ(info.topics.size(), 3u);
  EXPECT_EQ(info.topics[0].topic, "/joint_states");
  EXPECT_EQ(info.topics[0].type, "sensor_msgs/msg/JointState");
  EXPECT_EQ(info.topics[0].count, 60);

  auto joints = bag::OpenTopic(files, "/joint_states", "joint_state", &error);
  ASSERT_TRUE(joints) << error;
  EXPECT_EQ(joints->Count(), 60);
  const nlohmann::json want = Expected("/joint_states");
  bag::JointState js;
  size_t k = 0;
  for (; joints->Next(&js); ++k) {
    ASSERT_LT(k, want.size());
    EXPECT_EQ(js.t, Stamp(want[k])) << k;
    EXPECT_EQ(js.name, want[k]["name"].get<std::vector<std::string>>()) << k;
    EXPECT_EQ(js.position, want[k]["position"].get<std::vector<double>>()) << k;  // every bit
  }
  EXPECT_TRUE(joints->Error().empty()) << joints->Error();
  EXPECT_EQ(k, want.size());

  // Named as the raw topic, the compressed one is found (image_transport's /compressed).
  auto left = bag::OpenTopic(files, "/stereo/left/image_raw", "image", &error);
  ASSERT_TRUE(left) << error;
  EXPECT_EQ(left->Topic(), "/stereo/left/image_raw/compressed");
  const nlohmann::json want_left = Expected("/stereo/left/image_raw/compressed");
  bag::Image image;
  for (k = 0; left->Next(&image); ++k) {
    ASSERT_LT(k, want_left.size());
    EXPECT_TRUE(image.compressed);
    EXPECT_EQ(image.encoding, "jpeg");
    EXPECT_EQ(image.frame_id, "left_camera");
    EXPECT_EQ(image.t, Stamp(want_left[k]));
    EXPECT_EQ(image.data, want_left[k]["data"].get<std::vector<uint8_t>>());
  }
  EXPECT_EQ(k, 4u);

  auto right = bag::OpenTopic(files, "/stereo/right/image_raw", "image", &error);
  ASSERT_TRUE(right) << error;
  const nlohmann::json want_right = Expected("/stereo/right/image_raw");
  for (k = 0; right->Next(&image); ++k) {
    ASSERT_LT(k, want_right.size());
    EXPECT_FALSE(image.compressed);
    EXPECT_EQ(image.encoding, "mono8");
    EXPECT_EQ(image.width, 8u);
    EXPECT_EQ(image.height, 6u);
    EXPECT_EQ(image.step, 8u);
    EXPECT_EQ(image.data, want_right[k]["data"].get<std::vector<uint8_t>>());
  }
  EXPECT_EQ(k, 4u);
}

class Ros2Bag : public ::testing::TestWithParam<const char*> {};

TEST_P(Ros2Bag, EveryMessageReadsAsItsWriterWasGivenIt) { ExpectTheFixturesMessages({kData + GetParam()}); }

INSTANTIATE_TEST_SUITE_P(Writers, Ros2Bag,
                         ::testing::Values("ros2_plain.mcap", "ros2_zstd.mcap", "ros2_lz4.mcap", "ros2.db3"));

// The fixture's messages as bag.h's writer takes them.
void WriteTheFixturesMessages(bag::Writer* w) {
  std::ifstream in(kData + "expected.json");
  for (const auto& m : nlohmann::json::parse(in)) {
    const std::string type = m["type"];
    if (type == "sensor_msgs/msg/JointState") {
      bag::JointState js;
      js.t = Stamp(m), js.frame_id = m["frame_id"];
      js.name = m["name"].get<std::vector<std::string>>();
      js.position = m["position"].get<std::vector<double>>();
      ASSERT_TRUE(w->Write(m["topic"], js)) << w->Error();
      continue;
    }
    bag::Image image;
    image.t = Stamp(m), image.frame_id = m["frame_id"];
    image.compressed = type == "sensor_msgs/msg/CompressedImage";
    image.encoding = m[image.compressed ? "format" : "encoding"];
    if (!image.compressed) image.width = m["width"], image.height = m["height"], image.step = m["step"];
    image.data = m["data"].get<std::vector<uint8_t>>();
    ASSERT_TRUE(w->Write(m["topic"], image)) << w->Error();
  }
}

// autocal's own ROS 2 writers (bag/ros2_write.cc) read back every field;
// tests/bag/gen/read_written.mjs reads what they write with other people's
// readers.
TEST(Ros2BagWriter, WritesEveryMessageAsTheReadersReadIt) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("autocal_ros2_write_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto& [name, format] : {std::pair{"w.db3", bag::Format::kDb3}, {"w.mcap", bag::Format::kMcap},
                                     {"w_db3", bag::Format::kDb3}, {"w_mcap", bag::Format::kMcap}}) {
    SCOPED_TRACE(name);
    const std::string path = (dir / name).string();
    std::string error;
    std::unique_ptr<bag::Writer> w = bag::CreateWriter(path, format, &error);
    ASSERT_TRUE(w) << error;
    WriteTheFixturesMessages(w.get());
    ASSERT_TRUE(w->Close()) << w->Error();
    ExpectTheFixturesMessages({path});  // a file, or a bag folder with its metadata.yaml
  }
  fs::remove_all(dir);
}

// A stamp of 0, and an MCAP chunk compressed in a way autocal does not
// read: one sentence each, naming the file and the fix.
TEST(Ros2BagDamage, AStampOf0AndAnUnknownCompressionEachGetOneSentence) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("autocal_ros2_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto& [name, format] : {std::pair{"zero.db3", bag::Format::kDb3}, {"zero.mcap", bag::Format::kMcap}}) {
    const std::string path = (dir / name).string();
    std::string error;
    std::unique_ptr<bag::Writer> w = bag::CreateWriter(path, format, &error);
    ASSERT_TRUE(w) << error;
    bag::JointState js;
    js.name = {"joint_1"}, js.position = {0.5};
    ASSERT_TRUE(w->Write("/joint_states", js));  // t = 0
    ASSERT_TRUE(w->Close()) << w->Error();
    auto r = bag::OpenTopic({path}, "/joint_states", "joint_state", &error);
    ASSERT_TRUE(r) << error;
    EXPECT_FALSE(r->Next(&js));
    EXPECT_NE(r->Error().find(path + ": message 0 on /joint_states has a header.stamp of 0"), std::string::npos)
        << r->Error();
    EXPECT_NE(r->Error().find("set header.stamp where it publishes them"), std::string::npos) << r->Error();
  }
  // The zstd fixture with its chunks' compression renamed, the records walked as the spec lays them out.
  std::ifstream in(kData + "ros2_zstd.mcap", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int renamed = 0;
  for (size_t at = 8; at + 9 <= bytes.size();) {
    uint64_t len;
    std::memcpy(&len, bytes.data() + at + 1, 8);
    if (bytes[at] == 0x06 && bytes.compare(at + 9 + 32, 4, "zstd") == 0) bytes.replace(at + 9 + 32, 4, "brot"), ++renamed;
    at += 9 + len;
  }
  ASSERT_GT(renamed, 0);
  const std::string path = (dir / "brotli.mcap").string();
  std::ofstream(path, std::ios::binary) << bytes;
  std::string error;
  auto r = bag::OpenTopic({path}, "/joint_states", "joint_state", &error);
  ASSERT_TRUE(r) << error;
  bag::JointState js;
  EXPECT_FALSE(r->Next(&js));
  EXPECT_NE(r->Error().find(path + ": the chunk at byte "), std::string::npos) << r->Error();
  EXPECT_NE(r->Error().find("is compressed with 'brot', which autocal does not read (zstd, lz4 or none)"),
            std::string::npos)
      << r->Error();
  fs::remove_all(dir);
}

TEST(Ros2BagDamage, MessagesAfterADamagedChunkAreReadAndTheLossIsSaid) {
  const std::vector<std::string> files{kData + "ros2_zstd_damaged.mcap"};
  std::string error;
  bag::Info info;
  ASSERT_TRUE(bag::ReadInfo(files, &info, &error)) << error;
  EXPECT_NE(info.damage.find("the zstd chunk at byte"), std::string::npos) << info.damage;
  EXPECT_NE(info.damage.find("does not decompress"), std::string::npos) << info.damage;
  EXPECT_NE(info.damage.find("4 messages lost in all"), std::string::npos) << info.damage;
  EXPECT_EQ(info.messages, 64);
  auto joints = bag::OpenTopic(files, "/joint_states", "joint_state", &error);
  ASSERT_TRUE(joints) << error;
  const nlohmann::json want = Expected("/joint_states");
  bag::JointState js;
  long read = 0;
  double last = 0;
  while (joints->Next(&js)) ++read, last = js.t;
  EXPECT_TRUE(joints->Error().empty()) << joints->Error();
  EXPECT_EQ(read, 57);                      // three lost with the chunk
  EXPECT_EQ(last, Stamp(want.back()));      // and the rest read to the end
  EXPECT_NE(joints->Damage().find("3 messages on /joint_states lost with it"), std::string::npos) << joints->Damage();
  // A file cut off: what precedes the cut is read, and the cut is said.
  const std::string cut = (std::filesystem::temp_directory_path() / "autocal_cut.mcap").string();
  {
    std::ifstream in(kData + "ros2_zstd.mcap", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  }
  ASSERT_TRUE(bag::ReadInfo({cut}, &info, &error)) << error;
  EXPECT_NE(info.damage.find("(a recording cut off)"), std::string::npos) << info.damage;
  EXPECT_GT(info.messages, 20);
  std::filesystem::remove(cut);
}

TEST(Ros2BagLog, JointStatesFromTwoPublishersMakeOneLogWithTheLatestOfEach) {
  // The fixture's arm publishes joint_1 … joint_6, its head cam_right and
  // cam_left on every other stamp, 1 µs later: the default rig's readings.
  const config::Experiment e = testing::LoadSample("default.yaml");
  tracker::RecordingFiles::Bag b;
  b.files = {kData + "ros2.db3"};
  std::vector<std::string> columns{"t"};
  for (int j = 1; j <= 6; ++j) columns.push_back("joint_" + std::to_string(j));
  columns.push_back("cam_right");
  columns.push_back("cam_left");
  tracker::Table log;
  std::string error;
  ASSERT_TRUE(tracker::ReadBagLog(b, columns, e.rig.layout, &log, &error)) << error;
  const nlohmann::json want = Expected("/joint_states");
  // The first row once both have spoken (the head's first message), then one per message.
  ASSERT_EQ(log.rows.size(), want.size() - 1);
  EXPECT_EQ(log.rows[0][0], Stamp(want[1]));
  for (int j = 0; j < 6; ++j) EXPECT_EQ(log.rows[0][1 + j], want[0]["position"][j].get<double>());
  EXPECT_EQ(log.rows[0][7], want[1]["position"][0].get<double>());
  // An arm message after it keeps the head's latest.
  EXPECT_EQ(log.rows[1][0], Stamp(want[2]));
  EXPECT_EQ(log.rows[1][8], want[1]["position"][1].get<double>());
  EXPECT_EQ(log.rows[1][1], want[2]["position"][0].get<double>());
}

TEST(Ros2BagFrames, ARawMono8ImageIsTheFramesPixels) {
  tracker::RecordingFiles::Bag b;
  b.files = {kData + "ros2_lz4.mcap"};
  std::string error;
  auto source = tracker::OpenBagSource(b, "/stereo/right/image_raw", &error, tracker::Pixels::kGrey);
  ASSERT_TRUE(source) << error;
  const nlohmann::json want = Expected("/stereo/right/image_raw");
  tracker::Frame frame;
  ASSERT_TRUE(source->Grab(&frame)) << source->Error();
  ASSERT_TRUE(source->Retrieve(&frame)) << source->Error();
  EXPECT_EQ(frame.t, Stamp(want[0]));
  ASSERT_EQ(frame.image.cols, 8);
  ASSERT_EQ(frame.image.rows, 6);
  const std::vector<uint8_t> pixels = want[0]["data"].get<std::vector<uint8_t>>();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 8; ++c) EXPECT_EQ(frame.image.at<uint8_t>(r, c), pixels[r * 8 + c]);
  int frames = 1;
  while (source->Grab(&frame)) ++frames;
  EXPECT_TRUE(source->Error().empty()) << source->Error();
  EXPECT_EQ(frames, 4);
}

}  // namespace
}  // namespace autocal
