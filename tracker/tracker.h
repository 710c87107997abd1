// The tracker: recorded stereo video plus the joint log → samples (DESIGN.md §5).
//
// A first, working pipeline (issue "Tracker" is not complete yet; see
// docs/TRACKER.md): frames stream from a video and its timestamp CSV; the joint
// log gives the settled configurations (every reading still within a tolerance
// for a minimum time) and, per camera, the segments in which that camera's axis
// is still; a temporal-median background is learned per still segment (first
// pass over the video); the tip is the brightest compact blob of the foreground
// (second pass), refined by an intensity-weighted centroid; a sample is the
// median of the settled detections of both cameras.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "model/rig.h"

namespace autocal::tracker {

struct Options {
  double settle_tolerance = 2e-4;  // rad: every reading within this of its window median
  double settle_time = 0.25;       // s: minimum settled duration
  double settle_margin = 0.05;     // s dropped at both ends of a settled window
  double max_log_gap = 0.05;       // s: a longer gap in the joint log invalidates that time
  int background_frames = 25;      // frames sampled per still segment for the median
  int bright_threshold = 200;      // grey level a tip pixel reaches
  int contrast_threshold = 40;     // above the background
  int min_area = 3, max_area = 400;  // pixels of a tip blob
  double min_fill = 0.6;           // blob area / bounding-box area (a disc: π/4)
  double max_elongation = 1.4;     // bounding-box aspect ratio of a tip blob
  int min_detections = 3;          // per camera and settled configuration

  bool IsValid(std::string* error) const;
};

struct RecordingFiles {
  std::string left_video, right_video, left_timestamps, right_timestamps, joint_log;
};

struct TrackedSample {
  model::Sample sample;
  double t = 0;              // mid-window, video clock
  int detections_left = 0, detections_right = 0;
  double spread_left = 0, spread_right = 0;  // px, median absolute deviation of the detections
};

struct Stats {
  int frames_left = 0, frames_right = 0;
  int settled = 0;                       // settled configurations found in the log
  int rejected_no_tip = 0, rejected_ambiguous = 0;  // frame-level rejections
  int dropped_configurations = 0;        // settled but too few detections in a camera
  int frames_outside_log = 0;            // frames (both videos) outside the joint log's time span
};

using Progress = std::function<void(const std::string& stage, int done, int total)>;

// Returns false with `error` (file and place) on bad input.
bool Track(const RecordingFiles& files, const model::RigLayout& layout, const Options& options,
           std::vector<TrackedSample>* samples, Stats* stats, std::string* error,
           const Progress& progress = nullptr);

}  // namespace autocal::tracker
