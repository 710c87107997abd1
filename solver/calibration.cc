#include "solver/calibration.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "model/camera.h"
#include "model/check.h"

namespace autocal::solver {

CalibrationProblem::CalibrationProblem(const model::LoopModel& model,
                                       const model::ParameterTable& table,
                                       const std::vector<model::Sample>& samples,
                                       model::ResidualKind kind)
    : model_(model), full_(table.Values()), free_(table.FreeIndices()),
      column_of_(table.size(), -1), samples_(samples), kind_(kind) {
  AUTOCAL_CHECK(table.size() == model.table().size(), "table and model disagree");
  for (int c = 0; c < static_cast<int>(free_.size()); ++c) column_of_[free_[c]] = c;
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
  if (!(collapse_ratio > 0 && collapse_ratio < 1)) {
    if (error) *error = "collapse_ratio must lie in (0, 1)";
    return false;
  }
  return solver.IsValid(error);
}

bool Covariance(const Eigen::MatrixXd& jtj, double sigma2, Eigen::MatrixXd* covariance) {
  const int n = static_cast<int>(jtj.rows());
  const Eigen::VectorXd scale = jtj.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = scale.asDiagonal() * jtj * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd ev = eig.eigenvalues();
  // Scaled JᵀJ has unit diagonal, so its largest eigenvalue is between 1 and n;
  // an eigenvalue below n·ε of that is zero within rounding.
  if (eig.info() != Eigen::Success || !(ev.minCoeff() > ev.maxCoeff() * n * 1e-15)) {
    covariance->setConstant(n, n, std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  const Eigen::MatrixXd inv =
      eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  *covariance = sigma2 * (scale.asDiagonal() * inv * scale.asDiagonal());
  return true;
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
      if (p.name == "left.f" || p.name == "right.f") focal_cols.push_back(static_cast<int>(c));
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

}  // namespace

CalibrationResult Calibrate(const model::Rig& start, const std::vector<model::Sample>& samples,
                            const CalibrationOptions& options) {
  CalibrationResult out;
  out.rig = start;
  out.residual = options.residual;
  out.free = start.params.FreeIndices();
  out.std_dev.setConstant(start.params.size(), std::numeric_limits<double>::quiet_NaN());
  std::string error;
  if (!options.IsValid(&error)) {
    out.message = "Invalid solver settings: " + error + ".";
    return out;
  }
  const std::vector<std::string> forbidden = model::ForbiddenFree(start);
  if (!forbidden.empty()) {
    out.message = forbidden.front() +
                  " is redundant in this rig and must be fixed (DESIGN.md §3); remove it from the free set.";
    return out;
  }
  if (options.residual == model::ResidualKind::kTask) {
    const double* v = nullptr;
    Eigen::VectorXd values = start.params.Values();
    v = values.data();
    const int lk = start.params.CameraIndex("left", model::kF);
    const int rk = start.params.CameraIndex("right", model::kF);
    bool distortion_free = false;
    for (int k = model::kK1; k <= model::kK3; ++k)
      distortion_free = distortion_free || start.params[lk + k].free || start.params[rk + k].free;
    if (model::HasDistortion(v + lk) || model::HasDistortion(v + rk) || distortion_free) {
      out.message = "The task-space residual uses undistorted lines of sight (eq. 9) and cannot "
                    "model lens distortion; use residual: image, or undistort the samples and "
                    "set k1 k2 p1 p2 k3 to 0.";
      return out;
    }
  }

  const model::LoopModel model(start.layout);
  CalibrationProblem problem(model, start.params, samples, options.residual);
  out.num_residuals = problem.NumBlocks() * problem.BlockSize();
  const Eigen::VectorXd x0 = problem.FreeValues();

  std::string reason;
  const int bad = problem.FirstInvalidSample(x0, &reason);
  if (bad >= 0) {
    std::ostringstream msg;
    msg << "The start values cannot be evaluated at sample " << bad + 1 << ": " << reason
        << "; correct the nominal rig (camera orientation or offsets).";
    out.status = Status::kNumericalFailure;
    out.message = msg.str();
    return out;
  }

  // Guard against the trivial zero of the task-space error (DESIGN.md §4).
  CollapseProbe probe(start.params, out.free);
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

  Summary summary = Solve(problem, x0, options.solver, guard);
  out.status = summary.status;
  out.message = summary.status == Status::kDegenerate && !collapse.empty() ? collapse
                                                                           : summary.message;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = summary.iterations;
  out.cost_history = summary.cost_history;
  out.rig.params.SetValues(problem.FullValues(summary.x));
  if (summary.status == Status::kInvalidInput) return out;

  const int N = out.num_residuals, n = problem.NumParameters();
  out.rms = std::sqrt(2.0 * summary.final_cost / N);
  out.sigma = N > n ? std::sqrt(2.0 * summary.final_cost / (N - n))
                    : std::numeric_limits<double>::quiet_NaN();
  if (summary.normal_matrix.rows() == n) {
    Covariance(summary.normal_matrix, out.sigma * out.sigma, &out.covariance);
    for (int c = 0; c < n; ++c) out.std_dev[out.free[c]] = std::sqrt(out.covariance(c, c));
  }
  return out;
}

}  // namespace autocal::solver
