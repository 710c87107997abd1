// Options of the Levenberg–Marquardt solver (paper eqs. 18–19). Defaults are
// chosen for noise-free as well as noisy calibration data: tolerances tight
// enough to reach the Section 5 example's 1e-8 parameter error, iteration limit
// generous enough for starts 10 % off.
#pragma once

#include <string>

namespace autocal::solver {

// A robust loss ρ(s) on the squared norm s of each residual group (one camera's
// observation in the image-space residual), with its scale in residual units
// (pixels): Huber ρ = s for √s ≤ b, 2b√s − b² beyond; Cauchy ρ = b²·log(1 + s/b²).
// Applied by iteratively reweighted least squares: rows scaled by √ρ'(s).
enum class LossKind { kNone, kHuber, kCauchy };
const char* LossKindName(LossKind k);  // "none", "huber", "cauchy"

struct Loss {
  LossKind kind = LossKind::kNone;
  double scale = 1.0;  // b, in residual units
  // ρ(s) and ρ'(s) for a squared norm s.
  void Evaluate(double s, double* rho, double* drho) const;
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

}  // namespace autocal::solver
