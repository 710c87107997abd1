// The tip through the frames of one move (tracker.motion): the
// frames of a still camera between two settled configurations, whose tips the
// settled detection has found. A moving tip is a streak, dimmer than the still
// tip and of no fixed shape, so it is not detected on its own: it is followed
// from each end. From the tip of the configuration before, each frame is
// searched around the position the last two fixes predict; the streak is the
// bright connected region around the largest smoothed contrast, and its
// centroid weighted by coverage — how much of each pixel's exposure the tip
// covered, (frame − background) / (tip − background) — is the exposure's mean
// position, whatever the background behind it. The same is done
// backwards from the configuration after. Where both passes reached a frame
// they must have found the same streak, so a pass that strayed onto a link
// or a patch of wall is caught by the other; where only one did (the other
// ended before it: too dim, merged with something larger, out of the image),
// its fix stands alone, and the template fit below must hold. A frame whose
// streak is in front of something the background does not hold (a moving
// link: much of the ring around the streak differs from the background) is
// followed but not taken, as is one whose streak is longer than
// max_speed_px.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "tracker/detect.h"
#include "tracker/options.h"

namespace autocal::tracker {

// px: the square crop around a tip that a settled frame keeps (the moves'
// template, tracker/stream.cc) and that a slow moving frame's tip is detected in.
constexpr int kTipCrop = 48;

struct MotionFix {
  enum class Status { kFound, kLost, kBlurred, kTouched, kDisagree, kUnfitted };
  Status status = Status::kLost;
  double u = 0, v = 0;  // px, the streak's centroid (OpenCV pixel centres)
  double streak = 0;    // px, the streak's length beyond its width
  double residual = 0;  // grey levels, RMS: the template fit's residual (0: not fitted)
  bool detected = false;  // placed by the settled detector (a slow frame: motion.detect_travel), not the template
  bool at_still = false;  // within motion.still_radius of a still tip of its move: the arm still, not (yet, or any more) settled by the log
};

// A still tip to follow from: where it is, when (video clock), its grey
// level (the tip's own brightness, which a streak mixes with the background),
// and, if kept, a settled frame's crop showing it (its top left at `origin`).
// From the crop the tip becomes a template, and each frame taken is placed by
// the template swept along the streak, fitted to the frame (Gauss-Newton over
// the streak's centre and extent): the centroid is only where the fit starts.
// The centroid of a shaded tip, or of one with the pointer in front of part
// of it, is off its centre by up to 0.3 px even when still; the template
// holds that shading and the pointer beside the tip, and moves them along.
// The fit uses the pixels within the tip's disc and 1.5 px around each
// sub-position; the template holds max_speed_px more, the pointer that other
// sub-positions bring into those pixels.
struct StillTip {
  cv::Point2d at;
  double t = 0;
  double grey = 255;
  cv::Mat patch;
  cv::Point origin;
};

// A grey frame of a move whose rows are decoded as they are asked for: a
// fix looks at a window around the tip, so a moving frame held as its JPEG
// need not be decoded whole (tracker/stream.cc).
class FrameRows {
 public:
  virtual ~FrameRows() = default;
  virtual cv::Size Size() const = 0;
  // The frame with at least rows [y0, y1) as the video holds them (the
  // others may hold anything); null if it cannot be decoded.
  virtual const cv::Mat* Rows(int y0, int y1) = 0;
};

// A frame decoded already.
class DecodedRows final : public FrameRows {
 public:
  explicit DecodedRows(const cv::Mat& grey) : grey_(grey) {}
  cv::Size Size() const override { return grey_.size(); }
  const cv::Mat* Rows(int, int) override { return &grey_; }

 private:
  const cv::Mat& grey_;
};

// `frames` (grey, in time order, at `times`, video clock) lie between the
// tips `from` and `to`; `background` is the still camera's. One fix per
// frame; a frame that cannot be decoded is lost. `lens`: the camera's, for
// the slow frames' detector (MakeTipDetector).
std::vector<MotionFix> FollowMove(const std::vector<FrameRows*>& frames, const std::vector<double>& times,
                                  const cv::Mat& background, const StillTip& from, const StillTip& to,
                                  const Options& options, const Lens* lens = nullptr);

}  // namespace autocal::tracker
