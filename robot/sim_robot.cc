#include "robot/sim_robot.h"

#include "sim/move.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <random>
#include <thread>

#include <httplib.h>
#include <opencv2/imgcodecs.hpp>

#include "robot/client.h"
#include "robot/protocol.h"
#include "robot/socket.h"

namespace autocal::robot {


struct SimRobot::Impl {
  model::Rig truth;
  sim::RecordingOptions ro;
  SimRobotOptions o;
  int nj;
  std::chrono::steady_clock::time_point start;

  // The simulation's clock: real time while the renders keep up, held at the
  // next frame's time until that frame is out when they do not (a loaded
  // host, a sanitizer build). The whole simulation runs on it — the arm, the
  // robot's clock in its states and pongs, the faults — so what the cameras
  // show and what the robot reports agree, and no frame is skipped, however
  // slowly the host renders.
  mutable std::mutex clock_mutex;
  double limit = 0;         // the clock stops here until the frame of that time is out
  mutable double held = 0;  // s of real time the clock has been held, in all

  // Motion: the moves so far, latest last (a move starts where the arm is).
  // A frame's exposure begins before its time, so the arm it blurs may be on
  // the move before.
  mutable std::mutex motion_mutex;
  Eigen::VectorXd rest;  // before the first move
  std::deque<sim::Move> history;  // the last kHistory moves
  static constexpr size_t kHistory = 64;
  double move_start = 0, move_duration = 0;
  long move_id = 0, moves = 0;
  bool reach_owed = false, never_reach = false;

  // The true rig (a bump changes it) and the frames.
  mutable std::mutex rig_mutex;
  bool rig_changed = false;
  std::vector<char> bumped;
  std::mutex frame_mutex;
  std::condition_variable frame_cv;
  // Each camera's latest frames, the newest last: every viewer gets every
  // frame in turn, however late it reads, while it keeps within kRecent.
  static constexpr size_t kRecent = 90;
  std::deque<std::string> recent[2];
  long sequence[2] = {0, 0};  // frames out so far; recent's last is number sequence

  // Another transport's view of each frame (OnFrame), and whether this
  // one serves them over HTTP.
  std::function<void(int, double, const std::vector<unsigned char>&)> on_frame;
  bool serving = true;
  std::atomic<long> moves_taken{0};  // by Move, numbered for the events

  Listener listener;
  httplib::Server http;
  int camera_port = 0;
  std::atomic<bool> stopping{false};
  std::thread accept_thread, render_thread, http_thread;

  mutable std::mutex events_mutex;
  std::vector<std::string> events;

  Impl(const model::Rig& t, const sim::RecordingOptions& r, const SimRobotOptions& options)
      : truth(t), ro(r), o(options), nj(t.layout.NumJoints()), start(std::chrono::steady_clock::now()),
        bumped(options.faults.size(), 0) {
    rest = Eigen::VectorXd::Zero(t.layout.NumReadings());
    for (int k = 0; k < rest.size(); ++k) {
      const auto lim = t.layout.Limit(k);
      if (std::isfinite(lim.first) && std::isfinite(lim.second)) rest[k] = 0.5 * (lim.first + lim.second);
    }
  }

  double WallElapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  // The simulation's seconds now (clock_mutex held): real seconds less those
  // held, and any real time past `limit` counted as held.
  double NowLocked() const {
    const double v = WallElapsed() - held;
    if (v <= limit) return v;
    held += v - limit;
    return limit;
  }
  // The simulation's seconds since the start (see clock_mutex).
  double Elapsed() const {
    std::lock_guard<std::mutex> lock(clock_mutex);
    return NowLocked();
  }
  // Lets the clock run on to t; it resumes from where it was held.
  void AllowUntil(double t) {
    std::lock_guard<std::mutex> lock(clock_mutex);
    NowLocked();
    limit = t;
  }
  bool Holding() const {
    std::lock_guard<std::mutex> lock(clock_mutex);
    return NowLocked() >= limit;
  }
  double Held() const {
    std::lock_guard<std::mutex> lock(clock_mutex);
    NowLocked();
    return held;
  }
  // The robot's clock at `elapsed` seconds of the simulation: the host's at
  // the start plus those seconds plus clock_offset. The host's clock at the
  // start is read now, as HostNow() − steady seconds since: the host clock may
  // be slewed (NTP moves it up to 500 ppm), so a start read once drifts from
  // it by milliseconds within seconds, which a client's ping estimate sees.
  double RobotTime(double elapsed) const { return HostAtStart() + elapsed + ro.clock_offset; }
  // HostNow() less the steady seconds since the start, read between two
  // steady readings: a thread descheduled between the reads would put its
  // delay into one frame's stamp (28 µs between frames 1 ms apart, seen on
  // a loaded machine), so of three tries the tightest is kept.
  double HostAtStart() const {
    double gap = std::numeric_limits<double>::infinity(), out = 0;
    for (int i = 0; i < 3 && gap > 2e-6; ++i) {
      const double before = WallElapsed(), host = HostNow(), after = WallElapsed();
      if (after - before < gap) gap = after - before, out = host - 0.5 * (before + after);
    }
    return out;
  }

  void Event(const std::string& what) {
    std::lock_guard<std::mutex> lock(events_mutex);
    events.push_back(std::to_string(Elapsed()).substr(0, 7) + " s: " + what);
  }

  // The readings at `elapsed` (motion_mutex held), and whether it moves:
  // the latest move begun by then.
  Eigen::VectorXd At(double elapsed, bool* moving) const {
    if (moving) *moving = false;
    auto m = std::find_if(history.rbegin(), history.rend(), [&](const sim::Move& x) { return x.start <= elapsed; });
    if (m == history.rend()) return history.empty() ? rest : history.front().from;
    if (elapsed >= m->end()) return m->to;
    if (moving) *moving = true;
    return m->At(elapsed);
  }

  bool Active(Fault::Kind kind, double elapsed, int camera = 2) const {
    for (const Fault& f : o.faults)
      if (f.kind == kind && elapsed >= f.at && elapsed < f.at + f.duration &&
          (f.camera == 2 || camera == 2 || f.camera == camera))
        return true;
    return false;
  }
  const Fault* MoveFault(Fault::Kind kind, long move) const {
    for (const Fault& f : o.faults)
      if (f.kind == kind && f.move == move) return &f;
    return nullptr;
  }

  void ApplyBumps(double t) {
    std::lock_guard<std::mutex> lock(rig_mutex);
    for (size_t i = 0; i < o.faults.size(); ++i) {
      const Fault& f = o.faults[i];
      if (f.kind != Fault::Kind::kBump || bumped[i] || t < f.at) continue;
      const int p = truth.params.Find(f.parameter);
      if (p < 0) continue;
      truth.params[p].value += f.delta;
      bumped[i] = 1;
      rig_changed = true;
      Event("bump: " + f.parameter + " changed by " + std::to_string(f.delta));
    }
  }

  // One client's session: hello, then states at the state rate, moves and
  // pings answered, a move's end reported.
  void Session(Connection& c) {
    Hello hello;
    hello.robot = "autocal sim-robot";
    hello.joints = nj;
    hello.camera_axes = 2;
    if (!c.SendLine(Encode(hello))) return;
    StreamStates(
        [&](double wait) {
          std::string line;
          const auto read = c.ReadLine(&line, wait);
          if (read == Connection::Read::kClosed) return false;
          if (read == Connection::Read::kTooLong) c.SendLine(Encode(ErrorMessage{"a line longer than 64 KiB"}));
          if (read == Connection::Read::kLine) Handle(c, line);
          return true;
        },
        [&](const State& s) { return c.SendLine(Encode(s)); },
        [&](long id) { return c.SendLine(Encode(Reached{id})); });
  }

  // The robot's states at the state rate of the simulation's clock, until
  // Stop() or a send fails, whatever carries them: `idle(wait)` until the
  // next is due (false: the client is gone), `send` for each state (none in
  // a joint gap), `reached` for a move's end.
  void StreamStates(const std::function<bool(double)>& idle, const std::function<bool(const State&)>& send,
                    const std::function<bool(long)>& reached) {
    std::mt19937_64 rng(ro.seed + 17);
    std::normal_distribution<double> gauss(0.0, 1.0);
    double next_state = Elapsed();
    bool in_gap = false;
    while (!stopping) {
      const double now = Elapsed();
      // While the clock is held, the next state waits for the renders: poll
      // gently, leaving the host to them.
      const double wait = next_state - now;
      if (!idle(wait <= 0 ? 0.0 : Holding() ? std::max(wait, 0.002) : wait)) break;
      const double t = Elapsed();
      // Every state period of the simulation's clock has its state, sent
      // late if this thread was kept from running (a loaded host): a gap in
      // the joint log would break the still segments the tracker finds in it.
      // Over a second behind, the stream skips ahead, as a stalled one would.
      if (t - next_state > 1.0) next_state = t;
      bool sent = true;
      for (; t >= next_state && sent; next_state += 1.0 / o.state_rate)
        sent = SendState(next_state, rng, gauss, &in_gap, send, reached);
      if (!sent) break;
    }
  }

  // The state at `ts` of the simulation's clock (unless in a joint gap), then
  // the end of the move if it ended by then; false when the client is gone.
  bool SendState(double ts, std::mt19937_64& rng, std::normal_distribution<double>& gauss, bool* in_gap,
                 const std::function<bool(const State&)>& send, const std::function<bool(long)>& reached) {
    const double step = 2 * M_PI / std::pow(2.0, ro.encoder_bits);
    const bool gap = Active(Fault::Kind::kJointGap, ts);
    if (gap != *in_gap) Event(gap ? "joint stream gap begins" : "joint stream gap ends"), *in_gap = gap;
    bool moving;
    Eigen::VectorXd q;
    long owed = -1;
    {
      std::lock_guard<std::mutex> lock(motion_mutex);
      q = At(ts, &moving);
      if (!moving && reach_owed && ts >= move_start + move_duration) {
        reach_owed = false;
        if (!never_reach) owed = move_id;
      }
    }
    if (!gap) {
      State s;
      s.t = RobotTime(ts);
      for (int k = 0; k < q.size(); ++k) {
        const double v = std::round((q[k] + ro.encoder_noise * gauss(rng)) / step) * step;
        (k < nj ? s.joints : s.cameras).push_back(v);
      }
      s.moving = moving;
      if (!send(s)) return false;
    }
    if (owed >= 0) {
      reached(owed);
      Event("move " + std::to_string(owed) + " reached");
    }
    return true;
  }

  void Handle(Connection& c, const std::string& line) {
    Message m;
    std::string why;
    if (!Decode(line, &m, &why)) {
      c.SendLine(Encode(ErrorMessage{"malformed line: " + why}));
      return;
    }
    if (const auto* p = std::get_if<Ping>(&m)) {
      c.SendLine(Encode(Pong{p->id, RobotTime(Elapsed())}));
      return;
    }
    const auto* move = std::get_if<robot::Move>(&m);
    if (!move) {
      c.SendLine(Encode(ErrorMessage{"a robot takes move and ping messages"}));
      return;
    }
    std::string refusal;
    if (!BeginMove(move->id, move->joints, move->cameras, &refusal)) c.SendLine(Encode(Refused{move->id, refusal}));
  }

  // Starts move `id` to the targets from where the arm is now; false with
  // the reason when it is refused (the wrong count, outside the limits, or
  // the refuse_move fault).
  bool BeginMove(long id_number, const std::vector<double>& joints, const std::vector<double>& cameras,
                 std::string* refusal) {
    std::lock_guard<std::mutex> lock(motion_mutex);
    ++moves;
    const std::string id = std::to_string(id_number);
    if (static_cast<int>(joints.size()) != nj || cameras.size() != 2) {
      *refusal = "a move needs " + std::to_string(nj) + " joint and 2 camera targets";
      return false;
    }
    Eigen::VectorXd target(nj + 2);
    for (int k = 0; k < nj; ++k) target[k] = joints[k];
    target[nj] = cameras[0], target[nj + 1] = cameras[1];
    for (int k = 0; k < target.size(); ++k) {
      const auto lim = truth.layout.Limit(k);
      if (target[k] < lim.first || target[k] > lim.second) {
        *refusal = "outside the joint limits";
        Event("move " + id + " refused: outside the limits");
        return false;
      }
    }
    if (MoveFault(Fault::Kind::kRefuseMove, moves)) {
      *refusal = "refused (simulated fault refuse_move)";
      Event("move " + id + " refused (fault)");
      return false;
    }
    const double now = Elapsed();
    sim::Move next;
    next.start = now, next.from = At(now, nullptr), next.to = target;
    const double duration =
        sim::MoveDuration(next.from, next.to, nj, o.joint_speed, o.head_speed, 0.05, o.joint_accel, o.head_accel);
    next.duration = duration;
    history.push_back(std::move(next));
    if (history.size() > kHistory) history.pop_front();
    move_start = now, move_duration = duration, move_id = id_number, reach_owed = true;
    never_reach = MoveFault(Fault::Kind::kNeverReach, moves) != nullptr;
    Event("move " + id + " begins (" + std::to_string(duration).substr(0, 5) + " s)" +
          (never_reach ? ", never to be reported reached (fault)" : ""));
    return true;
  }

  void AcceptLoop() {
    while (!stopping) {
      const int fd = listener.Accept(0.2);
      if (fd < 0) continue;
      Event("a client connected");
      Connection c(fd);
      Session(c);
      Event("the client disconnected");
    }
  }

  // Renders both cameras at the recording's frame rate: frame k at k / fps
  // of the simulation's clock. The clock runs on while a frame renders, and
  // waits half a frame past the next frame's time if the frame is not out
  // by then (clock_mutex); the half frame leaves room for the renderer's
  // sleep to oversleep.
  std::unique_ptr<sim::CameraFrames> frames;
  sim::BackgroundCache cache[2];
  void RenderLoop() {
    std::mt19937_64 drop(ro.seed + 29);
    std::uniform_real_distribution<double> unit(0, 1);
    bool outage[2] = {false, false};
    for (long k = 0; !stopping; ++k) {
      const double t = k / ro.fps;
      for (double wait; (wait = t - Elapsed()) > 0 && !stopping;)
        std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      AllowUntil((k + 1.5) / ro.fps);
      // A bump shows from the first frame at or after its time, whenever
      // this thread gets to render it.
      ApplyBumps(t);
      {
        std::lock_guard<std::mutex> lock(rig_mutex);
        if (rig_changed) frames = std::make_unique<sim::CameraFrames>(truth, ro), rig_changed = false;
      }
      bool moving;
      {
        std::lock_guard<std::mutex> lock(motion_mutex);
        At(t, &moving);
      }
      auto readings_at = [&](double ts) {
        std::lock_guard<std::mutex> lock(motion_mutex);
        return At(ts, nullptr);
      };
      for (int cam = 0; cam < 2; ++cam) {
        const bool out = Active(Fault::Kind::kCameraOutage, t, cam);
        if (out != outage[cam])
          Event(std::string(cam == 0 ? "left" : "right") + " camera " + (out ? "disconnects" : "comes back")),
              outage[cam] = out;
        if (out) {
          frame_cv.notify_all();
          continue;
        }
        if (Active(Fault::Kind::kDropFrames, t, cam)) {
          double fraction = 1;
          for (const Fault& f : o.faults)
            if (f.kind == Fault::Kind::kDropFrames && t >= f.at && t < f.at + f.duration) fraction = f.fraction;
          if (unit(drop) < fraction) continue;
        }
        cv::Mat image;
        frames->Render(cam == 0, readings_at, t, moving, ro.seed ^ (static_cast<std::uint64_t>(k) * 2 + cam),
                       &cache[cam], &image);
        std::vector<uchar> buffer;
        cv::imencode(".jpg", image, buffer, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
        if (o.stamp_exposure) {
          // The exposure's middle on the robot's clock, in a comment segment
          // right after the JPEG's start marker (kExposureMarker).
          char stamp[64];
          const int length = std::snprintf(stamp, sizeof stamp, "%s%.6f", kExposureMarker, RobotTime(t));
          const std::size_t size = static_cast<std::size_t>(length) + 2;  // the length field counts itself
          const uchar segment[4] = {0xFF, 0xFE, static_cast<uchar>(size >> 8), static_cast<uchar>(size & 0xFF)};
          buffer.insert(buffer.begin() + 2, stamp, stamp + length);
          buffer.insert(buffer.begin() + 2, segment, segment + 4);
        }
        if (on_frame) on_frame(cam, RobotTime(t), buffer);
        if (!serving) continue;
        {
          std::lock_guard<std::mutex> lock(frame_mutex);
          recent[cam].emplace_back(buffer.begin(), buffer.end());
          if (recent[cam].size() > kRecent) recent[cam].pop_front();
          ++sequence[cam];
        }
        frame_cv.notify_all();
      }
    }
  }

  void ServeCamera(int cam, httplib::Response& res) {
    if (Active(Fault::Kind::kCameraOutage, Elapsed(), cam)) {
      res.status = 503;
      res.set_content("camera unavailable", "text/plain");
      return;
    }
    // The last frame sent: a viewer starts at the newest frame.
    long first;
    {
      std::lock_guard<std::mutex> lock(frame_mutex);
      first = std::max(0L, sequence[cam] - 1);
    }
    auto last = std::make_shared<long>(first);
    res.set_content_provider("multipart/x-mixed-replace; boundary=frame", [this, cam, last](size_t,
                                                                                           httplib::DataSink& sink) {
      std::string part;
      long fell_behind = 0;
      {
        std::unique_lock<std::mutex> lock(frame_mutex);
        frame_cv.wait_for(lock, std::chrono::milliseconds(500),
                          [&] { return stopping || sequence[cam] != *last || Active(Fault::Kind::kCameraOutage, Elapsed(), cam); });
        if (stopping || Active(Fault::Kind::kCameraOutage, Elapsed(), cam)) return false;  // the camera goes away
        if (sequence[cam] == *last) return true;
        const long oldest = sequence[cam] - static_cast<long>(recent[cam].size()) + 1;
        if (*last + 1 < oldest) fell_behind = oldest - (*last + 1), *last = oldest - 1;
        const std::string& jpeg = recent[cam][static_cast<size_t>(*last + 1 - oldest)];
        ++*last;
        part = "--frame\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(jpeg.size()) +
               "\r\n\r\n" + jpeg + "\r\n";
      }
      if (fell_behind > 0)
        Event("a viewer of the " + std::string(cam == 0 ? "left" : "right") + " camera fell " +
              std::to_string(fell_behind) + " frames behind; they were skipped");
      return sink.write(part.data(), part.size());
    });
  }
};

SimRobot::SimRobot(const model::Rig& truth, const sim::RecordingOptions& rendering, const SimRobotOptions& options)
    : impl_(std::make_unique<Impl>(truth, rendering, options)) {}

SimRobot::~SimRobot() { Stop(); }

bool SimRobot::Start(int port, std::string* error) {
  Impl& m = *impl_;
  if (!Check(error)) return false;
  if (!m.listener.Listen(port, error)) return false;
  m.http.Get("/left.mjpg", [&m](const httplib::Request&, httplib::Response& res) { m.ServeCamera(0, res); });
  m.http.Get("/right.mjpg", [&m](const httplib::Request&, httplib::Response& res) { m.ServeCamera(1, res); });
  const int wanted = port == 0 ? 0 : port + 1;
  if (wanted == 0) {
    m.camera_port = m.http.bind_to_any_port("127.0.0.1");
  } else {
    m.camera_port = m.http.bind_to_port("127.0.0.1", wanted) ? wanted : -1;
  }
  if (m.camera_port <= 0) {
    m.listener.Close();
    *error = "cannot serve the cameras on 127.0.0.1:" + std::to_string(wanted) + " (the port is in use); choose "
             "another --port";
    return false;
  }
  m.serving = true;
  Run();
  m.http_thread = std::thread([&m] { m.http.listen_after_bind(); });
  m.accept_thread = std::thread([&m] { m.AcceptLoop(); });
  m.Event("serving the robot on 127.0.0.1:" + std::to_string(m.listener.port()) + " and the cameras on 127.0.0.1:" +
          std::to_string(m.camera_port));
  return true;
}

bool SimRobot::StartUnserved(std::string* error) {
  if (!Check(error)) return false;
  impl_->serving = false;
  Run();
  return true;
}

bool SimRobot::Check(std::string* error) const {
  const Impl& m = *impl_;
  if (!m.o.IsValid(error) || !m.ro.IsValid(error)) return false;
  const model::CameraLayout& cl = m.truth.layout.left;
  const model::CameraLayout& cr = m.truth.layout.right;
  if (cl.dimensions != 2 || cr.dimensions != 2 || cl.width <= 0 || cl.height <= 0 || cr.width <= 0 ||
      cr.height <= 0) {
    *error = "the simulated cameras need two dimensions, a width and a height (rig.cameras)";
    return false;
  }
  return true;
}

void SimRobot::Run() {
  Impl& m = *impl_;
  // The renderer is made before the clock starts, so that a client's first
  // pings do not wait on it.
  m.frames = std::make_unique<sim::CameraFrames>(m.truth, m.ro);
  for (int cam = 0; cam < 2; ++cam) {  // and the backgrounds at the rest pose
    cv::Mat image;
    m.frames->Render(cam == 0, [&m](double) { return m.rest; }, 0, false, m.ro.seed, &m.cache[cam], &image);
  }
  m.limit = 1.5 / m.ro.fps, m.held = 0;  // frame 0's, as RenderLoop allows
  m.start = std::chrono::steady_clock::now();
  m.stopping = false;
  m.render_thread = std::thread([&m] { m.RenderLoop(); });
}

void SimRobot::OnFrame(std::function<void(int camera, double t, const std::vector<unsigned char>& jpeg)> frame) {
  impl_->on_frame = std::move(frame);
}

bool SimRobot::Move(const std::vector<double>& joints, const std::vector<double>& cameras, std::string* refusal) {
  return impl_->BeginMove(++impl_->moves_taken, joints, cameras, refusal);
}

void SimRobot::StreamStates(const std::function<bool(const State&)>& send) {
  impl_->StreamStates(
      [](double wait) {
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 0.05)));
        return true;
      },
      send, [](long) { return true; });
}

int SimRobot::port() const { return impl_->listener.port(); }
int SimRobot::camera_port() const { return impl_->camera_port; }

void SimRobot::Stop() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  m.AllowUntil(std::numeric_limits<double>::infinity());  // nothing waits on a renderer that stops
  m.frame_cv.notify_all();
  if (m.serving) m.http.stop();
  if (m.http_thread.joinable()) m.http_thread.join();
  if (m.accept_thread.joinable()) m.accept_thread.join();
  if (m.render_thread.joinable()) m.render_thread.join();
  m.listener.Close();
}

double SimRobot::Elapsed() const { return impl_->Elapsed(); }
double SimRobot::Held() const { return impl_->Held(); }
double SimRobot::RobotTime(double elapsed) const { return impl_->RobotTime(elapsed); }

std::vector<std::string> SimRobot::Events() const {
  std::lock_guard<std::mutex> lock(impl_->events_mutex);
  return impl_->events;
}

model::Rig SimRobot::Truth() const {
  std::lock_guard<std::mutex> lock(impl_->rig_mutex);
  return impl_->truth;
}

}  // namespace autocal::robot
