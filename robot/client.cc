#include "robot/client.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace autocal::robot {

double HostNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

RobotClient::~RobotClient() { Close(); }

void RobotClient::Close() {
  closing_ = true;
  connection_.Shutdown();
  if (reader_.joinable()) reader_.join();
  connection_.Close();
  connected_ = false;
  changed_.notify_all();
}

bool RobotClient::Connect(const std::string& url, int joints, int camera_axes, double timeout_s, std::string* error) {
  std::string host;
  int port = 0;
  if (!ParseTcpUrl(url, &host, &port)) {
    *error = "the robot is written tcp://HOST:PORT, not '" + url + "'";
    return false;
  }
  if (!connection_.Connect(host, port, timeout_s, error)) return false;
  std::string line;
  const auto read = connection_.ReadLine(&line, std::max(2.0, timeout_s));
  if (read != Connection::Read::kLine) {
    *error = url + " connected but sent no hello line (the robot protocol's first message; docs/ROBOT_PROTOCOL.md)";
    connection_.Close();
    return false;
  }
  Message m;
  std::string why;
  if (!Decode(line, &m, &why) || !std::holds_alternative<Hello>(m)) {
    *error = url + ": the first line must be a hello message; it is " + (why.empty() ? "another message" : why);
    connection_.Close();
    return false;
  }
  hello_ = std::get<Hello>(m);
  if (hello_.protocol != kProtocolVersion) {
    *error = url + " speaks protocol " + std::to_string(hello_.protocol) + "; this autocal speaks " +
             std::to_string(kProtocolVersion);
    connection_.Close();
    return false;
  }
  if (hello_.joints != joints || hello_.camera_axes != camera_axes) {
    *error = url + " is a robot with " + std::to_string(hello_.joints) + " joints and " +
             std::to_string(hello_.camera_axes) + " camera axes; the config's rig has " + std::to_string(joints) +
             " and " + std::to_string(camera_axes);
    connection_.Close();
    return false;
  }
  closing_ = false;
  connected_ = true;
  reader_ = std::thread([this] { ReadLoop(); });
  return true;
}

void RobotClient::ReadLoop() {
  std::string line;
  while (!closing_) {
    const auto read = connection_.ReadLine(&line, 0.2);
    if (read == Connection::Read::kTimeout) continue;
    if (read == Connection::Read::kClosed) break;
    if (read == Connection::Read::kTooLong) {
      ++malformed_;
      if (on_malformed_) on_malformed_("a line longer than 64 KiB");
      continue;
    }
    const double received = HostNow();
    Message m;
    std::string why;
    if (!Decode(line, &m, &why)) {
      ++malformed_;
      if (on_malformed_) on_malformed_(why + ": " + line.substr(0, 120));
      continue;
    }
    if (const auto* s = std::get_if<State>(&m)) {
      if (on_state_) on_state_(*s);
      std::lock_guard<std::mutex> lock(mutex_);
      last_state_ = *s;
      have_state_ = true;
      arrivals_.emplace_back(received, s->t);
      if (arrivals_.size() > kArrivals) arrivals_.pop_front();
    } else if (const auto* r = std::get_if<Reached>(&m)) {
      std::lock_guard<std::mutex> lock(mutex_);
      ended_[r->id] = {true, ""};
    } else if (const auto* f = std::get_if<Refused>(&m)) {
      std::lock_guard<std::mutex> lock(mutex_);
      ended_[f->id] = {false, f->reason};
    } else if (const auto* p = std::get_if<Pong>(&m)) {
      std::lock_guard<std::mutex> lock(mutex_);
      pongs_[p->id] = {p->t, received};
    } else if (const auto* e = std::get_if<ErrorMessage>(&m)) {
      ++malformed_;
      if (on_malformed_) on_malformed_("the robot reports an error: " + e->message);
    }
    changed_.notify_all();
  }
  connected_ = false;
  changed_.notify_all();
}

double RobotClient::RobotTimeAt(double host_time) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (arrivals_.empty()) return std::numeric_limits<double>::quiet_NaN();
  // The last state received by host_time, and the one after it.
  auto after = std::upper_bound(arrivals_.begin(), arrivals_.end(), host_time,
                                [](double h, const std::pair<double, double>& a) { return h < a.first; });
  if (after == arrivals_.begin()) return after->second - (after->first - host_time);
  const auto& [received, t] = *std::prev(after);
  const double since = host_time - received;
  if (after != arrivals_.end()) return std::min(t + since, after->second);
  // Beyond the last state: at most one and a half state periods on.
  const double period = arrivals_.size() > 1 ? t - std::prev(after, 2)->second : since;
  return t + std::min(since, 1.5 * period);
}

long RobotClient::SendMove(const std::vector<double>& joints, const std::vector<double>& cameras) {
  long id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = next_id_++;
  }
  if (!connected_ || !connection_.SendLine(Encode(Move{id, joints, cameras}))) return -1;
  return id;
}

RobotClient::MoveEnd RobotClient::WaitForMove(long id, double robot_timeout, double wall_timeout, std::string* reason,
                                              const std::function<bool()>& keep_going) {
  const auto wall_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wall_timeout);
  std::unique_lock<std::mutex> lock(mutex_);
  const double start = have_state_ ? last_state_.t : std::numeric_limits<double>::quiet_NaN();
  while (true) {
    const auto it = ended_.find(id);
    if (it != ended_.end()) {
      const bool reached = it->second.first;
      if (reason) *reason = it->second.second;
      ended_.erase(it);
      return reached ? MoveEnd::kReached : MoveEnd::kRefused;
    }
    if (!connected_) return MoveEnd::kDisconnected;
    if (keep_going && !keep_going()) return MoveEnd::kStopped;
    const double began = std::isnan(start) && have_state_ ? last_state_.t : start;
    if (have_state_ && last_state_.t - began > robot_timeout) return MoveEnd::kTimedOut;
    if (std::chrono::steady_clock::now() > wall_end) return MoveEnd::kTimedOut;
    changed_.wait_for(lock, std::chrono::milliseconds(50));
  }
}

bool RobotClient::WaitForRobotTime(double t, double wall_timeout, const std::function<bool()>& keep_going) {
  const auto wall_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wall_timeout);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!(have_state_ && last_state_.t >= t)) {
    if (!connected_ || (keep_going && !keep_going()) || std::chrono::steady_clock::now() > wall_end) return false;
    changed_.wait_for(lock, std::chrono::milliseconds(50));
  }
  return true;
}

bool RobotClient::EstimateClockOffset(int pings, double* offset, double* rtt, std::string* error) {
  double best_rtt = std::numeric_limits<double>::infinity();
  for (int k = 0; k < pings; ++k) {
    long id;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      id = next_id_++;
    }
    const double sent = HostNow();
    if (!connection_.SendLine(Encode(Ping{id}))) break;
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::seconds(2), [&] { return pongs_.count(id) || !connected_; });
    const auto it = pongs_.find(id);
    if (it == pongs_.end()) continue;
    const double round = it->second.second - sent;
    if (round < best_rtt) {
      best_rtt = round;
      *offset = it->second.first - 0.5 * (sent + it->second.second);
    }
    pongs_.erase(it);
  }
  if (!std::isfinite(best_rtt)) {
    *error = "the robot answered none of " + std::to_string(pings) + " pings";
    return false;
  }
  *rtt = best_rtt;
  return true;
}

State RobotClient::LastState() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_state_;
}

}  // namespace autocal::robot
