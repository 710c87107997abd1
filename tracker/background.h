// Background models for a still camera. Each is learned in an explicit
// learning phase (Learn on a set of frames, then Finish) and then held fixed
// while tips are detected against it, so a tip that stays still for the whole
// settled window is never absorbed into the background. Every method yields a
// background image; detection compares frames with that image. (MOG2's and
// KNN's own per-pixel masks are not used: a mixture model learns the tip as a
// background mode wherever it sat in more than about a tenth of the learning
// frames, as it does at each configuration of a still-head segment.)
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "tracker/options.h"

namespace autocal::tracker {

class Background {
 public:
  virtual ~Background() = default;
  // Learning phase: grey frames of the still camera (the arm may move).
  virtual void Learn(const cv::Mat& grey) = 0;
  // Ends the learning phase. Returns false when too few frames were learned.
  virtual bool Finish() = 0;
  // The background image (grey), after Finish.
  virtual const cv::Mat& Image() const = 0;
  int Learned() const { return learned_; }

 protected:
  int learned_ = 0;
};

// `frames`: how many frames the learning phase will feed (for the methods'
// history and learning rate).
std::unique_ptr<Background> MakeBackground(BackgroundMethod method, int frames);

}  // namespace autocal::tracker
