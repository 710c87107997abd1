// The candidates: configurations drawn within the limits at a few head poses,
// kept when the nominal rig sees the tip well, with their image Jacobians
// column-scaled to unit RMS (planner.h says why each test is made).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "plan/planner_impl.h"

namespace autocal::plan {

// The scaled image Jacobian of one configuration at the nominal rig (false
// when the tip is behind a camera there).
bool Planner::Impl::Jacobian(const Eigen::VectorXd& q, int target, double* out) const {
  const model::Prediction p = model.Predict(values.data(), q, target);
  if (!p.in_front_left || !p.in_front_right) return false;
  model::Sample s;
  s.readings = q;
  s.point = target;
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

// Whether the nominal rig sees the tip at q in both images, unhidden, and
// outside every exclusion (and if not, why); its coverage cells.
Planner::Impl::Reject Planner::Impl::Visible(const Eigen::VectorXd& q, int target, std::array<int, 2>* cells) const {
  const model::Prediction p = model.Predict(values.data(), q, target);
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
  const model::ArmBody body = model::ArmBodyAt(rig, q, o.body, rig.layout.TargetArm(target));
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
  // A pointer in front of the tip biases its centre, and with it the estimate
  // of the tip's offset on the last link (by several std).
  if (model::PointerCoversTip(body, eye_left) || model::PointerCoversTip(body, eye_right)) return kHidden;
  (*cells)[0] = CoverageCell(l.left, p.uv_left[0], p.uv_left[1], o.coverage_x, o.coverage_y);
  (*cells)[1] = CoverageCell(l.right, p.uv_right[0], p.uv_right[1], o.coverage_x, o.coverage_y);
  return kSeen;
}

void Planner::Impl::Draw() {
  const int nr = rig.layout.NumReadings(), nj = rig.layout.NumJoints();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // A reading without limits is drawn over [−π, π]; a joint within the
  // limits of the arm drawn for (arm 0's for the head's probes), 0 beyond
  // that arm's joints.
  auto limit = [&](int k, int arm = 0) {
    auto lim = k < nj ? rig.layout.ArmLimit(arm, k) : rig.layout.Limit(k);
    if (k < nj && k >= rig.layout.ArmJoints(arm)) lim = {0.0, 0.0};
    if (!std::isfinite(lim.first) || !std::isfinite(lim.second)) lim = {-model::RigLayout::kPi, model::RigLayout::kPi};
    return lim;
  };
  auto in = [&](int k, int arm = 0) {
    const auto lim = limit(k, arm);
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
    ParallelFor(workers, trials, kGrain, [&](int a, int e) {
      std::array<int, 2> cells;
      for (int h = a; h < e; ++h)
        for (int p = 0; p < probes; ++p) seen[h] += Visible(probe[static_cast<size_t>(h) * probes + p], 0, &cells) == kSeen;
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
  std::vector<int> targets(batch);
  std::vector<std::array<int, 2>> cells(batch);
  std::vector<char> keep(batch);
  // With several arms (rig.arms) the draws take turns among them.
  const int arms = rig.layout.NumArms();
  while (static_cast<int>(readings.size()) < o.candidates && drawn < max_draws) {
    for (int b = 0; b < batch; ++b) {
      const int arm = static_cast<int>(((drawn + b) / num_heads) % arms);
      targets[b] = rig.layout.ArmTip(arm);
      qs[b].resize(nr);
      for (int k = 0; k < nj; ++k) qs[b][k] = in(k, arm);
      const auto& hp = heads[(drawn + b) % num_heads];
      qs[b][nj] = hp.first, qs[b][nj + 1] = hp.second;
    }
    ParallelFor(workers, batch, kGrain, [&](int a, int e) {
      for (int b = a; b < e; ++b) keep[b] = Visible(qs[b], targets[b], &cells[b]);
    });
    for (int b = 0; b < batch && static_cast<int>(readings.size()) < o.candidates; ++b) {
      ++drawn;
      ++rejected[static_cast<int>(keep[b])];
      if (keep[b] != kSeen) continue;
      readings.push_back(qs[b]);
      target.push_back(targets[b]);
      head.push_back((drawn - 1) % num_heads);
      cell.push_back(cells[b]);
    }
  }
}

void Planner::Impl::Build() {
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
  ParallelFor(workers, C, kGrain, [&](int a, int e) {
    for (int c = a; c < e; ++c) good[c] = Jacobian(readings[c], target[c], J.data() + static_cast<size_t>(c) * kRows * n);
  });
  // (Visible candidates are in front, so every Jacobian exists; a
  // non-finite one is dropped.)
  int kept = 0;
  for (int c = 0; c < C; ++c) {
    if (!good[c]) continue;
    if (kept != c) {
      std::copy_n(J.begin() + static_cast<size_t>(c) * kRows * n, kRows * n, J.begin() + static_cast<size_t>(kept) * kRows * n);
      readings[kept] = readings[c], target[kept] = target[c], head[kept] = head[c], cell[kept] = cell[c];
    }
    ++kept;
  }
  readings.resize(kept), target.resize(kept), head.resize(kept), cell.resize(kept);
  J.resize(static_cast<size_t>(kept) * kRows * n);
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
void Planner::Impl::BuildWeight() {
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
      model.Tip(values.data(), readings[c].data(), jp.data(), column_of.data(), n, target[c]);
      const Eigen::MatrixXd js = jp * scale.asDiagonal();
      Q += js.transpose() * js;
    }
    Q /= std::max(w, 1);
  }
}

}  // namespace autocal::plan
