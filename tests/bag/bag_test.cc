// Bags in (bag/bag.h, tracker/bag_source.h): a recording read from a bag
// gives the samples its videos give. The ROS 1 bags are written by ROS's own
// writer (python3-rosbag, tests/bag/write_ros1_bag.py) as well as by
// autocal's, so that the reader is checked against someone else's writer;
// the ROS 2 readers are checked against other writers in ros2_test.cc.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "bag/bag.h"
#include "config/experiment.h"
#include "plan/planner.h"
#include "sim/recording.h"
#include "tests/common/sample_config.h"
#include "tracker/bag_source.h"
#include "tracker/tracker.h"

namespace autocal {
namespace {

namespace fs = std::filesystem;
using tracker::RecordingFiles;

// One short recording of the default rig (six planned configurations),
// rendered once for every test here.
class BagTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("autocal_bag_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    experiment_ = new config::Experiment(testing::LoadSample("default.yaml"));
    const config::SimulateSpec& sim = *experiment_->simulation();
    plan::Options few = experiment_->plan;  // the default rig's are planned
    few.count = 6;
    const plan::Plan plan = plan::PlanConfigurations(experiment_->rig, few);
    ASSERT_TRUE(plan.summary.ok) << plan.summary.message;
    const std::vector<Eigen::VectorXd>& configurations = plan.configurations;
    sim::RecordingSummary summary;
    std::string error;
    ASSERT_TRUE(sim::WriteRecording(sim.truth, configurations, sim.recording, dir_->string(), &summary, &error))
        << error;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
    delete experiment_;
  }

  static RecordingFiles Videos() { return RecordingFiles::InFolder(dir_->string()); }
  static RecordingFiles Bag(const std::string& name) {
    RecordingFiles f;
    f.bag.files = {(*dir_ / name).string()};
    return f;
  }
  static tracker::TrackResult TrackOk(const RecordingFiles& files) {
    tracker::TrackResult result;
    std::string error;
    EXPECT_TRUE(tracker::Track(files, experiment_->rig, experiment_->tracker, &result, &error)) << error;
    return result;
  }
  // ROS's writer on the recording; false (with the reason in the test's
  // failure) where python3-rosbag or ffmpeg is missing.
  static bool RosbagWrites(const std::string& name, const std::string& options = "") {
    const std::string out = (*dir_ / name).string();
    const std::string command = "/usr/bin/python3 " + std::string(AUTOCAL_SOURCE_DIR) +
                                "/tests/bag/write_ros1_bag.py " + dir_->string() + " " + out + " " + options;
    const int status = std::system(command.c_str());
    EXPECT_EQ(status, 0) << command
                         << " failed: it needs python3-rosbag, python3-sensor-msgs and ffmpeg (./dev.sh test "
                            "installs them)";
    return status == 0;
  }

  static fs::path* dir_;
  static config::Experiment* experiment_;
};
fs::path* BagTest::dir_ = nullptr;
config::Experiment* BagTest::experiment_ = nullptr;

// Every sample's every number, exactly.
void ExpectSameSamples(const tracker::TrackResult& a, const tracker::TrackResult& b, double tolerance = 0) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  ASSERT_GT(a.samples.size(), 3u);
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const model::Sample& x = a.samples[i].sample;
    const model::Sample& y = b.samples[i].sample;
    EXPECT_EQ(a.samples[i].configuration, b.samples[i].configuration);
    EXPECT_EQ(a.samples[i].t, b.samples[i].t);
    EXPECT_EQ(x.readings, y.readings) << "sample " << i;
    for (const auto& [u, v] : {std::pair{x.u_left, y.u_left}, {x.v_left, y.v_left}, {x.u_right, y.u_right},
                               {x.v_right, y.v_right}}) {
      if (tolerance == 0) EXPECT_EQ(u, v) << "sample " << i;
      else EXPECT_NEAR(u, v, tolerance) << "sample " << i;
    }
  }
}

TEST_F(BagTest, ABagThatRosbagWroteTracksAsItsVideosDoToTheLastBit) {
  ASSERT_TRUE(RosbagWrites("rosbag.bag"));
  const tracker::TrackResult videos = TrackOk(Videos());
  const tracker::TrackResult bag = TrackOk(Bag("rosbag.bag"));
  ExpectSameSamples(videos, bag);
  EXPECT_EQ(videos.stats.settled, bag.stats.settled);
  EXPECT_EQ(videos.stats.pairs, bag.stats.pairs);
}

TEST_F(BagTest, RawImagesAndTheRobotsOwnJointNamesAreRead) {
  // mono8 Images decoded by ffmpeg rather than libjpeg: the same frames to a
  // few thousandths of a grey level's rounding.
  ASSERT_TRUE(RosbagWrites("raw.bag", "--raw --joints joint_1=shoulder_pan_joint,cam_left=head_left_pan"));
  RecordingFiles files = Bag("raw.bag");
  std::string error;
  tracker::TrackResult result;
  EXPECT_FALSE(tracker::Track(files, experiment_->rig, experiment_->tracker, &result, &error));
  EXPECT_NE(error.find("never name joint_1, cam_left; they name shoulder_pan_joint, joint_2"), std::string::npos)
      << error;
  EXPECT_NE(error.find("data.recording.joints"), std::string::npos) << error;
  files.bag.joints = {{"joint_1", "shoulder_pan_joint"}, {"cam_left", "head_left_pan"}};
  const tracker::TrackResult videos = TrackOk(Videos());
  ExpectSameSamples(videos, TrackOk(files), 0.01);
  // Or the rig knows its joints' names (rig.arm[j].joint, as `import urdf` writes them).
  model::RigLayout named = experiment_->rig.layout;
  named.joint_names.assign(named.NumReadings(), "");
  named.joint_names[0] = "shoulder_pan_joint";
  named.joint_names[named.NumJoints() + 1] = "head_left_pan";
  files.bag.joints.clear();
  tracker::TrackResult by_rig;
  ASSERT_TRUE(tracker::Track(files, model::WithLayout(experiment_->rig, named), experiment_->tracker, &by_rig, &error))
      << error;
  ExpectSameSamples(videos, by_rig, 0.01);
}

// In each format autocal writes: a ROS 1 file, and ROS 2 bag folders
// (rosbag2's layout: NAME_0.db3 or NAME_0.mcap beside metadata.yaml).
TEST_F(BagTest, TheSimulatorsBagTwinTracksAsItsVideosInEveryFormat) {
  const tracker::TrackResult videos = TrackOk(Videos());
  for (const auto& [name, format, joint_type, ros2] :
       {std::tuple{"twin.bag", bag::Format::kRos1, "sensor_msgs/JointState", false},
        std::tuple{"twin_db3", bag::Format::kDb3, "sensor_msgs/msg/JointState", true},
        std::tuple{"twin_mcap", bag::Format::kMcap, "sensor_msgs/msg/JointState", true}}) {
    SCOPED_TRACE(name);
    const RecordingFiles twin = Bag(name);
    std::string error;
    ASSERT_TRUE(tracker::WriteRecordingBag(Videos(), experiment_->rig.layout, twin.bag.files[0], format, twin.bag,
                                           &error))
        << error;
    if (ros2) {
      const std::string file = std::string(name) + "_0" + (format == bag::Format::kDb3 ? ".db3" : ".mcap");
      EXPECT_TRUE(fs::exists(*dir_ / name / file));
      const YAML::Node meta = YAML::LoadFile((*dir_ / name / "metadata.yaml").string())["rosbag2_bagfile_information"];
      EXPECT_EQ(meta["storage_identifier"].as<std::string>(), format == bag::Format::kDb3 ? "sqlite3" : "mcap");
      EXPECT_EQ(meta["relative_file_paths"][0].as<std::string>(), file);
      EXPECT_EQ(meta["topics_with_message_count"].size(), 3u);
    }
    bag::Info info;
    ASSERT_TRUE(bag::ReadInfo(twin.bag.files, &info, &error)) << error;
    ASSERT_EQ(info.topics.size(), 3u);
    EXPECT_EQ(info.topics[0].topic, "/joint_states");
    EXPECT_EQ(info.topics[0].type, joint_type);
    EXPECT_EQ(info.topics[1].topic, "/stereo/left/image_raw/compressed");
    EXPECT_EQ(info.topics[1].type, ros2 ? "sensor_msgs/msg/CompressedImage" : "sensor_msgs/CompressedImage");
    EXPECT_EQ(info.messages, info.topics[0].count + info.topics[1].count + info.topics[2].count);
    EXPECT_EQ(info.damage, "");
    ExpectSameSamples(videos, TrackOk(twin));
  }
}

// The moving arm's frames (tracker.motion) from a bag: held as the
// CompressedImage's JPEG until their move is followed, as a video's are.
TEST_F(BagTest, TheMovingArmsFramesGiveTheVideosSamples) {
  const RecordingFiles twin = Bag("motion.mcap");
  std::string error;
  ASSERT_TRUE(tracker::WriteRecordingBag(Videos(), experiment_->rig.layout, twin.bag.files[0], bag::Format::kMcap,
                                         twin.bag, &error))
      << error;
  tracker::Options o = experiment_->tracker;
  o.motion.enabled = true;
  auto track = [&](const RecordingFiles& files) {
    tracker::TrackResult result;
    EXPECT_TRUE(tracker::Track(files, experiment_->rig, o, &result, &error)) << error;
    return result;
  };
  const tracker::TrackResult videos = track(Videos()), bag = track(twin);
  EXPECT_GT(videos.stats.motion.samples, 20);
  EXPECT_EQ(bag.stats.motion.samples, videos.stats.motion.samples);
  ExpectSameSamples(videos, bag);
}

TEST_F(BagTest, ABadBagGetsOneSentenceNamingTheFileTheTopicAndTheFix) {
  const RecordingFiles twin = Bag("bad_source.bag");
  std::string error;
  ASSERT_TRUE(tracker::WriteRecordingBag(Videos(), experiment_->rig.layout, twin.bag.files[0], bag::Format::kRos1,
                                         twin.bag, &error))
      << error;
  const config::Experiment& e = *experiment_;
  auto track_error = [&](const RecordingFiles& f) {
    tracker::TrackResult result;
    std::string why;
    EXPECT_FALSE(tracker::Track(f, e.rig, e.tracker, &result, &why));
    return why;
  };
  // A topic that is not there: the ones that are, and the key to set.
  RecordingFiles f = twin;
  f.bag.left_image = "/camera/left/image_raw";
  std::string why = track_error(f);
  EXPECT_NE(why.find("no topic /camera/left/image_raw; its sensor_msgs/Image or CompressedImage topics: "
                     "/stereo/left/image_raw/compressed, /stereo/right/image_raw/compressed"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("data.recording.left_image"), std::string::npos) << why;
  // A topic of the wrong type.
  f = twin;
  f.bag.joint_states = "/stereo/left/image_raw/compressed";
  why = track_error(f);
  EXPECT_NE(why.find("is a sensor_msgs/CompressedImage, not a sensor_msgs/JointState"), std::string::npos) << why;
  // A file cut off halfway, as a recording killed mid-write leaves it.
  const fs::path cut = *dir_ / "cut.bag";
  {
    std::ifstream in(twin.bag.files[0], std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  why = track_error(Bag("cut.bag"));
  EXPECT_NE(why.find(cut.string() + ": cannot read the ROS 1 bag"), std::string::npos) << why;
  EXPECT_NE(why.find("rosbag reindex"), std::string::npos) << why;
  // A file that is not there, and one that is no bag.
  why = track_error(Bag("missing.bag"));
  EXPECT_NE(why.find("missing.bag: cannot open the bag"), std::string::npos) << why;
  f = twin;
  f.bag.files = {(*dir_ / "joints.csv").string()};
  why = track_error(f);
  EXPECT_NE(why.find("not a bag autocal reads"), std::string::npos) << why;
  // Messages stamped 0: a publisher that does not stamp.
  {
    std::unique_ptr<bag::Writer> w = bag::CreateWriter((*dir_ / "zero.bag").string(), bag::Format::kRos1, &error);
    ASSERT_TRUE(w) << error;
    bag::JointState js;
    js.name = {"joint_1"};
    js.position = {0.1};
    js.t = 0;
    ASSERT_TRUE(w->Write("/joint_states", js)) << w->Error();
    ASSERT_TRUE(w->Close()) << w->Error();
  }
  why = track_error(Bag("zero.bag"));
  EXPECT_NE(why.find("message 0 on /joint_states has a header.stamp of 0"), std::string::npos) << why;
  EXPECT_NE(why.find("set header.stamp where it publishes them"), std::string::npos) << why;
}

TEST(BagConfig, AConfigTakesABagOrVideosNotBoth) {
  const fs::path dir = fs::temp_directory_path() / ("autocal_bag_config_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path config = dir / "both.yaml";
  // default.yaml with its data section replaced.
  std::ifstream in(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml");
  std::string before, after;
  bool in_data = false, seen_data = false;
  for (std::string line; std::getline(in, line);) {
    const bool top = !line.empty() && line[0] != ' ' && line[0] != '#';
    if (top) in_data = line.rfind("data:", 0) == 0, seen_data = seen_data || in_data;
    if (in_data) continue;
    (seen_data ? after : before) += line + "\n";
  }
  ASSERT_TRUE(seen_data);
  auto with_data = [&](const std::string& section) {
    std::ofstream(config) << before << "data:\n" << section << after;
    config::Experiment e;
    config::InputError error;
    const bool ok = config::LoadExperiment(config.string(), &e, &error);
    return std::make_pair(ok, error.Format());
  };
  auto [ok, why] = with_data("  recording:\n    bag: a.bag\n    left_video: left.avi\n");
  EXPECT_FALSE(ok);
  EXPECT_NE(why.find("a recording is a bag (its topics) or videos with a joint log, not both"), std::string::npos)
      << why;
  std::tie(ok, why) = with_data("  recording:\n    bag: [a.bag, b.bag]\n    joints: {joint_9: x}\n");
  EXPECT_FALSE(ok);
  EXPECT_NE(why.find("'joint_9' is not one of the rig's readings"), std::string::npos) << why;
  std::tie(ok, why) =
      with_data("  recording:\n    bag: [a.bag, b.bag]\n    left_image: /l\n    joints: {joint_1: shoulder}\n");
  EXPECT_TRUE(ok) << why;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal
