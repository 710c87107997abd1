// The closed loop arm → tip → cameras, and its two residuals.
//
//  * Task space (paper eqs. 11–13): the tip triangulated from both lines of
//    sight, x̃ = c·u_L + l with c = Γ(p) (eq. 12), minus the tip modelled by the
//    arm, x̂ = A0·A1…An·o (eq. 2). Three rows per sample, in base coordinates.
//  * Image space: the arm's tip projected into both cameras (eqs. 3–4, with
//    distortion) minus the measured image coordinates. One row per measured
//    coordinate: u_left, [v_left], u_right, [v_right].
//
// With the layout's tip_shift, each camera's image point moves by its
// shift (left.tip_shift, right.tip_shift) along the image of the last link,
// toward the wrist: the unit image direction of the tip's displacement from
// the axis of the joint that turns it, through the projection's Jacobian.
// Its column is that direction; how the direction itself turns with the
// other parameters is left out of theirs (the shift times the direction's
// turn: for 0.02 px, some 10⁻⁵ of each column).
//
// Both return their analytic Jacobian from the same function as the value. The
// columns follow paper eqs. 20–27, computed generically from the partial
// velocities of chain.h: a parameter of the arm moves the tip, a parameter of
// the head moves a camera frame, an intrinsic moves a projection or a ray.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "base/names.h"
#include "model/chain.h"
#include "model/rig.h"
#include "model/trajectory.h"

namespace autocal::model {

enum class ResidualKind { kImage, kTask };
const Names<ResidualKind>& ResidualKindNames();  // "image" or "task"

// One sample: the raw readings and the measured image coordinates.
//
// A sample from a moving arm also has its frame time `t` and the
// joint log it was taken from: on a timed layout (RigLayout::timed) each
// camera's rows then use the log's readings at t + that camera's time offset,
// so the offset can move them; `readings` holds them at the offset the sample
// was made with, for everything that does not know about time.
//
// `weight` scales the sample's image residual rows and their Jacobian: σ_ref/σ
// for a sample whose noise σ is estimated (`sigma`), 1 otherwise
// (WeightBySigma), so that residuals stay in pixels of a typical sample.
struct Sample {
  Eigen::VectorXd readings;  // joint_1..joint_N, cam_right, cam_left (rad)
  double u_left = 0, v_left = 0, u_right = 0, v_right = 0;  // v ignored for 1-D cameras
  int point = 0;             // which marker was seen: 0 the tip, k the layout's points[k − 1]
  double t = std::numeric_limits<double>::quiet_NaN();  // frame time, the cameras' clock (s)
  double sigma = 0;          // estimated image noise of this sample (px, 1σ per coordinate); 0 unknown
  double weight = 1;
  std::shared_ptr<const JointTrajectory> log;  // the joint log t refers to; null for settled samples
  // The move a moving-arm sample was taken in (the tracker's index of the
  // settled window that ends it), −1 for a settled one: one move's samples
  // share their tracking error, and the covariance counts them as a cluster
  // (solver::CalibrationResult::moves).
  int move = -1;

  bool Timed() const { return log != nullptr && t == t; }
};

// Sets every sample's weight from its sigma: σ_ref/σ, where σ_ref is the median
// of the sigmas given; samples without one (sigma 0) get weight 1, as if their
// noise were σ_ref. Without any sigma every weight is 1. Returns σ_ref (0 when
// none is given).
double WeightBySigma(std::vector<Sample>* samples);
// That σ_ref: the median of the sigmas given, 0 when none is.
double MedianSigma(const std::vector<Sample>& samples);
// One sample's weight against a σ_ref that WeightBySigma returned: σ_ref/σ,
// 1 without a sigma (or without a σ_ref).
inline double WeightOf(const Sample& s, double sigma_ref) {
  return s.sigma > 0 && sigma_ref > 0 ? sigma_ref / s.sigma : 1.0;
}

enum class EvalStatus { kOk, kBehindLeft, kBehindRight, kParallelRays };
const char* EvalStatusMessage(EvalStatus s);

struct Prediction {
  Eigen::Vector3d tip_in_base;
  Eigen::Vector3d tip_in_left, tip_in_right;  // camera frames (z < 0 in front)
  Eigen::Vector2d uv_left{0, 0}, uv_right{0, 0};
  bool in_front_left = false, in_front_right = false;
};

class LoopModel {
 public:
  explicit LoopModel(const RigLayout& layout);

  const RigLayout& layout() const { return layout_; }
  const ParameterTable& table() const { return table_; }
  int ResidualSize(ResidualKind kind) const;

  // Residual of one sample. `jacobian`, when not null, is a row-major
  // ResidualSize × num_columns block; column_of[i] is the column of full
  // parameter i, or −1 for parameters not wanted (fixed ones).
  EvalStatus Evaluate(ResidualKind kind, const double* params, const Sample& sample,
                      double* residual, double* jacobian = nullptr,
                      const int* column_of = nullptr, int num_columns = 0) const;

  // The tip and its image points; with the layout's tip_shift, the image
  // points shifted as the image residual shifts them (where a tracker sees
  // the tip, not its projection).
  Prediction Predict(const double* params, const Eigen::VectorXd& readings, int point = 0) const;
  // A sample's prediction as its residual sees it: a timed sample's left
  // image (and tip) at the log's readings at its left clock's time on the
  // log (t + offset + drift · (t + offset − t_0), model/rig.h), its right image at the
  // right clock's; otherwise Predict at its readings.
  Prediction PredictSample(const double* params, const Sample& sample) const;
  // The readings a camera's rows of a sample use (0 left, 1 right).
  Eigen::VectorXd SampleReadings(const double* params, const Sample& sample, int camera) const;

  // P in base coordinates (eq. 2) and, when `jacobian` is not null, its
  // 3 × num_columns row-major derivative (eqs. 20–22) for the mapped columns.
  Eigen::Vector3d Tip(const double* params, const double* readings, double* jacobian = nullptr,
                      const int* column_of = nullptr, int num_columns = 0, int point = 0) const;

  Eigen::Isometry3d BaseFromTip(const double* params, const double* readings, int point = 0) const;
  Eigen::Isometry3d BaseFromLeft(const double* params, const double* readings) const;
  Eigen::Isometry3d BaseFromRight(const double* params, const double* readings) const;

 private:
  const Chain& ArmTo(int point) const;
  EvalStatus EvaluateImage(const double* params, const Sample& s, double* r, double* J,
                           const int* column_of, int nc) const;
  EvalStatus EvaluateTask(const double* params, const Sample& s, double* r, double* J,
                          const int* column_of, int nc) const;

  RigLayout layout_;
  ParameterTable table_;  // names and indices only; values come with each call
  std::vector<Chain> arm_;  // per point, base → point: A0 A1 … An (point 0), A0 … An−1·point.k
  Chain left_;            // base → left camera: Ã2 Ã3
  Chain right_;           // base → right camera: Ã1⁻¹ Ã0⁻¹
  int left_k_, right_k_;  // first intrinsic index of each camera
  int left_dt_ = -1, right_dt_ = -1;        // the time offsets' indices (timed layouts)
  int left_drift_ = -1, right_drift_ = -1;  // the drift rates' (model/rig.h)
  int left_shift_ = -1, right_shift_ = -1;  // the tip shifts' (RigLayout::tip_shift)

  // A timed sample's time on the joint log's clock for one camera (0 left,
  // 1 right): t + offset + drift · (t + offset − t_0), t_0 the log's first
  // row (model/rig.h).
  double LogTime(const double* params, const Sample& s, int camera) const;
};

}  // namespace autocal::model
