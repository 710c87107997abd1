// Tip detection in one frame against a learned background: foreground mask →
// connected components → tip-shaped blobs by the configured cue → size, shape,
// border and contrast checks → sub-pixel refinement (intensity-weighted
// centroid) and a quality score. A frame may hold several tip-shaped blobs (a
// moving ball, say); which one is the tip is decided over the whole settled
// configuration, where the tip alone stays still (tracker.cc). A frame without
// any is rejected with a reason.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tracker/background.h"
#include "model/camera.h"
#include "model/rig.h"
#include "tracker/options.h"

namespace autocal::tracker {

enum class Verdict {
  kFound,
  kNoForeground,  // nothing differs from the background
  kNoCandidate,   // foreground, but nothing of a tip's size and shape (hidden, or cut)
  kAtBorder,      // the only tip-shaped blobs touch the image border: possibly cut off
  kLowQuality,    // the only tip-shaped blobs are below min_quality
  kCovered,       // the only tip-shaped blobs have part of their rim covered (circle refinement)
  kMoving,        // tip-shaped blobs, none at the configuration's still tip (a moving object)
  kAmbiguous,     // two tip-shaped blobs stay still through the configuration
  kNoBackground,  // the segment's background could not be learned
  kBufferFull,    // dropped while the background was learned (max_buffered_frames)
  kNumVerdicts
};
const char* VerdictName(Verdict verdict);

struct Candidate {
  cv::Rect box;
  int area = 0;
  const char* rejected = nullptr;  // why it is not a tip, or nullptr
};

// A tip-shaped blob, refined to sub-pixel.
struct Tip {
  double u = 0, v = 0;  // px, OpenCV pixel-centre convention
  double quality = 0;   // 0–1: contrast × roundness
  double score = 0;     // integrated contrast, for ranking
};

struct Detection {
  Verdict verdict = Verdict::kNoForeground;
  std::vector<Tip> tips;  // every tip-shaped blob of the frame, best first (kFound)
  Tip tip;                // the one taken, once the configuration is resolved
};

// For the overlay: the mask and the candidates considered.
struct DetectionTrace {
  cv::Mat mask;
  std::vector<Candidate> candidates;
};

// Finds the tip in frames by one cue (tracker.cue), as OpenCV's background
// subtractors are: an interface, a factory, one hidden implementation per
// cue. A detector keeps its working images between calls, so a stream's
// frames reuse them: one detector per camera stream.
// What a camera's tips show of its lens: the σ (px) of its point-spread
// (the median of the last tips', −1 before enough are measured) and its
// fall-off v (the light at the image's corners is 1 − v of the centre's; 0
// for an even lens, or before enough tips).
struct LensShown {
  double blur = -1;
  double vignetting = 0;
  // Whether it changes how tips are found: a soft lens, or a fall-off.
  bool Informative() const;
};

class TipDetector {
 public:
  virtual ~TipDetector() = default;
  // `image` is the frame as decoded (BGR for the colour cue), `grey` its
  // grey version, `background` the learned background: grey, or BGR for the
  // colour cue on a colour video. `origin`: where the image's top-left pixel
  // lies in the camera's (a crop's corner), for the lens; the tips found
  // are in the image's own pixels.
  virtual Detection Detect(const cv::Mat& image, const cv::Mat& grey, const cv::Mat& background,
                           DetectionTrace* trace = nullptr, cv::Point origin = {}) = 0;
  // What the tips have shown of the lens so far (the bright cue's outline
  // fit learns it); nothing where the cue does not measure it.
  virtual LensShown Shown() const { return {}; }
  // Starts from what an earlier pass over the same recording's tips showed,
  // instead of a sharp, even lens: its first tips are then fitted as its
  // later ones are. The tips go on teaching it as before.
  virtual void StartFrom(const LensShown&) {}
};

// Up to this σ (px) of its point-spread a lens counts as sharp: the rendered
// sharp recordings' tips measure 0.15 px at the median and 0.21 px at the
// 90th percentile (the codec's and the sensor's share).
constexpr double kSharpLensBlur = 0.4;

// A camera's lens as the bright cue's outline fit needs it: the model and
// its nominal intrinsics (model/camera.h's order, the rig's). Off the axis
// a ball's image is an ellipse: stretched along the image's radius by
// 1 / cos θ through a pinhole, squashed along it by 1.6 at a 185°
// fisheye's rim (BallStretch). The outline is fitted in the frame in which
// the lens images it round.
struct Lens {
  model::CameraModel model = model::CameraModel::kPinholeOpenCv;
  Eigen::VectorXd k;
};

// The rig's camera's ("left" or "right") lens; nothing where the rig gives
// it no focal length (a layout's parameters left at their defaults).
std::optional<Lens> LensOf(const model::Rig& rig, const std::string& camera);

// The detector of options.cue, with the options' thresholds; `lens`, when
// given, is the camera's (without, the outline is fitted in the image's own
// frame, as a circle).
std::unique_ptr<TipDetector> MakeTipDetector(const Options& options, const Lens* lens = nullptr);

}  // namespace autocal::tracker
