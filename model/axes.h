// From joint axes to links: the minimal D-H/Hayati chain whose joints turn
// about given lines and whose last frame's origin is a given tip.
//
// A robot description (URDF, a CAD export) fixes, at zero joint readings, each
// joint's axis as a line in the base frame and the tip as a point. Two chains
// with the same axis lines at zero and the same tip agree at every reading
// (both are the product of the same rotations, exp(ξ1 q1)…exp(ξN qN)·P), so
// the links below reproduce the description exactly, whatever its frames.
//
// Link j maps frame j−1 (whose z is the axis joint j turns about; frame −1 is
// the base, z its z axis) to frame j, whose z is the axis of joint j+1:
//   * D-H (docs/ARCHITECTURE.md §3) when the two axes are skew or cross: x_j along their
//     common normal, the origin at its foot on the new axis.
//   * Hayati (paper §4) when they are parallel within `parallel_tolerance`:
//     the origin where the new axis meets the plane normal to the old z
//     through the old origin, so nearly parallel axes give small values where
//     D-H's s would run off to infinity.
// The last link (the tip's) is D-H with α = 0: P = Rot(z,θ)·(a, 0, s).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/rig.h"

namespace autocal::model {

struct AxisLine {
  Eigen::Vector3d point;      // any point on the axis, base frame
  Eigen::Vector3d direction;  // unit; a positive reading turns right-handed about it
};

struct LinkValues {
  Convention convention = Convention::kDH;
  double theta_off = 0, s = 0, a = 0, alpha = 0, beta = 0;
};

// Links A0 … AN for the N joints' axes (at zero readings) and the tip P, all
// in the base frame. Axes closer than `parallel_tolerance` (rad) to parallel
// get a Hayati link.
std::vector<LinkValues> LinksFromAxes(const std::vector<AxisLine>& joints, const Eigen::Vector3d& tip,
                                      double parallel_tolerance = 0.05);

// The default tolerance: 0.05 rad (2.9°). Closer than that, a D-H link's s
// exceeds 20 times the distance between the axes.
constexpr double kParallelTolerance = 0.05;

}  // namespace autocal::model
