// The bad-input catalogue for recordings, through the command line: each
// broken video, timestamp file or joint log makes `autocal track` and `autocal
// run` exit 2 with one sentence naming the file and the place, and leaves no
// samples file behind that could pass for a result. (The config and samples
// CSV cases are in cli_test.cc.)
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sys/wait.h>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "tests/common/cli.h"

namespace {

namespace fs = std::filesystem;

using autocal::testing::Outcome;
using autocal::testing::RunAutocal;

constexpr int kFrames = 6;

// A valid tiny recording: two 64×48 videos, their timestamps, a joint log.
class BadRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("autocal_badrec_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    for (const std::string cam : {"left", "right"}) WriteVideo(cam + ".avi", kFrames);
    Write("left_frames.csv", Stamps(kFrames));
    Write("right_frames.csv", Stamps(kFrames));
    Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.2,0,0,0\n0.4,0,0,0\n0.6,0,0,0\n");
    Write("config.yaml", Config(1));
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A rig of `joints` joints with 64×48 cameras, and data.recording naming
  // the files of the fixture.
  static std::string Config(int joints) {
    std::string arm = "    - {convention: dh, a: 1.0, free: [a]}\n";
    for (int j = 1; j <= joints; ++j)
      arm += "    - {convention: dh, a: 0.5" + std::string(j == joints ? ", free: [theta_off]" : "") + "}\n";
    return "name: tiny\nrig:\n  arm:\n" + arm + R"(  head:
    - {convention: dh}
    - {convention: dh, a: 0.2}
    - {convention: dh}
    - {convention: dh}
  cameras:
    left: {dimensions: 2, width: 64, height: 48, f: 50}
    right: {dimensions: 2, width: 64, height: 48, f: 50}
data:
  recording: {left_video: left.avi, right_video: right.avi, left_timestamps: left_frames.csv,
              right_timestamps: right_frames.csv, joint_log: joints.csv}
)";
  }
  static std::string Stamps(int frames, double dt = 0.1) {
    std::string s = "t,frame\n";
    for (int f = 0; f < frames; ++f) s += std::to_string(f * dt) + "," + std::to_string(f) + "\n";
    return s;
  }
  void Write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }
  void WriteVideo(const std::string& name, int frames) const {
    cv::VideoWriter w((dir_ / name).string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48), false);
    for (int f = 0; f < frames; ++f) w << cv::Mat(48, 64, CV_8U, cv::Scalar(80));
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Both commands fail on the broken input with exit 2, a message holding
  // every phrase, and no samples file.
  void ExpectRejected(const std::vector<std::string>& phrases) const {
    const Outcome track = RunAutocal("track '" + Path("config.yaml") + "' --out '" + Path("s.csv") + "'");
    EXPECT_EQ(track.exit_code, 2) << track.output;
    for (const std::string& p : phrases) EXPECT_NE(track.output.find(p), std::string::npos) << p << "\n" << track.output;
    EXPECT_FALSE(fs::exists(dir_ / "s.csv")) << "a samples file from a failed track";
    const Outcome run = RunAutocal("run '" + Path("config.yaml") + "' --out '" + Path("out") + "'");
    EXPECT_EQ(run.exit_code, 2) << run.output;
    for (const std::string& p : phrases) EXPECT_NE(run.output.find(p), std::string::npos) << p << "\n" << run.output;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "samples.csv")) << "a samples file from a failed run";
    EXPECT_FALSE(fs::exists(dir_ / "out" / "result.yaml")) << "a result from a failed run";
  }

  fs::path dir_;
};

TEST_F(BadRecording, TheValidRecordingTracks) {
  const Outcome o = RunAutocal("track '" + Path("config.yaml") + "' --out '" + Path("s.csv") + "'");
  EXPECT_EQ(o.exit_code, 1) << o.output;  // it ran; a grey video holds no tip
  EXPECT_NE(o.output.find("no configuration gave a sample"), std::string::npos) << o.output;
}

TEST_F(BadRecording, MissingVideo) {
  fs::remove(dir_ / "left.avi");
  ExpectRejected({Path("left.avi") + ": cannot open the video (looked for " + Path("left.avi")});
}

TEST_F(BadRecording, UnreadableVideo) {
  Write("right.avi", "not a video at all");
  ExpectRejected({Path("right.avi") + ": cannot open the video"});
}

TEST_F(BadRecording, TruncatedVideo) {
  WriteVideo("left.avi", kFrames - 2);
  ExpectRejected({Path("left.avi") + ": the video ends at frame 4 but its timestamps list 6 frames"});
}

TEST_F(BadRecording, VideoLongerThanItsTimestamps) {
  Write("right_frames.csv", Stamps(kFrames - 1));
  ExpectRejected({Path("right.avi") + ": the video has more frames than the 5"});
}

TEST_F(BadRecording, MissingTimestampFile) {
  fs::remove(dir_ / "left_frames.csv");
  ExpectRejected({Path("left_frames.csv") + ": cannot open the file"});
}

TEST_F(BadRecording, NanInTheJointLog) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.2,nan,0,0\n");
  ExpectRejected({Path("joints.csv") + ":3: 'nan' in column joint_1 is not a finite number"});
}

TEST_F(BadRecording, InfiniteTimestamp) {
  Write("left_frames.csv", "t,frame\n0,0\ninf,1\n");
  ExpectRejected({Path("left_frames.csv") + ":3: 'inf' in column t is not a finite number"});
}

TEST_F(BadRecording, RaggedLogRow) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n0,0,0,0\n0.2,0,0\n");
  ExpectRejected({Path("joints.csv") + ":3: 3 fields, but the header has 4"});
}

TEST_F(BadRecording, TimestampsGoingBack) {
  Write("right_frames.csv", "t,frame\n0,0\n0.1,1\n0.05,2\n");
  ExpectRejected({Path("right_frames.csv") + ":4: time 0.05 does not increase"});
}

TEST_F(BadRecording, DuplicateFrameNumbers) {
  Write("left_frames.csv", "t,frame\n0,0\n0.1,1\n0.2,1\n");
  ExpectRejected({Path("left_frames.csv") + ":4: frame 1 where 2 was expected"});
}

TEST_F(BadRecording, EmptyJointLog) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n");
  ExpectRejected({Path("joints.csv") + ": no data rows"});
}

TEST_F(BadRecording, MisnamedLogColumn) {
  Write("joints.csv", "t,joint1,cam_right,cam_left\n0,0,0,0\n");
  ExpectRejected({Path("joints.csv") + ":1: missing column 'joint_1' (the header has t, joint1, cam_right, cam_left)"});
}

TEST_F(BadRecording, VideosThatDoNotOverlap) {
  std::string late = "t,frame\n";
  for (int f = 0; f < kFrames; ++f) late += std::to_string(50 + f * 0.1) + "," + std::to_string(f) + "\n";
  Write("right_frames.csv", late);
  ExpectRejected({Path("right_frames.csv"), "the two videos do not overlap in time"});
}

TEST_F(BadRecording, LogThatDoesNotCoverTheVideos) {
  Write("joints.csv", "t,joint_1,cam_right,cam_left\n100,0,0,0\n100.2,0,0,0\n");
  ExpectRejected({Path("joints.csv") + ": the joint log", "does not cover the videos"});
}

TEST_F(BadRecording, LogWithTheWrongNumberOfJoints) {
  Write("joints.csv", "t,joint_1,joint_2,cam_right,cam_left\n0,0,0,0,0\n");  // fine: extra columns are ignored
  Write("config.yaml", Config(3));
  ExpectRejected({Path("joints.csv") + ":1: missing column 'joint_3'"});
}

TEST_F(BadRecording, MissingRecordingFileInTheConfig) {
  Write("config.yaml", "name: tiny\nrig: {}\ndata:\n  recording: {left_video: left.avi}\n");
  const Outcome o = RunAutocal("track '" + Path("config.yaml") + "' --out '" + Path("s.csv") + "'");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find(Path("config.yaml") + ":"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "s.csv"));
}

}  // namespace
