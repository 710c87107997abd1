// The robot protocol (docs/ROBOT_PROTOCOL.md): newline-delimited JSON over
// TCP, one object per line with a "type". The robot (or the bridge to its
// controller, or `autocal sim-robot`) is the server; autocal connects.
//
//   robot → autocal   hello, state (at the robot's rate, on its own clock),
//                     reached / refused (a move's end), pong, error
//   autocal → robot   move (joint and camera-axis targets), ping
//
// Encoding and decoding go through nlohmann-json; a line that is not valid
// JSON, lacks a field, has the wrong type or a non-finite number is refused
// with one sentence naming what is wrong.
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace autocal::robot {

constexpr int kProtocolVersion = 1;

// The cameras' side of the protocol: an MJPEG frame may carry the middle of
// its exposure, on the robot's clock (or one synchronised to it), in a JPEG
// comment segment reading "autocal exposure <seconds>". With it, frames of
// the moving arm can be used live (tracker.motion). The tracker reads it
// (tracker::kExposureMarker, the same text).
inline constexpr const char* kExposureMarker = "autocal exposure ";

struct Hello {
  int protocol = kProtocolVersion;
  std::string robot;  // a name, for messages
  int joints = 0;     // readings joint_1..joint_N
  int camera_axes = 2;  // cam_right, cam_left (0 for fixed cameras)
};

struct State {
  double t = 0;                  // s, the robot's clock
  std::vector<double> joints;    // rad
  std::vector<double> cameras;   // cam_right, cam_left (rad)
  bool moving = false;
};

struct Move {
  long id = 0;
  std::vector<double> joints, cameras;  // targets, rad
};

struct Reached {
  long id = 0;
};

struct Refused {
  long id = 0;
  std::string reason;
};

struct Ping {
  long id = 0;
};

struct Pong {
  long id = 0;
  double t = 0;  // the robot's clock when the ping arrived
};

struct ErrorMessage {
  std::string message;
};

using Message = std::variant<Hello, State, Move, Reached, Refused, Ping, Pong, ErrorMessage>;

// One line of JSON, without the newline.
std::string Encode(const Message& message);
// false with `error` (one sentence) on anything malformed.
bool Decode(const std::string& line, Message* message, std::string* error);

}  // namespace autocal::robot
