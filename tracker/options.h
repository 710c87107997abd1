// Everything the tracker can be told (the `tracker:` section of a config;
// docs/TRACKER.md lists the keys).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "base/names.h"
#include "base/options.h"

namespace autocal::tracker {

// How a bright tip's blob is refined to sub-pixel.
enum class Refine {
  kCentroid,  // intensity-weighted centroid of the contrast (rim included)
  kCircle,    // also a circle fitted to the sub-pixel outline: it rejects a tip whose rim is covered, and
              // replaces the centroid where a bright surface next to the tip pulls the centroid away
};
const Names<Refine>& RefineNames();  // "centroid", "circle"

// How the tip is told apart from the rest of the foreground.
enum class Cue {
  kBright,      // the brightest compact blob (a lit or retro-reflective ball)
  kColour,      // a compact blob inside an HSV colour range (a painted ball)
  kSilhouette,  // the extremal point of the arm's silhouette along a direction
};
const Names<Cue>& CueNames();  // "bright", "colour", "silhouette"

// The background model learned per still-camera segment (tracker/background.h).
enum class BackgroundMethod { kMedian, kMog2, kKnn, kCnt };
const Names<BackgroundMethod>& BackgroundMethodNames();  // "median", "mog2", "knn", "cnt"

// Samples from the moving arm (tracker/motion.h): the frames of a
// still camera between two settled configurations whose tips were found, the
// tip followed through them from both ends. Every frame found by both passes
// alike pairs with the other camera's at its time into a timed sample with a
// noise estimate. Bright cue only. Off by default.
struct MotionOptions {
  bool enabled = false;
  double max_speed_px = 12;       // px: a streak longer than this (beyond its width) is dropped, counted as blurred
  double search_radius = 10;      // px around the predicted position, plus the travel since the last frame
  double max_disagreement = 0.3;  // px: the two passes' centroids further apart drop the frame
  double max_touched = 0.2;      // share of the ring around a streak unlike the background (a link behind it): more drops the frame
  double sigma_still = 0.3;       // px: a moving-arm frame's weight at no blur (its error is mostly its settled tip's: docs/TRACKER.md)
  double blur_noise = 0.03;       // a frame's σ = hypot(sigma_still, blur_noise · streak px, fit_noise · fit residual)
  double fit_noise = 0.01;        // px per grey level of the template fit's RMS residual, in σ
  double max_fit_residual = 30;   // grey levels: a template fit with a larger RMS residual drops the frame
  double detect_travel = 1.6;     // px per frame: a slower tip is placed by the settled detector, not the template (0: never)
  double sigma_detected = 0.05;   // px: a frame's σ when both cameras' tips were placed so (docs/TRACKER.md)
  double still_radius = 0.1;      // px: a frame whose tip lies this near its move's still tip in both cameras is no sample (0: every frame is)
  int max_buffered_frames = 1200;  // moving-arm frames held per camera until their move is followed (VGA grey: 0.3 MB)
};

// The streams of a recording. A video source may be a video file, an image
// folder, "camera:N" or a URL (tracker/source.h); a timestamp file may be
// empty for a video file (the container's timestamps are used then).
struct RecordingFiles {
  std::string left_video, right_video, left_timestamps, right_timestamps, joint_log;
  // Or a bag (data.recording.bag, bag/bag.h): its files in order, the
  // topics, and the JointState name of each rig reading that is not called
  // as the rig calls it (joint_1 … joint_N, cam_right, cam_left).
  struct Bag {
    std::vector<std::string> files;
    std::string joint_states = "/joint_states";
    std::string left_image = "/stereo/left/image_raw", right_image = "/stereo/right/image_raw";
    std::vector<std::pair<std::string, std::string>> joints;  // rig reading, JointState name
  } bag;
  bool FromBag() const { return !bag.files.empty(); }
  // The files of a recording that `simulate` writes, in `folder` ("": the
  // bare names): left.avi, right.avi, left_frames.csv, right_frames.csv, joints.csv.
  static RecordingFiles InFolder(const std::string& folder);
  // What messages call the joint log: its file, or the bag's topic.
  std::string LogName() const;
};

struct Options {
  // Settling and pairing (the joint log's clock).
  double settle_tolerance = 2e-4;  // rad: readings within this of their value 25 ms earlier
  double settle_time = 0.25;       // s: shortest settled run
  double settle_margin = 0.05;     // s dropped at both ends of a settled run
  double max_log_gap = 0.05;       // s: a longer gap between log rows invalidates the time between
  double pair_tolerance = 0.02;    // s: largest time difference of a left and a right frame paired
  double log_offset = 0;           // s: joint-log clock minus video clock

  // Background, learned per still-camera segment.
  BackgroundMethod background = BackgroundMethod::kMedian;
  int background_frames = 25;    // frames, evenly spaced over the learning phase
  double learning_time = 0;      // s from the segment's start; 0 = the whole segment
  int max_buffered_frames = 300;  // frames held while a segment's background is being learned

  // Detection.
  Cue cue = Cue::kBright;
  int bright_threshold = 200;     // grey level a tip pixel reaches (bright cue)
  int contrast_threshold = 40;    // grey levels above (bright) or away from (others) the background
  int min_area = 3, max_area = 400;  // pixels of a tip blob
  double min_fill = 0.6;          // blob area over bounding-box area (a disc: π/4)
  double max_elongation = 1.4;    // bounding-box aspect ratio
  double hue_min = 0, hue_max = 180;  // colour cue, OpenCV's hue scale 0–180 (min > max wraps through 0)
  int min_saturation = 80, min_value = 80;  // colour cue, 0–255
  double silhouette_dx = 0, silhouette_dy = -1;  // silhouette cue: image direction of the tip
  double silhouette_radius = 3;   // px around the extremal point averaged for the tip
  Refine refine = Refine::kCircle;  // bright cue; the other cues use the centroid
  double circle_switch = 0.15;    // px: circle refinement keeps the centroid unless the circle's centre is further
  double max_outline_gap = 100;   // degrees: circle refinement rejects a tip whose outline misses a wider arc
  double min_quality = 0.25;      // detections of lower quality are rejected
  double still_radius = 1.0;      // px: the tip stays within this through a settled configuration

  // Samples.
  int min_detections = 3;         // paired detections per settled configuration
  double min_found_fraction = 0.5;  // of a configuration's frames, per camera, with the tip found
  double max_spread = 1.0;        // px: larger median deviation of a configuration's detections drops it

  MotionOptions motion;           // tracker.motion

  bool IsValid(std::string* error) const;
};

const OptionTable<Options>& TrackerOptionTable();        // tracker: (but motion)
const OptionTable<MotionOptions>& MotionOptionTable();   // tracker.motion:

}  // namespace autocal::tracker
