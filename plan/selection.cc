// The design being chosen: its scaled information M, M⁻¹ kept by Woodbury
// updates, and each candidate's gain under the criterion (planner.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "base/numbers.h"
#include "plan/planner_impl.h"

namespace autocal::plan {

void Planner::Impl::Reset() {
  const int C = static_cast<int>(readings.size());
  // A small ridge makes the empty design's M invertible; it is negligible
  // against one configuration's information (unit RMS columns).
  M = 1e-6 * Eigen::MatrixXd::Identity(n, n);
  chosen.assign(C, 0);
  active.assign(C, 1);
  selected.clear();
  visited = 0;
  for (int k = 0; k < 2; ++k) cell_count[k].assign(o.coverage_x * o.coverage_y, 0);
  head_count.assign(num_heads, 0);
  Refresh();
}

// M⁻¹, P and every active candidate's G and H from M afresh (the rank
// updates drift slowly; this restarts them). G = ‖L⁻¹J_cᵀ‖² with M = LLᵀ.
void Planner::Impl::Refresh() {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  Minv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  Minv = 0.5 * (Minv + Minv.transpose());
  if (UsesA()) P = Minv * Q * Minv;
  const Eigen::MatrixXd Linv = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  const int C = static_cast<int>(readings.size());
  G.resize(C), H.resize(C);
  ParallelFor(workers, C, kGrain, [&](int a, int e) {
    Eigen::MatrixXd y(n, kRows);
    for (int c = a; c < e; ++c) {
      if (!active[c]) continue;
      const Eigen::Map<const Block> j = Jc(c);
      y.noalias() = Linv.triangularView<Eigen::Lower>() * j.transpose();
      G[c].noalias() = y.transpose() * y;
      if (UsesA()) H[c] = j * P * j.transpose();
    }
  });
  updates_since_refresh = 0;
}

// Adds (sign +1) or removes (−1) rows with information J_jᵀJ_j, updating
// M⁻¹ by Woodbury and every active candidate's G, H (refreshed from scratch
// every 128 updates).
void Planner::Impl::Update(const Block& jj, double sign) {
  const Tall u = Minv * jj.transpose();  // n × k
  const Small S = Small::Identity() + sign * (jj * u);
  const Small Sinv = S.inverse();
  M += sign * jj.transpose() * jj;
  Tall v;
  Small T;
  if (UsesA()) {
    v = Minv * Q * u;
    T = u.transpose() * Q * u;
    P += -sign * (u * Sinv * v.transpose() + v * Sinv * u.transpose()) + u * Sinv * T * Sinv * u.transpose();
  }
  Minv -= sign * u * Sinv * u.transpose();
  const int C = static_cast<int>(readings.size());
  ParallelFor(workers, C, kGrain, [&](int a, int e) {
    for (int c = a; c < e; ++c) {
      if (!active[c]) continue;
      const Eigen::Map<const Block> j = Jc(c);
      const Small W = Times(j, u);
      G[c] -= sign * W * Sinv * W.transpose();
      if (UsesA()) {
        const Small V = Times(j, v);
        H[c] += -sign * (W * Sinv * V.transpose() + V * Sinv * W.transpose()) + W * Sinv * T * Sinv * W.transpose();
      }
    }
  });
  if (++updates_since_refresh >= 128) Refresh();
}

void Planner::Impl::Choose(int c, double sign) {
  Update(Jc(c), sign);
  const int d = sign > 0 ? 1 : -1;
  chosen[c] = sign > 0;
  for (int k = 0; k < 2; ++k)
    if (cell[c][k] >= 0) cell_count[k][cell[c][k]] += d;
  head_count[head[c]] += d;
  if (sign > 0) selected.push_back(c);
  else selected.erase(std::find(selected.begin(), selected.end(), c));
}

// How much candidate c improves the criterion (larger is better).
double Planner::Impl::Gain(int c, Criterion criterion) const {
  const Small S = Small::Identity() + G[c];
  if (criterion == Criterion::kD) return std::log(std::max(S.determinant(), 1e-300));
  return (S.inverse() * H[c]).trace();  // A: the decrease of trace(Q M⁻¹)
}

bool Planner::Impl::Eligible(int c, int target, bool coverage) const {
  if (chosen[c] || !active[c]) return false;
  // (More configurations than max_run·head_poses lengthen every run.)
  if (num_heads > 1 && head_count[head[c]] >= std::max(o.max_run, (target + num_heads - 1) / num_heads)) return false;
  if (!coverage) return true;
  for (int k = 0; k < 2; ++k) {
    if (cell[c][k] < 0 || cells_reachable[k] == 0) continue;
    const double quota = std::ceil(o.coverage_share * target / cells_reachable[k]);
    if (cell_count[k][cell[c][k]] >= quota) return false;
  }
  return true;
}

double Planner::Impl::NoiseAmplification(const Eigen::MatrixXd& m) const {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd ev = eig.eigenvalues();
  return std::max(ev[0], 0.0) / std::sqrt(std::max(ev[ev.size() - 1], 1e-300));
}

int Planner::Impl::Best(const std::vector<char>* banned_heads) const {
  const int target = o.count;
  const int C = static_cast<int>(readings.size());
  const bool warm = static_cast<int>(selected.size()) + visited < Warmup();
  const Criterion criterion = warm ? Criterion::kD : o.criterion;
  for (bool coverage : {true, false}) {
    int best = -1;
    double best_gain = -std::numeric_limits<double>::infinity();
    auto allowed = [&](int c) {
      return Eligible(c, target, coverage) && (!banned_heads || !(*banned_heads)[head[c]]);
    };
    if (criterion == Criterion::kNoiseAmplification) {
      // Not a sum over configurations: evaluated on up to 400 allowed
      // candidates spread over the set.
      std::vector<int> pool;
      for (int c = 0; c < C; ++c)
        if (allowed(c)) pool.push_back(c);
      const size_t step = std::max<size_t>(1, pool.size() / 400);
      for (size_t i = 0; i < pool.size(); i += step) {
        const Eigen::Map<const Block> j = Jc(pool[i]);
        const double g = NoiseAmplification(M + j.transpose() * j);
        if (g > best_gain) best_gain = g, best = pool[i];
      }
    } else {
      for (int c = 0; c < C; ++c) {
        if (!allowed(c)) continue;
        const double g = Gain(c, criterion);
        if (g > best_gain) best_gain = g, best = c;
      }
    }
    if (best >= 0) return best;
  }
  return -1;
}

double Planner::Impl::Score() const {
  switch (o.criterion) {
    case Criterion::kD: return LogDet();
    case Criterion::kAIntrinsics:
    case Criterion::kATip: return (Q * Minv).trace();
    case Criterion::kNoiseAmplification: return NoiseAmplification(M);
  }
  return 0;
}

// The design's criterion, log det and image coverage, into a summary.
void Planner::Impl::Describe(Summary* s) const {
  s->criterion_value = Score();
  s->log_det = LogDet();
  for (int k = 0; k < 2; ++k) {
    int covered = 0;
    for (int v : cell_count[k]) covered += v > 0;
    (k == 0 ? s->cells_left : s->cells_right) = covered;
  }
}

// The median over the candidates (at most 1000, evenly spaced) of the
// tip's predicted std per unit image noise under the scaled information M:
// sqrt(trace(J_P D M⁻¹ D J_Pᵀ)), J_P the tip's derivative (eqs. 20–22).
// NaN when M does not determine every free parameter (its ridge alone
// holds a direction).
double Planner::Impl::TipSigma(const Eigen::MatrixXd& info) const {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()[0] > 10 * 1e-6)) return NAN;
  const Eigen::MatrixXd inverse = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                                  eig.eigenvectors().transpose();
  const int C = static_cast<int>(readings.size());
  const int stride = std::max(1, C / 1000);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, n);
  std::vector<double> radius;
  for (int c = 0; c < C; c += stride) {
    model.Tip(values.data(), readings[c].data(), jp.data(), column_of.data(), n, target[c]);
    const Eigen::MatrixXd scaled = jp * scale.asDiagonal();
    radius.push_back(std::sqrt((scaled * inverse * scaled.transpose()).trace()));
  }
  return Median(radius);
}

double Planner::Impl::LogDet() const {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  return 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
}

}  // namespace autocal::plan
