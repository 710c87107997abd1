// A simulated robot and its two cameras, served over loopback the way a real
// rig is reached (`autocal sim-robot`): the robot protocol on TCP (robot/
// protocol.h) and the cameras as MJPEG over HTTP, like IP cameras
// (/left.mjpg, /right.mjpg). It runs in real time, or as fast as its cameras
// render (Elapsed()), on the config's TRUE rig: moves follow smooth
// velocity- and acceleration-limited trajectories, states
// carry encoder quantisation and noise on a clock offset from the host's, the
// cameras are rendered at the recording's frame rate (sim/recording.h). Faults
// from the config: frames dropped, a camera that disconnects and comes back, a
// gap in the joint stream, a move refused or never reached, and a bump (a
// parameter of the true rig changes at a chosen time). Binds 127.0.0.1 only.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "model/rig.h"
#include "robot/protocol.h"
#include "robot/sim_robot_options.h"
#include "sim/recording.h"

namespace autocal::robot {


class SimRobot {
 public:
  // `truth` is the rig simulated; `rendering` the recording options (fps,
  // sensor noise, encoder, clock offset = robot clock minus host clock).
  SimRobot(const model::Rig& truth, const sim::RecordingOptions& rendering, const SimRobotOptions& options);
  ~SimRobot();
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  // Serves the protocol on 127.0.0.1:port and the cameras on port + 1
  // (port 0: free ports the OS picks, which port() and camera_port() tell);
  // false with `error` (a port in use is named).
  bool Start(int port, std::string* error);
  // Or the simulation alone, for another transport to carry (the ROS one,
  // ros1/ros1.h): its clock, the arm and the renders, with the frames
  // handed to OnFrame, moves taken by Move and states by StreamStates.
  bool StartUnserved(std::string* error);
  // Called on the renderer's thread with each frame out (not in an outage,
  // nor a dropped one): its camera (0 left, 1 right), the middle of its
  // exposure on the robot's clock, and its JPEG. Set before Start.
  void OnFrame(std::function<void(int camera, double t, const std::vector<unsigned char>& jpeg)> frame);
  // Starts a move to the targets (joint_1 … joint_N; cam_right, cam_left)
  // from where the arm is; false with the reason when it is refused.
  bool Move(const std::vector<double>& joints, const std::vector<double>& cameras, std::string* refusal);
  // The robot's states at its state rate, on the calling thread, until
  // Stop() or `send` returns false (none in a joint gap).
  void StreamStates(const std::function<bool(const State&)>& send);
  int port() const;
  int camera_port() const;
  void Stop();

  // Seconds of the simulation since the start. They are real seconds while
  // the cameras' renders keep up; on a host too loaded for them (or a
  // sanitizer build) the simulation's clock waits for each frame, and the
  // arm, the robot's clock, its states and the faults wait with it. So no
  // frame is skipped and what the cameras show always agrees with what the
  // robot reports, however slowly the host renders.
  double Elapsed() const;
  // Real seconds the clock has waited for the renders so far: the robot's
  // clock has fallen that far behind host time + clock_offset.
  double Held() const;
  // The robot's clock at `elapsed` seconds of the simulation.
  double RobotTime(double elapsed) const;
  // What happened, one line per event (a client, a move, a fault).
  std::vector<std::string> Events() const;
  // The true rig now (a bump changes it).
  model::Rig Truth() const;

  struct Impl;

 private:
  bool Check(std::string* error) const;
  void Run();  // the renderer and the clock
  std::unique_ptr<Impl> impl_;
};

}  // namespace autocal::robot
