// The sub-pixel measurements of a tip that the cue detectors share
// (refine.cc): the contrast-weighted centroid, the outline's circle and the
// disc fitted to the pixels' coverage. Private to tracker/.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "model/camera.h"

namespace autocal::tracker {

// The tip's outline as CircleCentre finds it.
struct Outline {
  double u = 0, v = 0, r = 0;
  double gap = 0;                     // rad: the widest arc without a crossing
  std::vector<double> touched;        // rad: the directions in which something touches the rim (TouchedDirections)
  bool surrounded = false;            // something touches the rim nearly all round: the tip is in front of a surface
  bool covered = false;               // something lies in front of the disc (Detect: pixels inside it not lit)
};

// The weighted centroid of (contrast − 8) over `region` (a mask the size of
// `box`, a dilated blob): the sub-pixel tip; false when nothing is above the floor.
bool Centroid(const cv::Mat& contrast, const cv::Mat& region, const cv::Rect& box, double* u, double* v);

// The image as an affine map makes it, in which a squashed tip's outline is
// a circle: p ↦ about + stretch·(p − about); and how soft the lens images
// its rim there: `blur`, the point-spread's σ in px (0: sharp, the pixel's
// own box only; EdgeBlur measures it).
struct OutlineFrame {
  Eigen::Vector2d about = Eigen::Vector2d::Zero();
  Eigen::Matrix2d stretch = Eigen::Matrix2d::Identity();
  double blur = 0;
  Eigen::Vector2d To(double x, double y) const { return about + stretch * (Eigen::Vector2d(x, y) - about); }
  Eigen::Vector2d From(const Eigen::Vector2d& p) const { return about + stretch.inverse() * (p - about); }
};

// The frame in which a lens images a ball seen at image point (u, v) round:
// the ball's outline is the image of the circular cone of rays that graze
// it, so to first order in the ball's angular radius it is the ellipse the
// projection's Jacobian across the ray (model::Project at the ray through
// (u, v), model::Unproject) makes of a circle. `stretch` stretches that
// ellipse's minor axis to its major's. θ off the axis, an equidistant
// lens squashes the ellipse along the image's radius by θ / sin θ (1.6 at
// a 185° fisheye's rim); a pinhole stretches it along the radius by
// 1 / cos θ. False where the model has no ray through (u, v).
bool BallStretch(model::CameraModel model, const double* k, double u, double v, Eigen::Matrix2d* stretch);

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
// With `frame` the outline is fitted as a circle in that frame (an ellipse
// in the image): its crossings, the rim's ring and the gap are measured
// there, and outline->u, v are the centre back in the image (r in the frame).
bool CircleCentre(const cv::Mat& grey, const cv::Mat& background, const cv::Rect& box, double level,
                  double touch_threshold, Outline* outline, const OutlineFrame* frame = nullptr);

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
// - pixels darker than the fitted disc by over 0.15 of the tip's contrast
//   are dropped from the second iteration on: something in front of the
//   disc (`covered`: the pointer seen across its edge) and its blended edge,
//   and the rim a touching link darkens beyond the touch's reach (its
//   codec's ringing and its blur spread over the neighbouring pixels; left
//   in, they pushed the tip 0.02–0.05 px away from the pointer at the mean
//   through a camera's JPEG or a soft lens, docs/TRACKER.md); through a
//   soft lens (the frame's point-spread σ) the pixels within 2 σ of a dark
//   one go too, which its blur darkens by less than that margin.
// In `frame` (the outline's, CircleCentre's) the disc is the frame's circle,
// an ellipse in the image: each pixel's distance to its rim is measured
// along the ellipse's normal, and its share is blurred by the frame's
// point-spread (the ring, the touch's reach and the surface's sample move
// out with it). False when the fit fails.
bool DiscFit(const cv::Mat& grey, const cv::Mat& background, const cv::Mat& region, const cv::Rect& box,
             double peak, const Outline& outline, double touch_threshold, const OutlineFrame& frame, double* u,
             double* v);

// How soft the lens images the tip's rim: the σ (px) of a Gaussian
// point-spread that, convolved with each pixel's share of a disc
// (DiscFit's), fits the pixels within 3.5 px of the outline's circle (its
// radius fitted too, about the outline's centre) where nothing touches it.
// Through a sharp lens the pixel's box alone makes the edge and σ is near 0.
// False with too few pixels or where the fit fails.
bool EdgeBlur(const cv::Mat& grey, const cv::Mat& background, const cv::Rect& box, double peak,
              const Outline& outline, const OutlineFrame& frame, double* blur);

// Whether something lies in front of the tip's disc: a pixel more than 1.5 px
// inside the outline below the bright threshold, which the evenly lit tip
// would reach there (the pointer seen across the disc's edge); inside as
// `frame` measures it.
bool CoveredInside(const cv::Mat& grey, const cv::Rect& box, const Outline& outline, const OutlineFrame& frame,
                   int bright_threshold);

}  // namespace autocal::tracker
