#include "live/tcp_robot.h"

#include "robot/client.h"

namespace autocal::live {

namespace {

class TcpRobot final : public Robot {
 public:
  explicit TcpRobot(const LiveOptions& o) : o_(o) {}

  std::string Address() const override { return o_.robot; }
  void OnState(std::function<void(const robot::State&)> state) override { client_.OnState(std::move(state)); }
  void OnProblem(std::function<void(const std::string&)> problem) override {
    client_.OnMalformed([problem](const std::string& what) { problem("a line autocal does not take: " + what); });
  }
  bool Connect(int joints, int camera_axes, double timeout, std::string* error) override {
    return client_.Connect(o_.robot, joints, camera_axes, timeout, error);
  }
  bool connected() const override { return client_.connected(); }
  std::string Name() const override { return client_.hello().robot; }
  bool EstimateClockOffset(double* offset, double* uncertainty, std::string* error) override {
    double rtt = 0;
    // The offset is the pings' midpoint: known to half the round trip.
    if (!client_.EstimateClockOffset(10, offset, &rtt, error)) return false;
    *uncertainty = rtt / 2;
    return true;
  }
  long SendMove(const Eigen::VectorXd& q) override {
    const int nj = static_cast<int>(q.size()) - 2;
    return client_.SendMove(std::vector<double>(q.data(), q.data() + nj),
                            std::vector<double>(q.data() + nj, q.data() + nj + 2));
  }
  MoveEnd WaitForMove(long id, double robot_timeout, double host_timeout, std::string* reason,
                      const std::function<bool()>& keep_going) override {
    using E = robot::RobotClient::MoveEnd;
    switch (client_.WaitForMove(id, robot_timeout, host_timeout, reason, keep_going)) {
      case E::kReached: return MoveEnd::kReached;
      case E::kRefused: return MoveEnd::kRefused;
      case E::kTimedOut: return MoveEnd::kTimedOut;
      case E::kDisconnected: return MoveEnd::kDisconnected;
      case E::kStopped: return MoveEnd::kStopped;
    }
    return MoveEnd::kDisconnected;
  }
  void WaitForRobotTime(double t, double host_timeout, const std::function<bool()>& keep_going) override {
    client_.WaitForRobotTime(t, host_timeout, keep_going);
  }
  double LastStateTime() const override { return client_.LastState().t; }
  double RobotTimeAt(double host_time) const override { return client_.RobotTimeAt(host_time); }
  void Close() override { client_.Close(); }
  std::unique_ptr<tracker::FrameSource> OpenCamera(tracker::Camera camera, std::string* error) override {
    return tracker::OpenSource(camera == tracker::Camera::kLeft ? o_.left : o_.right, "", error);
  }

 private:
  const LiveOptions o_;
  robot::RobotClient client_;
};

}  // namespace

std::unique_ptr<Robot> MakeTcpRobot(const LiveOptions& options) { return std::make_unique<TcpRobot>(options); }

}  // namespace autocal::live
