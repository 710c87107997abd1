// Options of the Levenberg–Marquardt solver (paper eqs. 18–19). Defaults are
// chosen for noise-free as well as noisy calibration data: tolerances tight
// enough to reach the Section 5 example's 1e-8 parameter error, iteration limit
// generous enough for starts 10 % off.
#pragma once

#include <string>

#include "base/names.h"
#include "base/options.h"
#include "model/loop.h"

namespace autocal::solver {

// A robust loss ρ(s) on the squared norm s of each residual group (one camera's
// observation in the image-space residual), with its scale in residual units
// (pixels): Huber ρ = s for √s ≤ b, 2b√s − b² beyond; Cauchy ρ = b²·log(1 + s/b²).
// Applied by iteratively reweighted least squares: rows scaled by √ρ'(s).
enum class LossKind { kNone, kHuber, kCauchy };
const Names<LossKind>& LossKindNames();  // "none", "huber", "cauchy"

struct Loss {
  LossKind kind = LossKind::kNone;
  double scale = 1.0;  // b, in residual units
  // ρ(s) and ρ'(s) for a squared norm s.
  void Evaluate(double s, double* rho, double* drho) const;
  // ρ''(s): how fast a group's weight falls as it grows (0 without a loss).
  double Curvature(double s) const;
};

struct Options {
  int max_iterations = 200;             // LM steps tried, accepted or not
  double function_tolerance = 1e-14;    // stop when |Δcost| ≤ tol·cost on an accepted step
  double gradient_tolerance = 1e-10;    // stop when r is within this angle (rad) of ⊥ every column
  double parameter_tolerance = 1e-12;   // stop when ‖δ‖ ≤ tol·(‖x‖ + tol)
  double initial_damping = 1e-4;        // λ at the first step (relative to diag(JᵀJ))
  double max_damping = 1e32;            // λ above this: no step can reduce the cost
  double min_relative_decrease = 1e-3;  // accept a step when actual/predicted ≥ this
  double min_diagonal = 1e-12;          // lower clamp of the column scaling diag(JᵀJ)
  int num_threads = 2;                  // for the normal equations; used when m is large
  int min_blocks_per_thread = 2048;     // below this, one thread (spawning costs more)
  Loss loss;                            // none: plain least squares

  // Returns true when valid; otherwise writes one sentence naming the option.
  bool IsValid(std::string* error) const;
};


// The `solver:` section of a config: the residual, the LM solver and its
// robust loss, outlier rejection, the start.
struct CalibrationOptions {
  model::ResidualKind residual = model::ResidualKind::kImage;  // image space: no collapse
  Options solver;
  // Task-space collapse guard: stop when the free lengths shrink below this
  // fraction of their start (as a norm) or a free focal length grows beyond its
  // start divided by it.
  double collapse_ratio = 0.2;
  // Iterative outlier rejection: after a solve, samples whose residual norm
  // exceeds median + threshold·1.4826·MAD (over the kept samples) are dropped
  // and the solve repeated, warm, until the rejected set no longer changes.
  bool reject_outliers = false;
  double outlier_threshold = 4.0;   // in robust standard deviations (MAD)
  int max_rejection_rounds = 5;
  double correlation_threshold = 0.9;  // |ρ| above this is reported
  double weak_tip_ratio = 10;          // the tip's worst direction is named when known this × worse than one view
  // The start, before LM (done by the app, app/initialize.h): kAuto puts each
  // camera where the data says (robust PnP of the measured pixels against the
  // nominal arm's tips), kAutoFocal also estimates its focal length; kNone
  // starts from the nominal rig as it is.
  enum class Initialize { kNone, kAuto, kAutoFocal };
  Initialize initialize = Initialize::kAuto;

  bool IsValid(std::string* error) const;
};
const Names<CalibrationOptions::Initialize>& InitializeNames();  // "auto", "auto_focal", "none"
const OptionTable<CalibrationOptions>& CalibrationOptionTable();  // solver: (but time_offset)

// The `check:` section: identifiability thresholds.
struct IdentifiabilityOptions {
  double null_threshold = 1e-9;   // relative singular value of a null direction
  double weak_threshold = 1e-6;   // relative singular value of a weak direction
  double member_threshold = 0.1;  // |component| of a unit direction to name a parameter
  // `run` (and the report) also fit every lens model to the samples and
  // say which the data supports (solver/model_choice.h); `check --models`
  // does it on its own.
  bool models = false;

  // Returns true when valid; otherwise writes one sentence naming the option.
  bool IsValid(std::string* error) const;
};
const OptionTable<IdentifiabilityOptions>& IdentifiabilityOptionTable();  // check:

// The `validation:` section: held-out configurations.
struct ValidationOptions {
  int folds = 5;            // 0 turns validation off
  unsigned seed = 1;        // which configurations go to which fold
  double generalise_ratio = 2.0;  // held-out RMS over the fit's σ̂ above this: does not generalise
  // A samples column (e.g. `recording`): leave one group out instead of
  // k-fold, with a score per group. Shuffled folds mix every workspace into
  // every fit; a group left out asks whether the model carries over to a
  // workspace (or a day, a recording) it never saw.
  std::string group_by;

  // Returns true when valid; otherwise writes one sentence naming the option.
  bool IsValid(std::string* error) const;
};
const OptionTable<ValidationOptions>& ValidationOptionTable();  // validation:

}  // namespace autocal::solver
