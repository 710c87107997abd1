#include "tracker/background.h"

#include <algorithm>
#include <vector>

#include <opencv2/bgsegm.hpp>
#include <opencv2/video/background_segm.hpp>

namespace autocal::tracker {
namespace {

// The temporal median of the learned frames, per pixel: robust to an arm that
// covers any pixel in fewer than half of them.
class MedianBackground : public Background {
 public:
  void Learn(const cv::Mat& grey) override {
    frames_.push_back(grey.clone());
    ++learned_;
  }
  bool Finish() override {
    if (frames_.size() < 3) return false;
    // Odd-even transposition sort of whole images (n rounds of pairwise
    // min/max, which OpenCV vectorises); the middle image is then the median.
    const size_t n = frames_.size();
    cv::Mat lo;
    for (size_t round = 0; round < n; ++round)
      for (size_t i = round % 2; i + 1 < n; i += 2) {
        cv::min(frames_[i], frames_[i + 1], lo);
        cv::max(frames_[i], frames_[i + 1], frames_[i + 1]);
        std::swap(frames_[i], lo);
      }
    image_ = frames_[n / 2];
    frames_.clear();
    return true;
  }
  const cv::Mat& Image() const override { return image_; }

 private:
  std::vector<cv::Mat> frames_;
  cv::Mat image_;
};

// An OpenCV subtractor, learned with a rate of 1/k on the k-th frame (an
// average over the learning phase; CNT counts stable frames instead), then
// read out as its background image.
class SubtractorBackground : public Background {
 public:
  SubtractorBackground(cv::Ptr<cv::BackgroundSubtractor> s, bool rate) : subtractor_(std::move(s)), rate_(rate) {}
  void Learn(const cv::Mat& grey) override {
    cv::Mat mask;
    subtractor_->apply(grey, mask, rate_ ? 1.0 / (learned_ + 1) : -1.0);
    ++learned_;
  }
  bool Finish() override {
    if (learned_ < 3) return false;
    subtractor_->getBackgroundImage(image_);
    return !image_.empty();
  }
  const cv::Mat& Image() const override { return image_; }

 private:
  cv::Ptr<cv::BackgroundSubtractor> subtractor_;
  bool rate_;  // learn at 1/k, or at the method's own rate (from its history)
  cv::Mat image_;
};

}  // namespace

std::unique_ptr<Background> MakeBackground(BackgroundMethod method, int frames) {
  const int history = std::max(3, frames);
  switch (method) {
    case BackgroundMethod::kMedian: return std::make_unique<MedianBackground>();
    case BackgroundMethod::kMog2:
      return std::make_unique<SubtractorBackground>(cv::createBackgroundSubtractorMOG2(history, 16, false), true);
    case BackgroundMethod::kKnn:
      return std::make_unique<SubtractorBackground>(cv::createBackgroundSubtractorKNN(history, 400, false), false);
    case BackgroundMethod::kCnt:
      return std::make_unique<SubtractorBackground>(
          cv::bgsegm::createBackgroundSubtractorCNT(std::max(2, history / 3), true, history, false), true);
  }
  return nullptr;
}

}  // namespace autocal::tracker
