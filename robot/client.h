// autocal's side of the robot protocol: connects, reads the robot's states on
// a thread of its own, sends moves and waits for their end, and estimates the
// offset between the robot's clock and the host's (NTP-style, from pings).
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "robot/protocol.h"
#include "robot/socket.h"

namespace autocal::robot {

// The host clock every live stamp uses: seconds since the epoch (the tracker's
// live camera sources stamp frames with it at grab).
double HostNow();

class RobotClient {
 public:
  RobotClient() = default;
  ~RobotClient();
  RobotClient(const RobotClient&) = delete;
  RobotClient& operator=(const RobotClient&) = delete;

  // Called on the reader thread for every state (set before Connect).
  void OnState(std::function<void(const State&)> f) { on_state_ = std::move(f); }
  // Called on the reader thread for each line that is not a valid message.
  void OnMalformed(std::function<void(const std::string&)> f) { on_malformed_ = std::move(f); }

  // Connects to tcp://host:port, retrying for up to timeout_s, reads the hello
  // and checks it names `joints` joints and `camera_axes` camera axes.
  bool Connect(const std::string& url, int joints, int camera_axes, double timeout_s, std::string* error);
  bool connected() const { return connected_; }
  const Hello& hello() const { return hello_; }

  // Sends a move; its id, or −1 when the robot is gone.
  long SendMove(const std::vector<double>& joints, const std::vector<double>& cameras);

  enum class MoveEnd { kReached, kRefused, kTimedOut, kDisconnected, kStopped };
  // Waits for move `id` to end: reached, refused (with the robot's reason),
  // or not within robot_timeout seconds of the robot's own clock (states keep
  // coming while it moves) — bounded by wall_timeout seconds of the host's.
  // `keep_going`, when given, is asked every 50 ms (Ctrl-C).
  MoveEnd WaitForMove(long id, double robot_timeout, double wall_timeout, std::string* reason,
                      const std::function<bool()>& keep_going = nullptr);
  // Waits until the robot's clock passes t; false on a disconnect, a stop or
  // wall_timeout.
  bool WaitForRobotTime(double t, double wall_timeout, const std::function<bool()>& keep_going = nullptr);

  // Robot clock minus host clock (s): each of `pings` pings gives
  // t_robot − (t_send + t_receive)/2; the one with the shortest round trip
  // is kept. `rtt` receives that round trip (s).
  bool EstimateClockOffset(int pings, double* offset, double* rtt, std::string* error);

  // The robot's clock when the host's read host_time (HostNow()), from the
  // states received around then: the latest state received by then plus the
  // host's seconds since, but not past the next state (after a pause in the
  // robot's clock) nor more than one and a half state periods beyond the
  // last. It follows a robot clock that drifts from or waits behind the
  // host's, which a clock offset measured once does not. NaN before any state.
  double RobotTimeAt(double host_time) const;

  State LastState() const;
  int malformed() const { return malformed_; }
  void Close();

 private:
  void ReadLoop();

  Connection connection_;
  Hello hello_;
  std::thread reader_;
  std::atomic<bool> connected_{false}, closing_{false};
  std::function<void(const State&)> on_state_;
  std::function<void(const std::string&)> on_malformed_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  State last_state_;
  bool have_state_ = false;
  std::map<long, std::pair<bool, std::string>> ended_;  // move id → (reached, reason)
  std::map<long, std::pair<double, double>> pongs_;     // ping id → (robot t, host receive time)
  static constexpr size_t kArrivals = 512;
  std::deque<std::pair<double, double>> arrivals_;      // the latest states' (host receive time, robot t)
  long next_id_ = 1;
  std::atomic<int> malformed_{0};
};

}  // namespace autocal::robot
