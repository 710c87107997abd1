// The live loop's cameras: each camera's frames into the online tracker on a
// thread of its own, put on the robot's clock; and live.window, both
// cameras side by side with the last sample's tips ringed.
#pragma once

#include <array>
#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

#include "base/outcome.h"
#include "live/robot.h"
#include "model/loop.h"
#include "tracker/stream.h"

namespace autocal::live {

// One camera's frames into the tracker, on a thread of its own. A camera that
// stops delivering is logged once and reopened until it comes back.
class CaptureThread {
 public:
  // The tracker takes frames on the host's clock and puts them on the
  // robot's with its log_offset, `robot_offset`: how far the robot's clock
  // ran ahead of the host's when it was measured. A frame stamped with its
  // exposure on the robot's clock (kExposureMarker) is put on the host's
  // with that offset. A frame stamped by the host at grab is first put on the
  // robot's clock by the states received around then (RobotTimeAt), which
  // follow a robot clock that drifts from the host's or waits (a simulated
  // robot on a loaded host) since the offset was measured.
  CaptureThread(tracker::Camera camera, tracker::StreamTracker* stream, Robot& robot, double robot_offset,
                const Hooks& hooks)
      : name_(camera == tracker::Camera::kLeft ? "left" : "right"), camera_(camera), stream_(stream), robot_(robot),
        robot_offset_(robot_offset), hooks_(hooks), thread_([this] { Loop(); }) {}
  ~CaptureThread() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  long frames() const { return frames_; }
  bool delivering() const { return delivering_; }
  // The robot's clock at the latest frame's exposure (or grab); −∞ before one.
  double latest_robot_time() const { return latest_robot_time_; }
  // A copy of the latest frame (for the window).
  cv::Mat Latest() const {
    std::lock_guard<std::mutex> lock(latest_mutex_);
    return latest_.clone();
  }
  void KeepLatest(bool keep) { keep_latest_ = keep; }

 private:
  void Loop();

  std::string name_;
  tracker::Camera camera_;
  tracker::StreamTracker* stream_;
  Robot& robot_;
  double robot_offset_;
  std::atomic<double> latest_robot_time_{-std::numeric_limits<double>::infinity()};
  const Hooks& hooks_;
  std::atomic<bool> stop_{false}, delivering_{false}, keep_latest_{false};
  std::atomic<long> frames_{0};
  mutable std::mutex latest_mutex_;
  cv::Mat latest_;
  std::thread thread_;
};

// live.window: both cameras side by side, the last sample's tips ringed, in
// a window of its own thread (HighGUI wants one). Needs a display.
class LiveWindow {
 public:
  LiveWindow(const CaptureThread& left, const CaptureThread& right) : left_(left), right_(right) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~LiveWindow() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void Tips(const model::Sample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    tips_ = {s.u_left, s.v_left, s.u_right, s.v_right};
  }

 private:
  void Loop();
  const CaptureThread& left_;
  const CaptureThread& right_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::array<double, 4> tips_{-100, -100, -100, -100};
  std::thread thread_;
};

}  // namespace autocal::live
