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

// How much brighter a grey frame is lit than its learned grey background: the
// median of frame / background over a grid of every 24th pixel each way
// (denser in an image under 512 px), of the pixels neither dark nor
// saturated in either. The arm and the tip, covering well under half of the
// view, do not move it. A flicker, a light switched on or an exposure loop's
// step changes it; the detector then compares the frame with the background
// scaled by it (LitBackground).
double LightRatio(const cv::Mat& grey, const cv::Mat& background);

// The background as lit for `grey`: `background` itself while the light is
// within kLightTolerance of it (a grey level at mid-grey, below the sensor's
// noise), else scaled by LightRatio into *scratch. Colour backgrounds are
// returned as they are.
constexpr double kLightTolerance = 0.01;
const cv::Mat& LitBackground(const cv::Mat& grey, const cv::Mat& background, cv::Mat* scratch);

}  // namespace autocal::tracker
