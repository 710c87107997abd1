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
    image_.create(frames_[0].size(), CV_8U);
    std::vector<uchar> values(frames_.size());
    const size_t mid = values.size() / 2;
    for (int y = 0; y < image_.rows; ++y) {
      std::vector<const uchar*> rows(frames_.size());
      for (size_t k = 0; k < frames_.size(); ++k) rows[k] = frames_[k].ptr<uchar>(y);
      uchar* out = image_.ptr<uchar>(y);
      for (int x = 0; x < image_.cols; ++x) {
        for (size_t k = 0; k < rows.size(); ++k) values[k] = rows[k][x];
        std::nth_element(values.begin(), values.begin() + mid, values.end());
        out[x] = values[mid];
      }
    }
    frames_.clear();
    return true;
  }
  const cv::Mat& Image() const override { return image_; }

 private:
  std::vector<cv::Mat> frames_;
  cv::Mat image_;
};

// An OpenCV subtractor, learned with a rate of 1/k on the k-th frame (an
// average over the learning phase) and applied with rate 0 afterwards.
class SubtractorBackground : public Background {
 public:
  SubtractorBackground(cv::Ptr<cv::BackgroundSubtractor> s, bool rate_applies)
      : subtractor_(std::move(s)), rate_applies_(rate_applies) {}
  void Learn(const cv::Mat& grey) override {
    cv::Mat mask;
    subtractor_->apply(grey, mask, 1.0 / (learned_ + 1));
    ++learned_;
  }
  bool Finish() override {
    if (learned_ < 3) return false;
    subtractor_->getBackgroundImage(image_);
    if (image_.channels() != 1) cv::extractChannel(image_, image_, 0);
    return !image_.empty();
  }
  const cv::Mat& Image() const override { return image_; }
  void Foreground(const cv::Mat& grey, cv::Mat* mask) override {
    // CNT ignores the learning rate and would absorb a still tip; it
    // contributes its learned image only.
    if (!rate_applies_) return mask->release();
    subtractor_->apply(grey, *mask, 0.0);
    cv::threshold(*mask, *mask, 200, 255, cv::THRESH_BINARY);  // shadows (127) are not foreground
  }

 private:
  cv::Ptr<cv::BackgroundSubtractor> subtractor_;
  bool rate_applies_;
  cv::Mat image_;
};

}  // namespace

const char* BackgroundMethodName(BackgroundMethod method) {
  switch (method) {
    case BackgroundMethod::kMedian: return "median";
    case BackgroundMethod::kMog2: return "mog2";
    case BackgroundMethod::kKnn: return "knn";
    case BackgroundMethod::kCnt: return "cnt";
  }
  return "?";
}

bool ParseBackgroundMethod(const std::string& name, BackgroundMethod* method) {
  for (BackgroundMethod m : {BackgroundMethod::kMedian, BackgroundMethod::kMog2, BackgroundMethod::kKnn,
                             BackgroundMethod::kCnt})
    if (name == BackgroundMethodName(m)) {
      *method = m;
      return true;
    }
  return false;
}

std::unique_ptr<Background> MakeBackground(BackgroundMethod method, int frames) {
  const int history = std::max(3, frames);
  switch (method) {
    case BackgroundMethod::kMedian: return std::make_unique<MedianBackground>();
    case BackgroundMethod::kMog2:
      return std::make_unique<SubtractorBackground>(cv::createBackgroundSubtractorMOG2(history, 16, false), true);
    case BackgroundMethod::kKnn:
      return std::make_unique<SubtractorBackground>(cv::createBackgroundSubtractorKNN(history, 400, false), true);
    case BackgroundMethod::kCnt:
      return std::make_unique<SubtractorBackground>(
          cv::bgsegm::createBackgroundSubtractorCNT(std::max(2, history / 3), true, history, false), false);
  }
  return nullptr;
}

}  // namespace autocal::tracker
