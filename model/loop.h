// The closed loop arm → tip → cameras, and its two residuals.
//
//  * Task space (paper eqs. 11–13): the tip triangulated from both lines of
//    sight, x̃ = c·u_L + l with c = Γ(p) (eq. 12), minus the tip modelled by the
//    arm, x̂ = A0·A1…An·o (eq. 2). Three rows per sample, in base coordinates.
//  * Image space: the arm's tip projected into both cameras (eqs. 3–4, with
//    distortion) minus the measured image coordinates. One row per measured
//    coordinate: u_left, [v_left], u_right, [v_right].
//
// Both return their analytic Jacobian from the same function as the value. The
// columns follow paper eqs. 20–27, computed generically from the partial
// velocities of chain.h: a parameter of the arm moves the tip, a parameter of
// the head moves a camera frame, an intrinsic moves a projection or a ray.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/chain.h"
#include "model/rig.h"

namespace autocal::model {

enum class ResidualKind { kImage, kTask };
const char* ResidualKindName(ResidualKind k);  // "image" or "task"

// One configuration: the raw readings and the measured image coordinates.
struct Sample {
  Eigen::VectorXd readings;  // joint_1..joint_N, cam_right, cam_left (rad)
  double u_left = 0, v_left = 0, u_right = 0, v_right = 0;  // v ignored for 1-D cameras
  int point = 0;             // which marker was seen: 0 the tip, k the layout's points[k − 1]
};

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

  Prediction Predict(const double* params, const Eigen::VectorXd& readings, int point = 0) const;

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
};

}  // namespace autocal::model
