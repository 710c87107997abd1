// The robot protocol (robot/protocol.h), its client (robot/client.h) against
// a fake robot that misbehaves, and the simulated robot (robot/sim_robot.h):
// moves, limits, faults, the clock offset and the MJPEG cameras. Everything
// listens on 127.0.0.1 at ports the OS picks; every wait is bounded.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "config/experiment.h"
#include "robot/client.h"
#include "robot/protocol.h"
#include "robot/sim_robot.h"
#include "robot/socket.h"
#include "tracker/source.h"

namespace autocal::robot {
namespace {

TEST(RobotProtocol, EveryMessageRoundTrips) {
  const std::vector<Message> messages = {
      Hello{1, "arm", 6, 2},
      State{12.5, {0.1, -0.2, 0.3}, {0.01, -0.02}, true},
      Move{7, {1, 2, 3}, {0.5, 0.25}},
      Reached{7},
      Refused{8, "outside the joint limits"},
      Ping{3},
      Pong{3, 99.125},
      ErrorMessage{"busy"},
  };
  for (const Message& m : messages) {
    Message back;
    std::string error;
    ASSERT_TRUE(Decode(Encode(m), &back, &error)) << Encode(m) << ": " << error;
    EXPECT_EQ(back.index(), m.index());
    EXPECT_EQ(Encode(back), Encode(m));
  }
}

TEST(RobotProtocol, MalformedLinesAreRefusedWithASentence) {
  struct Case {
    const char* line;
    const char* says;
  };
  for (const Case& c : std::vector<Case>{
           {"{\"type\": \"state\", \"t\": 1", "not valid JSON"},
           {"[1, 2, 3]", "not a JSON object"},
           {"{\"t\": 1}", "lacks \"type\""},
           {"{\"type\": \"teleport\"}", "not one of hello, state"},
           {"{\"type\": \"state\", \"joints\": [0]}", "lacks \"t\""},
           {"{\"type\": \"state\", \"t\": \"soon\", \"joints\": [0]}", "\"t\" must be a number"},
           {"{\"type\": \"state\", \"t\": 1, \"joints\": [0, \"x\"]}", "finite numbers only"},
           {"{\"type\": \"state\", \"t\": 1, \"joints\": [0], \"moving\": 1}", "true or false"},
           {"{\"type\": \"move\", \"id\": 1.5, \"joints\": [0]}", "whole number"},
           {"{\"type\": \"hello\", \"protocol\": 1, \"joints\": 0}", "from 1 to 64"},
           {"{\"type\": \"pong\", \"id\": 1, \"t\": 1e999}", "not valid JSON"},
       }) {
    Message m;
    std::string error;
    EXPECT_FALSE(Decode(c.line, &m, &error)) << c.line;
    EXPECT_NE(error.find(c.says), std::string::npos) << c.line << ": " << error;
  }
}

// A robot that sends a malformed line among its states, answers one move,
// then hangs up.
TEST(RobotClient, SurvivesMalformedLinesAndTellsADisconnect) {
  Listener listener;
  std::string error;
  ASSERT_TRUE(listener.Listen(0, &error)) << error;
  std::thread robot([&] {
    Connection c(listener.Accept(10));
    c.SendLine(Encode(Hello{1, "fake", 2, 2}));
    c.SendLine("this is not json");
    for (int k = 0; k < 5; ++k) c.SendLine(Encode(State{k * 0.01, {0, 0}, {0, 0}, false}));
    std::string line;
    ASSERT_EQ(c.ReadLine(&line, 10), Connection::Read::kLine);
    Message m;
    ASSERT_TRUE(Decode(line, &m, &error));
    c.SendLine(Encode(Reached{std::get<Move>(m).id}));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  });  // then the connection closes
  RobotClient client;
  std::atomic<int> states{0};
  client.OnState([&](const State&) { ++states; });
  ASSERT_TRUE(client.Connect("tcp://127.0.0.1:" + std::to_string(listener.port()), 2, 2, 10, &error)) << error;
  const long id = client.SendMove({0.1, 0.2}, {0, 0});
  ASSERT_GT(id, 0);
  std::string reason;
  EXPECT_EQ(client.WaitForMove(id, 5, 10, &reason), RobotClient::MoveEnd::kReached);
  robot.join();
  const long next = client.SendMove({0, 0}, {0, 0});
  EXPECT_EQ(client.WaitForMove(next, 5, 10, &reason), RobotClient::MoveEnd::kDisconnected);
  EXPECT_FALSE(client.connected());
  EXPECT_EQ(states.load(), 5);
  EXPECT_EQ(client.malformed(), 1);
}

TEST(RobotClient, RefusesARobotWithOtherJointsOrNoHello) {
  for (const std::string& first : {Encode(Hello{1, "small", 3, 2}), Encode(State{0, {0}, {0, 0}, false})}) {
    Listener listener;
    std::string error;
    ASSERT_TRUE(listener.Listen(0, &error));
    std::thread robot([&] {
      Connection c(listener.Accept(10));
      c.SendLine(first);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    });
    RobotClient client;
    EXPECT_FALSE(client.Connect("tcp://127.0.0.1:" + std::to_string(listener.port()), 6, 2, 5, &error));
    EXPECT_TRUE(error.find("3 joints") != std::string::npos || error.find("must be a hello") != std::string::npos)
        << error;
    robot.join();
  }
  RobotClient client;
  std::string error;
  EXPECT_FALSE(client.Connect("127.0.0.1:7000", 6, 2, 1, &error));
  EXPECT_NE(error.find("tcp://HOST:PORT"), std::string::npos) << error;
}

TEST(RobotSocket, APortInUseIsNamed) {
  Listener a, b;
  std::string error;
  ASSERT_TRUE(a.Listen(0, &error));
  EXPECT_FALSE(b.Listen(a.port(), &error));
  EXPECT_NE(error.find("in use"), std::string::npos) << error;
}

// The default experiment's true rig as a simulated robot.
struct Rig {
  config::Experiment e;
  Rig() {
    config::InputError error;
    EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml", &e, &error))
        << error.Format();
  }
  std::vector<double> Joints(double j1) const {
    std::vector<double> q(e.rig.layout.NumJoints(), 0.0);
    q[0] = j1, q[1] = 0.5, q[2] = -0.5;
    return q;
  }
};

TEST(SimRobot, MovesAnswersPingsAndServesCameras) {
  Rig rig;
  SimRobotOptions o;
  o.joint_speed = 4, o.joint_accel = 20;
  o.faults.push_back({Fault::Kind::kRefuseMove, 0, 0, 2, 1, 2, "", 0});
  o.faults.push_back({Fault::Kind::kNeverReach, 0, 0, 2, 1, 3, "", 0});
  SimRobot robot(rig.e.simulation()->truth, rig.e.simulation()->recording, o);
  std::string error;
  const double host_before_start = HostNow();
  ASSERT_TRUE(robot.Start(0, &error)) << error;
  // A second robot on the same ports is refused with the reason.
  SimRobot twin(rig.e.simulation()->truth, rig.e.simulation()->recording, o);
  EXPECT_FALSE(twin.Start(robot.port(), &error));
  EXPECT_NE(error.find("in use"), std::string::npos) << error;

  RobotClient client;
  ASSERT_TRUE(client.Connect("tcp://127.0.0.1:" + std::to_string(robot.port()), 6, 2, 10, &error)) << error;
  double offset = 0, rtt = 0;
  ASSERT_TRUE(client.EstimateClockOffset(10, &offset, &rtt, &error)) << error;
  // The recording's clock offset, 13 ms, to within the round trip, less what
  // the simulation's clock has waited for its renders (none on an idle host).
  EXPECT_LE(offset, rig.e.simulation()->recording.clock_offset + 0.002 + rtt);
  EXPECT_GE(offset, rig.e.simulation()->recording.clock_offset - robot.Held() - 0.002 - rtt);
  std::string reason;
  long id = client.SendMove(rig.Joints(0.2), {-0.1, -0.1});
  EXPECT_EQ(client.WaitForMove(id, 10, 20, &reason), RobotClient::MoveEnd::kReached);
  id = client.SendMove(rig.Joints(0.3), {-0.1, -0.1});  // the second move: refused by the fault
  EXPECT_EQ(client.WaitForMove(id, 10, 20, &reason), RobotClient::MoveEnd::kRefused);
  EXPECT_NE(reason.find("refuse_move"), std::string::npos) << reason;
  id = client.SendMove(rig.Joints(0.4), {-0.1, -0.1});  // the third: never reported reached
  EXPECT_EQ(client.WaitForMove(id, 1.5, 20, &reason), RobotClient::MoveEnd::kTimedOut);
  id = client.SendMove(rig.Joints(9.0), {-0.1, -0.1});  // outside joint 1's ±160°
  EXPECT_EQ(client.WaitForMove(id, 10, 20, &reason), RobotClient::MoveEnd::kRefused);
  EXPECT_NE(reason.find("limits"), std::string::npos) << reason;
  // The cameras, as an IP camera's MJPEG stream through OpenCV.
  std::unique_ptr<tracker::FrameSource> left =
      tracker::OpenSource("http://127.0.0.1:" + std::to_string(robot.camera_port()) + "/left.mjpg", "", &error);
  ASSERT_TRUE(left) << error;
  tracker::Frame frame;
  ASSERT_TRUE(left->Grab(&frame) && left->Retrieve(&frame)) << left->Error();
  EXPECT_EQ(frame.image.cols, 640);
  EXPECT_EQ(frame.image.rows, 480);
  // Stamped with its exposure (the protocol's marker is the one the tracker
  // reads), on the robot's clock, which runs clock_offset ahead of the
  // host's: a time of this run there. (How long ago depends on how far the
  // rendering lags, which a sanitizer build makes long.)
  EXPECT_STREQ(robot::kExposureMarker, tracker::kExposureMarker);
  EXPECT_TRUE(frame.exposure_time);
  const double ahead = rig.e.simulation()->recording.clock_offset;
  EXPECT_LT(frame.t, HostNow() + ahead);
  EXPECT_GT(frame.t, host_before_start + ahead - 0.05);  // the host's clock may be slewed by a few ms
  client.Close();
  robot.Stop();
}

// Cameras that do not stamp their frames (sim_robot.stamp_exposure off, like
// most webcams): the frame's time is the host's at grab.
TEST(SimRobot, UnstampedCamerasGiveTheHostsTimeAtGrab) {
  Rig rig;
  SimRobotOptions o;
  o.stamp_exposure = false;
  SimRobot robot(rig.e.simulation()->truth, rig.e.simulation()->recording, o);
  std::string error;
  ASSERT_TRUE(robot.Start(0, &error)) << error;
  std::unique_ptr<tracker::FrameSource> left =
      tracker::OpenSource("http://127.0.0.1:" + std::to_string(robot.camera_port()) + "/left.mjpg", "", &error);
  ASSERT_TRUE(left) << error;
  tracker::Frame frame;
  const double before = HostNow();
  ASSERT_TRUE(left->Grab(&frame) && left->Retrieve(&frame)) << left->Error();
  EXPECT_FALSE(frame.exposure_time);
  EXPECT_GE(frame.t, before);
  EXPECT_LE(frame.t, HostNow());
  robot.Stop();
}

// Cameras at 1000 fps, which no host renders in real time: the simulation's
// clock waits for each frame. Every frame comes, one millisecond after the
// one before on the robot's clock, to a viewer slower than real time too; the
// robot's clock falls behind the host's by what the clock waited; and the
// client's RobotTimeAt follows it, where the offset measured at the start
// does not.
TEST(SimRobot, ItsClockWaitsForRendersThatFallBehindAndNoFrameIsSkipped) {
  Rig rig;
  sim::RecordingOptions fast = rig.e.simulation()->recording;
  fast.fps = 1000, fast.clock_jitter = 0, fast.exposure = 0;
  SimRobot robot(rig.e.simulation()->truth, fast, SimRobotOptions{});
  std::string error;
  ASSERT_TRUE(robot.Start(0, &error)) << error;
  RobotClient client;
  ASSERT_TRUE(client.Connect("tcp://127.0.0.1:" + std::to_string(robot.port()), 6, 2, 10, &error)) << error;
  double offset = 0, rtt = 0;
  ASSERT_TRUE(client.EstimateClockOffset(5, &offset, &rtt, &error)) << error;
  std::unique_ptr<tracker::FrameSource> left =
      tracker::OpenSource("http://127.0.0.1:" + std::to_string(robot.camera_port()) + "/left.mjpg", "", &error);
  ASSERT_TRUE(left) << error;
  const auto started = std::chrono::steady_clock::now();
  std::vector<double> stamps;
  double worst_mapped = 0, worst_offset = 0;
  for (int k = 0; k < 24; ++k) {
    tracker::Frame frame;
    ASSERT_TRUE(left->Grab(&frame) && left->Retrieve(&frame)) << left->Error();
    const double grabbed = HostNow();
    ASSERT_TRUE(frame.exposure_time);
    stamps.push_back(frame.t);
    if (k >= 12) {  // once the clock has waited a while
      worst_mapped = std::max(worst_mapped, std::abs(client.RobotTimeAt(grabbed) - frame.t));
      worst_offset = std::max(worst_offset, std::abs(grabbed + offset - frame.t));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(k % 2 ? 5 : 0));  // a slow viewer, at times
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (size_t k = 1; k < stamps.size(); ++k) EXPECT_NEAR(stamps[k] - stamps[k - 1], 0.001, 2e-6) << "frame " << k;
  const double held = robot.Held();
  EXPECT_GT(held, 0.3 * wall);
  // Within one and a half state periods (5 ms each); the first offset is off
  // by about what the clock waited.
  EXPECT_LT(worst_mapped, 0.02);
  EXPECT_GT(worst_offset, 0.5 * held);
  std::printf("1000 fps: 24 frames in %.3f s of the host's, the clock held %.3f s; a grab's robot time from the "
              "states off by %.4f s at most, from the first offset by %.3f s\n",
              wall, held, worst_mapped, worst_offset);
  client.Close();
  robot.Stop();
}

TEST(SimRobot, AJointGapAndACameraOutageHappenWhenTheConfigSays) {
  Rig rig;
  SimRobotOptions o;
  o.faults.push_back({Fault::Kind::kJointGap, 1.0, 0.6, 2, 1, 0, "", 0});
  o.faults.push_back({Fault::Kind::kCameraOutage, 0.5, 1.5, 1, 1, 0, "", 0});
  SimRobot robot(rig.e.simulation()->truth, rig.e.simulation()->recording, o);
  std::string error;
  ASSERT_TRUE(robot.Start(0, &error)) << error;
  RobotClient client;
  std::mutex mutex;
  std::vector<double> times;
  client.OnState([&](const State& s) {
    std::lock_guard<std::mutex> lock(mutex);
    times.push_back(s.t);
  });
  ASSERT_TRUE(client.Connect("tcp://127.0.0.1:" + std::to_string(robot.port()), 6, 2, 10, &error)) << error;
  while (robot.Elapsed() < 0.8) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // The right camera is away now: its stream does not open.
  EXPECT_FALSE(tracker::OpenSource("http://127.0.0.1:" + std::to_string(robot.camera_port()) + "/right.mjpg", "",
                                   &error));
  while (robot.Elapsed() < 2.3) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(tracker::OpenSource("http://127.0.0.1:" + std::to_string(robot.camera_port()) + "/right.mjpg", "",
                                  &error))
      << error;
  client.Close();
  robot.Stop();
  double widest = 0;
  for (size_t i = 1; i < times.size(); ++i) widest = std::max(widest, times[i] - times[i - 1]);
  EXPECT_GT(widest, 0.5);   // the 0.6 s gap
  EXPECT_LT(widest, 0.75);
  bool gap_logged = false;
  for (const std::string& event : robot.Events()) gap_logged = gap_logged || event.find("gap begins") != std::string::npos;
  EXPECT_TRUE(gap_logged);
}

}  // namespace
}  // namespace autocal::robot
