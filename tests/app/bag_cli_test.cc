// The bag commands as a user runs them (the built binary): `simulate --bag`,
// `bag write` in each format, `bag info`, `track` on the bag, and a bad
// bag's one sentence and exit 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "tests/common/cli.h"
#include "tests/common/text.h"

namespace {

namespace fs = std::filesystem;
using autocal::testing::Outcome;
using autocal::testing::Replace;
using autocal::testing::RunAutocal;
using autocal::testing::Slurp;
const std::string kSource = AUTOCAL_SOURCE_DIR;

// One recording of six planned configurations, rendered once with its
// .db3 twin, for every test here.
class BagCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("autocal_bag_cli_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    std::string c = Slurp(kSource + "/samples/default.yaml");
    c = Replace(c, "\n  count: 60\n", "\n  count: 6\n");
    const std::string config = autocal::testing::WriteIn(*dir_, "small.yaml", c);
    simulated_ = new Outcome(RunAutocal("simulate '" + config + "' --out " + Q("rec") + " --bag db3"));
    if (simulated_->exit_code == 0)
      videos_ = new Outcome(RunAutocal("track " + Q("rec/recording.yaml") + " --out " + Q("videos.csv")));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_, delete simulated_, delete videos_;
  }
  void SetUp() override {
    ASSERT_EQ(simulated_->exit_code, 0) << simulated_->output;
    ASSERT_TRUE(videos_ && videos_->exit_code == 0) << (videos_ ? videos_->output : "");
  }
  static std::string Q(const std::string& name) { return "'" + (*dir_ / name).string() + "'"; }
  static std::string Samples(const std::string& name) { return Slurp((*dir_ / name).string()); }
  static fs::path* dir_;
  static Outcome *simulated_, *videos_;
};
fs::path* BagCli::dir_ = nullptr;
Outcome* BagCli::simulated_ = nullptr;
Outcome* BagCli::videos_ = nullptr;

TEST_F(BagCli, EveryFormatWrittenTracksAsItsVideos) {
  // simulate --bag db3: a ROS 2 bag folder and its config.
  EXPECT_NE(simulated_->output.find("and as a bag, recording_bag (config: recording_bag.yaml)"), std::string::npos)
      << simulated_->output;
  EXPECT_TRUE(fs::exists(*dir_ / "rec" / "recording_bag" / "metadata.yaml"));
  EXPECT_TRUE(fs::exists(*dir_ / "rec" / "recording_bag" / "recording_bag_0.db3"));
  const Outcome track = RunAutocal("track " + Q("rec/recording_bag.yaml") + " --out " + Q("db3.csv"));
  ASSERT_EQ(track.exit_code, 0) << track.output;
  EXPECT_EQ(Samples("db3.csv"), Samples("videos.csv"));
  // bag write: a ROS 1 file, an MCAP bag folder; each with its config beside it.
  for (const auto& [out, format, shown] : {std::tuple{"session.bag", "", "/joint_states +sensor_msgs/JointState"},
                                            {"session_mcap", " --format mcap", "/joint_states +sensor_msgs/msg/JointState"}}) {
    SCOPED_TRACE(out);
    const Outcome write = RunAutocal("bag write " + Q("rec/recording.yaml") + " --out " + Q(out) + format);
    ASSERT_EQ(write.exit_code, 0) << write.output;
    const Outcome info = RunAutocal("bag info " + Q(out));
    ASSERT_EQ(info.exit_code, 0) << info.output;
    EXPECT_TRUE(std::regex_search(info.output, std::regex(shown))) << info.output;
    EXPECT_NE(info.output.find("/stereo/left/image_raw/compressed"), std::string::npos) << info.output;
    const std::string config = fs::path(out).replace_extension(".yaml").string();
    const Outcome t = RunAutocal("track " + Q(config) + " --out " + Q(std::string(out) + ".csv"));
    ASSERT_EQ(t.exit_code, 0) << t.output;
    EXPECT_EQ(Samples(std::string(out) + ".csv"), Samples("videos.csv"));
  }
}

TEST_F(BagCli, ABadBagOrFormatIsOneSentenceAndExit2) {
  // A topic the bag does not hold.
  const std::string bag_config = Slurp((*dir_ / "rec" / "recording_bag.yaml").string());
  const std::string wrong = autocal::testing::WriteIn(
      *dir_ / "rec", "wrong.yaml", std::regex_replace(bag_config, std::regex("left_image: [^\n]*"), "left_image: /camera/left"));
  const Outcome missing = RunAutocal("track '" + wrong + "' --out " + Q("w.csv"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("no topic /camera/left; its sensor_msgs/msg/Image or CompressedImage topics: "
                                "/stereo/left/image_raw/compressed, /stereo/right/image_raw/compressed. Name the "
                                "topic in data.recording.left_image or right_image."),
            std::string::npos)
      << missing.output;
  // A file cut off: what precedes the cut is read, and `bag info` says what it cost.
  ASSERT_EQ(RunAutocal("bag write " + Q("rec/recording.yaml") + " --out " + Q("whole.mcap")).exit_code, 0);
  const std::string bytes = Slurp((*dir_ / "whole.mcap").string());
  std::ofstream(*dir_ / "cut.mcap", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const Outcome cut = RunAutocal("bag info " + Q("cut.mcap"));
  EXPECT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_NE(cut.output.find("(a recording cut off)"), std::string::npos) << cut.output;
  // A name and a format that disagree.
  const Outcome disagree =
      RunAutocal("bag write " + Q("rec/recording.yaml") + " --out " + Q("x.bag") + " --format mcap");
  EXPECT_EQ(disagree.exit_code, 2) << disagree.output;
  EXPECT_NE(disagree.output.find("x.bag: an MCAP bag is a file named *.mcap, or a folder; change the name or the "
                                 "format."),
            std::string::npos)
      << disagree.output;
}

}  // namespace
