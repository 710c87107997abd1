// Samples with everything known about where they came from: what a stage
// that acquires samples returns (a recording tracked, a file read, a
// simulation, the live loop), for the calibration and the report.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "model/loop.h"

namespace autocal::tracker {

// A detection's crops around the tip, one per camera, for the report.
struct Thumbnail {
  int configuration = 0;
  cv::Mat left, right;  // grey
};

struct SampleSet {
  std::vector<model::Sample> samples;
  std::string origin;                 // for a person: a file, or how they were simulated
  std::string file;                   // the samples CSV they were read from or tracked into; "" when simulated
  std::string tracking;               // the tracker's summary when tracked
  // Each camera's lens point-spread at the tips as the tracker measured it
  // (σ px, Stats::lens): left, right; negative when not tracked or not
  // measured. A soft lens shifts the tips along the pointer (SoftLens).
  double lens_blur[2] = {-1, -1};
  std::vector<Thumbnail> thumbnails;  // one detection crop per tracked configuration
  // Live: how far the robot's clock (the joint log's) ran ahead of the
  // host's (s) when measured, where a timed rig's clock offsets start. NaN
  // otherwise.
  double clock_offset = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace autocal::tracker
