// Identifiability of the free parameters (paper §4): the closed loop is
// identifiable iff the Jacobian C of eq. (17) has full column rank at (or near)
// the solution. The report works before a solve (at the nominal rig, with
// samples synthesised from the configurations) and after one.
//
// C is analysed with its columns scaled to unit norm, so that lengths, angles
// and pixels are comparable; singular values below `null_threshold`·σ_max are
// null directions (rank deficiency), below `weak_threshold`·σ_max weak ones.
// Each such direction is reported as the named parameters that move together
// (the right singular vector in the column-scaled variables).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "model/loop.h"
#include "model/rig.h"
#include "solver/options.h"

namespace autocal::solver {


struct Direction {
  double relative_singular_value = 0;  // σ_i / σ_max
  bool null = false;                   // false: weak
  bool is_scale = false;               // all free lengths in proportion (paper eq. 29)
  // For a null direction: what it is ("scale", "rotation": only angles move,
  // "translation": only lengths, "parallel axes": only D-H offsets s, or
  // "mixed") and the one parameter whose fixing removes it (with several null
  // directions, each names a different one).
  std::string kind;
  std::string fix;
  // Named members with their components in the direction (unit vector in
  // scaled variables, sign normalised so the largest is positive).
  std::vector<std::pair<std::string, double>> members;
};

struct IdentifiabilityReport {
  int num_free = 0;
  int num_residuals = 0;
  int rank = 0;
  std::vector<double> singular_values;  // of the column-scaled C, descending
  double condition_number = 0;          // σ_max/σ_min of the column-scaled C (∞ if singular)
  double raw_condition_number = 0;      // the same without column scaling
  std::vector<std::string> zero_columns;  // parameters that change no residual at all
  std::vector<Direction> directions;    // null first, then weak; smallest σ first
  bool evaluated = false;               // false when the model could not be evaluated
  std::string message;                  // one paragraph for a person

  bool Identifiable() const { return evaluated && rank == num_free && zero_columns.empty(); }
};

IdentifiabilityReport AnalyzeIdentifiability(const model::Rig& rig,
                                             const std::vector<model::Sample>& samples,
                                             model::ResidualKind kind,
                                             const IdentifiabilityOptions& options = {});

// The report in a few lines, for `autocal check` and the run summary.
std::string FormatReport(const IdentifiabilityReport& report);

// Sentences, one per null direction, naming its members and the fix.
std::string ExplainNull(const std::vector<Direction>& directions);

// The null directions of an information matrix JᵀJ over the free parameters
// at x: eigenvectors of its column-scaled form whose relative singular value
// sqrt(λ/λmax) is at most `threshold`, described as in the report. For a
// calibration whose covariance cannot be formed.
std::vector<Direction> NullDirectionsOfNormalMatrix(const Eigen::MatrixXd& jtj, const model::ParameterTable& table,
                                                    const std::vector<int>& free, const Eigen::VectorXd& x,
                                                    double threshold, const IdentifiabilityOptions& options = {});

}  // namespace autocal::solver
