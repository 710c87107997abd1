// How configurations are planned (the config's `plan:` section, and
// data.simulate.plan), with its option table (base/options.h). The planner
// itself is plan/planner.h.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "base/names.h"
#include "base/options.h"
#include "model/body.h"

namespace autocal::plan {

enum class Criterion { kD, kAIntrinsics, kATip, kNoiseAmplification };
const Names<Criterion>& CriterionNames();  // "d", "a_intrinsics", "a_tip", "nai"

// A region the robot must not visit.
struct Exclusion {
  // Readings inside all of these [lo, hi] (one per reading; NaN bounds: no
  // limit on that reading) exclude a configuration. Empty: not used.
  std::vector<std::pair<double, double>> readings;
  // A base-frame box that no link, the pointer nor the tip may enter.
  bool has_box = false;
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero(), box_max = Eigen::Vector3d::Zero();
};

// The bounds of a plan's size (plan.count, `plan --count`) and candidates.
constexpr int kMaxCount = 100000;
constexpr int kMaxCandidates = 2000000;

struct Options {
  int count = 60;                   // configurations to choose, 1 … kMaxCount
  Criterion criterion = Criterion::kD;
  int candidates = 20000;           // visible candidate configurations to choose from
  std::uint64_t seed = 1;           // same seed, same plan
  double margin = 20;               // px the tip stays inside both images
  // px: the tip's apparent radius in both images (f·tip_radius/depth) within
  // these, so the tracker takes it for a tip (tracker.min_area and max_area
  // are areas: 3 px² and 400 px² by default, radii 1 px and 11 px).
  double min_tip_px = 2.5, max_tip_px = 9.0;
  int head_poses = 12;              // distinct head poses among the candidates (rigs with camera axes)
  int min_run = 4;                  // configurations per still head, at least (rigs with camera axes)
  // … and at most: the tracker holds a still head's frames until its
  // background is learned (tracker.max_buffered_frames, 300 by default, about
  // 20 configurations at 30 fps and a 0.5 s dwell).
  int max_run = 16;
  int coverage_x = 8, coverage_y = 6;  // image coverage grid per camera
  double coverage_share = 1.5;      // a cell takes at most this times its even share of the configurations
  int exchange_passes = 2;          // 0: greedy only
  int num_threads = 2;
  model::BodyOptions body;          // link and tip radii for the occlusion test
  std::vector<Exclusion> exclusions;

  bool IsValid(std::string* error) const;
};

const OptionTable<Options>& PlanOptionTable();  // plan: (but exclude)

}  // namespace autocal::plan
