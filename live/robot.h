// What the live loop needs of a robot: its states as they come, moves and
// their end, its clock, and its two cameras. The robot protocol over TCP is
// one (live/tcp_robot.h, robot/client.h); a robot on another transport plugs
// into the loop here and nowhere else.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "robot/protocol.h"
#include "tracker/source.h"
#include "tracker/stream.h"

namespace autocal::live {

class Robot {
 public:
  enum class MoveEnd { kReached, kRefused, kTimedOut, kDisconnected, kStopped };

  virtual ~Robot() = default;

  // Where it is, for messages (an address, a topic namespace).
  virtual std::string Address() const = 0;
  // Called on the robot's own thread for every state, and for each thing it
  // sent that autocal does not take; set before Connect.
  virtual void OnState(std::function<void(const robot::State&)> state) = 0;
  virtual void OnProblem(std::function<void(const std::string&)> problem) = 0;
  // Reaches the robot within `timeout` s and checks it has `joints` joints
  // and `camera_axes` camera axes; false with one sentence otherwise.
  virtual bool Connect(int joints, int camera_axes, double timeout, std::string* error) = 0;
  virtual bool connected() const = 0;
  // Its name, once connected.
  virtual std::string Name() const = 0;
  // Its clock minus the host's (s), and how well that is known (s).
  virtual bool EstimateClockOffset(double* offset, double* uncertainty, std::string* error) = 0;

  // Sends a move to `readings` (joint_1 … joint_N, cam_right, cam_left); its
  // id, or −1 when the robot is gone.
  virtual long SendMove(const Eigen::VectorXd& readings) = 0;
  // Waits for a move's end: reached, refused (with the robot's reason), or
  // not within robot_timeout s of the robot's clock, bounded by host_timeout
  // s of the host's; `keep_going` is asked now and then (Ctrl-C).
  virtual MoveEnd WaitForMove(long id, double robot_timeout, double host_timeout, std::string* reason,
                              const std::function<bool()>& keep_going) = 0;
  // Waits until the robot's clock passes t.
  virtual void WaitForRobotTime(double t, double host_timeout, const std::function<bool()>& keep_going) = 0;
  // The robot's clock at its latest state, and at a host time
  // (robot::HostNow()) from the states received around it (NaN before one).
  virtual double LastStateTime() const = 0;
  virtual double RobotTimeAt(double host_time) const = 0;
  virtual void Close() = 0;

  // A camera's frames (its exposure stamped on the robot's clock, or the
  // host's time at grab), opened anew after it stops.
  virtual std::unique_ptr<tracker::FrameSource> OpenCamera(tracker::Camera camera, std::string* error) = 0;
};

}  // namespace autocal::live
