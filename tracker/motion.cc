#include "tracker/motion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace autocal::tracker {
namespace {

struct Scratch {
  cv::Mat contrast, smooth, mask, labels, stats, centroids, region;
};

// One frame: the streak nearest the prediction, or why there is none.
MotionFix FindStreak(const cv::Mat& grey, const cv::Mat& background, const cv::Point2d& predicted, double radius,
                     double tip_grey, const Options& o, Scratch* w) {
  MotionFix fix;
  const cv::Rect image(0, 0, grey.cols, grey.rows);
  const int r = static_cast<int>(std::ceil(radius));
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::lround(predicted.x)) - r, static_cast<int>(std::lround(predicted.y)) - r,
               2 * r + 1, 2 * r + 1) & image;
  if (roi.width < 3 || roi.height < 3) return fix;  // out of the image
  cv::subtract(grey(roi), background(roi), w->contrast, cv::noArray(), CV_16S);
  // The largest contrast after a 3×3 box filter: a streak, not a hot pixel.
  cv::blur(w->contrast, w->smooth, cv::Size(3, 3));
  double peak = 0;
  cv::Point at;
  cv::minMaxLoc(w->smooth, nullptr, &peak, nullptr, &at);
  if (peak < o.contrast_threshold) return fix;  // too dim: hidden, or gone
  // The streak's core: pixels of at least `level` of that contrast,
  // connected to it. Where the core reaches the window's edge, it has merged
  // with something larger (a link, the pointer's sweep): the level is raised
  // until the tip, the brightest thing there, stands alone.
  cv::Rect box;
  int label = 0;
  for (double level = 0.6;; level += 0.1) {
    if (level > 0.85) return fix;
    cv::compare(w->contrast, level * peak, w->mask, cv::CMP_GE);
    const int n = cv::connectedComponentsWithStats(w->mask, w->labels, w->stats, w->centroids, 8, CV_32S);
    label = 0;
    double best = -1;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Point p = at + cv::Point(dx, dy);
        if (p.x < 0 || p.y < 0 || p.x >= roi.width || p.y >= roi.height) continue;
        const int l = w->labels.at<int>(p);
        if (l > 0 && w->contrast.at<short>(p) > best) label = l, best = w->contrast.at<short>(p);
      }
    if (label <= 0 || label >= n) continue;
    box = cv::Rect(w->stats.at<int>(label, cv::CC_STAT_LEFT), w->stats.at<int>(label, cv::CC_STAT_TOP),
                   w->stats.at<int>(label, cv::CC_STAT_WIDTH), w->stats.at<int>(label, cv::CC_STAT_HEIGHT));
    const bool at_edge = (box.x == 0 && roi.x > 0) || (box.y == 0 && roi.y > 0) ||
                         (box.x + box.width == roi.width && roi.x + roi.width < grey.cols) ||
                         (box.y + box.height == roi.height && roi.y + roi.height < grey.rows);
    if (!at_edge && box.area() <= 4 * o.max_area) break;
  }
  // The core's weighted moments: its centre, axis, length and width.
  auto moments = [&](const cv::Mat& in, const cv::Rect& r, double floor, double m[6]) {
    for (int k = 0; k < 6; ++k) m[k] = 0;
    for (int y = 0; y < r.height; ++y) {
      const short* c = w->contrast.ptr<short>(y + r.y) + r.x;
      const uchar* inside = in.ptr<uchar>(y);
      for (int x = 0; x < r.width; ++x) {
        if (!inside[x]) continue;
        const double wt = std::max(0.0, c[x] - floor);
        const double X = x + r.x, Y = y + r.y;
        m[0] += wt, m[1] += wt * X, m[2] += wt * Y, m[3] += wt * X * X, m[4] += wt * Y * Y, m[5] += wt * X * Y;
      }
    }
  };
  double m[6];
  const cv::Mat core = w->labels(box) == label;
  moments(core, box, 0, m);
  if (!(m[0] > 0)) return fix;
  double mx = m[1] / m[0], my = m[2] / m[0];
  const double cxx = m[3] / m[0] - mx * mx, cyy = m[4] / m[0] - my * my, cxy = m[5] / m[0] - mx * my;
  const double spread = std::sqrt(std::max(0.0, 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
  const double l1 = 0.5 * (cxx + cyy) + spread, l2 = std::max(0.0, 0.5 * (cxx + cyy) - spread);
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  const cv::Point2d axis(std::cos(angle), std::sin(angle));
  // The region weighted: a capsule around the core's axis (a disc swept
  // along the streak), wide enough for the tip's anti-aliased rim. Unlike the
  // core dilated, it leaves out what touches the streak from the side.
  const double half = std::sqrt(3 * std::max(0.0, l1 - l2));
  const double width = 2 * std::sqrt(l2) + 1.0;
  w->region = cv::Mat::zeros(w->contrast.size(), CV_8U);
  const cv::Point2d a(mx - half * axis.x, my - half * axis.y), b(mx + half * axis.x, my + half * axis.y);
  cv::line(w->region, cv::Point(static_cast<int>(std::lround(a.x * 16)), static_cast<int>(std::lround(a.y * 16))),
           cv::Point(static_cast<int>(std::lround(b.x * 16)), static_cast<int>(std::lround(b.y * 16))), 255,
           std::max(1, static_cast<int>(std::lround(2 * width))), cv::LINE_8, 4);
  // Weighted by coverage, not contrast: a tip over a darker patch of the
  // background has more contrast there, and its contrast-weighted centroid is
  // pulled towards the patch (by up to 1.4 px on the rendered recordings).
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < w->region.rows; ++y) {
    const short* c = w->contrast.ptr<short>(y);
    const uchar* b = background.ptr<uchar>(y + roi.y) + roi.x;
    const uchar* inside = w->region.ptr<uchar>(y);
    for (int x = 0; x < w->region.cols; ++x) {
      if (!inside[x] || c[x] <= 8) continue;
      const double coverage = std::min(1.0, c[x] / std::max(tip_grey - b[x], 2.0 * o.contrast_threshold));
      sum += coverage, sx += coverage * x, sy += coverage * y;
    }
  }
  if (!(sum > 0)) return fix;
  mx = sx / sum, my = sy / sum;
  // The ring 1–3 px around the capsule: the background's, unless the streak
  // lies in front of something that moves with the arm.
  cv::dilate(w->region, w->mask, cv::Mat::ones(7, 7, CV_8U));
  int ring = 0, touched = 0;
  for (int y = 0; y < w->mask.rows; ++y) {
    const short* c = w->contrast.ptr<short>(y);
    const uchar* outer = w->mask.ptr<uchar>(y);
    const uchar* inner = w->region.ptr<uchar>(y);
    for (int x = 0; x < w->mask.cols; ++x)
      if (outer[x] && !inner[x]) ++ring, touched += std::abs(c[x]) >= o.contrast_threshold;
  }
  fix.streak = 2 * half;
  fix.u = mx + roi.x;
  fix.v = my + roi.y;
  fix.status = fix.streak > o.motion.max_speed_px             ? MotionFix::Status::kBlurred
               : touched > o.motion.max_touched * std::max(ring, 1) ? MotionFix::Status::kTouched
                                                                    : MotionFix::Status::kFound;
  return fix;
}

// One pass through the frames in the order given, from a tip at `start`.
std::vector<MotionFix> Pass(const std::vector<const cv::Mat*>& frames, const std::vector<double>& times,
                            const std::vector<size_t>& order, const cv::Mat& background, const StillTip& start,
                            const Options& o) {
  std::vector<MotionFix> out(frames.size());
  cv::Point2d p = start.at, velocity(0, 0);
  double t = start.t;
  Scratch scratch;
  for (size_t i : order) {
    const double dt = times[i] - t;
    const cv::Point2d travel = velocity * dt;
    const MotionFix fix = FindStreak(*frames[i], background, p + travel,
                                     o.motion.search_radius + std::hypot(travel.x, travel.y), start.grey, o, &scratch);
    out[i] = fix;
    if (fix.status == MotionFix::Status::kLost) break;  // the rest of the pass is lost too
    const cv::Point2d now(fix.u, fix.v);
    if (std::abs(dt) > 0) velocity = (now - p) / dt;
    p = now, t = times[i];
  }
  return out;
}

}  // namespace

std::vector<MotionFix> FollowMove(const std::vector<const cv::Mat*>& frames, const std::vector<double>& times,
                                  const cv::Mat& background, const StillTip& from, const StillTip& to,
                                  const Options& o) {
  std::vector<size_t> order(frames.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const std::vector<MotionFix> forward = Pass(frames, times, order, background, from, o);
  std::reverse(order.begin(), order.end());
  const std::vector<MotionFix> backward = Pass(frames, times, order, background, to, o);
  std::vector<MotionFix> out(frames.size());
  using S = MotionFix::Status;
  for (size_t i = 0; i < frames.size(); ++i) {
    const MotionFix& f = forward[i];
    const MotionFix& b = backward[i];
    MotionFix& m = out[i];
    if (f.status == S::kLost || b.status == S::kLost) continue;
    m.u = 0.5 * (f.u + b.u), m.v = 0.5 * (f.v + b.v), m.streak = std::max(f.streak, b.streak);
    if (std::hypot(f.u - b.u, f.v - b.v) > o.motion.max_disagreement) m.status = S::kDisagree;
    else if (f.status == S::kBlurred || b.status == S::kBlurred) m.status = S::kBlurred;
    else if (f.status == S::kTouched || b.status == S::kTouched) m.status = S::kTouched;
    else m.status = S::kFound;
  }
  return out;
}

}  // namespace autocal::tracker
