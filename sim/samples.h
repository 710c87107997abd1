// Simulated samples: configurations from a grid or a list, the true rig's
// noise-free image coordinates of the tip, and Gaussian pixel noise from a seed.
// Rendered recordings are in sim/recording.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/options.h"
#include "model/loop.h"
#include "model/rig.h"

namespace autocal::sim {

// Cartesian product of per-reading value lists; axis k is reading k
// (joint_1..joint_N, cam_right, cam_left). The last reading varies fastest.
std::vector<Eigen::VectorXd> GridConfigurations(const std::vector<std::vector<double>>& axes);

// Uniform random configurations within per-reading [low, high] ranges, kept only
// where the true rig sees the tip in front of both cameras and at least
// `margin` pixels inside both images (when their size is known), and, with
// `reject_collisions`, where the tip does not run into a link
// (model::TipInsideLink, default body sizes). Tries at most
// max(10⁵, 100·count) draws (and never more than 2·10⁷); returns fewer when the ranges rarely keep the tip in view.
// With `head_hold` > 1 the camera-axis readings (the last two) are drawn once
// for each run of that many consecutive configurations: the head stays still
// while the arm visits them, as a recording whose background is learned per
// still head needs.
std::vector<Eigen::VectorXd> RandomVisibleConfigurations(
    const model::Rig& truth, const std::vector<std::pair<double, double>>& ranges, int count,
    std::uint64_t seed, double margin, int head_hold = 1, bool reject_collisions = false);

// Per reading, the [min, max] spanned by a set of configurations.
std::vector<std::pair<double, double>> ReadingRanges(const std::vector<Eigen::VectorXd>& configurations);


struct SimulatedSample {
  model::Sample sample;
  bool visible = true;  // tip in front of both cameras and inside both images (when sized)
};

// Noise-free projections of the true rig at each configuration, plus noise:
// one sample per configuration and target (each arm's tip and rig.points,
// model::RigLayout::NumTargets), target 0 first.
// Configurations whose tip is behind a camera, or outside an image of known
// size, are flagged not visible.
std::vector<SimulatedSample> SimulateSamples(const model::Rig& truth,
                                             const std::vector<Eigen::VectorXd>& configurations,
                                             const NoiseOptions& noise);

// The samples of the visible configurations only.
std::vector<model::Sample> VisibleSamples(const std::vector<SimulatedSample>& simulated);

}  // namespace autocal::sim
