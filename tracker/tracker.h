// The tracker: recorded stereo video plus the joint log → samples (docs/TRACKER.md, docs/FORMATS.md).
//
// Per camera, frames stream from a source (tracker/source.h) once: the joint
// log's camera-axis readings cut the stream into segments in which that camera
// is still; each segment's background is learned in an explicit learning phase
// (tracker/background.h) while the frames to examine wait in a bounded buffer;
// frames inside settled windows (every reading still, from the log) are
// examined for the tip (tracker/detect.h). Both cameras run in parallel. Then
// left and right detections are paired by timestamp, the log is interpolated at
// each pair's time, and each settled configuration gives one sample: the median
// of its paired detections, with their spread and quality. docs/TRACKER.md.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "model/loop.h"
#include "model/rig.h"
#include "model/trajectory.h"
#include "tracker/detect.h"
#include "tracker/options.h"

namespace autocal::tracker {



struct TrackedSample {
  model::Sample sample;
  int configuration = 0;  // the settled window's index in the log, from 0; −1 for a frame of the moving arm
  double t = 0;           // s, video clock: the median time of the paired frames (a moving-arm sample: the left frame's)
  int detections = 0;     // paired frames with the tip found in both images (1 for the moving arm)
  double spread_left = 0, spread_right = 0;    // px, median distance of the detections from the sample
  double quality_left = 0, quality_right = 0;  // median detection quality, 0–1
  cv::Mat thumb_left, thumb_right;             // grey crops (32×32) around the tip, for the report
};

struct CameraStats {
  int frames = 0;    // frames read
  int examined = 0;  // frames inside settled windows, looked at for the tip
  std::array<int, static_cast<int>(Verdict::kNumVerdicts)> verdicts{};  // of the examined frames
  int crowded = 0;   // examined frames with more than one tip-shaped blob (a distractor, a reflection)
  int segments = 0, segments_without_background = 0;
  // Segments whose background was learned from their start only: learned
  // from the whole, the settled frames waiting for it would have overflowed
  // max_buffered_frames (a fixed camera's one long segment).
  int segments_learned_early = 0;
  LensShown lens;  // what the tips showed of the lens by the end (TipDetector::Shown)
};

// A settled configuration without a sample: why, in a few words for the
// console, and in full (with each camera's frame counts) for dropped.csv.
struct DroppedConfiguration {
  int configuration = 0;
  double t_begin = 0, t_end = 0;  // s, log clock
  std::string brief;              // e.g. "partly hidden: left tip in 0 of 17 frames"
  std::string detail;             // the whole sentence
};

struct Stats {
  CameraStats left, right;
  // The joint log's first time (s, log clock; NaN before a reading): a robot
  // that counts from an epoch has its times said from here.
  double log_start = std::numeric_limits<double>::quiet_NaN();
  int settled = 0;            // settled configurations in the joint log
  int pairs = 0;              // examined left frames with a right frame within pair_tolerance
  int unpaired = 0;           // examined left frames without one
  int log_gaps = 0;           // pairs at a time the log does not cover (gap > max_log_gap)
  int frames_outside_log = 0;  // frames (both streams) outside the joint log's span
  std::vector<DroppedConfiguration> dropped;  // one per settled configuration without a sample
  std::vector<std::string> damage;  // what damaged files cost (a bag's chunk), one sentence each
  bool stopped = false;        // the progress callback asked to stop; samples are those finished
  // tracker.motion: frames of the moving arm (head still), both cameras, and
  // what became of them.
  struct Motion {
    int frames = 0;       // held for a move
    int unanchored = 0;   // in a move without a tip found at both ends in the same still segment
    int buffer_full = 0;  // dropped: max_buffered_frames were held
    int grab_timed = 0;   // not held: timed when the host grabbed them, not at exposure (Frame::exposure_time)
    int found = 0;        // followed to the streak (by both passes alike, or by the one that reached it)
    int lost = 0;         // a pass lost the tip before this frame
    int blurred = 0;      // streak longer than max_speed_px
    int touched = 0;      // streak in front of something moving (max_touched)
    int disagree = 0;     // the two passes found different streaks
    int unfitted = 0;     // the still tip's template swept along the streak did not fit it
    int detected = 0;     // of those found, placed by the settled detector (slow: motion.detect_travel)
    int samples = 0;      // left frames found, paired with the right camera's track at their time
    int at_still = 0;     // left frames found and paired, no sample: both tips at a still tip (motion.still_radius)
    int unpaired = 0;     // left frames found without right frames found on both sides of their time
  } motion;
};

// A learned background, for the report.
struct SegmentBackground {
  std::string camera;  // "left" or "right"
  int segment = 0;
  double t_begin = 0, t_end = 0;  // s, log clock
  int learned = 0;                // frames learned
  cv::Mat image;                  // empty when it could not be learned
};

struct TrackResult {
  std::vector<TrackedSample> samples;
  Stats stats;
  std::vector<SegmentBackground> backgrounds;
};

struct TrackProgress {
  long frames_done = 0;
  long frames_total = -1;  // -1 when a stream's length is unknown
};

struct TrackHooks {
  // Called from the calling thread before the first frame and then a few times
  // a second; returning false stops the tracking cleanly (the samples of
  // windows finished so far are kept).
  std::function<bool(const TrackProgress&)> progress;
  // When not empty: a folder for left_overlay.avi and right_overlay.avi, one
  // frame per examined frame showing mask, candidates, tip and verdict.
  std::string overlay_dir;
  // What an earlier pass over the same recording showed of each camera's
  // lens (Stats::lens), to start its detector from (TipDetector::StartFrom).
  LensShown start_left, start_right;
};

// The tracker's account of every frame and configuration, a few lines for a
// person (what `track` prints).
std::string FormatStats(const Stats& stats);
// Whether the lenses' point-spread at the tips (Stats::lens's blur, σ px;
// negative: not measured) leaves the tracked tips shifted along the pointer
// by more than their noise would hide: above 0.7 px in either camera. A run
// then fits that shift (solver.tip_shift: auto, model/rig.h).
bool SoftLens(double blur_left, double blur_right);
// What a soft lens does to the tips, for the run's summary and report: one
// sentence, with the shift fitted (`shift_fitted`) a note of it, without it
// a caution that the std do not hold it. Empty with sharp lenses.
std::string SoftLensNote(double blur_left, double blur_right, bool shift_fitted);

// A span of log time for a person: "126.475–126.920 s" on a log that counts
// from its own start, "12.305–12.750 s into the joint log" on one that counts
// from an epoch (|log_start| ≥ 10⁶ s), whose raw times say nothing.
std::string LogSpan(double begin, double end, double log_start);

// A recording's joint log (t, joint_1 … joint_N, cam_right, cam_left; the
// log's clock: files.joint_log, or the bag's joint states) as the smooth
// trajectory timed samples take their readings from. Returns false with
// `error` on bad input.
bool ReadJointLog(const RecordingFiles& files, const model::RigLayout& layout, model::JointTrajectory* log,
                  std::string* error);

// The settled configurations of a joint log as the tracker finds them (every
// reading still for settle_time, settle_margin dropped at both ends): the
// median readings of each window, in log order. What `check` analyses for a
// recording before anything is tracked. Returns false with `error` on bad input.
bool SettledConfigurations(const RecordingFiles& files, const model::RigLayout& layout, const Options& options,
                           std::vector<Eigen::VectorXd>* configurations, std::string* error);

// Tracks the recording of the nominal `rig` (its layout, and a wide lens's
// intrinsics: StreamTracker). Returns false with `error` (file and place) on
// bad input. hooks.progress is called once before any frame is read, so a
// stop asked for at once stops before the first frame.
bool Track(const RecordingFiles& files, const model::Rig& rig, const Options& options,
           TrackResult* result, std::string* error, const TrackHooks& hooks = {});

}  // namespace autocal::tracker
