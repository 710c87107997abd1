// A simulated recording that looks like a real one (docs/RECORDING.md): the
// arm visits a list of configurations with smooth joint-space moves and a dwell
// at each, the head moves stop-and-go with it, both cameras film the scene
// (sim/render.h) at their own jittered frame times, and the joint log runs at
// its own rate on a clock offset from the video's, with encoder quantisation and
// noise. Deterministic: the same options and seed give the same files.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/options.h"
#include "model/loop.h"
#include "model/rig.h"
#include "model/trajectory.h"
#include "sim/render.h"

namespace autocal::sim {


// What a written recording's clocks (the frames' and the joint log's) read
// at the start of its path: the files' times are the path's plus this. No
// camera's or robot's clock reads 0, and no bag can stamp it.
constexpr double kClockStart = 1.0;  // s

// The readings along a recording's trajectory (path time, s: the video clock less kClockStart): a dwell at
// configuration 0, then for each next one a minimum-jerk move, as long as its
// largest joint step needs at the options' peak speeds (at least min_move),
// and a dwell.
class Path {
 public:
  Path(const std::vector<Eigen::VectorXd>& configurations, const RecordingOptions& options, int num_joints);
  double end() const { return end_; }
  double move_begin(int k) const { return move_begin_[k]; }
  double dwell_begin(int k) const { return dwell_begin_[k]; }
  double dwell_end(int k) const;
  int size() const { return static_cast<int>(q_.size()); }
  // The readings at t (clamped to the path); `moving` says whether the arm
  // or head is between configurations.
  Eigen::VectorXd At(double t, bool* moving) const;
  // The configuration being visited or moved to at t.
  int ConfigurationAt(double t) const;
  // Whether the camera axes are still at t: in a dwell, or in a move that
  // leaves them where they were.
  bool HeadStillAt(double t) const;

 private:
  std::vector<Eigen::VectorXd> q_;
  int num_joints_;
  std::vector<double> move_begin_, dwell_begin_;
  double end_ = 0;
};

// The joint log of a path as a recording writes it: on its own clock (log =
// (video + clock_offset) · (1 + clock_drift)), at log_rate, each reading with encoder noise and
// quantised to 2π/2^encoder_bits. Draws from `rng` through `gauss`.
model::JointTrajectory LogPath(const Path& path, const RecordingOptions& options, std::mt19937_64* rng,
                               std::normal_distribution<double>* gauss);

// One configuration as it happened: when the arm was settled there, its true
// readings, the noise-free image coordinates of P and whether each camera saw it.
struct SettledConfiguration {
  int index = 0;
  double t_begin = 0, t_end = 0;  // video clock (the files' times), s
  Eigen::VectorXd readings;
  Eigen::Vector2d uv_left{0, 0}, uv_right{0, 0};
  bool visible_left = false, visible_right = false;  // in front, inside the image, not occluded
};

struct RecordingSummary {
  int frames = 0;
  int log_rows = 0;
  std::vector<SettledConfiguration> settled;
  double duration = 0;  // s of video
  // For a person: a camera outside the textured room (background_depth on
  // each base axis) sees no texture, and a tracker learns nothing from it.
  std::vector<std::string> warnings;
};

using Progress = std::function<void(int done, int total)>;

// Writes left.avi, right.avi, left_frames.csv, right_frames.csv, joints.csv and
// truth_samples.csv into `dir` (which must exist). The caller writes truth.yaml
// and recording.yaml. Returns false with `error` set.
bool WriteRecording(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configurations,
                    const RecordingOptions& options, const std::string& dir,
                    RecordingSummary* summary, std::string* error, const Progress& progress = nullptr);

// One camera's frames of the true rig as the arm moves: `readings_at(t)` gives
// the readings at any time; while `moving`, motion blur averages
// blur_subframes sub-frames of the arm over the exposure (half a frame period
// unless set), and a rolling shutter draws bands of rows at their own times
// (the camera's pose is that at t).
// Sensor noise is seeded per frame. What `simulate` and `sim-robot` draw.
class CameraFrames {
 public:
  CameraFrames(const model::Rig& truth, const RecordingOptions& options);
  void Render(bool left, const std::function<Eigen::VectorXd(double)>& readings_at, double t, bool moving,
              std::uint64_t seed, BackgroundCache* cache, cv::Mat* out) const;

 private:
  // One exposure (motion blur, no noise) at t with the camera at `pose`.
  void RenderExposure(bool left, const std::function<Eigen::VectorXd(double)>& readings_at, double t,
                      const Eigen::Isometry3d& pose, bool moving, BackgroundCache* cache, cv::Mat* out) const;

  model::Rig truth_;
  RecordingOptions o_;
  model::LoopModel loop_;
  Eigen::VectorXd values_;
  RayMap rays_left_, rays_right_;
  Renderer renderer_;
};

// The arm drawn as capsules (links between consecutive frame origins, the last
// one a thin pointer) and the tip, for the given readings.
Scene ArmScene(const model::Rig& rig, const Eigen::VectorXd& readings, const RecordingOptions& options);

}  // namespace autocal::sim
