#include "solver/calibration.h"

#include "base/numbers.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "model/camera.h"
#include "base/check.h"
#include "solver/covariance.h"
#include "solver/identifiability.h"
#include "solver/tip_uncertainty.h"

namespace autocal::solver {

CalibrationProblem::CalibrationProblem(const model::LoopModel& model,
                                       const model::ParameterTable& table,
                                       const std::vector<model::Sample>& samples,
                                       model::ResidualKind kind)
    : model_(model), full_(table.Values()), free_(table.FreeIndices()),
      column_of_(table.size(), -1), samples_(samples), kind_(kind) {
  AUTOCAL_CHECK(table.size() == model.table().size(), "table and model disagree");
  std::vector<double> mean, sigma;
  for (int c = 0; c < static_cast<int>(free_.size()); ++c) {
    column_of_[free_[c]] = c;
    if (!table[free_[c]].HasPrior()) continue;
    prior_.columns.push_back(c);
    mean.push_back(table[free_[c]].prior_mean);
    sigma.push_back(table[free_[c]].prior_sigma);
  }
  prior_.mean = Eigen::Map<const Eigen::VectorXd>(mean.data(), static_cast<Eigen::Index>(mean.size()));
  prior_.sigma = Eigen::Map<const Eigen::VectorXd>(sigma.data(), static_cast<Eigen::Index>(sigma.size()));
}

Eigen::VectorXd CalibrationProblem::FreeValues() const {
  Eigen::VectorXd x(free_.size());
  for (size_t c = 0; c < free_.size(); ++c) x[c] = full_[free_[c]];
  return x;
}

Eigen::VectorXd CalibrationProblem::FullValues(const Eigen::VectorXd& x) const {
  Eigen::VectorXd full = full_;
  for (size_t c = 0; c < free_.size(); ++c) full[free_[c]] = x[c];
  return full;
}

bool CalibrationProblem::EvaluateBlock(int block, const Eigen::VectorXd& x, double* residual,
                                       double* jacobian) const {
  thread_local Eigen::VectorXd full;
  full = full_;
  for (size_t c = 0; c < free_.size(); ++c) full[free_[c]] = x[c];
  return model_.Evaluate(kind_, full.data(), samples_[block], residual, jacobian,
                         column_of_.data(), NumParameters()) == model::EvalStatus::kOk;
}

std::vector<int> CalibrationProblem::ResidualGroups() const {
  if (kind_ == model::ResidualKind::kTask) return {3};
  return {model_.layout().left.dimensions, model_.layout().right.dimensions};
}

int CalibrationProblem::FirstInvalidSample(const Eigen::VectorXd& x, std::string* reason) const {
  const Eigen::VectorXd full = FullValues(x);
  Eigen::VectorXd r(BlockSize());
  for (int i = 0; i < NumBlocks(); ++i) {
    const model::EvalStatus st = model_.Evaluate(kind_, full.data(), samples_[i], r.data());
    if (st != model::EvalStatus::kOk || !r.allFinite()) {
      if (reason) *reason = st != model::EvalStatus::kOk ? model::EvalStatusMessage(st)
                                                         : "the residual is not finite";
      return i;
    }
  }
  return -1;
}

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(collapse_ratio > 0 && collapse_ratio < 1)) return fail("collapse_ratio must lie in (0, 1)");
  if (!(outlier_threshold > 0)) return fail("outlier_threshold must be > 0");
  if (max_rejection_rounds < 1) return fail("max_rejection_rounds must be at least 1");
  if (!(correlation_threshold > 0 && correlation_threshold < 1))
    return fail("correlation_threshold must lie in (0, 1)");
  if (!(weak_tip_ratio >= 1 && std::isfinite(weak_tip_ratio)))
    return fail("weak_tip_ratio must be at least 1 (a finite number)");
  return solver.IsValid(error);
}


namespace {

// The quantities the task-space collapse drives: the norm of the free lengths
// (→ 0) and the largest free focal length (→ ∞).
struct CollapseProbe {
  std::vector<int> length_cols, focal_cols;
  double length0 = 0, focal0 = 0;

  CollapseProbe(const model::ParameterTable& t, const std::vector<int>& free) {
    for (size_t c = 0; c < free.size(); ++c) {
      const model::Parameter& p = t[free[c]];
      if (p.is_length) length_cols.push_back(static_cast<int>(c));
      if (free[c] == t.CameraIndex("left", model::kF) || free[c] == t.CameraIndex("right", model::kF))
        focal_cols.push_back(static_cast<int>(c));
    }
  }
  double Lengths(const Eigen::VectorXd& x) const {
    double s = 0;
    for (int c : length_cols) s += x[c] * x[c];
    return std::sqrt(s);
  }
  double Focal(const Eigen::VectorXd& x) const {
    double f = 0;
    for (int c : focal_cols) f = std::max(f, std::abs(x[c]));
    return f;
  }
};

// One solve of `samples` from `start`, filling the solve-related fields.
void SolveOnce(const model::Rig& start, const std::vector<model::Sample>& samples,
               const CalibrationOptions& options, CalibrationResult* out) {
  const model::LoopModel model(start.layout);
  CalibrationProblem problem(model, start.params, samples, options.residual);
  out->num_residuals = problem.NumBlocks() * problem.BlockSize();
  const Eigen::VectorXd x0 = problem.FreeValues();

  std::string reason;
  const int bad = problem.FirstInvalidSample(x0, &reason);
  if (bad >= 0) {
    std::ostringstream msg;
    msg << "The start values cannot be evaluated at sample " << bad + 1 << ": " << reason
        << "; correct the nominal rig (camera orientation or offsets).";
    out->status = Status::kNumericalFailure;
    out->message = msg.str();
    return;
  }

  // Guard against the trivial zero of the task-space error (docs/ARCHITECTURE.md §6).
  CollapseProbe probe(start.params, out->free);
  probe.length0 = probe.Lengths(x0);
  probe.focal0 = probe.Focal(x0);
  std::string collapse;
  IterationCallback guard;
  if (options.residual == model::ResidualKind::kTask) {
    guard = [&](const IterationInfo& info) {
      const double lengths = probe.Lengths(*info.x), focal = probe.Focal(*info.x);
      const bool shrunk = probe.length0 > 0 && lengths < options.collapse_ratio * probe.length0;
      const bool grown = probe.focal0 > 0 && focal > probe.focal0 / options.collapse_ratio;
      if (!shrunk && !grown) return true;
      std::ostringstream msg;
      msg << "The task-space loop error collapsed toward its trivial zero (after " << info.iteration
          << " iterations the free lengths are at " << 100.0 * lengths / probe.length0
          << " % of their start and the focal length at " << focal / probe.focal0
          << "x), which fits any data; use residual: image, or start closer to the truth.";
      collapse = msg.str();
      return false;
    };
  }

  const int N = out->num_residuals, n = problem.NumParameters(), p = problem.Prior()->size();
  // σ̂ of a cost over the data's rows and the prior's (pseudo-observations).
  auto sigma_of = [&](double cost) {
    return N + p > n ? std::sqrt(2.0 * cost / (N + p - n)) : std::numeric_limits<double>::quiet_NaN();
  };
  // The prior's rows are in units of the data's σ̂, which the solve finds:
  // from the start's RMS, the MAP solve is repeated, warm, at the σ̂ it
  // gives until that settles (to 1 %, a few rounds).
  if (p > 0) {
    double cost = 0;
    problem.SetPriorScale(0);
    problem.SetPriorScale(EvaluateCost(problem, x0, options.solver, &cost) && cost > 0 ? std::sqrt(2 * cost / N) : 1);
  }
  Summary summary;
  std::string message;  // the last round's that took a step: a last round may only confirm it
  for (int round = 0;; ++round) {
    summary = Solve(problem, round == 0 ? x0 : summary.x, options.solver, guard);
    if (round == 0 || summary.iterations > 0 || !summary.IsSolutionUsable()) message = summary.message;
    if (out->cost_history.empty()) out->initial_cost = summary.initial_cost;  // first round
    out->iterations += summary.iterations;
    out->accepted_steps += summary.accepted_steps;
    out->cost_history.insert(out->cost_history.end(), summary.cost_history.begin(), summary.cost_history.end());
    const double sigma = sigma_of(summary.final_cost), scale = problem.Prior()->scale;
    if (p == 0 || round == 5 || !summary.IsSolutionUsable() || !(sigma > 0) || std::abs(sigma / scale - 1) < 0.01)
      break;
    problem.SetPriorScale(sigma);
  }
  out->status = summary.status;
  out->message = summary.status == Status::kDegenerate && !collapse.empty() ? collapse : message;
  out->final_cost = summary.final_cost;
  out->rig.params.SetValues(problem.FullValues(summary.x));
  if (summary.status == Status::kInvalidInput) return;

  // The RMS is of the residuals themselves; with a robust loss the cost is
  // ρ's, and σ̂ (which scales the covariance) comes from it.
  double plain_cost = summary.final_cost;
  if (options.solver.loss.kind != LossKind::kNone) {
    Options plain = options.solver;
    plain.loss.kind = LossKind::kNone;
    if (!EvaluateCost(problem, summary.x, plain, &plain_cost)) plain_cost = std::numeric_limits<double>::quiet_NaN();
  }
  out->rms = std::sqrt(2.0 * (plain_cost - problem.Prior()->Cost(summary.x)) / N);
  out->sigma = sigma_of(summary.final_cost);
  out->prior_scale = p > 0 ? problem.Prior()->scale : 0;
  out->std_dev.setConstant(start.params.size(), std::numeric_limits<double>::quiet_NaN());
  out->covariance.resize(0, 0);
  out->normal_matrix = summary.normal_matrix;
  out->moves = 0, out->move_widening = 1;
  if (summary.normal_matrix.rows() == n) {
    Covariance(summary.normal_matrix, out->sigma * out->sigma, &out->covariance);
    WidenForMoves(problem, summary.x, samples, options, out);
    CovarianceUnderLoss(problem, summary.x, options, out);
    for (int c = 0; c < n; ++c) out->std_dev[out->free[c]] = std::sqrt(out->covariance(c, c));
  }
}

// Residual norms of every sample at the rig's values (infinite where invalid).
std::vector<double> ResidualNorms(const model::Rig& rig, const std::vector<model::Sample>& samples,
                                  model::ResidualKind kind, std::vector<Eigen::VectorXd>* rows) {
  const model::LoopModel model(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  std::vector<double> norms(samples.size());
  if (rows) rows->resize(samples.size());
  Eigen::VectorXd r(model.ResidualSize(kind));
  for (size_t i = 0; i < samples.size(); ++i) {
    const bool ok = model.Evaluate(kind, v.data(), samples[i], r.data()) == model::EvalStatus::kOk;
    norms[i] = ok ? r.norm() : std::numeric_limits<double>::infinity();
    if (rows) (*rows)[i] = r;
  }
  return norms;
}

void Diagnose(const std::vector<model::Sample>& samples, const CalibrationOptions& options,
              CalibrationResult* out) {
  const int n = static_cast<int>(out->free.size());
  if (out->covariance.rows() != n || !out->covariance.allFinite()) return;
  out->priors = PriorHolds(out->rig.params, out->free, out->covariance);
  const Eigen::VectorXd sd = out->covariance.diagonal().cwiseSqrt();
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double rho = out->covariance(a, b) / (sd[a] * sd[b]);
      if (std::abs(rho) > options.correlation_threshold)
        out->correlations.push_back(
            {out->rig.params[out->free[a]].name, out->rig.params[out->free[b]].name, rho});
    }
  std::sort(out->correlations.begin(), out->correlations.end(),
            [](const Correlation& x, const Correlation& y) { return std::abs(x.rho) > std::abs(y.rho); });

  // The weakest direction's remedy is tried with image rows, so only for an
  // image-space fit.
  const double sigma = out->residual == model::ResidualKind::kImage ? out->sigma : 0.0;
  out->tip_uncertainty =
      TipUncertaintyOf(out->rig, out->free, out->covariance, samples, 4096, sigma, options.weak_tip_ratio);
}

}  // namespace

namespace {

// Why the samples cannot calibrate this start as asked, or empty.
std::string Refusal(const model::Rig& start, const std::vector<model::Sample>& samples,
                    const CalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return "Invalid solver settings: " + error + ".";
  const std::vector<std::string> forbidden = model::ForbiddenFree(start);
  if (!forbidden.empty())
    return forbidden.front() +
           " is redundant in this rig and must be fixed (docs/ARCHITECTURE.md §3); remove it from the free set.";
  if (options.residual == model::ResidualKind::kTask) {
    // A pinhole's lines of sight there are eq. (9)'s, without distortion
    // (the other models' are their inverses).
    for (const char* camera : {"left", "right"}) {
      if (start.layout.CameraOf(camera).model != model::CameraModel::kPinholeOpenCv) continue;
      bool distorted = false;
      for (const std::string& name : model::LensParameterNames(start.layout, camera)) {
        const model::Parameter& p = start.params[start.params.Find(name)];
        distorted = distorted || p.free || p.value != 0;
      }
      if (distorted)
        return "The task-space residual uses the pinhole's undistorted lines of sight (eq. 9) and cannot model its "
               "lens distortion; use residual: image, or undistort the samples and set k1 k2 p1 p2 k3 to 0.";
    }
  }

  // With no more residuals than parameters the fit has no redundancy: no
  // σ̂, no covariance, nothing to tell a good fit from a bad one.
  const int per_sample = model::LoopModel(start.layout).ResidualSize(options.residual);
  const long residuals = static_cast<long>(samples.size()) * per_sample;
  const size_t free = start.params.FreeIndices().size();
  if (residuals <= static_cast<long>(free)) {
    std::ostringstream msg;
    msg << "There are " << residuals << " residuals (" << samples.size() << " samples) for " << free
        << " free parameters; a calibration needs more residuals than free parameters: add configurations or "
           "fix parameters.";
    return msg.str();
  }
  return "";
}

// The outlier rounds (options.reject_outliers): samples whose residual lies
// beyond the median by outlier_threshold robust stds are left out and the
// solve repeated, warm, until the set no longer changes. The samples kept.
std::vector<int> RejectOutliers(const std::vector<model::Sample>& samples, const CalibrationOptions& options,
                                CalibrationResult* out) {
  std::vector<int> kept(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) kept[i] = static_cast<int>(i);
  if (!options.reject_outliers || !out->IsSolutionUsable()) return kept;
  std::vector<bool> rejected(samples.size(), false);
  for (int round = 1; round <= options.max_rejection_rounds; ++round) {
    const std::vector<double> norms = ResidualNorms(out->rig, samples, options.residual, nullptr);
    std::vector<double> kept_norms;
    for (int i : kept) kept_norms.push_back(norms[i]);
    const double med = Median(kept_norms);
    for (double& e : kept_norms) e = std::abs(e - med);
    const double limit = med + options.outlier_threshold * 1.4826 * Median(kept_norms);
    std::vector<bool> now(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) now[i] = norms[i] > limit;
    if (now == rejected) break;
    rejected = now;
    kept.clear();
    std::vector<model::Sample> subset;
    for (size_t i = 0; i < samples.size(); ++i)
      if (!rejected[i]) {
        kept.push_back(static_cast<int>(i));
        subset.push_back(samples[i]);
      }
    out->rejection_rounds = round;
    model::Rig warm = out->rig;  // continue from the current estimate
    SolveOnce(warm, subset, options, out);
    if (!out->IsSolutionUsable()) break;
  }
  std::vector<Eigen::VectorXd> rows;
  const std::vector<double> norms = ResidualNorms(out->rig, samples, options.residual, &rows);
  for (size_t i = 0; i < samples.size(); ++i)
    if (rejected[i]) out->rejected.push_back({static_cast<int>(i), norms[i], rows[i]});
  return kept;
}

// Converged is not enough: without a covariance the estimate is one point
// of a family that fits equally well (paper §4); the status says so and the
// message names the family's directions.
void MarkUnidentifiable(CalibrationResult* out) {
  const int n = static_cast<int>(out->free.size());
  // Nor is running out of iterations on a rank-deficient problem: that is the
  // same family, and its directions are the answer.
  if ((out->IsSolutionUsable() || out->status == Status::kMaxIterations) &&
      (out->covariance.rows() != n || !out->covariance.allFinite())) {
    const bool ran_out = out->status == Status::kMaxIterations;
    out->status = Status::kUnidentifiable;
    std::ostringstream msg;
    msg << (ran_out ? "The solve ran out of iterations" : "The solve converged")
        << ", but the free parameters are not all determined by these samples (the normal matrix is rank-deficient "
           "at the estimate).";
    if (out->normal_matrix.rows() == n) {
      Eigen::VectorXd x(n);
      for (int c = 0; c < n; ++c) x[c] = out->rig.params[out->free[c]].value;
      // The covariance fails below n·1e-15 of the largest scaled eigenvalue:
      // name the directions that lie there (at least the weakest one).
      const double threshold = std::sqrt(n * 1e-15) * 2;
      std::vector<Direction> null = NullDirectionsOfNormalMatrix(out->normal_matrix, out->rig.params, out->free, x, 1.0);
      size_t keep = 1;
      while (keep < null.size() && null[keep].relative_singular_value <= threshold) ++keep;
      null.resize(std::min(keep, null.size()));
      msg << ExplainNull(null);
    }
    out->message = msg.str();
  }
}

}  // namespace

CalibrationResult Calibrate(const model::Rig& start, const std::vector<model::Sample>& samples,
                            const CalibrationOptions& options) {
  CalibrationResult out;
  out.rig = start;
  out.residual = options.residual;
  out.loss = options.solver.loss.kind;
  out.loss_scale = options.solver.loss.scale;
  out.correlation_threshold = options.correlation_threshold;
  out.free = start.params.FreeIndices();
  out.std_dev.setConstant(start.params.size(), std::numeric_limits<double>::quiet_NaN());
  out.message = Refusal(start, samples, options);
  if (!out.message.empty()) return out;
  SolveOnce(start, samples, options, &out);
  std::vector<model::Sample> used;
  for (int i : RejectOutliers(samples, options, &out)) used.push_back(samples[i]);
  if (out.status != Status::kInvalidInput)
    ImageFigures(out.rig, used, static_cast<int>(out.free.size()), &out.num_image_residuals, &out.image_rms,
                 &out.image_sigma);
  MarkUnidentifiable(&out);
  if (out.IsSolutionUsable()) Diagnose(used, options, &out);
  return out;
}

std::string FitFigures(const CalibrationResult& r, const std::string& unit) {
  const std::string px = model::ImageUnit(r.rig.layout);
  std::ostringstream out;
  if (r.residual == model::ResidualKind::kTask)
    out << "task-space RMS " << FormatNumber(r.rms, 4) << " " << unit << " (the residual solved); in image space ";
  if (std::isfinite(r.image_rms))
    out << "RMS " << FormatNumber(r.image_rms, 4) << " " << px << ", σ̂ " << FormatNumber(r.image_sigma, 4) << " " << px;
  else
    out << "no RMS (the estimate puts a tip behind a camera or on parallel lines of sight)";
  // With a robust loss the covariance is scaled by the M-estimator's σ_ψ
  // (solver/covariance.h), not the plain σ̂.
  if (r.loss != LossKind::kNone && std::isfinite(r.sigma) && r.residual == model::ResidualKind::kImage)
    out << " (the std are scaled by " << FormatNumber(r.sigma, 4) << " " << px << ", the spread the "
        << LossKindNames()(r.loss) << " loss at " << FormatNumber(r.loss_scale, 4) << " " << px
        << " sees: its residuals' pull over their slope)";
  out << ", " << r.num_image_residuals << " image residuals, " << r.free.size() << " free parameters, "
      << r.iterations << " iterations (" << r.accepted_steps << " steps accepted";
  if (r.prior_scale > 0) {
    int priors = 0;
    for (int i : r.free) priors += r.rig.params[i].HasPrior();
    out << "; " << priors << " priors: with their rows σ̂ is " << FormatNumber(r.prior_scale, 4);
    if (r.loss == LossKind::kNone) out << ", which scales the std";
  }
  if (r.rejection_rounds > 0) out << ", over " << r.rejection_rounds + 1 << " solves";
  out << ")";
  if (r.moves > 0 && r.move_widening > 1)
    out << "; the std widened " << FormatNumber(r.move_widening, 3) << "x for the errors the frames of each of " << r.moves
        << " moves share (delete-one-cluster jackknife, a cluster a settled sample with the halves of the moves at "
           "it; median over the parameters)";
  else if (r.moves > 0)
    out << "; the frames of each of " << r.moves
        << " moves share no error that widens the std (delete-one-cluster jackknife, a cluster a settled sample "
           "with the halves of the moves at it; median over the parameters)";
  return out.str();
}

std::string BriefReport(const CalibrationResult& r, const std::string& unit) {
  std::ostringstream out;
  out << "status: " << StatusNames()(r.status) << " — " << r.message << "\n"
      << "fit: " << FitFigures(r, unit) << "\n";
  if (!r.rejected.empty()) {
    out << "rejected " << r.rejected.size() << " outlier sample(s) in " << r.rejection_rounds << " round(s):";
    for (size_t i = 0; i < r.rejected.size() && i < 10; ++i)
      out << " #" << r.rejected[i].sample + 1 << " (" << FormatNumber(r.rejected[i].residual_norm, 3) << ")";
    if (r.rejected.size() > 10) out << " … (all in the result file)";
    out << "\n";
  }
  if (!r.correlations.empty()) {
    out << "strongly correlated (|ρ| > " << FormatNumber(r.correlation_threshold, 3) << "): ";
    for (size_t i = 0; i < r.correlations.size() && i < 8; ++i)
      out << (i ? ", " : "") << r.correlations[i].a << "~" << r.correlations[i].b << " "
          << FormatNumber(r.correlations[i].rho, 3);
    if (r.correlations.size() > 8) out << ", … " << r.correlations.size() << " pairs in all";
    out << "\n";
  }
  if (r.tip_uncertainty.valid) {
    out << "predicted tip uncertainty (1σ, base frame) over the sampled configurations, at this fit's noise: median "
        << TipLength(r.tip_uncertainty.median, unit) << ", 95 % " << TipLength(r.tip_uncertainty.p95, unit) << ", max "
        << TipLength(r.tip_uncertainty.max, unit) << "\n";
  }
  if (const std::string weak = WeakTipSentence(r.tip_uncertainty, unit); !weak.empty())
    out << "weak direction: " << weak << "\n";
  if (const std::string priors = PriorSentence(r.priors, r.rig.layout, unit); !priors.empty())
    out << "priors: " << priors << "\n";
  return out.str();
}

void ImageFigures(const model::Rig& rig, const std::vector<model::Sample>& samples, int free, int* count,
                  double* rms, double* sigma) {
  const model::LoopModel model(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  Eigen::VectorXd r(model.ResidualSize(model::ResidualKind::kImage));
  double sum = 0;
  bool ok = true;
  for (const model::Sample& s : samples) {
    ok = ok && model.Evaluate(model::ResidualKind::kImage, v.data(), s, r.data()) == model::EvalStatus::kOk;
    sum += r.squaredNorm();
  }
  *count = static_cast<int>(samples.size()) * static_cast<int>(r.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  *rms = ok && *count > 0 ? std::sqrt(sum / *count) : nan;
  *sigma = ok && *count > free ? std::sqrt(sum / (*count - free)) : nan;
}

}  // namespace autocal::solver
