#include "tracker/background.h"

#include <algorithm>
#include <cmath>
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

double LightRatio(const cv::Mat& grey, const cv::Mat& background) {
  // Every 24th pixel (about 500 of a VGA frame), denser in a small image.
  const int kStep = std::max(1, std::min({24, grey.cols / 32, grey.rows / 32}));
  std::vector<float> ratios;
  ratios.reserve(static_cast<size_t>((grey.rows / kStep + 1) * (grey.cols / kStep + 1)));
  for (int y = kStep / 2; y < grey.rows; y += kStep) {
    const uchar* g = grey.ptr<uchar>(y);
    const uchar* b = background.ptr<uchar>(y);
    for (int x = kStep / 2; x < grey.cols; x += kStep)
      if (b[x] >= 16 && b[x] < 250 && g[x] >= 8 && g[x] < 250) ratios.push_back(static_cast<float>(g[x]) / b[x]);
  }
  if (ratios.size() < 16) return 1;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  return ratios[ratios.size() / 2];
}

const cv::Mat& LitBackground(const cv::Mat& grey, const cv::Mat& background, cv::Mat* scratch) {
  if (background.type() != CV_8U || grey.type() != CV_8U || grey.size() != background.size()) return background;
  const double ratio = LightRatio(grey, background);
  if (std::abs(ratio - 1) <= kLightTolerance) return background;
  background.convertTo(*scratch, CV_8U, ratio);
  return *scratch;
}

}  // namespace autocal::tracker
