#include "tracker/detect.h"

#include "base/check.h"

#include <algorithm>
#include <cmath>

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

// The weighted centroid of (contrast − 8) over `region` (a mask the size of
// `box`, a dilated blob): the sub-pixel tip; false when nothing is above the floor.
bool Centroid(const cv::Mat& contrast, const cv::Mat& region, const cv::Rect& box, double* u, double* v) {
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < box.height; ++y) {
    const short* c = contrast.ptr<short>(y + box.y) + box.x;
    const uchar* r = region.ptr<uchar>(y);
    for (int x = 0; x < box.width; ++x) {
      if (!r[x]) continue;
      const double w = std::max(0, c[x] - 8);
      sum += w, sx += w * (x + box.x), sy += w * (y + box.y);
    }
  }
  if (!(sum > 0)) return false;
  *u = sx / sum;
  *v = sy / sum;
  return true;
}

// The directions (rad, from the centre) in which something other than the
// background lies just beyond the rim: pixels 1.2–2.7 px beyond the fitted
// outline that differ from the background by `threshold` or more. Their
// blend with the rim is not the background's. Empty, with `*all_round` set,
// when they surround three quarters of the tip or more: in front of a
// surface all round there is no clean rim to keep (and a tip a compressed
// stream rings around looks the same).
std::vector<double> TouchedDirections(const cv::Mat& grey, const cv::Mat& background, double cx, double cy, double r,
                                      double threshold, bool* all_round) {
  std::vector<double> at;
  int ring = 0;
  const int lo_x = std::max(0, static_cast<int>(std::floor(cx - r - 3))),
            hi_x = std::min(grey.cols - 1, static_cast<int>(std::ceil(cx + r + 3))),
            lo_y = std::max(0, static_cast<int>(std::floor(cy - r - 3))),
            hi_y = std::min(grey.rows - 1, static_cast<int>(std::ceil(cy + r + 3)));
  for (int y = lo_y; y <= hi_y; ++y)
    for (int x = lo_x; x <= hi_x; ++x) {
      const double d = std::hypot(x - cx, y - cy);
      if (d < r + 1.2 || d > r + 2.7) continue;
      ++ring;
      if (std::abs(static_cast<double>(grey.at<uchar>(y, x)) - background.at<uchar>(y, x)) >= threshold)
        at.push_back(std::atan2(y - cy, x - cx));
    }
  *all_round = 4 * static_cast<int>(at.size()) > 3 * ring;
  if (*all_round) at.clear();
  return at;
}

// How far along the rim (rad) the blend with a touching pixel reaches.
double TouchReach(double r) { return 1.0 / std::max(r, 1.0); }

struct Outline {
  double u = 0, v = 0, r = 0;
  double gap = 0;                     // rad: the widest arc without a crossing
  std::vector<double> touched;        // rad: the directions in which something touches the rim (TouchedDirections)
  bool surrounded = false;            // something touches the rim nearly all round: the tip is in front of a surface
  bool covered = false;               // something lies in front of the disc (Detect: pixels inside it not lit)
};

// The centre of the tip's outline: sub-pixel crossings of `level` between
// 4-neighbours in `box`, a least-squares circle through them (Kåsa), refitted
// without the crossings off the circle (where something crosses the disc or
// touches the tip). Unlike the intensity centroid, a brighter surface next to
// the tip does not pull it. `gap` is the widest arc of the circle without a
// crossing on it: a thin pointer across the disc interrupts the outline for
// about 60° in the default recording, an arm link over the rim for 140° and
// more. Crossings where something touches the rim (TouchedDirections, with
// `touch_threshold`) are left out of the fit, as their neighbours along it:
// blending with it instead of the background moves them. Returns false when
// too few crossings remain.
//
// Longer than most: the crossings, the rim test and the circle fit are one
// measurement over the same rays from the centre, kept in one place.
bool CircleCentre(const cv::Mat& grey, const cv::Mat& background, const cv::Rect& box, double level,
                  double touch_threshold, Outline* outline) {
  std::vector<cv::Point2d> edge;
  auto at = [&](int x, int y) { return static_cast<double>(grey.at<uchar>(y, x)); };
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) {
      const double a = at(x, y);
      if (x + 1 < box.x + box.width) {
        const double b = at(x + 1, y);
        if ((a >= level) != (b >= level)) edge.emplace_back(x + (a - level) / (a - b), y);
      }
      if (y + 1 < box.y + box.height) {
        const double b = at(x, y + 1);
        if ((a >= level) != (b >= level)) edge.emplace_back(x, y + (a - level) / (a - b));
      }
    }
  std::vector<char> keep(edge.size(), 1), clean(edge.size(), 1);
  double cx = 0, cy = 0, r = 0;
  for (int round = 0; round < 5; ++round) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < edge.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d row(edge[i].x, edge[i].y, 1);
      A += row * row.transpose();
      b -= row * (edge[i].x * edge[i].x + edge[i].y * edge[i].y);
      ++n;
    }
    if (n < 8) return false;
    const Eigen::Vector3d d = A.ldlt().solve(b);
    cx = -d[0] / 2, cy = -d[1] / 2;
    const double r2 = cx * cx + cy * cy - d[2];
    if (!(r2 > 0)) return false;
    r = std::sqrt(r2);
    if (round == 0) {
      // What touches the rim, judged once from the first fit; a crossing
      // within `reach` of it is left out.
      outline->touched = TouchedDirections(grey, background, cx, cy, r, touch_threshold, &outline->surrounded);
      const double reach = TouchReach(r);
      for (size_t i = 0; i < edge.size(); ++i) {
        const double a = std::atan2(edge[i].y - cy, edge[i].x - cx);
        for (double b : outline->touched)
          if (std::abs(std::remainder(a - b, 2 * M_PI)) <= reach) {
            clean[i] = 0;
            break;
          }
      }
      // Touched (with the reach) most of the way round, the tip blends with
      // what surrounds it nearly evenly: the whole outline is fitted.
      const long kept = std::count(clean.begin(), clean.end(), 1);
      if (4 * kept < static_cast<long>(edge.size())) {
        std::fill(clean.begin(), clean.end(), 1);
        outline->touched.clear();
        outline->surrounded = true;
      } else if (kept < 8) {
        // Too few left for a circle (a small tip): the whole outline gives
        // the start, and the disc fit still leaves the touched rim out.
        std::fill(clean.begin(), clean.end(), 1);
      }
    }
    bool changed = false;
    for (size_t i = 0; i < edge.size(); ++i) {
      const bool in = clean[i] && std::abs(std::hypot(edge[i].x - cx, edge[i].y - cy) - r) <= 0.35;
      changed = changed || in != static_cast<bool>(keep[i]);
      keep[i] = in;
    }
    if (!changed) break;
  }
  outline->u = cx, outline->v = cy, outline->r = r;
  // The outline's largest gap: the widest arc without a crossing on the
  // circle. A touched crossing is still the tip's outline (whatever touches
  // it lies behind), though pulled from the circle by up to a pixel.
  std::vector<double> angles;
  for (size_t i = 0; i < edge.size(); ++i)
    if (keep[i] || (!clean[i] && std::abs(std::hypot(edge[i].x - cx, edge[i].y - cy) - r) <= 1.0))
      angles.push_back(std::atan2(edge[i].y - cy, edge[i].x - cx));
  std::sort(angles.begin(), angles.end());
  double& gap = outline->gap;
  gap = angles.empty() ? 2 * M_PI : angles.front() + 2 * M_PI - angles.back();
  for (size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
  return angles.size() >= 8;
}

// The share of a unit pixel covered by a half-plane whose edge passes at
// signed distance s from the pixel's centre (positive: the centre is inside),
// with the edge's normal at angle θ: the distribution of a uniform square
// projected on the normal is trapezoidal, with sides a = |cos θ| ≥ b = |sin θ|.
// Returns the share and its derivative in s.
double PixelCoverage(double s, double cos_t, double sin_t, double* slope) {
  double a = std::abs(cos_t), b = std::abs(sin_t);
  if (a < b) std::swap(a, b);
  const double t = std::abs(s), inner = (a - b) / 2, outer = (a + b) / 2;
  double share, density;
  if (t <= inner) {
    share = 0.5 + t / a, density = 1 / a;
  } else if (t < outer) {
    const double rest = outer - t;
    share = 1 - rest * rest / (2 * a * b), density = rest / (a * b);
  } else {
    share = 1, density = 0;
  }
  *slope = density;
  return s >= 0 ? share : 1 - share;
}

// Bilinear interpolation of an 8-bit image, clamped to its pixels.
double Bilinear(const cv::Mat& m, double x, double y) {
  if (m.cols < 2 || m.rows < 2) return m.at<uchar>(0, 0);
  x = std::min(std::max(x, 0.0), m.cols - 1.001), y = std::min(std::max(y, 0.0), m.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const uchar *a = m.ptr<uchar>(y0) + x0, *b = m.ptr<uchar>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * a[0] + fx * a[1]) + fy * ((1 - fx) * b[0] + fx * b[1]);
}

// The tip as a disc fitted to each pixel's share of it, (grey − background) /
// (peak − background), by Gauss–Newton in centre and radius; unlike an
// intensity centroid the fit needs no symmetric set of pixels. Locally the
// rim is taken as straight across a pixel. What touches or covers the tip:
// - the rim where something touches it (the outline's touched directions) is
//   left out: there the share is not the tip's;
// - in front of a surface all round (`surrounded`), nothing is left out; a
//   rim pixel's background is instead the frame itself just beyond the rim
//   along the pixel's radius, where that differs from the learned background
//   by `touch_threshold` (the surface behind the tip, which the learned
//   background does not hold);
// - with something in front of the disc (`covered`: the pointer seen across
//   its edge), pixels darker than the fitted disc by over 0.15 of the tip's
//   contrast are dropped from the second iteration on: the cover and its
//   blended edge.
// False when the fit fails.
bool DiscFit(const cv::Mat& grey, const cv::Mat& background, const cv::Mat& region, const cv::Rect& box,
             double peak, const Outline& outline, double touch_threshold, double* u, double* v) {
  const double reach = TouchReach(outline.r);
  struct Pixel {
    double x, y, share;
  };
  std::vector<Pixel> pixels;
  for (int y = 0; y < box.height; ++y) {
    const uchar* g = grey.ptr<uchar>(y + box.y) + box.x;
    const uchar* b = background.ptr<uchar>(y + box.y) + box.x;
    const uchar* m = region.ptr<uchar>(y);
    for (int x = 0; x < box.width; ++x) {
      if (!m[x]) continue;
      const double px = x + box.x, py = y + box.y;
      const double dx = px - outline.u, dy = py - outline.v, d = std::hypot(dx, dy);
      double behind = b[x];
      if (d > outline.r - 1.0) {
        const double angle = std::atan2(dy, dx);
        bool touched = false;
        for (double t : outline.touched) touched = touched || std::abs(std::remainder(angle - t, 2 * M_PI)) <= reach;
        if (touched) continue;
        if (outline.surrounded && d > 1e-9) {
          const double beyond = outline.r + 2.2;
          const double qx = outline.u + beyond * dx / d, qy = outline.v + beyond * dy / d;
          const double seen = Bilinear(grey, qx, qy);
          if (std::abs(seen - Bilinear(background, qx, qy)) >= touch_threshold) behind = seen;
        }
      }
      if (!(peak - behind > 10)) continue;
      pixels.push_back({px, py, std::min(1.2, std::max(-0.2, (g[x] - behind) / (peak - behind)))});
    }
  }
  if (pixels.size() < 8) return false;
  // The outline was found at a level near the peak, inside the rim.
  Eigen::Vector3d p(outline.u, outline.v, outline.r + 0.4);
  for (int iteration = 0; iteration < 8; ++iteration) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const Pixel& q : pixels) {
      const double dx = q.x - p[0], dy = q.y - p[1], d = std::hypot(dx, dy);
      if (!(d > 1e-9)) continue;
      double slope = 0;
      const double share = PixelCoverage(p[2] - d, dx / d, dy / d, &slope);
      if (outline.covered && iteration > 0 && q.share - share < -0.15) continue;
      const Eigen::Vector3d J(slope * dx / d, slope * dy / d, slope);  // ∂share/∂(cx, cy, r)
      A += J * J.transpose();
      g += J * (q.share - share);
    }
    if (!(A.determinant() > 1e-12)) return false;
    const Eigen::Vector3d step = A.ldlt().solve(g);
    if (!step.allFinite()) return false;
    p += step;
    if (step.head<2>().norm() < 1e-4) break;
  }
  if (!(p[2] > 0) || std::hypot(p[0] - outline.u, p[1] - outline.v) > outline.r) return false;
  *u = p[0], *v = p[1];
  return true;
}

// Whether something lies in front of the tip's disc: a pixel more than 1.5 px
// inside the outline below the bright threshold, which the evenly lit tip
// would reach there (the pointer seen across the disc's edge).
bool CoveredInside(const cv::Mat& grey, const cv::Rect& box, const Outline& outline, int bright_threshold) {
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uchar* g = grey.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x)
      if (g[x] < bright_threshold && std::hypot(x - outline.u, y - outline.v) < outline.r - 1.5) return true;
  }
  return false;
}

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
                   DetectionTrace* trace) final {
    Detection out;
    DetectScratch& w = w_;
    cv::Rect roi(0, 0, full_grey.cols, full_grey.rows);
    if (!Roi(full_grey, &roi)) {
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
    Frame f{grey, background, labels, stats, offset, full_size, cv::Rect(0, 0, grey.cols, grey.rows), n};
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
    const cv::Mat& labels;
    const cv::Mat& stats;
    cv::Point offset;       // of the region of interest in the frame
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
  virtual bool Roi(const cv::Mat&, cv::Rect*) { return true; }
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
  using BlobDetector::BlobDetector;

 protected:
  // Only around the pixels bright enough to be a tip (a margin for the rim):
  // most of a frame is then never touched twice.
  bool Roi(const cv::Mat& grey, cv::Rect* roi) override {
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
    // The outline at a level between the tip's peak and the bright threshold.
    double peak_grey = 0;
    cv::minMaxLoc(f.grey(shaped.box), nullptr, &peak_grey, nullptr, nullptr, shaped.region);
    const double level = peak_grey - 0.35 * (peak_grey - o_.bright_threshold);
    // What differs from the background by a quarter of the contrast threshold touches the tip.
    const double touch_threshold = o_.contrast_threshold / 4.0;
    Outline outline;
    if (!CircleCentre(f.grey, f.background, shaped.box, level, touch_threshold, &outline)) return "no outline";
    if (outline.gap > o_.max_outline_gap * M_PI / 180) return ++counts->partly_covered, "rim covered";
    // Where something touches the rim (the pointer behind the tip, a link, a
    // bright neighbour), surrounds it, or covers the disc's edge (the pointer
    // in front), the disc is fitted (DiscFit says how each is met). On a
    // clean disc the centroid is the more precise; where it disagrees with
    // the circle's centre, something next to the tip pulls it, and the
    // circle's centre is taken.
    outline.covered = CoveredInside(f.grey, shaped.box, outline, o_.bright_threshold);
    if (!outline.touched.empty() || outline.surrounded || outline.covered) {
      if (!DiscFit(f.grey, f.background, shaped.region, shaped.box, peak_grey, outline, touch_threshold, &tip->u,
                   &tip->v))
        tip->u = outline.u, tip->v = outline.v;
    } else if (std::hypot(outline.u - tip->u, outline.v - tip->v) > o_.circle_switch) {
      tip->u = outline.u, tip->v = outline.v;
    }
    return nullptr;
  }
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

std::unique_ptr<TipDetector> MakeTipDetector(const Options& options) {
  switch (options.cue) {
    case Cue::kBright: return std::make_unique<BrightDetector>(options);
    case Cue::kColour: return std::make_unique<ColourDetector>(options);
    case Cue::kSilhouette: return std::make_unique<SilhouetteDetector>(options);
  }
  AUTOCAL_CHECK(false, "a cue without a detector");
  return nullptr;
}

}  // namespace autocal::tracker
