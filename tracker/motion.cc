#include "tracker/motion.h"

#include "base/numbers.h"

#include "tracker/detect.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <optional>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace autocal::tracker {
namespace {

constexpr int kDetectHalf = kTipCrop / 2;

struct Scratch {
  cv::Mat contrast, smooth, mask, labels, stats, centroids, region;
};

// One frame: the streak nearest the prediction, or why there is none.
//
// Longer than most: one measurement whose steps (the window, the core at a
// rising level, its moments, the capsule, the coverage-weighted centre, the
// ring around it) each read the previous one's scratch images; each step is
// marked.
MotionFix FindStreak(FrameRows& frame, const cv::Mat& background, const cv::Point2d& predicted, double radius,
                     double tip_grey, const Options& o, Scratch* w) {
  MotionFix fix;
  const cv::Rect image(cv::Point(0, 0), frame.Size());
  const int r = static_cast<int>(std::ceil(radius));
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::lround(predicted.x)) - r, static_cast<int>(std::lround(predicted.y)) - r,
               2 * r + 1, 2 * r + 1) & image;
  if (roi.width < 3 || roi.height < 3) return fix;  // out of the image
  const cv::Mat* rows = frame.Rows(roi.y, roi.y + roi.height);
  if (!rows) return fix;
  const cv::Mat& grey = *rows;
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
std::vector<MotionFix> Pass(const std::vector<FrameRows*>& frames, const std::vector<double>& times,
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
  double reach = 0;                  // px: the disc the fit uses, around each sub-position
  double extent = 0;                 // px: the disc the planes hold (reach + the longest streak); a fit uses reach + its own
  cv::Mat planes[6];  // CV_32F: D + M·b, M, and their x and y gradients (e, m, ex, ey, mx, my)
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
    if (ring.empty() || Median(ring) < 0.5) break;
    radius = r;
  }
  if (radius <= 0) return std::nullopt;
  t.reach = radius + 1.5;
  // A pixel within reach of one sub-position lies up to a streak's length
  // from another, and the template must say what that one covers there: the
  // pointer, which goes on beyond the reach (a fit takes the reach plus its
  // own streak's length). Cut at the reach, a streak moving along its
  // pointer met the pointer's smear where the model had background, and the
  // fit moved away from the pointer: 0.08 px on average above 300 px/s
  // (docs/TRACKER.md). Only in the pointer's sector, the direction in which
  // the ring just beyond the disc differs most from the background (within
  // 10° of the true one for half the rendered tips, 24° for three quarters):
  // elsewhere lies background, or something that does not move with the tip
  // (a link near the still tip, which pulled a few fits by up to 2 px).
  t.extent = t.reach + o.motion.max_speed_px;
  cv::Point2d pointer(0, 0);
  {
    double total = 0;
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const cv::Point2d off(x - t.centre.x, y - t.centre.y);
        const double rr = std::hypot(off.x, off.y);
        if (rr < radius + 0.5 || rr > radius + 3.5) continue;
        const double w = std::abs(d.at<float>(y, x));
        pointer += w * off / rr, total += w;
      }
    const double n = std::hypot(pointer.x, pointer.y);
    pointer = total > 0 && n > 0.2 * total ? pointer / n : cv::Point2d(0, 0);
  }
  const double cos_sector = std::cos(35 * M_PI / 180);  // the sector's half-width
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      // A soft edge a pixel wide, so the gradients are finite: at the
      // extent in the pointer's sector, at the reach elsewhere.
      const cv::Point2d off(x - t.centre.x, y - t.centre.y);
      const double rr = std::hypot(off.x, off.y);
      const double edge = pointer.dot(off) > cos_sector * rr ? t.extent : t.reach;
      const float keep = static_cast<float>(std::clamp(edge + 0.5 - rr, 0.0, 1.0));
      // Inside the disc the tip covers all of the pixel, however it is shaded.
      if (rr <= radius - 1) m.at<float>(y, x) = 1;
      d.at<float>(y, x) *= keep, m.at<float>(y, x) *= keep;
    }
  const cv::Mat e = d + m.mul(b);
  cv::Mat ex, ey, mx, my;
  cv::Sobel(e, ex, CV_32F, 1, 0, 3, 1.0 / 8), cv::Sobel(e, ey, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::Sobel(m, mx, CV_32F, 1, 0, 3, 1.0 / 8), cv::Sobel(m, my, CV_32F, 0, 1, 3, 1.0 / 8);
  t.planes[0] = e, t.planes[1] = m, t.planes[2] = ex, t.planes[3] = ey, t.planes[4] = mx, t.planes[5] = my;
  return t;
}

// One row of one sub-position's template added to the accumulators (the
// model, −J over c and d, and the count of sub-positions within reach), for
// columns [lo, hi): `taps` are the six planes' rows above and below, `w` the
// bilinear weights, pixel i's offset from the sub-position (ox0 + i, oy).
void SplatRow(const float* const taps[12], const float* __restrict b, const std::array<float, 4>& w, float s, float ox0,
              float oy2, float reach2, float edge2, int lo, int hi, float* const out[6]) {
  const float *__restrict e0 = taps[0], *__restrict e1 = taps[1], *__restrict m0 = taps[2], *__restrict m1 = taps[3],
              *__restrict ex0 = taps[4], *__restrict ex1 = taps[5], *__restrict ey0 = taps[6],
              *__restrict ey1 = taps[7], *__restrict mx0 = taps[8], *__restrict mx1 = taps[9],
              *__restrict my0 = taps[10], *__restrict my1 = taps[11];
  float *__restrict pm = out[0], *__restrict p0 = out[1], *__restrict p1 = out[2], *__restrict p2 = out[3],
        *__restrict p3 = out[4], *__restrict pr = out[5];
  const float w00 = w[0], w01 = w[1], w10 = w[2], w11 = w[3];
  // The rows do not overlap; GCC would otherwise check 18 arrays pairwise
  // for aliasing, more than it will, and not vectorise.
#if defined(__clang__)
#pragma clang loop vectorize(assume_safety)
#elif defined(__GNUC__)
#pragma GCC ivdep
#endif
  for (int i = lo; i < hi; ++i) {
    const float ox = ox0 + static_cast<float>(i), d2 = ox * ox + oy2;
    const float keep = d2 <= edge2 ? 1.0f : 0.0f;  // within the template's edge of this sub-position
    const float e = keep * (w00 * e0[i] + w01 * e0[i + 1] + w10 * e1[i] + w11 * e1[i + 1]);
    const float m = keep * (w00 * m0[i] + w01 * m0[i + 1] + w10 * m1[i] + w11 * m1[i + 1]);
    const float ex = keep * (w00 * ex0[i] + w01 * ex0[i + 1] + w10 * ex1[i] + w11 * ex1[i + 1]);
    const float ey = keep * (w00 * ey0[i] + w01 * ey0[i + 1] + w10 * ey1[i] + w11 * ey1[i + 1]);
    const float mx = keep * (w00 * mx0[i] + w01 * mx0[i + 1] + w10 * mx1[i] + w11 * mx1[i + 1]);
    const float my = keep * (w00 * my0[i] + w01 * my0[i + 1] + w10 * my1[i] + w11 * my1[i + 1]);
    pm[i] += e - m * b[i];
    const float gx = ex - b[i] * mx, gy = ey - b[i] * my;
    // d model / d p: y moves against p.
    p0[i] += gx, p1[i] += gy, p2[i] += s * gx, p3[i] += s * gy;
    pr[i] += d2 <= reach2 ? 1.0f : 0.0f;
  }
}

// The streak's mean position c: the template swept from c − d/2 to c + d/2
// fitted to the frame's contrast by Gauss-Newton over (c, d), with Cauchy
// weights so that what the template does not hold (the pointer beyond it, a
// link) is left out. False if it does not settle or moves far from `c0`;
// `residual` is the RMS of the last iteration's residuals (grey levels).
//
// Longer than most: one Gauss-Newton loop whose residual, weights and
// normal equations are accumulated in the same pass over the window.
bool FitStreak(const TipTemplate& t, FrameRows& frame, const cv::Mat& background, const cv::Point2d& c0,
               const cv::Point2d& d0, const Options& o, cv::Point2d* c_out, cv::Point2d* d_out, double* residual) {
  Eigen::Vector4d p(c0.x, c0.y, d0.x, d0.y);
  Eigen::Vector4d last_step = Eigen::Vector4d::Zero();
  double rss = 0;
  int count = 0;
  // Sub-positions 0.5 px apart (1 px apart left a 2.9 px outlier on the
  // rendered recording).
  const int n = std::clamp(static_cast<int>(std::ceil(2 * std::hypot(d0.x, d0.y))) + 3, 3, 33);
  const double scale = 2.0 * o.contrast_threshold;  // grey levels: the Cauchy weight's half point
  std::vector<float> acc, bgf;  // per iteration: the accumulated model, and the background, over the roi
  float sub[33];  // the sub-positions, as fractions of d from c
  for (int k = 0; k < n; ++k) sub[k] = static_cast<float>((k + 0.5) / n - 0.5);
  for (int iteration = 0; iteration < 15; ++iteration) {
    const double half = 0.5 * std::hypot(p[2], p[3]) + t.reach + 2;
    const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(p[0] - half)), static_cast<int>(std::floor(p[1] - half)),
                                  static_cast<int>(std::ceil(2 * half)) + 1, static_cast<int>(std::ceil(2 * half)) + 1) &
                         cv::Rect(cv::Point(0, 0), frame.Size());
    if (roi.area() == 0) return false;
    const cv::Mat* rows = frame.Rows(roi.y, roi.y + roi.height);
    if (!rows) return false;
    const cv::Mat& grey = *rows;
    // The swept template, sub-position by sub-position: each lands on the
    // pixel grid at one fractional offset, so one set of bilinear weights
    // serves all its pixels, and the rows are contiguous (vectorised).
    const int W = roi.width, H = roi.height;
    bgf.resize(static_cast<size_t>(W) * H);
    for (int j = 0; j < H; ++j) {
      const uchar* bg = background.ptr<uchar>(roi.y + j) + roi.x;
      for (int i = 0; i < W; ++i) bgf[j * W + i] = bg[i];
    }
    acc.assign(static_cast<size_t>(6) * W * H, 0.0f);
    float *am = acc.data(), *a0 = am + W * H, *a1 = a0 + W * H, *a2 = a1 + W * H, *a3 = a2 + W * H,
          *reached = a3 + W * H;  // model, −J (c, d), and how many sub-positions are within reach
    // What the template holds within this streak's length of the reach.
    const double edge = std::min(t.extent, t.reach + std::hypot(p[2], p[3])) + 1;
    const float reach2 = static_cast<float>(t.reach * t.reach), edge2 = static_cast<float>(edge * edge);
    const int tw = t.planes[0].cols, th = t.planes[0].rows;
    for (int k = 0; k < n; ++k) {
      const float s = sub[k];
      // Pixel x (roi column i) samples the template at x − c − s d + centre.
      const double fx = roi.x - p[0] - s * p[2] + t.centre.x, fy = roi.y - p[1] - s * p[3] + t.centre.y;
      const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
      const float ax = static_cast<float>(fx - ix), ay = static_cast<float>(fy - iy);
      const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
      // Columns and rows whose four taps lie in the template, and within
      // its edge of the sub-position.
      const double oy0 = fy - t.centre.y, ox0 = fx - t.centre.x;  // pixel (i, j)'s offset from it: (ox0 + i, oy0 + j)
      const int j_lo = std::max({0, -iy, static_cast<int>(std::ceil(-edge - oy0))});
      const int j_hi = std::min({H, th - 1 - iy, static_cast<int>(std::floor(edge - oy0)) + 1});
      for (int j = j_lo; j < j_hi; ++j) {
        const float oy = static_cast<float>(oy0 + j), oy2 = oy * oy;
        const double half_width = std::sqrt(std::max(0.0, edge * edge - (oy0 + j) * (oy0 + j)));
        const int i_lo = std::max({0, -ix, static_cast<int>(std::ceil(-half_width - ox0))});
        const int i_hi = std::min({W, tw - 1 - ix, static_cast<int>(std::floor(half_width - ox0)) + 1});
        const float* taps[12];
        for (int c = 0; c < 6; ++c)
          taps[2 * c] = t.planes[c].ptr<float>(iy + j) + ix, taps[2 * c + 1] = t.planes[c].ptr<float>(iy + j + 1) + ix;
        float* out[6];
        for (int c = 0; c < 6; ++c) out[c] = acc.data() + (c * H + j) * W;
        SplatRow(taps, bgf.data() + j * W, {w00, w01, w10, w11}, s, static_cast<float>(ox0), oy2, reach2, edge2, i_lo,
                 i_hi, out);
      }
    }
    Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    rss = 0, count = 0;
    for (int j = 0; j < H; ++j) {
      const uchar* fr = grey.ptr<uchar>(roi.y + j) + roi.x;
      const uchar* bg = background.ptr<uchar>(roi.y + j) + roi.x;
      for (int i = 0; i < W; ++i) {
        const int o = j * W + i;
        // Only where the swept template reaches: what lies beyond it (the
        // rest of the pointer, sweeping along beside the streak) it does not
        // describe.
        if (reached[o] == 0) continue;
        const double model = am[o] / n;
        const Eigen::Vector4d jac(-a0[o] / n, -a1[o] / n, -a2[o] / n, -a3[o] / n);
        const double r = (static_cast<double>(fr[i]) - bg[i]) - model;
        const double w = 1.0 / (1.0 + (r / scale) * (r / scale));
        h += w * jac * jac.transpose();
        rss += r * r, ++count;
        g += w * jac * r;
      }
    }
    h.diagonal() += Eigen::Vector4d::Constant(1e-6 + 1e-3 * h.diagonal().maxCoeff());
    const Eigen::Vector4d step = h.ldlt().solve(g);
    if (!step.allFinite()) return false;
    // The model is even in d (the segment from c − d/2 to c + d/2 is the one
    // from c + d/2 to c − d/2), so for a short streak Gauss-Newton can
    // overshoot through d = 0 and cycle between two points, c moving back
    // and forth by a few hundredths of a pixel (a third of the fits did, to
    // their last iteration): the cycle's middle is the answer.
    if (iteration > 0 && step.dot(last_step) < -0.8 * step.norm() * last_step.norm()) {
      p += 0.5 * step;
      break;
    }
    last_step = step;
    p += step;
    if (std::hypot(p[0] - c0.x, p[1] - c0.y) > 2.0) return false;
    if (step.head<2>().norm() < 5e-3) break;  // px: a tenth of the samples' median error
  }
  *c_out = cv::Point2d(p[0], p[1]);
  *d_out = cv::Point2d(p[2], p[3]);
  *residual = std::sqrt(rss / std::max(count, 1));
  return true;
}

// The two passes' fixes of each frame combined: their mean where both
// reached it and agree; where one pass alone did, its fix (marked in
// `alone`, for the template fit to check).
std::vector<MotionFix> MergePasses(const std::vector<MotionFix>& forward, const std::vector<MotionFix>& backward,
                                   const Options& o, std::vector<bool>* alone_out) {
  std::vector<MotionFix> out(forward.size());
  std::vector<bool>& alone = *alone_out;
  alone.assign(forward.size(), false);
  using S = MotionFix::Status;
  for (size_t i = 0; i < forward.size(); ++i) {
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
  return out;
}

// The settled detector's place for a slow frame's tip, taken when it is
// within half a pixel of the fit's (FollowMove says why).
void PlaceSlowFrame(FrameRows& frame, const cv::Mat& background, TipDetector& detector, MotionFix* fix) {
  MotionFix& m = *fix;
  const cv::Rect roi = cv::Rect(static_cast<int>(std::lround(m.u)) - kDetectHalf,
                                static_cast<int>(std::lround(m.v)) - kDetectHalf, 2 * kDetectHalf, 2 * kDetectHalf) &
                       cv::Rect(cv::Point(0, 0), frame.Size());
  const cv::Mat* rows = roi.area() > 0 ? frame.Rows(roi.y, roi.y + roi.height) : nullptr;
  if (!rows) return;
  const cv::Mat grey = (*rows)(roi);
  const Detection found = detector.Detect(grey, grey, background(roi), nullptr, roi.tl());
  if (found.verdict != Verdict::kFound) return;
  const cv::Point2d at(found.tips.front().u + roi.x, found.tips.front().v + roi.y);
  if (std::hypot(at.x - m.u, at.y - m.v) <= 0.5) m.u = at.x, m.v = at.y, m.detected = true;
}

}  // namespace

std::vector<MotionFix> FollowMove(const std::vector<FrameRows*>& frames, const std::vector<double>& times,
                                  const cv::Mat& background, const StillTip& from, const StillTip& to,
                                  const Options& o, const Lens* lens) {
  std::vector<size_t> order(frames.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const std::vector<MotionFix> forward = Pass(frames, times, order, background, from, o);
  std::reverse(order.begin(), order.end());
  const std::vector<MotionFix> backward = Pass(frames, times, order, background, to, o);
  const std::optional<TipTemplate> template_from = MakeTemplate(from, background, o),
                                   template_to = MakeTemplate(to, background, o);
  std::vector<bool> alone;  // reached by one pass only
  std::vector<MotionFix> out = MergePasses(forward, backward, o, &alone);
  const std::unique_ptr<TipDetector> detector = MakeTipDetector(o, lens);  // for the slow frames
  using S = MotionFix::Status;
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
    double travel = 0;  // px per frame
    if (b > a) {
      const cv::Point2d step = (cv::Point2d(out[b].u, out[b].v) - cv::Point2d(out[a].u, out[a].v)) / double(b - a);
      travel = std::hypot(step.x, step.y);
      if (travel > 0) d = step * (std::min(m.streak, travel) / travel);
    }
    // The fit's extent d, not the moments' length, is the streak `sigma`
    // grows with: the moments of a slow tip with its pointer say 2.5 px
    // where the fit says under 1 (docs/TRACKER.md).
    cv::Point2d c, extent;
    if (FitStreak(*t, *frames[i], background, cv::Point2d(m.u, m.v), d, o, &c, &extent, &m.residual) &&
        m.residual <= o.motion.max_fit_residual) {
      m.u = c.x, m.v = c.y, m.streak = std::hypot(extent.x, extent.y);
      // A slow frame's tip is a disc as a settled one is, and the settled
      // detector (circle refinement) places it on its own, where the
      // template carries what changed since its still frames (its pointer,
      // the background behind its rim): below 50 px/s its error is about
      // half the fit's away from the still tip (docs/ACCURACY.md, "Slow
      // frames placed as settled tips are"). It must agree with the fit to
      // within half a pixel.
      if (o.motion.detect_travel > 0 && b > a && travel <= o.motion.detect_travel)
        PlaceSlowFrame(*frames[i], background, *detector, &m);
      // A tip still where a still tip of its move is, before the joint
      // readings count as settled or after: the settled configuration again.
      const double still = std::min(std::hypot(m.u - from.at.x, m.v - from.at.y), std::hypot(m.u - to.at.x, m.v - to.at.y));
      m.at_still = o.motion.still_radius > 0 && still <= o.motion.still_radius;
    } else {
      m.status = S::kUnfitted;
    }
  }
  return out;
}

}  // namespace autocal::tracker
