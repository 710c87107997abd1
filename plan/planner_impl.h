// The planner's state, private to plan/: the candidates with their scaled
// Jacobians (built in candidates.cc) and the design being chosen with the
// rank updates that keep every candidate's gain current (selection.cc).
// planner.cc composes them into Planner's search, exchange and ordering.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/workers.h"
#include "model/loop.h"
#include "plan/planner.h"

namespace autocal::plan {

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

// Candidates per thread at least, in the loops over them.
constexpr int kGrain = 512;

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
  std::vector<int> target;                   // what each shows (model::Sample::point: an arm's tip)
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

  Workers workers;                           // o.num_threads, for the loops over the candidates

  Impl(const model::Rig& r, const Options& options)
      : rig(r), o(options), model(r.layout), workers(std::clamp(options.num_threads, 1, 256)) {}

  Eigen::Map<const Block> Jc(int c) const { return Eigen::Map<const Block>(J.data() + static_cast<size_t>(c) * kRows * n, kRows, n); }

  bool UsesA() const { return o.criterion == Criterion::kAIntrinsics || o.criterion == Criterion::kATip; }
  // A and NAI criteria start from a D-optimal core that makes M well posed.
  int Warmup() const { return o.criterion == Criterion::kD ? 0 : (n + kRows - 1) / kRows + 2; }

  // The scaled image Jacobian of one configuration at the nominal rig, of
  // the target it shows (an arm's tip, RigLayout::ArmTip; false when the tip
  // is behind a camera there).
  bool Jacobian(const Eigen::VectorXd& q, int target, double* out) const;

  // Why a drawn configuration is no candidate (kSeen: it is one).
  enum Reject : char { kSeen = 0, kNotInView, kTipSize, kExcluded, kHidden, kNumRejects };

  // Whether the nominal rig sees the tip at q in both images, unhidden, and
  // outside every exclusion (and if not, why); its coverage cells.
  Reject Visible(const Eigen::VectorXd& q, int target, std::array<int, 2>* cells) const;
  long rejected[kNumRejects] = {0, 0, 0, 0, 0};  // the draws, by why they are no candidate

  void Draw();

  void Build();

  // The A-criteria's weight Q, in scaled columns.
  void BuildWeight();

  void Reset();

  // M⁻¹, P and every active candidate's G and H from M afresh (the rank
  // updates drift slowly; this restarts them). G = ‖L⁻¹J_cᵀ‖² with M = LLᵀ.
  void Refresh();

  // Adds (sign +1) or removes (−1) rows with information J_jᵀJ_j, updating
  // M⁻¹ by Woodbury and every active candidate's G, H (refreshed from scratch
  // every 128 updates).
  void Update(const Block& jj, double sign);

  void Choose(int c, double sign);

  // How much candidate c improves the criterion (larger is better).
  double Gain(int c, Criterion criterion) const;

  bool Eligible(int c, int target, bool coverage) const;

  double NoiseAmplification(const Eigen::MatrixXd& m) const;

  int Best(const std::vector<char>* banned_heads) const;

  double Score() const;
  // The design's criterion, log det and image coverage, into a summary.
  void Describe(Summary* s) const;

  // The median over the candidates (at most 1000, evenly spaced) of the
  // tip's predicted std per unit image noise under the scaled information M:
  // sqrt(trace(J_P D M⁻¹ D J_Pᵀ)), J_P the tip's derivative (eqs. 20–22).
  // NaN when M does not determine every free parameter (its ridge alone
  // holds a direction).
  double TipSigma(const Eigen::MatrixXd& info) const;

  double LogDet() const;

  // The steps of Planner::Batch (planner.cc).
  void Fill(const std::vector<char>& banned);
  void Exchange(const std::vector<char>& banned);
  void KeepRuns(std::vector<char>* banned);
  std::vector<int> Route() const;
};

}  // namespace autocal::plan
