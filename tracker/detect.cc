#include "tracker/detect.h"

#include "base/check.h"
#include "tracker/refine.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace autocal::tracker {

const char* VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kFound: return "found";
    case Verdict::kNoForeground: return "no foreground";
    case Verdict::kNoCandidate: return "no tip-shaped blob";
    case Verdict::kAtBorder: return "at the image border";
    case Verdict::kLowQuality: return "low quality";
    case Verdict::kCovered: return "rim partly covered";
    case Verdict::kMoving: return "not at the still tip";
    case Verdict::kAmbiguous: return "two still tips";
    case Verdict::kNoBackground: return "no background";
    case Verdict::kBufferFull: return "buffer full";
    case Verdict::kNumVerdicts: break;
  }
  return "?";
}

namespace {

bool TouchesBorder(const cv::Rect& box, const cv::Size& size) {
  return box.x <= 0 || box.y <= 0 || box.x + box.width >= size.width || box.y + box.height >= size.height;
}

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

// The steps every cue shares, each cue's own in its detector below:
// contrast against the background, a mask of what differs (and what the cue
// looks for), connected components, each one's shape or its rejection, the
// contrast-weighted centroid, a refinement, and a quality score.
// Working images kept between calls, so that a stream's frames reuse them.
struct DetectScratch {
  cv::Mat contrast, mask, bright, labels, stats, centroids, colour;
  std::vector<cv::Mat> channels;
};

class CueDetector : public TipDetector {
 public:
  explicit CueDetector(const Options& o) : o_(o) {}

  Detection Detect(const cv::Mat& full_image, const cv::Mat& full_grey, const cv::Mat& full_background,
                   DetectionTrace* trace, cv::Point origin) final {
    Detection out;
    DetectScratch& w = w_;
    cv::Rect roi(0, 0, full_grey.cols, full_grey.rows);
    if (!Roi(full_grey, origin, &roi)) {
      if (trace) trace->mask = cv::Mat::zeros(full_grey.size(), CV_8U);
      out.verdict = Verdict::kNoForeground;
      return out;
    }
    const cv::Mat image = full_image(roi), grey = full_grey(roi), background = full_background(roi);
    const cv::Point offset = roi.tl();
    const cv::Size full_size = full_grey.size();
    cv::Mat& contrast = w.contrast;
    cv::Mat& mask = w.mask;
    if (background.channels() == 3 && image.channels() == 3) {
      // A colour background (colour cue): the largest difference of a channel.
      cv::absdiff(image, background, w.colour);
      cv::split(w.colour, w.channels);
      cv::max(w.channels[0], w.channels[1], w.channels[0]);
      cv::max(w.channels[0], w.channels[2], w.channels[0]);
      w.channels[0].convertTo(contrast, CV_16S);
    } else {
      cv::subtract(grey, background, contrast, cv::noArray(), CV_16S);
      if (!SignedContrast()) contrast = cv::abs(contrast);
    }
    cv::compare(contrast, o_.contrast_threshold, mask, cv::CMP_GE);
    Mask(image, grey, roi, &mask);
    if (trace) {
      trace->mask = cv::Mat::zeros(full_size, CV_8U);
      mask.copyTo(trace->mask(roi));
    }
    cv::Mat& labels = w.labels;
    cv::Mat& stats = w.stats;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, w.centroids, 8, CV_32S);
    if (n <= 1) {
      out.verdict = Verdict::kNoForeground;
      return out;
    }
    Frame f{grey, background, contrast, labels, stats, offset, origin, full_size, cv::Rect(0, 0, grey.cols, grey.rows),
            n};
    Counts counts;
    BeginComponents(f);
    for (int i = 1; i < n; ++i) {
      Candidate c{f.BoxOf(i), stats.at<int>(i, cv::CC_STAT_AREA), nullptr};
      Shaped shaped;
      shaped.box = c.box;
      c.rejected = Shape(f, i, c, &shaped, &counts);
      Tip tip;
      if (!c.rejected && !Centroid(contrast, shaped.region, shaped.box, &tip.u, &tip.v)) c.rejected = "no contrast";
      if (!c.rejected) c.rejected = Refine(f, shaped, &tip, &counts);
      if (!c.rejected) {
        double peak = 0;
        cv::minMaxLoc(contrast(shaped.box), nullptr, &peak, nullptr, nullptr, shaped.region);
        tip.score = cv::mean(contrast(shaped.box), shaped.region)[0] * cv::countNonZero(shaped.region);
        tip.quality = Clamp01((peak - o_.contrast_threshold) / o_.contrast_threshold) * shaped.shape;
        if (tip.quality < o_.min_quality) c.rejected = "low quality", ++counts.low_quality;
      }
      c.box += offset;
      tip.u += offset.x, tip.v += offset.y;
      if (trace) trace->candidates.push_back(c);
      if (!c.rejected) out.tips.push_back(tip);
    }
    std::sort(out.tips.begin(), out.tips.end(), [](const Tip& a, const Tip& b) { return a.score > b.score; });
    if (!out.tips.empty()) {
      out.verdict = Verdict::kFound;
      out.tip = out.tips.front();
    } else {
      out.verdict = counts.at_border        ? Verdict::kAtBorder
                    : counts.partly_covered ? Verdict::kCovered
                    : counts.low_quality    ? Verdict::kLowQuality
                                            : Verdict::kNoCandidate;
    }
    return out;
  }

 protected:
  // One frame's components, in the region of interest's coordinates.
  struct Frame {
    const cv::Mat& grey;
    const cv::Mat& background;
    const cv::Mat& contrast;  // grey − background, CV_16S
    const cv::Mat& labels;
    const cv::Mat& stats;
    cv::Point offset;       // of the region of interest in the frame
    cv::Point origin;       // of the frame in the camera's image (Detect)
    cv::Size full_size;     // the frame's
    cv::Rect rect;          // the region of interest's own
    int components;
    cv::Rect BoxOf(int i) const {
      return cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                      stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    }
  };
  // A candidate's pixels for its centroid: its region within its box, and
  // how tip-like its shape is (0–1).
  struct Shaped {
    cv::Rect box;
    cv::Mat region;
    double shape = 1;
  };
  // Why the frame's candidates were rejected, for its verdict.
  struct Counts {
    int at_border = 0, low_quality = 0, partly_covered = 0;
  };

  // Narrows the region examined; false when the frame can hold no tip.
  virtual bool Roi(const cv::Mat&, cv::Point /*origin*/, cv::Rect*) { return true; }
  // A bright tip's contrast keeps its sign; the others' is absolute.
  virtual bool SignedContrast() const { return false; }
  // What the cue looks for, ANDed into the mask of what differs.
  virtual void Mask(const cv::Mat& image, const cv::Mat& grey, const cv::Rect& roi, cv::Mat* mask) = 0;
  virtual void BeginComponents(const Frame&) {}
  // Component i's shape and pixels, or why it is no tip.
  virtual const char* Shape(const Frame& f, int i, const Candidate& c, Shaped* shaped, Counts* counts) = 0;
  // The tip refined beyond its centroid, or why it is no tip.
  virtual const char* Refine(const Frame&, const Shaped&, Tip*, Counts*) { return nullptr; }

  const Options o_;
  DetectScratch w_;
};

// A compact blob: area, fill, elongation and the border, then its pixels
// with the anti-aliased rim (below the thresholds) around them.
class BlobDetector : public CueDetector {
 public:
  using CueDetector::CueDetector;

 protected:
  const char* Shape(const Frame& f, int i, const Candidate& c, Shaped* shaped, Counts* counts) override {
    const double fill = static_cast<double>(c.area) / c.box.area();
    const int lo = std::min(c.box.width, c.box.height), hi = std::max(c.box.width, c.box.height);
    const char* rejected = nullptr;
    if (c.area < o_.min_area) rejected = "small";
    else if (c.area > o_.max_area) rejected = "large";
    else if (fill < o_.min_fill) rejected = "not filled";
    else if (hi > o_.max_elongation * lo + 1) rejected = "elongated";
    else if (TouchesBorder(c.box + f.offset, f.full_size)) rejected = "at border", ++counts->at_border;
    shaped->shape = Clamp01(fill / (M_PI / 4)) * Clamp01((lo + 1.0) / hi);
    if (rejected) return rejected;
    const cv::Mat region = f.labels(c.box) == i;
    const cv::Rect grown = cv::Rect(c.box.x - 2, c.box.y - 2, c.box.width + 4, c.box.height + 4) & f.rect;
    cv::Mat grown_region = cv::Mat::zeros(grown.size(), CV_8U);
    region.copyTo(grown_region(c.box - grown.tl()));
    cv::dilate(grown_region, shaped->region, cv::Mat::ones(5, 5, CV_8U));
    shaped->box = grown;
    return nullptr;
  }
};

// The brightest compact blob (a lit or retro-reflective ball), refined by
// its outline's circle where tracker.refine is circle.
class BrightDetector final : public BlobDetector {
 public:
  BrightDetector(const Options& options, const Lens* lens) : BlobDetector(options) {
    if (lens) lens_ = *lens;
  }

 protected:
  // Only around the pixels bright enough to be a tip (a margin for the rim):
  // most of a frame is then never touched twice. Bright enough is the
  // threshold as the lens's fall-off dims it there (Threshold).
  bool Roi(const cv::Mat& grey, cv::Point origin, cv::Rect* roi) override {
    if (vignetting_ > 0 && thresholds_.empty() && origin == cv::Point()) BuildThresholds(grey.size());
    const cv::Rect in_camera(origin, grey.size());
    if (vignetting_ > 0 && (in_camera & cv::Rect(cv::Point(0, 0), thresholds_.size())) == in_camera)
      cv::compare(grey, thresholds_(in_camera), w_.bright, cv::CMP_GE);
    else
      cv::compare(grey, o_.bright_threshold, w_.bright, cv::CMP_GE);
    if (cv::countNonZero(w_.bright) == 0) return false;
    const cv::Rect b = cv::boundingRect(w_.bright);
    *roi &= cv::Rect(b.x - 4, b.y - 4, b.width + 8, b.height + 8);
    return true;
  }
  bool SignedContrast() const override { return true; }
  void Mask(const cv::Mat&, const cv::Mat&, const cv::Rect& roi, cv::Mat* mask) override {
    cv::bitwise_and(*mask, w_.bright(roi), *mask);
  }
  const char* Refine(const Frame& f, const Shaped& shaped, Tip* tip, Counts* counts) override {
    if (o_.refine != Refine::kCircle) return nullptr;
    // Off the lens's axis a tip is an ellipse: its outline, and the disc
    // below, are fitted as a circle in the frame in which the lens images it
    // round (Lens), about the centroid. Through the fisheye head a frame
    // from the blob's own second moments, and for the rim's tips only, left
    // the tips 0.072 px from the truth at the median, 0.23 px at the 90th
    // percentile: the moments of a tip that the pointer or a link touches
    // hide its squash, and the disc's fit of a touched tip was a circle's
    // (docs/ACCURACY.md, "The fisheye head, rendered and tracked").
    OutlineFrame frame;
    frame.about = Eigen::Vector2d(tip->u, tip->v);
    frame.blur = blur_;  // the lens's point-spread, as the camera's earlier tips showed it (Learn)
    const cv::Point at = f.offset + f.origin;  // the region of interest's corner in the camera's image
    if (lens_ && !BallStretch(lens_->model, lens_->k.data(), tip->u + at.x, tip->v + at.y, &frame.stretch))
      frame.stretch.setIdentity();
    // The outline at a level between the tip's peak and the bright threshold.
    double peak_grey = 0;
    cv::minMaxLoc(f.grey(shaped.box), nullptr, &peak_grey, nullptr, nullptr, shaped.region);
    const cv::Point2d in_camera(tip->u + at.x, tip->v + at.y);
    const double bright = Threshold(in_camera);
    const double level = peak_grey - 0.35 * (peak_grey - bright);
    // What differs from the background by a quarter of the contrast threshold touches the tip.
    const double touch_threshold = o_.contrast_threshold / 4.0;
    Outline outline;
    if (!CircleCentre(f.grey, f.background, shaped.box, level, touch_threshold, &outline, &frame))
      return "no outline";
    if (outline.gap > o_.max_outline_gap * M_PI / 180) return ++counts->partly_covered, "rim covered";
    outline.covered = CoveredInside(f.grey, shaped.box, outline, frame, static_cast<int>(std::lround(bright)));
    if (!outline.covered && f.origin == cv::Point()) LearnFallOff(in_camera, f.full_size, peak_grey);  // a full frame
    double seen = 0;
    if (!outline.covered && WantsBlur() && EdgeBlur(f.grey, f.background, shaped.box, peak_grey, outline, frame, &seen))
      Learn(seen);
    // Where something touches the rim (the pointer behind the tip, a link, a
    // bright neighbour), surrounds it, or covers the disc's edge (the pointer
    // in front), the disc is fitted (DiscFit says how each is met). On a
    // clean disc the centroid is the more precise (it is what the camera
    // models predict, model/camera.h, BallCentroid); where it disagrees with
    // the circle's centre, something next to the tip pulls it, and the
    // circle's centre is taken.
    if (!outline.touched.empty() || outline.surrounded || outline.covered) {
      if (!DiscFit(f.grey, f.background, shaped.region, shaped.box, peak_grey, outline, touch_threshold, frame,
                   &tip->u, &tip->v))
        tip->u = outline.u, tip->v = outline.v;
    } else if (std::hypot(outline.u - tip->u, outline.v - tip->v) > o_.circle_switch) {
      tip->u = outline.u, tip->v = outline.v;
    }
    return nullptr;
  }

 private:
  // A tip's measured blur into the camera's: the median of the last
  // kBlurTips tips', from the kBlurFirst-th on (one tip's is scattered by
  // the noise, and by what touches it unseen), and taken as sharp up to
  // kSharpLensBlur; tips rendered with a point-spread of σ 1 px measure
  // 1.02 px.
  static constexpr size_t kBlurTips = 31, kBlurFirst = 9;
  // Once kBlurTips are measured, every kBlurEvery-th tip is: a lens's blur
  // changes slowly, and measuring every tip made `autocal track` on the
  // default recording take 15 % more CPU time (every 32nd: 2 %, with the
  // lit background's and the fall-off's share).
  static constexpr long kBlurEvery = 32;
  bool WantsBlur() { return recent_.size() < kBlurTips || ++since_blur_ % kBlurEvery == 0; }
  void Learn(double blur) {
    recent_.push_back(blur);
    if (recent_.size() > kBlurTips) recent_.pop_front();
    if (recent_.size() < kBlurFirst) return;
    std::vector<double> sorted(recent_.begin(), recent_.end());
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    seen_blur_ = sorted[sorted.size() / 2];
    blur_ = seen_blur_ > kSharpLensBlur ? seen_blur_ : 0;
  }

 public:
  LensShown Shown() const override { return {seen_blur_, vignetting_}; }
  void StartFrom(const LensShown& shown) override {
    seen_blur_ = shown.blur;
    blur_ = seen_blur_ > kSharpLensBlur ? seen_blur_ : 0;
    vignetting_ = shown.vignetting > kSlightFallOff ? shown.vignetting : 0;
    thresholds_.release();  // built at the first full frame (Roi), when its size is known
  }

 private:

  // The lens's fall-off (vignetting) as the tips show it: an evenly bright
  // tip's peak is P0 · (1 − v ρ²), ρ its distance from the image's centre
  // over the half diagonal, fitted to the last kFallOffTips unsaturated
  // tips of full frames, from the kFallOffFirst-th on and every tenth
  // after. Below kSlightFallOff (or with the tips' ρ² too close together to
  // tell) the lens is taken as even; otherwise the bright threshold follows
  // the fall-off: thresholds_ holds it per pixel of the camera's image.
  static constexpr size_t kFallOffTips = 300, kFallOffFirst = 30;
  static constexpr double kSlightFallOff = 0.05;
  void LearnFallOff(const cv::Point2d& at, const cv::Size& image, double peak) {
    if (peak >= 254) return;  // saturated: it does not show the fall-off
    const double cx = (image.width - 1) / 2.0, cy = (image.height - 1) / 2.0;
    const double rho2 = ((at.x - cx) * (at.x - cx) + (at.y - cy) * (at.y - cy)) / (cx * cx + cy * cy);
    falloff_.emplace_back(rho2, peak);
    if (falloff_.size() > kFallOffTips) falloff_.pop_front();
    if (falloff_.size() < kFallOffFirst || (++falloff_tips_ - 1) % 10 != 0) return;
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [x, y] : falloff_) n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    const double var = sxx / n - (sx / n) * (sx / n);
    double v = 0;
    if (var > 0.01) {
      const double slope = (sxy / n - sx / n * sy / n) / var, p0 = sy / n - slope * sx / n;
      v = p0 > 0 ? std::min(0.8, -slope / p0) : 0;
    }
    v = v > kSlightFallOff ? v : 0;
    if (v == 0 || (std::abs(v - vignetting_) < 0.01 && thresholds_.size() == image)) {
      if (v == 0) vignetting_ = 0;
      return;
    }
    vignetting_ = v;
    BuildThresholds(image);
  }
  // thresholds_ for an image of that size, with vignetting_.
  void BuildThresholds(const cv::Size& image) {
    const double cx = (image.width - 1) / 2.0, cy = (image.height - 1) / 2.0;
    thresholds_.create(image, CV_8U);
    for (int y = 0; y < image.height; ++y) {
      uchar* t = thresholds_.ptr<uchar>(y);
      for (int x = 0; x < image.width; ++x) {
        const double rho2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (cx * cx + cy * cy);
        t[x] = cv::saturate_cast<uchar>(o_.bright_threshold * (1 - vignetting_ * rho2));
      }
    }
  }
  // The bright threshold at a point of the camera's image.
  double Threshold(const cv::Point2d& at) const {
    if (!(vignetting_ > 0)) return o_.bright_threshold;
    const cv::Point p(std::clamp(static_cast<int>(std::lround(at.x)), 0, thresholds_.cols - 1),
                      std::clamp(static_cast<int>(std::lround(at.y)), 0, thresholds_.rows - 1));
    return thresholds_.at<uchar>(p);
  }

  std::optional<Lens> lens_;
  std::deque<std::pair<double, double>> falloff_;  // the last tips' (ρ², peak)
  long falloff_tips_ = 0;  // tips since kFallOffFirst were seen
  double vignetting_ = 0;  // v, 0 for an even lens
  cv::Mat thresholds_;     // the bright threshold per pixel of the camera's image, with vignetting_
  std::deque<double> recent_;  // the last tips' blur (EdgeBlur)
  long since_blur_ = 0;        // tips since recent_ filled
  double seen_blur_ = -1;      // the median of recent_, once kBlurFirst are measured
  double blur_ = 0;            // the camera's, as the tips show it: seen_blur_, or 0 up to kSharpLensBlur
};

// A compact blob inside an HSV colour range (a painted ball).
class ColourDetector final : public BlobDetector {
 public:
  using BlobDetector::BlobDetector;

 protected:
  void Mask(const cv::Mat& image, const cv::Mat& grey, const cv::Rect&, cv::Mat* mask) override {
    cv::Mat hsv, in_range;
    if (image.channels() == 3) {
      cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
      auto range = [&](double lo, double hi, cv::Mat* m) {
        cv::inRange(hsv, cv::Scalar(lo, o_.min_saturation, o_.min_value), cv::Scalar(hi, 255, 255), *m);
      };
      if (o_.hue_min <= o_.hue_max) {
        range(o_.hue_min, o_.hue_max, &in_range);
      } else {  // wraps through red
        cv::Mat a, b;
        range(o_.hue_min, 180, &a);
        range(0, o_.hue_max, &b);
        in_range = a | b;
      }
    } else {
      in_range = cv::Mat::zeros(grey.size(), CV_8U);  // a grey video has no colour
    }
    *mask &= in_range;
  }
};

// The extremal point of the arm's silhouette along a direction: one
// candidate, the largest foreground component, and the pixels of it within
// silhouette_radius of its extremal pixel.
class SilhouetteDetector final : public CueDetector {
 public:
  using CueDetector::CueDetector;

 protected:
  void Mask(const cv::Mat&, const cv::Mat&, const cv::Rect&, cv::Mat* mask) override {
    cv::morphologyEx(*mask, *mask, cv::MORPH_OPEN, cv::Mat::ones(3, 3, CV_8U));
  }
  void BeginComponents(const Frame& f) override {
    largest_ = 1;
    for (int i = 2; i < f.components; ++i)
      if (f.stats.at<int>(i, cv::CC_STAT_AREA) > f.stats.at<int>(largest_, cv::CC_STAT_AREA)) largest_ = i;
  }
  const char* Shape(const Frame& f, int i, const Candidate& c, Shaped* shaped, Counts* counts) override {
    if (i != largest_) return "not the largest";
    if (c.area < o_.min_area) return "small";
    const cv::Rect box = c.box;
    const cv::Mat region = f.labels(box) == i;
    const double norm = std::hypot(o_.silhouette_dx, o_.silhouette_dy);
    const double dx = o_.silhouette_dx / norm, dy = o_.silhouette_dy / norm;
    // Ties (a flat end square to the direction) are averaged.
    double reach = -1e300;
    for (int y = 0; y < box.height; ++y)
      for (int x = 0; x < box.width; ++x)
        if (region.at<uchar>(y, x)) reach = std::max(reach, dx * (x + box.x) + dy * (y + box.y));
    double ex = 0, ey = 0;
    int count = 0;
    for (int y = 0; y < box.height; ++y)
      for (int x = 0; x < box.width; ++x)
        if (region.at<uchar>(y, x) && dx * (x + box.x) + dy * (y + box.y) >= reach - 0.5)
          ex += x + box.x, ey += y + box.y, ++count;
    const cv::Point extreme(static_cast<int>(std::lround(ex / count)), static_cast<int>(std::lround(ey / count)));
    if (TouchesBorder(cv::Rect(extreme + f.offset, cv::Size(1, 1)), f.full_size)) return ++counts->at_border, "at border";
    const int r = static_cast<int>(std::ceil(o_.silhouette_radius));
    const cv::Rect disc_box = cv::Rect(extreme.x - r, extreme.y - r, 2 * r + 1, 2 * r + 1) & f.rect;
    cv::Mat disc = cv::Mat::zeros(disc_box.size(), CV_8U);
    cv::circle(disc, extreme - disc_box.tl(), r, 255, cv::FILLED);
    shaped->region = (f.labels(disc_box) == i) & disc;
    shaped->box = disc_box;
    return nullptr;
  }

 private:
  int largest_ = 1;
};

}  // namespace

std::optional<Lens> LensOf(const model::Rig& rig, const std::string& camera) {
  Lens lens{(camera == "left" ? rig.layout.left : rig.layout.right).model, model::CameraIntrinsics(rig, camera)};
  if (!(lens.k[model::kF] > 0)) return std::nullopt;
  return lens;
}

bool LensShown::Informative() const { return blur > kSharpLensBlur || vignetting > 0; }

std::unique_ptr<TipDetector> MakeTipDetector(const Options& options, const Lens* lens) {
  switch (options.cue) {
    case Cue::kBright: return std::make_unique<BrightDetector>(options, lens);
    case Cue::kColour: return std::make_unique<ColourDetector>(options);
    case Cue::kSilhouette: return std::make_unique<SilhouetteDetector>(options);
  }
  AUTOCAL_CHECK(false, "a cue without a detector");
  return nullptr;
}

}  // namespace autocal::tracker
