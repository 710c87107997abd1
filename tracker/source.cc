#include "tracker/source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tracker/table.h"

namespace autocal::tracker {
namespace {

namespace fs = std::filesystem;

class VideoFileSource : public FrameSource {
 public:
  bool Open(const std::string& path, const std::string& timestamps, std::string* error) {
    name_ = path;
    if (!timestamps.empty() && !ReadFrameTimestamps(timestamps, &stamps_, error)) return false;
    if (!fs::is_regular_file(path)) {
      *error = path + ": cannot open the video: no such file.";
      return false;
    }
    if (!cap_.open(path, cv::CAP_FFMPEG) || !cap_.isOpened()) {
      *error = path + ": cannot open the video (unreadable, or a codec OpenCV lacks).";
      return false;
    }
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    count_ = timestamps.empty() ? static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_COUNT)) : static_cast<int>(stamps_.rows.size());
    use_stamps_ = !timestamps.empty();
    return true;
  }
  bool Grab(Frame* frame) override {
    const int next = frame_ + 1;
    if (use_stamps_ && next == static_cast<int>(stamps_.rows.size())) {
      // Every listed frame was read; a frame more means the lists disagree.
      if (cap_.grab())
        error_ = name_ + ": the video has more frames than the " + std::to_string(next) +
                 " its timestamp file lists; one timestamp row per frame.";
      return false;
    }
    if (!cap_.grab()) {
      if (use_stamps_)
        error_ = name_ + ": the video ends at frame " + std::to_string(next) + " but its timestamps list " +
                 std::to_string(stamps_.rows.size()) + " frames (truncated or unreadable?).";
      else if (next == 0)
        error_ = name_ + ": no frame could be decoded (unreadable video?).";
      return false;
    }
    frame_ = next;
    double t;
    if (use_stamps_) {
      t = stamps_.rows[frame_][0];
    } else {
      t = cap_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
      if (frame_ > 0 && !(t > last_t_)) {
        error_ = name_ + ": frame " + std::to_string(frame_) + ": the container's timestamp " + std::to_string(t) +
                 " s does not increase; give the video a timestamp CSV.";
        return false;
      }
    }
    last_t_ = t;
    frame->index = frame_;
    frame->t = t;
    return true;
  }
  bool Retrieve(Frame* frame) override {
    if (cap_.retrieve(frame->image) && !frame->image.empty()) return true;
    error_ = name_ + ": frame " + std::to_string(frame_) + " cannot be decoded (corrupt video?).";
    return false;
  }
  int Count() const override { return count_; }
  double Fps() const override { return fps_; }
  bool TimeSpan(double* first, double* last) const override {
    if (!use_stamps_) return false;
    *first = stamps_.rows.front()[0], *last = stamps_.rows.back()[0];
    return true;
  }

 private:
  cv::VideoCapture cap_;
  Table stamps_;
  bool use_stamps_ = false;
  int frame_ = -1, count_ = -1;
  double fps_ = 0, last_t_ = 0;
};

class ImageSequenceSource : public FrameSource {
 public:
  bool Open(const std::string& folder, const std::string& timestamps, std::string* error) {
    name_ = folder;
    static const std::vector<std::string> kImage{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
    for (const auto& entry : fs::directory_iterator(folder)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (entry.is_regular_file() && std::find(kImage.begin(), kImage.end(), ext) != kImage.end())
        files_.push_back(entry.path().string());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) {
      *error = folder + ": the folder holds no images (.png, .jpg, .bmp, .tif, .pgm, .ppm).";
      return false;
    }
    if (timestamps.empty()) {
      *error = folder + ": an image sequence needs a timestamp CSV (columns t,frame) in data.recording.";
      return false;
    }
    if (!ReadFrameTimestamps(timestamps, &stamps_, error)) return false;
    if (stamps_.rows.size() != files_.size()) {
      *error = timestamps + ": " + std::to_string(stamps_.rows.size()) + " timestamp rows, but " + folder + " holds " +
               std::to_string(files_.size()) + " images; one row per image, in name order.";
      return false;
    }
    return true;
  }
  bool Grab(Frame* frame) override {
    if (frame_ + 1 >= static_cast<int>(files_.size())) return false;
    ++frame_;
    frame->index = frame_;
    frame->t = stamps_.rows[frame_][0];
    return true;
  }
  bool Retrieve(Frame* frame) override {
    frame->image = cv::imread(files_[frame_], cv::IMREAD_ANYCOLOR);
    if (!frame->image.empty()) return true;
    error_ = files_[frame_] + ": cannot read the image (frame " + std::to_string(frame_) + ").";
    return false;
  }
  int Count() const override { return static_cast<int>(files_.size()); }
  bool TimeSpan(double* first, double* last) const override {
    *first = stamps_.rows.front()[0], *last = stamps_.rows.back()[0];
    return true;
  }

 private:
  std::vector<std::string> files_;
  Table stamps_;
  int frame_ = -1;
};

// A GStreamer pipeline: elements joined by " ! " (… ! appsink).
bool IsPipeline(const std::string& source) { return source.find(" ! ") != std::string::npos; }

class LiveSource : public FrameSource {
 public:
  bool Open(const std::string& source, std::string* error) {
    name_ = source;
    bool ok;
    if (source.rfind("camera:", 0) == 0) {
      int device = -1;
      try {
        size_t used = 0;
        device = std::stoi(source.substr(7), &used);
        if (used != source.size() - 7) device = -1;
      } catch (const std::exception&) {
      }
      if (device < 0) {
        *error = source + ": a device is written camera:N with N = 0, 1, ….";
        return false;
      }
      ok = cap_.open(device);
    } else if (IsPipeline(source)) {
      ok = cap_.open(source, cv::CAP_GSTREAMER);
    } else {
      ok = cap_.open(source, cv::CAP_FFMPEG);  // RTSP, HTTP (MJPEG) …
    }
    if (!ok || !cap_.isOpened()) {
      *error = source + ": cannot open the live source (no such device, or the URL does not answer).";
      return false;
    }
    return true;
  }
  bool Grab(Frame* frame) override {
    if (!cap_.grab()) {
      error_ = name_ + ": the live source stopped delivering frames.";
      return false;
    }
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    frame->index = ++frame_;
    frame->t = std::chrono::duration<double>(now).count();
    return true;
  }
  bool Retrieve(Frame* frame) override {
    if (cap_.retrieve(frame->image) && !frame->image.empty()) return true;
    error_ = name_ + ": frame " + std::to_string(frame_) + " cannot be decoded.";
    return false;
  }
  double Fps() const override { return cap_.get(cv::CAP_PROP_FPS); }

 private:
  mutable cv::VideoCapture cap_;
  int frame_ = -1;
};

}  // namespace

SourceKind KindOf(const std::string& source) {
  if (source.rfind("camera:", 0) == 0 || source.find("://") != std::string::npos || IsPipeline(source))
    return SourceKind::kLive;
  std::error_code ec;
  if (fs::is_directory(source, ec)) return SourceKind::kImageSequence;
  return SourceKind::kVideoFile;
}

std::unique_ptr<FrameSource> OpenSource(const std::string& source, const std::string& timestamps, std::string* error) {
  switch (KindOf(source)) {
    case SourceKind::kLive: {
      auto s = std::make_unique<LiveSource>();
      if (!s->Open(source, error)) return nullptr;
      return s;
    }
    case SourceKind::kImageSequence: {
      auto s = std::make_unique<ImageSequenceSource>();
      if (!s->Open(source, timestamps, error)) return nullptr;
      return s;
    }
    case SourceKind::kVideoFile: {
      auto s = std::make_unique<VideoFileSource>();
      if (!s->Open(source, timestamps, error)) return nullptr;
      return s;
    }
  }
  return nullptr;
}

}  // namespace autocal::tracker
