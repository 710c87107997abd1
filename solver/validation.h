// Held-out validation (k-fold): each fold's configurations are predicted by a
// calibration that never saw them. The prediction error in pixels says whether
// the model generalises; the tip error in length units is the distance between
// the arm model's tip and the tip triangulated from the held-out images by the
// calibrated cameras.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "model/rig.h"
#include "solver/calibration.h"
#include "solver/tip_uncertainty.h"

namespace autocal::solver {


struct HeldOut {
  int sample = 0;             // index into the input samples
  int fold = 0;
  Eigen::Vector4d residual{0, 0, 0, 0};  // predicted minus measured: u_left v_left u_right v_right (px)
  double tip_error = NAN;     // length units; NaN for one-dimensional cameras or failed triangulation
};

// The held-out score of one group of leave-one-group-out validation.
struct GroupScore {
  std::string label;
  int samples = 0;
  bool failed = false;         // its fit (without it) gave no usable calibration
  std::string failure;         // why, in a few words: "ran out of iterations", "left parameters undetermined", …
  double rms_px = NAN;         // held-out prediction error, image units
  double median_tip = NAN;     // held-out tip error, length units
  bool generalises = false;    // rms_px ≤ generalise_ratio·fit_sigma
  // The tip's uncertainty at this group's configurations by the fit without
  // it, with its weakest direction there: why a group is not predicted, when
  // the others leave a direction loose that it needs.
  TipUncertainty tip_without;
  // The mean of its held-out residuals (u_left v_left u_right v_right,
  // image units) and the share of their squares it makes: near 1 the
  // group is off as a whole (the cameras or the robot moved between
  // groups, or it lies where the model lacks something), near 0 its error
  // varies within it.
  Eigen::Vector4d mean_residual = Eigen::Vector4d::Zero();
  double offset_share = NAN;
  // Fixed cameras, a group off as a whole (offset_share ≥ 0.5): the fit
  // without it held and only the two cameras' poses refitted to its samples
  // (Relocalise). Its image RMS then (NaN when not tried: too few samples,
  // or the fit failed), and how far each camera's centre moved from where
  // the others put it (left, right; length units). Near σ̂, what differs
  // between the group and the others is where the cameras stood against the
  // robot's base (or a displacement of the arm that looks so there).
  // Judged against sigma_without, the σ̂ of the fit without the group.
  double relocalised_rms = NAN;
  double camera_moved[2] = {NAN, NAN};
  double sigma_without = NAN;  // the σ̂ of the fit without it, which relocalised_rms is judged against
  double relocalised_tip = NAN;  // the held-out tip error (median) with the cameras so placed
};

struct ValidationResult {
  bool ran = false;
  std::string group_by;        // empty: k-fold
  std::vector<GroupScore> groups;  // leave-one-group-out: one per group, in order of first appearance
  int folds = 0;
  int failed_folds = 0;        // folds whose calibration did not converge (their samples are not scored)
  // Why each of those did not: "fold 2: <what stopped it>", naming a weakly
  // determined direction when that is what stopped it.
  std::vector<std::string> fold_failures;
  bool error_within = false;   // rms_px ≤ generalise_ratio·fit_sigma (every scored group's too)
  std::vector<HeldOut> held_out;
  double rms_px = NAN;         // sqrt(mean of squared coordinates), held out (model::ImageUnit)
  double median_tip = NAN, p95_tip = NAN;  // length units
  double fit_sigma = NAN;      // image-space σ̂ of the full calibration, for comparison
  bool generalises = false;    // error_within and no fold failed
  std::string message;
};

// `full` is the calibration on all samples: each fold starts from it (the
// fold's own minimum is then found in a few steps). With `groups` (one label
// per sample, validation.group_by's column) each group is a fold and the
// result scores every group, and the message names the weak direction that
// leaves the worst group unpredicted, if there is one (lengths in
// `length_unit`, the config's unit).
ValidationResult CrossValidate(const CalibrationResult& full, const std::vector<model::Sample>& samples,
                               const CalibrationOptions& options, const ValidationOptions& validation,
                               const std::vector<std::string>* groups = nullptr, const std::string& length_unit = "m");

// The point closest, in reprojection error, to both measured image points
// (Gauss–Newton from `start`, base coordinates); false when it does not converge.
bool Triangulate(const model::LoopModel& model, const double* params, const model::Sample& sample,
                 const Eigen::Vector3d& start, Eigen::Vector3d* point);

}  // namespace autocal::solver
