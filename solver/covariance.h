// The covariance of a calibration whose samples come from moves of the arm.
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

// Widens out->covariance for the moves among `samples` and sets out->moves
// and out->move_widening; unchanged without moves, or when the fit has no
// σ̂ or covariance. `x` is the estimate's free values.
void WidenForMoves(const CalibrationProblem& problem, const Eigen::VectorXd& x, const std::vector<model::Sample>& samples,
                   const CalibrationOptions& options, CalibrationResult* out);

}  // namespace autocal::solver
