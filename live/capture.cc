#include "live/capture.h"

#include <chrono>
#include <cmath>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

namespace autocal::live {

void CaptureThread::Loop() {
  std::unique_ptr<tracker::FrameSource> source;
  tracker::Frame frame;
  bool lost = false;
  while (!stop_) {
    if (!source) {
      std::string error;
      source = robot_.OpenCamera(camera_, &error);
      if (!source) {
        if (!lost) hooks_.Note("live: the " + name_ + " camera cannot be opened (" + error + "); retrying");
        lost = true;
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        continue;
      }
      if (lost) hooks_.Note("live: the " + name_ + " camera is back");
      lost = false;
    }
    if (!source->Grab(&frame) || !source->Retrieve(&frame)) {
      hooks_.Note("live: the " + name_ + " camera stopped delivering frames; reconnecting");
      source.reset();
      lost = true;
      delivering_ = false;
      continue;
    }
    delivering_ = true;
    ++frames_;
    if (!frame.exposure_time) {
      const double t = robot_.RobotTimeAt(frame.t);
      frame.t = std::isfinite(t) ? t : frame.t + robot_offset_;
    }
    latest_robot_time_ = frame.t;
    frame.t -= robot_offset_;
    if (keep_latest_) {
      std::lock_guard<std::mutex> lock(latest_mutex_);
      frame.image.copyTo(latest_);
    }
    stream_->PushFrame(camera_, frame);
  }
}

void LiveWindow::Loop() {
  const std::string title = "autocal live";
  cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
  while (!stop_) {
    cv::Mat l = left_.Latest(), r = right_.Latest();
    if (!l.empty() && !r.empty() && l.rows == r.rows && l.type() == r.type()) {
      std::array<double, 4> tips;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        tips = tips_;
      }
      cv::circle(l, cv::Point(static_cast<int>(tips[0]), static_cast<int>(tips[1])), 10, cv::Scalar(0, 255, 0), 1);
      cv::circle(r, cv::Point(static_cast<int>(tips[2]), static_cast<int>(tips[3])), 10, cv::Scalar(0, 255, 0), 1);
      cv::Mat both;
      cv::hconcat(l, r, both);
      cv::imshow(title, both);
    }
    cv::waitKey(100);
  }
  cv::destroyWindow(title);
}

}  // namespace autocal::live
