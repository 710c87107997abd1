#include "plan/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "base/check.h"
#include "plan/planner_impl.h"

namespace autocal::plan {

Planner::Planner(const model::Rig& nominal, const Options& options)
    : impl_(std::make_unique<Impl>(nominal, options)) {
  impl_->Build();
}
Planner::~Planner() = default;
bool Planner::ok() const { return impl_->ok; }
const std::string& Planner::message() const { return impl_->message; }
int Planner::NumCandidates() const { return static_cast<int>(impl_->readings.size()); }
const Eigen::VectorXd& Planner::Candidate(int i) const { return impl_->readings[i]; }

void Planner::AddVisited(const Eigen::VectorXd& q, int target) {
  Impl& m = *impl_;
  AUTOCAL_CHECK(m.ok, "planner not ready: " << m.message);
  AUTOCAL_CHECK(q.size() == m.rig.layout.NumReadings(), "readings of size " << q.size());
  Block j(kRows, m.n);
  if (!m.Jacobian(q, target, j.data())) return;  // the nominal rig cannot evaluate it: no information to count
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

// The greedy search: the best eligible candidate added until the design holds
// plan.count or none is left (candidates at banned head poses excluded).
void Planner::Impl::Fill(const std::vector<char>& banned) {
  while (static_cast<int>(selected.size()) < o.count) {
    const int c = Best(&banned);
    if (c < 0) break;
    Choose(c, +1);
  }
}

// Exchange: each selected configuration in turn is taken out and the best
// candidate put back (often itself), until a pass changes nothing. Only the
// selected and the candidates that were close to being chosen are kept up to
// date meanwhile.
void Planner::Impl::Exchange(const std::vector<char>& banned) {
  const int target = o.count;
  for (int pass = 0; pass < o.exchange_passes && static_cast<int>(selected.size()) == target; ++pass) {
    const int C = static_cast<int>(readings.size());
    const int pool = std::min(C, std::max(20 * target, 4000));
    std::vector<std::pair<double, int>> gains;
    for (int c = 0; c < C; ++c)
      if (!chosen[c])
        gains.emplace_back(Gain(c, o.criterion == Criterion::kNoiseAmplification ? Criterion::kD : o.criterion), c);
    std::partial_sort(gains.begin(), gains.begin() + std::min<size_t>(pool, gains.size()), gains.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
    std::fill(active.begin(), active.end(), 0);
    for (int c : selected) active[c] = 1;
    for (size_t i = 0; i < gains.size() && i < static_cast<size_t>(pool); ++i) active[gains[i].second] = 1;
    bool changed = false;
    const std::vector<int> order = selected;
    for (int c : order) {
      Choose(c, -1);
      const int back = Best(&banned);
      Choose(back < 0 ? c : back, +1);
      changed = changed || back != c;
    }
    std::fill(active.begin(), active.end(), 1);
    Refresh();
    if (!changed) break;
  }
}

// Runs: every head pose used holds at least min_run configurations, so the
// tracker sees the arm move while the head is still. The shortest run's head
// pose is banned and its configurations replaced, until none is short.
void Planner::Impl::KeepRuns(std::vector<char>* banned) {
  if (num_heads <= 1) return;
  const int min_run = std::min(o.min_run, o.count);
  while (true) {
    int worst = -1;
    for (int h = 0; h < num_heads; ++h)
      if (head_count[h] > 0 && head_count[h] < min_run && (worst < 0 || head_count[h] < head_count[worst])) worst = h;
    if (worst < 0) break;
    (*banned)[worst] = 1;
    std::vector<int> out;
    for (int c : selected)
      if (head[c] == worst) out.push_back(c);
    for (int c : out) Choose(c, -1);
    Fill(*banned);
    if (std::all_of(banned->begin(), banned->end(), [](char b) { return b; })) break;
  }
}

// The visiting order: head-pose groups one after another, each visited by
// nearest neighbour and 2-opt on joint travel, starting next to where the
// last ended.
std::vector<int> Planner::Impl::Route() const {
  const auto& R = readings;
  auto dist = [&](int a, int b) { return (R[a] - R[b]).cwiseAbs().sum(); };
  std::vector<std::vector<int>> groups(num_heads);
  for (int c : selected) groups[head[c]].push_back(c);
  std::vector<int> route;
  std::vector<char> done(num_heads, 0);
  for (int g = 0; g < num_heads; ++g) {
    // The next group: the one whose nearest member is closest to the end so far.
    int next = -1, start = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int h = 0; h < num_heads; ++h) {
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
  return route;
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
  m.Fill(banned);
  m.Exchange(banned);
  m.KeepRuns(&banned);
  const std::vector<int> route = m.Route();
  const auto& R = m.readings;
  for (int c : route) {
    plan.configurations.push_back(R[c]);
    plan.points.push_back(m.target[c]);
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

double Planner::Evaluate(const std::vector<Eigen::VectorXd>& configurations, Criterion criterion,
                         const std::vector<int>& points) const {
  const Impl& m = *impl_;
  AUTOCAL_CHECK(m.ok, "planner not ready: " << m.message);
  Eigen::MatrixXd M = 1e-6 * Eigen::MatrixXd::Identity(m.n, m.n);
  Block j(kRows, m.n);
  for (size_t i = 0; i < configurations.size(); ++i) {
    if (!m.Jacobian(configurations[i], i < points.size() ? points[i] : 0, j.data())) continue;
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
  weights.readings = m.readings, weights.target = m.target, weights.scale = m.scale;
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
    plan.points.push_back(m.target[c]);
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

Plan PlanConfigurations(const model::Rig& nominal, const Options& options, const std::vector<Eigen::VectorXd>& visited,
                        const std::vector<int>& visited_points) {
  const auto t0 = std::chrono::steady_clock::now();
  Planner planner(nominal, options);
  if (planner.ok())
    for (size_t i = 0; i < visited.size(); ++i) planner.AddVisited(visited[i], i < visited_points.size() ? visited_points[i] : 0);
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
