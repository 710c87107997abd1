// The covariance of a calibration under a robust loss, and of one whose
// samples come from moves of the arm.
//
// Under a loss the solver's normal matrix A = Σ ρ'·JᵀJ down-weights the
// large residuals and σ̂ from the cost Σρ counts them at ρ's slope, so
// σ̂²A⁻¹ is too small once the residuals outgrow the loss's scale: a tracker
// whose tips are 0.08 px off under a Huber loss at 0.03 px reported stds of
// half the estimates' own spread. CovarianceUnderLoss gives the M-estimator's
// (Huber, Robust Statistics, 1981, §7.6): with ψ_g = ρ'(‖r_g‖²)·r_g, each
// residual group's pull,
//
//   σ_ψ² = K² · [Σ_g ‖ψ_g‖² / (M + p − n)] / ψ̄'²,   ψ̄' = Σ_g tr(∂ψ_g/∂r_g) / M,
//   K = 1 + (n/M)·var(ψ')/ψ̄'²,   covariance σ_ψ²·(JᵀJ + σ_ψ²·W)⁻¹,
//
// M the data rows, p the prior's, n the free parameters, ψ' a row's slope
// (its group's trace over its size), JᵀJ unweighted and W the prior's
// information. K corrects for the parameters fitted, which pull the
// residuals inside the loss's scale. Without a loss σ_ψ is σ̂ and this is σ̂²A⁻¹;
// with the residuals inside the scale it changes nothing.
//
// A move's tracking error is neither independent from frame to frame nor one
// offset: it drifts along the move on top of an offset of the whole move, and
// a frame near a settled tip shares that tip's error. Counted as independent,
// such samples claim stds too small. WidenForMoves measures by how much with
// the delete-one-cluster jackknife, each settled sample a cluster with the
// halves of the moves nearest it (a move with no settled sample to join is a
// cluster of its own):
//
//   (G − 1)/G · Σ_g δ_g δ_gᵀ,   δ_g = (A − B_g)⁻¹ s_g,   s_g = Σ_{i in g} J̃ᵢᵀ r̃ᵢ,
//
// A the normal matrix, B_g cluster g's share of it, J̃ᵢ and r̃ᵢ sample i's rows
// as the solver weights them: δ_g is how far one Gauss-Newton step moves the
// estimate when g is left out. The plain cluster-robust sandwich runs small
// from G clusters a few times n, since each cluster pulls the fit toward its
// own error; the jackknife does not. Its diagonal is good to about √(2/G) but
// its inverse is not, so σ̂²A⁻¹ is widened by one factor, the median over the
// parameters of the jackknife's std over σ̂²A⁻¹'s, and keeps its structure;
// never below 1, as with independent errors σ̂²A⁻¹ is right. The figures that
// chose it are in docs/ACCURACY.md, "One move, one error".
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "solver/calibration.h"

namespace autocal::solver {

// Replaces out->covariance with the one above (times move_widening², so
// after WidenForMoves) and out->sigma with σ_ψ, the scale its std are in;
// unchanged without a loss or when a sample cannot be evaluated at x.
void CovarianceUnderLoss(const CalibrationProblem& problem, const Eigen::VectorXd& x, const CalibrationOptions& options,
                         CalibrationResult* out);

// Widens out->covariance for the moves among `samples` and sets out->moves
// and out->move_widening; unchanged without moves, or when the fit has no
// σ̂ or covariance. `x` is the estimate's free values.
void WidenForMoves(const CalibrationProblem& problem, const Eigen::VectorXd& x, const std::vector<model::Sample>& samples,
                   const CalibrationOptions& options, CalibrationResult* out);

}  // namespace autocal::solver
