// The sub-pixel measurements of a tip the detectors share (refine.h).
#include "tracker/refine.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace autocal::tracker {

namespace {

// Where, beyond the rim (px), the touch ring starts: 1.2 px through a sharp
// lens; through a soft one 2.5 σ of its point-spread past the pixel's half
// width, where the tip's own halo is below a grey level.
double RingStart(double blur) { return std::max(1.2, 0.7 + 2.5 * blur); }

// The directions (rad, from the centre) in which something other than the
// background lies just beyond the rim: pixels 1.2–2.7 px beyond the fitted
// outline (through a sharp lens) that differ from the background by `threshold` or more. Their
// blend with the rim is not the background's. Empty, with `*all_round` set,
// when they surround three quarters of the tip or more: in front of a
// surface all round there is no clean rim to keep (and a tip a compressed
// stream rings around looks the same).
// With `frame`, the ring and the directions are the frame's (cx, cy, r in it).
// Through a soft lens (`blur`, the point-spread's σ) the ring starts beyond
// the tip's own halo (RingStart).
std::vector<double> TouchedDirections(const cv::Mat& grey, const cv::Mat& background, double cx, double cy, double r,
                                      double threshold, double blur, bool* all_round, const OutlineFrame& frame) {
  std::vector<double> at;
  int ring = 0;
  const double start = RingStart(blur), end = start + 1.5;
  // The frame only stretches: the ring's pixels lie within r + end of the
  // centre in the image too.
  const Eigen::Vector2d c = frame.From(Eigen::Vector2d(cx, cy));
  const double reach = r + end + 0.5;
  const int lo_x = std::max(0, static_cast<int>(std::floor(c.x() - reach))),
            hi_x = std::min(grey.cols - 1, static_cast<int>(std::ceil(c.x() + reach))),
            lo_y = std::max(0, static_cast<int>(std::floor(c.y() - reach))),
            hi_y = std::min(grey.rows - 1, static_cast<int>(std::ceil(c.y() + reach)));
  for (int y = lo_y; y <= hi_y; ++y)
    for (int x = lo_x; x <= hi_x; ++x) {
      const Eigen::Vector2d p = frame.To(x, y);
      const double d = std::hypot(p.x() - cx, p.y() - cy);
      if (d < r + start || d > r + end) continue;
      ++ring;
      if (std::abs(static_cast<double>(grey.at<uchar>(y, x)) - background.at<uchar>(y, x)) >= threshold)
        at.push_back(std::atan2(p.y() - cy, p.x() - cx));
    }
  *all_round = 4 * static_cast<int>(at.size()) > 3 * ring;
  if (*all_round) at.clear();
  return at;
}

// How far along the rim (rad) the blend with a touching pixel reaches: a
// pixel, and twice the point-spread's σ beyond it.
double TouchReach(double r, double blur) { return (1.0 + 2 * blur) / std::max(r, 1.0); }

// Whether direction `angle` (rad, from the centre) lies within `reach` of
// one of the `touched` directions along the rim.
bool Touched(const std::vector<double>& touched, double angle, double reach) {
  for (double t : touched)
    if (std::abs(std::remainder(angle - t, 2 * M_PI)) <= reach) return true;
  return false;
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

// Gauss–Hermite quadrature of order kHermite: ∫ f(x) e^(−x²) dx ≈
// Σ w_i f(x_i), its nodes the eigenvalues of the Jacobi matrix of the
// Hermite polynomials (Golub–Welsch), computed once.
constexpr int kHermite = 12;
struct Hermite {
  Eigen::Matrix<double, kHermite, 1> x, w;
  Hermite() {
    Eigen::Matrix<double, kHermite, kHermite> J = Eigen::Matrix<double, kHermite, kHermite>::Zero();
    for (int i = 1; i < kHermite; ++i) J(i, i - 1) = J(i - 1, i) = std::sqrt(i / 2.0);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kHermite, kHermite>> e(J);
    x = e.eigenvalues();
    w = std::sqrt(M_PI) * e.eigenvectors().row(0).transpose().array().square();
  }
};

// PixelCoverage through a Gaussian point-spread of σ `blur` (px) across the
// edge: the pixel's share convolved with it, and its derivative in s.
double BlurredCoverage(double s, double cos_t, double sin_t, double blur, double* slope) {
  if (!(blur > 0)) return PixelCoverage(s, cos_t, sin_t, slope);
  static const Hermite h;
  double share = 0, density = 0;
  for (int i = 0; i < kHermite; ++i) {
    double d = 0;
    share += h.w[i] * PixelCoverage(s + std::sqrt(2.0) * blur * h.x[i], cos_t, sin_t, &d);
    density += h.w[i] * d;
  }
  *slope = density / std::sqrt(M_PI);
  return share / std::sqrt(M_PI);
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

}  // namespace

bool Centroid(const cv::Mat& contrast, const cv::Mat& region, const cv::Rect& box, double* u, double* v) {
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < box.height; ++y) {
    const short* c = contrast.ptr<short>(y + box.y) + box.x;
    const uchar* r = region.ptr<uchar>(y);
    for (int x = 0; x < box.width; ++x) {
      if (!r[x]) continue;
      const double w = std::max(0, c[x] - 8);  // above the background's noise
      sum += w, sx += w * (x + box.x), sy += w * (y + box.y);
    }
  }
  if (!(sum > 0)) return false;
  *u = sx / sum;
  *v = sy / sum;
  return true;
}

bool BallStretch(model::CameraModel model, const double* k, double u, double v, Eigen::Matrix2d* stretch) {
  Eigen::Vector3d ray;
  Eigen::Vector2d uv;
  model::CameraJacobianPoint d_point;
  if (!model::Unproject(model, k, u, v, &ray) || !model::Project(model, k, ray, &uv, &d_point)) return false;
  // Two unit directions across the ray: the cone's circle, at unit distance.
  const Eigen::Vector3d other = std::abs(ray.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d across = ray.cross(other).normalized();
  Eigen::Matrix2d image;
  image << d_point * across, d_point * ray.cross(across);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ellipse(image * image.transpose());
  const Eigen::Vector2d axes = ellipse.eigenvalues();  // ascending: the squares of the semi-axes
  if (!(axes[0] > 0) || !axes.allFinite()) return false;
  const Eigen::Vector2d minor = ellipse.eigenvectors().col(0);
  *stretch = Eigen::Matrix2d::Identity() + (std::sqrt(axes[1] / axes[0]) - 1) * minor * minor.transpose();
  return true;
}

// Longer than most: the crossings, the rim test and the circle fit are one
// measurement over the same rays from the centre, kept in one place.
bool CircleCentre(const cv::Mat& grey, const cv::Mat& background, const cv::Rect& box, double level,
                  double touch_threshold, Outline* outline, const OutlineFrame* in_frame) {
  const OutlineFrame frame = in_frame ? *in_frame : OutlineFrame{};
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
  if (in_frame)
    for (cv::Point2d& e : edge) {
      const Eigen::Vector2d p = frame.To(e.x, e.y);
      e = cv::Point2d(p.x(), p.y());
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
      outline->touched =
          TouchedDirections(grey, background, cx, cy, r, touch_threshold, frame.blur, &outline->surrounded, frame);
      const double reach = TouchReach(r, frame.blur);
      for (size_t i = 0; i < edge.size(); ++i)
        if (Touched(outline->touched, std::atan2(edge[i].y - cy, edge[i].x - cx), reach)) clean[i] = 0;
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
  const Eigen::Vector2d centre = frame.From(Eigen::Vector2d(cx, cy));
  outline->u = centre.x(), outline->v = centre.y(), outline->r = r;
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

bool DiscFit(const cv::Mat& grey, const cv::Mat& background, const cv::Mat& region, const cv::Rect& box,
             double peak, const Outline& outline, double touch_threshold, const OutlineFrame& frame, double* u,
             double* v) {
  const double reach = TouchReach(outline.r, frame.blur);
  const Eigen::Vector2d centre = frame.To(outline.u, outline.v);  // the outline's, in the frame
  struct Pixel {
    Eigen::Vector2d at;  // the pixel's centre, in the frame
    double share;
  };
  std::vector<Pixel> pixels;
  for (int y = 0; y < box.height; ++y) {
    const uchar* g = grey.ptr<uchar>(y + box.y) + box.x;
    const uchar* b = background.ptr<uchar>(y + box.y) + box.x;
    const uchar* m = region.ptr<uchar>(y);
    for (int x = 0; x < box.width; ++x) {
      if (!m[x]) continue;
      const Eigen::Vector2d at = frame.To(x + box.x, y + box.y), out = at - centre;
      const double d = out.norm();
      double behind = b[x];
      if (d > outline.r - 1.0 - 2 * frame.blur) {  // a touching pixel's blur reaches inside the rim too
        if (Touched(outline.touched, std::atan2(out.y(), out.x()), reach)) continue;
        if (outline.surrounded && d > 1e-9) {
          const Eigen::Vector2d beyond = frame.From(centre + (outline.r + RingStart(frame.blur) + 1.0) / d * out);
          const double seen = Bilinear(grey, beyond.x(), beyond.y());
          if (std::abs(seen - Bilinear(background, beyond.x(), beyond.y())) >= touch_threshold) behind = seen;
        }
      }
      if (!(peak - behind > 10)) continue;
      pixels.push_back({at, std::min(1.2, std::max(-0.2, (g[x] - behind) / (peak - behind)))});
    }
  }
  if (pixels.size() < 8) return false;
  // The outline was found at a level near the peak, inside the rim.
  Eigen::Vector3d p(centre.x(), centre.y(), outline.r + 0.4);
  // Through a soft lens what darkens the disc also darkens, by less than
  // the dark pixels' margin, the pixels within the blur's reach of them:
  // those go too, 2 σ about each dark pixel (none through a sharp lens).
  const double dark_reach = 2 * frame.blur;
  struct Fitted {
    double share, slope;
    Eigen::Vector2d out;
    double d;
    bool left_out;
  };
  std::vector<Fitted> model(pixels.size());
  for (int iteration = 0; iteration < 8; ++iteration) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector2d> dark;
    for (size_t i = 0; i < pixels.size(); ++i) {
      const Pixel& q = pixels[i];
      Fitted& f = model[i];
      f.out = q.at - p.head<2>();
      f.d = f.out.norm();
      f.left_out = !(f.d > 1e-9);
      if (f.left_out) continue;
      // The rim's normal in the image and the pixel's distance along it:
      // the frame's distance over its gradient (the frame is symmetric).
      const Eigen::Vector2d normal = frame.stretch * (f.out / f.d);
      const double scale = normal.norm();
      f.share = BlurredCoverage((p[2] - f.d) / scale, normal.x() / scale, normal.y() / scale, frame.blur, &f.slope);
      f.slope /= scale;
      if (iteration > 0 && q.share - f.share < -0.15) f.left_out = true, dark.push_back(q.at);
    }
    for (size_t i = 0; i < pixels.size(); ++i) {
      Fitted& f = model[i];
      if (f.left_out) continue;
      if (dark_reach > 0 && std::any_of(dark.begin(), dark.end(), [&](const Eigen::Vector2d& at) {
            return (pixels[i].at - at).norm() <= dark_reach;
          }))
        continue;
      // ∂share/∂(cx, cy, r)
      const Eigen::Vector3d J(f.slope * f.out.x() / f.d, f.slope * f.out.y() / f.d, f.slope);
      A += J * J.transpose();
      g += J * (pixels[i].share - f.share);
    }
    if (!(A.determinant() > 1e-12)) return false;
    const Eigen::Vector3d step = A.ldlt().solve(g);
    if (!step.allFinite()) return false;
    p += step;
    if (step.head<2>().norm() < 1e-4) break;
  }
  if (!(p[2] > 0) || (p.head<2>() - centre).norm() > outline.r) return false;
  const Eigen::Vector2d fitted = frame.From(p.head<2>());
  *u = fitted.x(), *v = fitted.y();
  return true;
}

bool EdgeBlur(const cv::Mat& grey, const cv::Mat& background, const cv::Rect& box, double peak,
              const Outline& outline, const OutlineFrame& frame, double* blur) {
  const Eigen::Vector2d centre = frame.To(outline.u, outline.v);
  const double reach = TouchReach(outline.r, frame.blur);
  struct Pixel {
    double d;                // from the centre, in the frame
    Eigen::Vector2d normal;  // the rim's, in the image, unit
    double scale;            // the frame's distance per image pixel along it
    double share;
  };
  std::vector<Pixel> pixels;
  constexpr double kBand = 3.5;  // px either side of the outline: the edge of a σ of up to a pixel and more
  const int grow = static_cast<int>(std::ceil(kBand));
  const cv::Rect around = cv::Rect(box.x - grow, box.y - grow, box.width + 2 * grow, box.height + 2 * grow) &
                          cv::Rect(0, 0, grey.cols, grey.rows);
  for (int y = around.y; y < around.y + around.height; ++y) {
    const uchar* g = grey.ptr<uchar>(y);
    const uchar* b = background.ptr<uchar>(y);
    for (int x = around.x; x < around.x + around.width; ++x) {
      const Eigen::Vector2d out = frame.To(x, y) - centre;
      const double d = out.norm();
      if (!(d > 1e-9) || std::abs(d - outline.r) > kBand || !(peak - b[x] > 10)) continue;
      if (Touched(outline.touched, std::atan2(out.y(), out.x()), reach)) continue;
      const Eigen::Vector2d normal = frame.stretch * (out / d);
      pixels.push_back({d, normal / normal.norm(), normal.norm(), (g[x] - b[x]) / (peak - b[x])});
    }
  }
  if (pixels.size() < 12) return false;
  // Gauss–Newton in the rim's radius and the point-spread's variance (in σ²,
  // whose derivative does not vanish at a sharp lens); from the second
  // iteration on, pixels off the fit by over 0.15 of the contrast (what
  // touches the tip unseen by the ring, a neighbour's halo) are left out.
  Eigen::Vector2d p(outline.r + 0.4, 0.25);
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    constexpr double h = 1e-3;
    for (const Pixel& q : pixels) {
      double slope = 0, unused = 0;
      const double s = (p[0] - q.d) / q.scale;
      const double share = BlurredCoverage(s, q.normal.x(), q.normal.y(), std::sqrt(p[1]), &slope);
      if (iteration > 0 && std::abs(q.share - share) > 0.15) continue;
      const double wider = BlurredCoverage(s, q.normal.x(), q.normal.y(), std::sqrt(p[1] + h), &unused);
      const Eigen::Vector2d J(slope / q.scale, (wider - share) / h);
      A += J * J.transpose();
      g += J * (q.share - share);
    }
    if (!(A.determinant() > 1e-12)) return false;
    const Eigen::Vector2d step = A.ldlt().solve(g);
    if (!step.allFinite()) return false;
    p += step;
    p[1] = std::min(std::max(p[1], 0.0), 9.0);
    if (std::abs(step[0]) < 1e-4 && std::abs(step[1]) < 1e-4) break;
  }
  *blur = std::sqrt(p[1]);
  return true;
}

bool CoveredInside(const cv::Mat& grey, const cv::Rect& box, const Outline& outline, const OutlineFrame& frame,
                   int bright_threshold) {
  const Eigen::Vector2d centre = frame.To(outline.u, outline.v);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uchar* g = grey.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x)
      if (g[x] < bright_threshold && (frame.To(x, y) - centre).norm() < outline.r - 1.5 - frame.blur) return true;
  }
  return false;
}

}  // namespace autocal::tracker
