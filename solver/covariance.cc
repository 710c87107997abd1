// The covariance of a calibration: σ̂²(JᵀJ)⁻¹ (Covariance, calibration.h) and
// its widening for samples from moves (covariance.h).
#include "solver/covariance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "base/numbers.h"
#include "solver/lm.h"
#include "solver/prior.h"

namespace autocal::solver {

namespace {

// The diagonal scaling D that gives D·A·D a unit diagonal (A a normal
// matrix): the frame in which the covariance and the jackknife factor A.
Eigen::VectorXd UnitDiagonalScale(const Eigen::MatrixXd& a) {
  return a.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
}

}  // namespace

bool Covariance(const Eigen::MatrixXd& jtj, double sigma2, Eigen::MatrixXd* covariance) {
  const int n = static_cast<int>(jtj.rows());
  const Eigen::VectorXd scale = UnitDiagonalScale(jtj);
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

// Which cluster each sample is in (clusters by the settled sample whose
// still tip a moving frame is nearest: WidenForMoves); returns the count.
int ClustersByAnchor(const std::vector<model::Sample>& samples, std::vector<int>* cluster, int* moves) {
  struct Move {
    double first = std::numeric_limits<double>::infinity(), last = -std::numeric_limits<double>::infinity();
    size_t at_first = 0, at_last = 0;  // its samples at those times
    int anchors[2] = {-1, -1};         // the settled samples nearest in readings to its two ends
  };
  std::map<int, Move> by_move;
  std::vector<size_t> settled;
  for (size_t i = 0; i < samples.size(); ++i) {
    const model::Sample& s = samples[i];
    if (s.move < 0) {
      settled.push_back(i);
      continue;
    }
    Move& m = by_move[s.move];
    if (s.t < m.first) m.first = s.t, m.at_first = i;
    if (s.t > m.last) m.last = s.t, m.at_last = i;
  }
  *moves = static_cast<int>(by_move.size());
  auto nearest = [&](const Eigen::VectorXd& q) {
    int best = -1;
    double d = std::numeric_limits<double>::infinity();
    for (size_t j : settled)
      if (const double dj = (samples[j].readings - q).squaredNorm(); dj < d) d = dj, best = static_cast<int>(j);
    return best;
  };
  for (auto& [id, m] : by_move)
    m.anchors[0] = nearest(samples[m.at_first].readings), m.anchors[1] = nearest(samples[m.at_last].readings);
  cluster->assign(samples.size(), -1);
  int clusters = 0;
  for (size_t j : settled) (*cluster)[j] = clusters++;
  std::map<int, int> own;  // a move without a settled sample to join: a cluster of its own
  for (size_t i = 0; i < samples.size(); ++i) {
    const model::Sample& s = samples[i];
    if (s.move < 0) continue;
    const Move& m = by_move[s.move];
    const int anchor = m.anchors[s.t < 0.5 * (m.first + m.last) ? 0 : 1];
    if (anchor >= 0) {
      (*cluster)[i] = (*cluster)[anchor];
    } else {
      const auto [it, added] = own.emplace(s.move, clusters);
      clusters += added;
      (*cluster)[i] = it->second;
    }
  }
  return clusters;
}

}  // namespace

void WidenForMoves(const CalibrationProblem& problem, const Eigen::VectorXd& x, const std::vector<model::Sample>& samples,
                   const CalibrationOptions& options, CalibrationResult* out) {
  std::vector<int> cluster;
  int moves = 0;
  const int clusters = ClustersByAnchor(samples, &cluster, &moves);
  const int n = static_cast<int>(x.size()), N = static_cast<int>(samples.size());
  if (moves == 0 || clusters < 2 || N <= n || !(out->sigma > 0) || !out->covariance.allFinite()) return;
  Eigen::MatrixXd scores;
  std::vector<Eigen::MatrixXd> normals;
  if (!ClusterScores(problem, x, options.solver, cluster, clusters, &scores, &normals)) return;
  // Cluster g's term of the jackknife: how far the estimate moves when
  // g's samples are left out, one Gauss-Newton step, (A − B_g)⁻¹ s_g with
  // B_g their share of A, solved in A's diagonal scaling. A cluster that
  // alone fixes some direction (A − B_g not positive definite) keeps the
  // plain sandwich's term A⁻¹ s_g.
  const Eigen::MatrixXd& A = out->normal_matrix;
  const Eigen::MatrixXd bread = out->covariance / (out->sigma * out->sigma);  // A⁻¹
  const Eigen::VectorXd scale = UnitDiagonalScale(A);
  const Eigen::MatrixXd scaled = scale.asDiagonal() * A * scale.asDiagonal();
  Eigen::VectorXd robust = Eigen::VectorXd::Zero(n);
  for (int g = 0; g < clusters; ++g) {
    const Eigen::LLT<Eigen::MatrixXd> left_out(scaled - scale.asDiagonal() * normals[g] * scale.asDiagonal());
    Eigen::VectorXd d;
    if (left_out.info() == Eigen::Success) d = scale.cwiseProduct(left_out.solve(scale.cwiseProduct(scores.col(g))));
    if (left_out.info() != Eigen::Success || !d.allFinite()) d = bread * scores.col(g);
    robust += d.cwiseAbs2();
  }
  robust *= (clusters - 1.0) / clusters;
  std::vector<double> widen(n);
  for (int p = 0; p < n; ++p) widen[p] = std::sqrt(robust[p] / out->covariance(p, p));
  const double w = std::max(1.0, Median(widen));
  if (!std::isfinite(w)) return;
  out->covariance *= w * w;
  out->moves = moves;
  out->move_widening = w;
}

void CovarianceUnderLoss(const CalibrationProblem& problem, const Eigen::VectorXd& x, const CalibrationOptions& options,
                         CalibrationResult* out) {
  const Loss& loss = options.solver.loss;
  const int n = problem.NumParameters(), k = problem.BlockSize(), m = problem.NumBlocks();
  if (loss.kind == LossKind::kNone || out->covariance.rows() != n) return;
  const std::vector<int> groups = problem.ResidualGroups();
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(n, n);
  RowMajorMatrix J(k, n);
  Eigen::VectorXd r(k);
  double pull = 0, slope = 0, slope2 = 0;  // Σ‖ψ_g‖², Σ tr ∂ψ_g/∂r_g, Σ (tr ∂ψ_g/∂r_g / g)² · g
  for (int b = 0; b < m; ++b) {
    if (!problem.EvaluateBlock(b, x, r.data(), J.data()) || !r.allFinite() || !J.allFinite()) return;
    jtj.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    int row = 0;
    for (const int g : groups) {
      const double s = r.segment(row, g).squaredNorm();
      double rho = 0, drho = 1;
      loss.Evaluate(s, &rho, &drho);
      pull += drho * drho * s;
      const double trace = g * drho + 2 * loss.Curvature(s) * s;  // ∂ψ/∂r = ρ'·I + 2ρ''·r·rᵀ
      slope += trace, slope2 += trace * trace / g;
      row += g;
    }
  }
  const int M = m * k, p = problem.Prior()->size();
  if (M + p <= n || !(slope > 0) || !(pull > 0)) return;
  // Huber's correction for the parameters fitted (his K, §7.6), from the
  // spread of the slope over the rows.
  const double mean = slope / M, K = 1 + static_cast<double>(n) / M * std::max(0.0, slope2 / M / (mean * mean) - 1);
  const double sigma2 = K * K * pull / (M + p - n) / (mean * mean);
  jtj = jtj.selfadjointView<Eigen::Lower>();
  AddPriorInformation(out->rig.params, out->free, std::sqrt(sigma2), &jtj);
  Eigen::MatrixXd covariance;
  if (!Covariance(jtj, sigma2 * out->move_widening * out->move_widening, &covariance)) return;
  out->covariance = covariance;
  out->sigma = std::sqrt(sigma2);
}

}  // namespace autocal::solver
