#include "plan/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <thread>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "base/check.h"
#include "model/loop.h"

namespace autocal::plan {


namespace {

constexpr int kRows = 4;  // image rows per configuration; 1-D cameras leave two of them zero
using Block = Eigen::Matrix<double, kRows, Eigen::Dynamic, Eigen::RowMajor>;
using Small = Eigen::Matrix<double, kRows, kRows>;
using Tall = Eigen::Matrix<double, Eigen::Dynamic, kRows, Eigen::RowMajor>;  // n × 4

// J_c·U for one candidate's kRows × n block and an n × 4 matrix: the inner
// loop of every update, written out so that it stays in registers (a general
// matrix product packs its operands first, which costs more than the product
// at this size).
inline Small Times(const Eigen::Map<const Block>& j, const Tall& u) {
  const int n = static_cast<int>(j.cols());
  const double* a = j.data();
  Eigen::Matrix<double, 1, kRows> w0 = Eigen::Matrix<double, 1, kRows>::Zero(), w1 = w0, w2 = w0, w3 = w0;
  for (int i = 0; i < n; ++i) {
    const auto ui = u.row(i);
    w0 += a[i] * ui;
    w1 += a[n + i] * ui;
    w2 += a[2 * n + i] * ui;
    w3 += a[3 * n + i] * ui;
  }
  Small w;
  w << w0, w1, w2, w3;
  return w;
}

// Runs fn(begin, end) over [0, n) split across threads.
template <class F>
void ParallelFor(int n, int threads, const F& fn) {
  threads = std::max(1, std::min(threads, n / 512 + 1));
  if (threads == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back([&, t] { fn(n * t / threads, n * (t + 1) / threads); });
  for (auto& th : pool) th.join();
}

}  // namespace

struct Planner::Impl {
  model::Rig rig;
  Options o;
  model::LoopModel model;
  Eigen::VectorXd values;
  std::vector<int> free, column_of;
  int n = 0;
  bool ok = false;
  std::string message;
  int drawn = 0;

  // Candidates.
  std::vector<Eigen::VectorXd> readings;
  std::vector<int> head;                     // head pose of each
  std::vector<std::array<int, 2>> cell;      // coverage cell per camera (−1: none)
  std::vector<double> J;                     // kRows × n per candidate, row-major, scaled
  Eigen::VectorXd scale;                     // column scaling D
  int cells_reachable[2] = {0, 0};
  int num_heads = 1;

  // State.
  Eigen::MatrixXd M, Minv, Q, P;             // scaled information, its inverse, A-weight, M⁻¹QM⁻¹
  std::vector<Small> G, H;                   // J_c M⁻¹ J_cᵀ, J_c P J_cᵀ per candidate
  std::vector<char> chosen;
  std::vector<int> selected;                 // candidate indices in selection order
  int visited = 0;                           // configurations added by AddVisited
  std::vector<int> cell_count[2];
  std::vector<int> head_count;
  int updates_since_refresh = 0;
  std::vector<char> active;                  // candidates whose G/H are kept up to date

  Impl(const model::Rig& r, const Options& options) : rig(r), o(options), model(r.layout) {}

  Eigen::Map<const Block> Jc(int c) const { return Eigen::Map<const Block>(J.data() + static_cast<size_t>(c) * kRows * n, kRows, n); }

  bool UsesA() const { return o.criterion == Criterion::kAIntrinsics || o.criterion == Criterion::kATip; }
  // A and NAI criteria start from a D-optimal core that makes M well posed.
  int Warmup() const { return o.criterion == Criterion::kD ? 0 : (n + kRows - 1) / kRows + 2; }

  // The scaled image Jacobian of one configuration at the nominal rig (false
  // when the tip is behind a camera there).
  bool Jacobian(const Eigen::VectorXd& q, double* out) const {
    const model::Prediction p = model.Predict(values.data(), q);
    if (!p.in_front_left || !p.in_front_right) return false;
    model::Sample s;
    s.readings = q;
    s.u_left = p.uv_left[0], s.v_left = p.uv_left[1], s.u_right = p.uv_right[0], s.v_right = p.uv_right[1];
    const int rows = model.ResidualSize(model::ResidualKind::kImage);
    std::vector<double> r(rows), jac(static_cast<size_t>(rows) * n);
    if (model.Evaluate(model::ResidualKind::kImage, values.data(), s, r.data(), jac.data(), column_of.data(), n) !=
        model::EvalStatus::kOk)
      return false;
    std::fill(out, out + kRows * n, 0.0);
    std::copy(jac.begin(), jac.end(), out);
    for (size_t k = 0; k < jac.size(); ++k)
      if (!std::isfinite(out[k])) return false;
    return true;
  }

  // Why a drawn configuration is no candidate (kSeen: it is one).
  enum Reject : char { kSeen = 0, kNotInView, kTipSize, kExcluded, kHidden, kNumRejects };

  // Whether the nominal rig sees the tip at q in both images, unhidden, and
  // outside every exclusion (and if not, why); its coverage cells.
  Reject Visible(const Eigen::VectorXd& q, std::array<int, 2>* cells) const {
    const model::Prediction p = model.Predict(values.data(), q);
    const model::RigLayout& l = rig.layout;
    if (!p.in_front_left || !p.in_front_right) return kNotInView;
    if (!l.left.InImage(p.uv_left[0], p.uv_left[1], o.margin) || !l.right.InImage(p.uv_right[0], p.uv_right[1], o.margin))
      return kNotInView;
    for (const auto& [cam, tip] : {std::pair<const char*, const Eigen::Vector3d*>{"left", &p.tip_in_left},
                                   {"right", &p.tip_in_right}}) {
      const double f = values[rig.params.CameraIndex(cam, model::kF)];
      const double radius_px = std::abs(f) * o.body.tip_radius / std::max(-tip->z(), 1e-9);
      if (radius_px < o.min_tip_px || radius_px > o.max_tip_px) return kTipSize;
    }
    for (const Exclusion& x : o.exclusions)
      if (!x.readings.empty()) {
        bool inside = true;
        for (size_t k = 0; k < x.readings.size() && k < static_cast<size_t>(q.size()); ++k)
          inside = inside && !(q[k] < x.readings[k].first) && !(q[k] > x.readings[k].second);
        if (inside) return kExcluded;
      }
    const model::ArmBody body = model::ArmBodyAt(rig, q, o.body);
    for (const Exclusion& x : o.exclusions) {
      if (!x.has_box) continue;
      auto in_box = [&](const Eigen::Vector3d& pt, double pad) {
        return (pt.array() >= x.box_min.array() - pad).all() && (pt.array() <= x.box_max.array() + pad).all();
      };
      if (in_box(body.tip, body.tip_radius)) return kExcluded;
      for (const model::Capsule& c : body.capsules)
        for (int s = 0; s <= 8; ++s)
          if (in_box(c.a + (c.b - c.a) * (s / 8.0), c.radius)) return kExcluded;
    }
    const Eigen::Vector3d eye_left = model.BaseFromLeft(values.data(), q.data()).translation();
    const Eigen::Vector3d eye_right = model.BaseFromRight(values.data(), q.data()).translation();
    if (model::TipHidden(body, eye_left) || model::TipHidden(body, eye_right)) return kHidden;
    // A pointer in front of the tip biases its centre (measured: the estimate
    // of the tip's offset on the last link then drifts by 3–4 std).
    if (model::PointerCoversTip(body, eye_left) || model::PointerCoversTip(body, eye_right)) return kHidden;
    (*cells)[0] = CoverageCell(l.left, p.uv_left[0], p.uv_left[1], o.coverage_x, o.coverage_y);
    (*cells)[1] = CoverageCell(l.right, p.uv_right[0], p.uv_right[1], o.coverage_x, o.coverage_y);
    return kSeen;
  }
  long rejected[kNumRejects] = {0, 0, 0, 0, 0};  // the draws, by why they are no candidate

  void Draw() {
    const int nr = rig.layout.NumReadings(), nj = rig.layout.NumJoints();
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // A reading without limits is drawn over [−π, π].
    auto limit = [&](int k) {
      auto lim = rig.layout.Limit(k);
      if (!std::isfinite(lim.first) || !std::isfinite(lim.second)) lim = {-model::RigLayout::kPi, model::RigLayout::kPi};
      return lim;
    };
    auto in = [&](int k) {
      const auto lim = limit(k);
      return lim.first + (lim.second - lim.first) * unit(rng);
    };
    // Head poses: the camera axes' readings. Eight times as many as wanted
    // are drawn and the ones that see the arm's workspace best are kept (a
    // head turned away sees nothing, whatever the arm does).
    const bool fixed_head =
        limit(nj).first == limit(nj).second && limit(nj + 1).first == limit(nj + 1).second;
    num_heads = fixed_head ? 1 : o.head_poses;
    std::vector<std::pair<double, double>> heads;
    if (fixed_head) {
      heads.emplace_back(limit(nj).first, limit(nj + 1).first);
    } else {
      const int trials = 8 * o.head_poses, probes = 256;
      std::vector<std::pair<double, double>> tried;
      std::vector<Eigen::VectorXd> probe(static_cast<size_t>(trials) * probes, Eigen::VectorXd(nr));
      for (int h = 0; h < trials; ++h) {
        tried.emplace_back(in(nj), in(nj + 1));
        for (int p = 0; p < probes; ++p) {
          Eigen::VectorXd& q = probe[static_cast<size_t>(h) * probes + p];
          for (int k = 0; k < nj; ++k) q[k] = in(k);
          q[nj] = tried[h].first, q[nj + 1] = tried[h].second;
        }
      }
      std::vector<int> seen(trials, 0);
      ParallelFor(trials, o.num_threads, [&](int a, int e) {
        std::array<int, 2> cells;
        for (int h = a; h < e; ++h)
          for (int p = 0; p < probes; ++p) seen[h] += Visible(probe[static_cast<size_t>(h) * probes + p], &cells) == kSeen;
      });
      std::vector<int> order(trials);
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return seen[a] > seen[b]; });
      for (int i = 0; i < o.head_poses && seen[order[i]] > 0; ++i) heads.push_back(tried[order[i]]);
      if (heads.empty()) heads.push_back(tried[order[0]]);
      num_heads = static_cast<int>(heads.size());
    }
    // Draws in batches, evaluated in parallel, kept in draw order (deterministic).
    const long max_draws = std::max<long>(200000, 200L * o.candidates);
    const int batch = 4096;
    std::vector<Eigen::VectorXd> qs(batch);
    std::vector<std::array<int, 2>> cells(batch);
    std::vector<char> keep(batch);
    while (static_cast<int>(readings.size()) < o.candidates && drawn < max_draws) {
      for (int b = 0; b < batch; ++b) {
        qs[b].resize(nr);
        for (int k = 0; k < nj; ++k) qs[b][k] = in(k);
        const auto& hp = heads[(drawn + b) % num_heads];
        qs[b][nj] = hp.first, qs[b][nj + 1] = hp.second;
      }
      ParallelFor(batch, o.num_threads, [&](int a, int e) {
        for (int b = a; b < e; ++b) keep[b] = Visible(qs[b], &cells[b]);
      });
      for (int b = 0; b < batch && static_cast<int>(readings.size()) < o.candidates; ++b) {
        ++drawn;
        ++rejected[static_cast<int>(keep[b])];
        if (keep[b] != kSeen) continue;
        readings.push_back(qs[b]);
        head.push_back((drawn - 1) % num_heads);
        cell.push_back(cells[b]);
      }
    }
  }

  void Build() {
    std::string error;
    if (!o.IsValid(&error)) {
      message = "plan settings: " + error + ".";
      return;
    }
    values = rig.params.Values();
    // A configuration is planned as a settled one, which the clocks'
    // parameters (model/rig.h) do not move: they are not planned for, as
    // `check` leaves them out too, and a timed rig plans as its untimed one.
    for (int i : rig.params.FreeIndices()) {
      const std::vector<std::string>& clocks = model::ClockParameterNames();
      if (std::find(clocks.begin(), clocks.end(), rig.params[i].name) == clocks.end()) free.push_back(i);
    }
    n = static_cast<int>(free.size());
    column_of.assign(rig.params.size(), -1);
    for (int c = 0; c < n; ++c) column_of[free[c]] = c;
    if (n == 0) {
      message = "no parameter is free: there is nothing to plan for.";
      return;
    }
    Draw();
    if (static_cast<int>(readings.size()) < o.count) {
      // What took the draws, largest first, each with its remedy.
      std::vector<std::pair<long, std::string>> why{
          {rejected[kNotInView], "had the tip outside an image (by " + std::to_string(static_cast<int>(o.margin)) +
                                     " px, plan.margin) or behind a camera: widen the limits or turn the head towards "
                                     "the arm"},
          {rejected[kTipSize], "showed the tip too small or too large (plan.min_tip_px, max_tip_px)"},
          {rejected[kExcluded], "lay in an exclusion (plan.exclude): shrink or remove it"},
          {rejected[kHidden], "had the tip hidden by a link or the pointer"}};
      std::stable_sort(why.begin(), why.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      std::string reasons;
      for (const auto& [count, what] : why)
        if (count > 0) reasons += (reasons.empty() ? "" : "; ") + std::to_string(count) + " " + what;
      message = "only " + std::to_string(readings.size()) + " of " + std::to_string(drawn) +
                " configurations drawn within the limits are candidates, and " + std::to_string(o.count) +
                " are needed (or ask for fewer): of the draws, " + reasons + ".";
      return;
    }
    // Jacobians, then the column scaling D: unit RMS over the candidates.
    const int C = static_cast<int>(readings.size());
    J.assign(static_cast<size_t>(C) * kRows * n, 0.0);
    std::vector<char> good(C, 1);
    ParallelFor(C, o.num_threads, [&](int a, int e) {
      for (int c = a; c < e; ++c) good[c] = Jacobian(readings[c], J.data() + static_cast<size_t>(c) * kRows * n);
    });
    // (Visible candidates are in front, so every Jacobian exists; a
    // non-finite one is dropped.)
    int kept = 0;
    for (int c = 0; c < C; ++c) {
      if (!good[c]) continue;
      if (kept != c) {
        std::copy_n(J.begin() + static_cast<size_t>(c) * kRows * n, kRows * n, J.begin() + static_cast<size_t>(kept) * kRows * n);
        readings[kept] = readings[c], head[kept] = head[c], cell[kept] = cell[c];
      }
      ++kept;
    }
    readings.resize(kept), head.resize(kept), cell.resize(kept), J.resize(static_cast<size_t>(kept) * kRows * n);
    Eigen::VectorXd sq = Eigen::VectorXd::Zero(n);
    for (int c = 0; c < kept; ++c) sq += Jc(c).colwise().squaredNorm().transpose();
    scale = (sq / std::max(kept, 1)).cwiseSqrt().unaryExpr([](double v) { return v > 0 ? 1.0 / v : 1.0; });
    for (int c = 0; c < kept; ++c) {
      Eigen::Map<Block> j(J.data() + static_cast<size_t>(c) * kRows * n, kRows, n);
      j = j * scale.asDiagonal();
    }
    for (int k = 0; k < 2; ++k) {
      std::vector<char> seen(o.coverage_x * o.coverage_y, 0);
      for (const auto& cl : cell)
        if (cl[k] >= 0) seen[cl[k]] = 1;
      cells_reachable[k] = static_cast<int>(std::count(seen.begin(), seen.end(), 1));
    }
    BuildWeight();
    Reset();
    ok = true;
  }

  // The A-criteria's weight Q, in scaled columns.
  void BuildWeight() {
    Q = Eigen::MatrixXd::Zero(n, n);
    if (o.criterion == Criterion::kAIntrinsics) {
      for (int c = 0; c < n; ++c)
        if (rig.params.IsIntrinsic(free[c])) Q(c, c) = 1;
    } else if (o.criterion == Criterion::kATip) {
      // The mean over up to 512 workspace configurations of J_Pᵀ J_P (base
      // frame), in scaled columns.
      const int C = static_cast<int>(readings.size());
      const int step = std::max(1, C / 512);
      Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, n);
      int w = 0;
      for (int c = 0; c < C; c += step, ++w) {
        model.Tip(values.data(), readings[c].data(), jp.data(), column_of.data(), n);
        const Eigen::MatrixXd js = jp * scale.asDiagonal();
        Q += js.transpose() * js;
      }
      Q /= std::max(w, 1);
    }
  }

  void Reset() {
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
  void Refresh() {
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    Minv = llt.solve(Eigen::MatrixXd::Identity(n, n));
    Minv = 0.5 * (Minv + Minv.transpose());
    if (UsesA()) P = Minv * Q * Minv;
    const Eigen::MatrixXd Linv = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
    const int C = static_cast<int>(readings.size());
    G.resize(C), H.resize(C);
    ParallelFor(C, o.num_threads, [&](int a, int e) {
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
  void Update(const Block& jj, double sign) {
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
    ParallelFor(C, o.num_threads, [&](int a, int e) {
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

  void Choose(int c, double sign) {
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
  double Gain(int c, Criterion criterion) const {
    const Small S = Small::Identity() + G[c];
    if (criterion == Criterion::kD) return std::log(std::max(S.determinant(), 1e-300));
    return (S.inverse() * H[c]).trace();  // A: the decrease of trace(Q M⁻¹)
  }

  bool Eligible(int c, int target, bool coverage) const {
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

  double NoiseAmplification(const Eigen::MatrixXd& m) const {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m, Eigen::EigenvaluesOnly);
    const Eigen::VectorXd ev = eig.eigenvalues();
    return std::max(ev[0], 0.0) / std::sqrt(std::max(ev[ev.size() - 1], 1e-300));
  }

  int Best(const std::vector<char>* banned_heads) const {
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

  double Score() const {
    switch (o.criterion) {
      case Criterion::kD: return LogDet();
      case Criterion::kAIntrinsics:
      case Criterion::kATip: return (Q * Minv).trace();
      case Criterion::kNoiseAmplification: return NoiseAmplification(M);
    }
    return 0;
  }
  // The design's criterion, log det and image coverage, into a summary.
  void Describe(Summary* s) const {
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
  double TipSigma(const Eigen::MatrixXd& info) const {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()[0] > 10 * 1e-6)) return NAN;
    const Eigen::MatrixXd inverse = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                                    eig.eigenvectors().transpose();
    const int C = static_cast<int>(readings.size());
    const int stride = std::max(1, C / 1000);
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, n);
    std::vector<double> radius;
    for (int c = 0; c < C; c += stride) {
      model.Tip(values.data(), readings[c].data(), jp.data(), column_of.data(), n);
      const Eigen::MatrixXd scaled = jp * scale.asDiagonal();
      radius.push_back(std::sqrt((scaled * inverse * scaled.transpose()).trace()));
    }
    if (radius.empty()) return NAN;
    std::nth_element(radius.begin(), radius.begin() + radius.size() / 2, radius.end());
    return radius[radius.size() / 2];
  }

  double LogDet() const {
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    return 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  }
};

Planner::Planner(const model::Rig& nominal, const Options& options)
    : impl_(std::make_unique<Impl>(nominal, options)) {
  impl_->Build();
}
Planner::~Planner() = default;
bool Planner::ok() const { return impl_->ok; }
const std::string& Planner::message() const { return impl_->message; }
int Planner::NumCandidates() const { return static_cast<int>(impl_->readings.size()); }
const Eigen::VectorXd& Planner::Candidate(int i) const { return impl_->readings[i]; }

void Planner::AddVisited(const Eigen::VectorXd& q) {
  Impl& m = *impl_;
  AUTOCAL_CHECK(m.ok, "planner not ready: " << m.message);
  AUTOCAL_CHECK(q.size() == m.rig.layout.NumReadings(), "readings of size " << q.size());
  Block j(kRows, m.n);
  if (!m.Jacobian(q, j.data())) return;  // the nominal rig cannot evaluate it: no information to count
  j = j * m.scale.asDiagonal();
  m.Update(j, +1);
  ++m.visited;
}

void Planner::AddCandidate(int index) {
  AUTOCAL_CHECK(impl_->ok && index >= 0 && index < NumCandidates() && !impl_->chosen[index], "candidate " << index);
  impl_->Choose(index, +1);
}

int Planner::NextBest() const {
  AUTOCAL_CHECK(impl_->ok, "planner not ready: " << impl_->message);
  return impl_->Best(nullptr);
}

int Planner::NextBest(int head_pose) const {
  AUTOCAL_CHECK(impl_->ok, "planner not ready: " << impl_->message);
  std::vector<char> banned(impl_->num_heads, 1);
  if (head_pose < 0 || head_pose >= impl_->num_heads) return -1;
  banned[head_pose] = 0;
  return impl_->Best(&banned);
}

int Planner::HeadPoseOf(int index) const {
  AUTOCAL_CHECK(index >= 0 && index < NumCandidates(), "candidate " << index);
  return impl_->head[index];
}

void Planner::Exclude(int index) {
  AUTOCAL_CHECK(index >= 0 && index < NumCandidates(), "candidate " << index);
  impl_->active[index] = 0;
}

Plan Planner::Batch() {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  Plan plan;
  plan.summary.drawn = m.drawn;
  plan.summary.visible = NumCandidates();
  if (!m.ok) {
    plan.summary.message = m.message;
    return plan;
  }
  const int target = m.o.count;
  std::vector<char> banned(m.num_heads, 0);
  auto fill = [&] {
    while (static_cast<int>(m.selected.size()) < target) {
      const int c = m.Best(&banned);
      if (c < 0) break;
      m.Choose(c, +1);
    }
  };
  fill();
  // Exchange: each selected configuration in turn is taken out and the best
  // candidate put back (often itself). Only the selected and the candidates
  // that were close to being chosen are kept up to date meanwhile.
  for (int pass = 0; pass < m.o.exchange_passes && static_cast<int>(m.selected.size()) == target; ++pass) {
    const int C = NumCandidates();
    const int pool = std::min(C, std::max(20 * target, 4000));
    std::vector<std::pair<double, int>> gains;
    for (int c = 0; c < C; ++c)
      if (!m.chosen[c])
        gains.emplace_back(m.Gain(c, m.o.criterion == Criterion::kNoiseAmplification ? Criterion::kD : m.o.criterion), c);
    std::partial_sort(gains.begin(), gains.begin() + std::min<size_t>(pool, gains.size()), gains.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
    std::fill(m.active.begin(), m.active.end(), 0);
    for (int c : m.selected) m.active[c] = 1;
    for (size_t i = 0; i < gains.size() && i < static_cast<size_t>(pool); ++i) m.active[gains[i].second] = 1;
    bool changed = false;
    const std::vector<int> order = m.selected;
    for (int c : order) {
      m.Choose(c, -1);
      const int back = m.Best(&banned);
      m.Choose(back < 0 ? c : back, +1);
      changed = changed || back != c;
    }
    std::fill(m.active.begin(), m.active.end(), 1);
    m.Refresh();
    if (!changed) break;
  }
  // Runs: every head pose used holds at least min_run configurations, so the
  // tracker sees the arm move while the head is still.
  if (m.num_heads > 1) {
    const int min_run = std::min(m.o.min_run, target);
    while (true) {
      int worst = -1;
      for (int h = 0; h < m.num_heads; ++h)
        if (m.head_count[h] > 0 && m.head_count[h] < min_run && (worst < 0 || m.head_count[h] < m.head_count[worst]))
          worst = h;
      if (worst < 0) break;
      banned[worst] = 1;
      std::vector<int> out;
      for (int c : m.selected)
        if (m.head[c] == worst) out.push_back(c);
      for (int c : out) m.Choose(c, -1);
      fill();
      if (std::all_of(banned.begin(), banned.end(), [](char b) { return b; })) break;
    }
  }
  // Order: head-pose groups one after another, each visited by nearest
  // neighbour and 2-opt on joint travel, starting next to where the last ended.
  const auto& R = m.readings;
  auto dist = [&](int a, int b) { return (R[a] - R[b]).cwiseAbs().sum(); };
  std::vector<std::vector<int>> groups(m.num_heads);
  for (int c : m.selected) groups[m.head[c]].push_back(c);
  std::vector<int> route;
  std::vector<char> done(m.num_heads, 0);
  for (int g = 0; g < m.num_heads; ++g) {
    // The next group: the one whose nearest member is closest to the end so far.
    int next = -1, start = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int h = 0; h < m.num_heads; ++h) {
      if (done[h] || groups[h].empty()) continue;
      for (int c : groups[h]) {
        const double d = route.empty() ? R[c].cwiseAbs().sum() : dist(route.back(), c);
        if (d < best) best = d, next = h, start = c;
      }
    }
    if (next < 0) break;
    done[next] = 1;
    std::vector<int> path{start}, rest;
    for (int c : groups[next])
      if (c != start) rest.push_back(c);
    while (!rest.empty()) {
      size_t k = 0;
      for (size_t i = 1; i < rest.size(); ++i)
        if (dist(path.back(), rest[i]) < dist(path.back(), rest[k])) k = i;
      path.push_back(rest[k]);
      rest.erase(rest.begin() + k);
    }
    // 2-opt on the open path (its first configuration stays first).
    for (bool improved = true; improved;) {
      improved = false;
      for (size_t i = 1; i + 1 < path.size(); ++i)
        for (size_t j = i + 1; j < path.size(); ++j) {
          const double before = dist(path[i - 1], path[i]) + (j + 1 < path.size() ? dist(path[j], path[j + 1]) : 0);
          const double after = dist(path[i - 1], path[j]) + (j + 1 < path.size() ? dist(path[i], path[j + 1]) : 0);
          if (after < before - 1e-12) {
            std::reverse(path.begin() + i, path.begin() + j + 1);
            improved = true;
          }
        }
    }
    route.insert(route.end(), path.begin(), path.end());
  }
  for (int c : route) {
    plan.configurations.push_back(R[c]);
    plan.head_pose.push_back(m.head[c]);
  }
  Summary& s = plan.summary;
  s.ok = static_cast<int>(route.size()) == target;
  m.Describe(&s);
  s.travel = JointTravel(plan.configurations);
  std::vector<Eigen::VectorXd> shuffled = plan.configurations;
  std::mt19937_64 rng(m.o.seed + 7);
  double total = 0;
  for (int k = 0; k < 20; ++k) {
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    total += JointTravel(shuffled);
  }
  s.random_travel = total / 20;
  // Against as many candidates drawn at random (what docs/ACCURACY.md
  // compares the plan with).
  s.tip_sigma = m.TipSigma(m.M);
  std::vector<int> order(NumCandidates());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  Eigen::MatrixXd random = 1e-6 * Eigen::MatrixXd::Identity(m.n, m.n);
  for (size_t k = 0; k < order.size() && k < static_cast<size_t>(target); ++k)
    random += m.Jc(order[k]).transpose() * m.Jc(order[k]);
  s.random_tip_sigma = m.TipSigma(random);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.message = s.ok ? "planned " + std::to_string(route.size()) + " configurations from " + std::to_string(NumCandidates()) +
                         " candidates"
                   : "only " + std::to_string(route.size()) + " of " + std::to_string(target) +
                         " configurations could be planned within the limits, coverage and head runs.";
  return plan;
}

double Planner::Evaluate(const std::vector<Eigen::VectorXd>& configurations, Criterion criterion) const {
  const Impl& m = *impl_;
  AUTOCAL_CHECK(m.ok, "planner not ready: " << m.message);
  Eigen::MatrixXd M = 1e-6 * Eigen::MatrixXd::Identity(m.n, m.n);
  Block j(kRows, m.n);
  for (const Eigen::VectorXd& q : configurations) {
    if (!m.Jacobian(q, j.data())) continue;
    j = j * m.scale.asDiagonal();
    M += j.transpose() * j;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  switch (criterion) {
    case Criterion::kD: return 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    case Criterion::kNoiseAmplification: return m.NoiseAmplification(M);
    default: break;
  }
  // The A criteria's weight, built for this criterion.
  Impl weights(m.rig, m.o);
  weights.o.criterion = criterion;
  weights.values = m.values, weights.free = m.free, weights.column_of = m.column_of, weights.n = m.n;
  weights.readings = m.readings, weights.scale = m.scale;
  weights.BuildWeight();
  return (weights.Q * llt.solve(Eigen::MatrixXd::Identity(m.n, m.n))).trace();
}

void Planner::Reset() {
  if (impl_->ok) impl_->Reset();
}

Plan Planner::RandomDesign(int count, std::uint64_t seed) {
  Impl& m = *impl_;
  Plan plan;
  if (!m.ok) {
    plan.summary.message = m.message;
    return plan;
  }
  const Eigen::MatrixXd M0 = m.M;
  const std::vector<int> selected0 = m.selected;
  const int visited0 = m.visited;
  std::vector<int> order(NumCandidates());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  order.resize(std::min<size_t>(order.size(), count));
  m.Reset();
  std::fill(m.active.begin(), m.active.end(), 0);  // only M matters here
  for (int c : order) {
    m.Choose(c, +1);
    plan.configurations.push_back(m.readings[c]);
    plan.head_pose.push_back(m.head[c]);
  }
  Summary& s = plan.summary;
  s.ok = static_cast<int>(order.size()) == count;
  s.drawn = m.drawn, s.visible = NumCandidates();
  m.Describe(&s);
  s.travel = s.random_travel = JointTravel(plan.configurations);
  // Back to the state before.
  m.Reset();
  for (int c : selected0) m.Choose(c, +1);
  m.M = M0;
  m.visited = visited0;
  m.Refresh();
  return plan;
}

Plan PlanConfigurations(const model::Rig& nominal, const Options& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Planner planner(nominal, options);
  Plan plan = planner.Batch();
  plan.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

int CoverageCell(const model::CameraLayout& camera, double u, double v, int grid_x, int grid_y) {
  if (camera.width <= 0 || camera.height <= 0 || camera.dimensions != 2 || !camera.InImage(u, v)) return -1;
  const int cx = std::clamp(static_cast<int>(u / camera.width * grid_x), 0, grid_x - 1);
  const int cy = std::clamp(static_cast<int>(v / camera.height * grid_y), 0, grid_y - 1);
  return cy * grid_x + cx;
}

double JointTravel(const std::vector<Eigen::VectorXd>& q) {
  double t = 0;
  for (size_t i = 1; i < q.size(); ++i) t += (q[i] - q[i - 1]).cwiseAbs().sum();
  return t;
}

}  // namespace autocal::plan
