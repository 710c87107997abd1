// Background models for a still camera. Each is learned in an explicit
// learning phase (Learn on a set of frames, then Finish) and then held fixed
// while tips are detected against it, so a tip that stays still for the whole
// settled window is never absorbed into the background.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace autocal::tracker {

enum class BackgroundMethod { kMedian, kMog2, kKnn, kCnt };
const char* BackgroundMethodName(BackgroundMethod method);
bool ParseBackgroundMethod(const std::string& name, BackgroundMethod* method);

class Background {
 public:
  virtual ~Background() = default;
  // Learning phase: grey frames of the still camera (the arm may move).
  virtual void Learn(const cv::Mat& grey) = 0;
  // Ends the learning phase. Returns false when too few frames were learned.
  virtual bool Finish() = 0;
  // The background image (grey), after Finish.
  virtual const cv::Mat& Image() const = 0;
  // The method's own foreground mask for a frame (255 foreground), without
  // learning from it; empty when the method has none beyond the image (median).
  virtual void Foreground(const cv::Mat& /*grey*/, cv::Mat* mask) { mask->release(); }
  int Learned() const { return learned_; }

 protected:
  int learned_ = 0;
};

// `frames`: how many frames the learning phase will feed (for the methods'
// history and learning rate).
std::unique_ptr<Background> MakeBackground(BackgroundMethod method, int frames);

}  // namespace autocal::tracker
