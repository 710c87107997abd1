#include "tracker/motion.h"

#include <algorithm>
#include <cmath>

#include <optional>

#include <Eigen/Dense>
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

// The still tip as a template (tracker/motion.h): its contrast D = patch −
// background and coverage M = D / (tip − background) within a disc around
// the tip, the rest (the pointer further on) left out. Swept over sub-pixel
// positions p_k, the tip adds to pixel x of a moving frame
//   D(y) + M(y) (b(y) − bg(x)),   y = x − p_k,
// b being the background behind the still tip: it covers bg(x) instead.
struct TipTemplate {
  cv::Point2d centre;                // the tip, in template pixels
  double reach = 0;                  // px: the disc kept
  cv::Mat planes;  // CV_32FC(6), per pixel: D + M·b, M, and their x and y gradients (e, m, ex, ey, mx, my)
};

std::optional<TipTemplate> MakeTemplate(const StillTip& tip, const cv::Mat& background, const Options& o) {
  if (tip.patch.empty()) return std::nullopt;
  const cv::Rect box(tip.origin, tip.patch.size());
  if ((box & cv::Rect(0, 0, background.cols, background.rows)) != box) return std::nullopt;
  TipTemplate t;
  t.centre = tip.at - cv::Point2d(tip.origin);
  cv::Mat patch, b, d;
  tip.patch.convertTo(patch, CV_32F);
  background(box).convertTo(b, CV_32F);
  d = patch - b;
  cv::Mat m(d.size(), CV_32F);  // the coverage
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      m.at<float>(y, x) = static_cast<float>(
          std::clamp(d.at<float>(y, x) / std::max(tip.grey - b.at<float>(y, x), 2.0 * o.contrast_threshold), 0.0, 1.0));
  // The tip's radius: where the coverage's median over a ring falls below
  // half (the pointer fills a sector of the ring, not half of it).
  double radius = 0;
  for (double r = 0.5; r < 12; r += 0.5) {
    std::vector<float> ring;
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const double rr = std::hypot(x - t.centre.x, y - t.centre.y);
        if (rr >= r - 0.5 && rr < r + 0.5) ring.push_back(m.at<float>(y, x));
      }
    if (ring.empty()) break;
    std::nth_element(ring.begin(), ring.begin() + ring.size() / 2, ring.end());
    if (ring[ring.size() / 2] < 0.5) break;
    radius = r;
  }
  if (radius <= 0) return std::nullopt;
  t.reach = radius + 1.5;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      // A soft edge a pixel wide at the reach, so the gradients are finite.
      const double rr = std::hypot(x - t.centre.x, y - t.centre.y);
      const float keep = static_cast<float>(std::clamp(t.reach + 0.5 - rr, 0.0, 1.0));
      // Inside the disc the tip covers all of the pixel, however it is shaded.
      if (rr <= radius - 1) m.at<float>(y, x) = 1;
      d.at<float>(y, x) *= keep, m.at<float>(y, x) *= keep;
    }
  const cv::Mat e = d + m.mul(b);
  cv::Mat ex, ey, mx, my;
  cv::Sobel(e, ex, CV_32F, 1, 0, 3, 1.0 / 8), cv::Sobel(e, ey, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::Sobel(m, mx, CV_32F, 1, 0, 3, 1.0 / 8), cv::Sobel(m, my, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::merge(std::vector<cv::Mat>{e, m, ex, ey, mx, my}, t.planes);
  return t;
}

// The six planes bilinear at (x, y); 0 outside.
inline void Sample(const cv::Mat& f, double x, double y, float out[6]) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= f.cols || y0 + 1 >= f.rows) {
    for (int c = 0; c < 6; ++c) out[c] = 0;
    return;
  }
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
  const float* r0 = f.ptr<float>(y0) + 6 * x0;
  const float* r1 = f.ptr<float>(y0 + 1) + 6 * x0;
  for (int c = 0; c < 6; ++c) out[c] = w00 * r0[c] + w01 * r0[6 + c] + w10 * r1[c] + w11 * r1[6 + c];
}

// The streak's mean position c: the template swept from c − d/2 to c + d/2
// fitted to the frame's contrast by Gauss-Newton over (c, d), with Cauchy
// weights so that what the template does not hold (the pointer beyond it, a
// link) is left out. False if it does not settle or moves far from `c0`;
// `residual` is the RMS of the last iteration's residuals (grey levels).
bool FitStreak(const TipTemplate& t, const cv::Mat& grey, const cv::Mat& background, const cv::Point2d& c0,
               const cv::Point2d& d0, const Options& o, cv::Point2d* c_out, double* residual) {
  Eigen::Vector4d p(c0.x, c0.y, d0.x, d0.y);
  double rss = 0;
  int count = 0;
  // Sub-positions 0.5 px apart (1 px apart left a 2.9 px outlier on the
  // rendered recording).
  const int n = std::clamp(static_cast<int>(std::ceil(2 * std::hypot(d0.x, d0.y))) + 3, 3, 33);
  const double scale = 2.0 * o.contrast_threshold;  // grey levels: the Cauchy weight's half point
  for (int iteration = 0; iteration < 15; ++iteration) {
    const double half = 0.5 * std::hypot(p[2], p[3]) + t.reach + 2;
    const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(p[0] - half)), static_cast<int>(std::floor(p[1] - half)),
                                  static_cast<int>(std::ceil(2 * half)) + 1, static_cast<int>(std::ceil(2 * half)) + 1) &
                         cv::Rect(0, 0, grey.cols, grey.rows);
    if (roi.area() == 0) return false;
    Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    rss = 0, count = 0;
    const double reach2 = t.reach * t.reach, edge2 = (t.reach + 1) * (t.reach + 1);
    const double dd = p[2] * p[2] + p[3] * p[3];
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      const uchar* fr = grey.ptr<uchar>(y);
      const uchar* bg = background.ptr<uchar>(y);
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        // Beyond the template's edge from every point of the segment: nothing.
        const double rx = x - p[0], ry = y - p[1];
        const double along = dd > 0 ? std::clamp((rx * p[2] + ry * p[3]) / dd, -0.5, 0.5) : 0.0;
        const double qx = rx - along * p[2], qy = ry - along * p[3];
        if (qx * qx + qy * qy > edge2) continue;
        double model = 0;
        Eigen::Vector4d j = Eigen::Vector4d::Zero();
        bool covered = false;
        for (int k = 0; k < n; ++k) {
          const double s = (k + 0.5) / n - 0.5;
          const double ox = rx - s * p[2], oy = ry - s * p[3];  // from the sub-position
          const double from_centre2 = ox * ox + oy * oy;
          if (from_centre2 > edge2) continue;
          covered = covered || from_centre2 <= reach2;
          const double tx = ox + t.centre.x, ty = oy + t.centre.y;
          float v[6];
          Sample(t.planes, tx, ty, v);
          model += v[0] - v[1] * bg[x];
          const double gx = v[2] - bg[x] * v[4], gy = v[3] - bg[x] * v[5];
          // d model / d p: y moves against p.
          j[0] -= gx, j[1] -= gy, j[2] -= s * gx, j[3] -= s * gy;
        }
        // Only where the swept template reaches: what lies beyond it (the
        // rest of the pointer, sweeping along beside the streak) it does not
        // describe.
        if (!covered) continue;
        model /= n, j /= n;
        const double r = (static_cast<double>(fr[x]) - bg[x]) - model;
        const double w = 1.0 / (1.0 + (r / scale) * (r / scale));
        h += w * j * j.transpose();
        rss += r * r, ++count;
        g += w * j * r;
      }
    }
    h.diagonal() += Eigen::Vector4d::Constant(1e-6 + 1e-3 * h.diagonal().maxCoeff());
    const Eigen::Vector4d step = h.ldlt().solve(g);
    if (!step.allFinite()) return false;
    p += step;
    if (std::hypot(p[0] - c0.x, p[1] - c0.y) > 2.0) return false;
    if (step.head<2>().norm() < 5e-3) break;  // px: a tenth of the samples' median error
  }
  *c_out = cv::Point2d(p[0], p[1]);
  *residual = std::sqrt(rss / std::max(count, 1));
  return true;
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
  const std::optional<TipTemplate> template_from = MakeTemplate(from, background, o),
                                   template_to = MakeTemplate(to, background, o);
  std::vector<MotionFix> out(frames.size());
  std::vector<bool> alone(frames.size(), false);  // reached by one pass only
  using S = MotionFix::Status;
  for (size_t i = 0; i < frames.size(); ++i) {
    const MotionFix& f = forward[i];
    const MotionFix& b = backward[i];
    MotionFix& m = out[i];
    if (f.status == S::kLost && b.status == S::kLost) continue;
    // Where one pass ended before this frame, the other's fix stands alone:
    // the template fit below checks it (a stray pass onto a link does not
    // fit the tip).
    if (f.status == S::kLost || b.status == S::kLost) {
      m = f.status == S::kLost ? b : f;
      alone[i] = true;
      continue;
    }
    m.u = 0.5 * (f.u + b.u), m.v = 0.5 * (f.v + b.v), m.streak = std::max(f.streak, b.streak);
    if (std::hypot(f.u - b.u, f.v - b.v) > o.motion.max_disagreement) m.status = S::kDisagree;
    else if (f.status == S::kBlurred || b.status == S::kBlurred) m.status = S::kBlurred;
    else if (f.status == S::kTouched || b.status == S::kTouched) m.status = S::kTouched;
    else m.status = S::kFound;
  }
  // Each frame taken, placed by the still tip's template swept along the
  // streak (the end nearer in time), started from the centroid.
  for (size_t i = 0; i < out.size(); ++i) {
    MotionFix& m = out[i];
    if (m.status != S::kFound) continue;
    const bool nearer_from = times[i] - from.t <= to.t - times[i];
    const std::optional<TipTemplate>& t = (nearer_from && template_from) || !template_to ? template_from : template_to;
    if (!t) {
      if (alone[i]) m.status = S::kUnfitted;  // nothing checks a lone pass's fix
      continue;
    }
    // The streak's direction from the neighbouring fixes, its length from
    // the moments (the travel between them, at most).
    const size_t a = i > 0 && out[i - 1].status != S::kLost ? i - 1 : i;
    const size_t b = i + 1 < out.size() && out[i + 1].status != S::kLost ? i + 1 : i;
    cv::Point2d d(0, 0);
    if (b > a) {
      const cv::Point2d step = (cv::Point2d(out[b].u, out[b].v) - cv::Point2d(out[a].u, out[a].v)) / double(b - a);
      const double n = std::hypot(step.x, step.y);
      if (n > 0) d = step * (std::min(m.streak, n) / n);
    }
    cv::Point2d c;
    if (FitStreak(*t, *frames[i], background, cv::Point2d(m.u, m.v), d, o, &c, &m.residual) &&
        m.residual <= o.motion.max_fit_residual)
      m.u = c.x, m.v = c.y;
    else
      m.status = S::kUnfitted;
  }
  return out;
}

}  // namespace autocal::tracker
