#include "solver/lm.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <thread>

#include <Eigen/Cholesky>

namespace autocal::solver {

const Names<Status>& StatusNames() {
  static const Names<Status> names{{Status::kConverged, "converged"},         {Status::kMaxIterations, "max_iterations"},
                                   {Status::kDegenerate, "degenerate"},       {Status::kNumericalFailure, "numerical_failure"},
                                   {Status::kInvalidInput, "invalid_input"},  {Status::kUnidentifiable, "unidentifiable"}};
  return names;
}

void Loss::Evaluate(double s, double* rho, double* drho) const {
  const double b2 = scale * scale;
  switch (kind) {
    case LossKind::kNone:
      *rho = s;
      *drho = 1.0;
      return;
    case LossKind::kHuber:
      if (s <= b2) {
        *rho = s;
        *drho = 1.0;
      } else {
        const double r = std::sqrt(s);
        *rho = 2.0 * scale * r - b2;
        *drho = scale / r;
      }
      return;
    case LossKind::kCauchy:
      *rho = b2 * std::log1p(s / b2);
      *drho = 1.0 / (1.0 + s / b2);
      return;
  }
}

double Loss::Curvature(double s) const {
  const double b2 = scale * scale;
  switch (kind) {
    case LossKind::kNone:
      return 0;
    case LossKind::kHuber:
      return s <= b2 ? 0 : -0.5 * scale / (s * std::sqrt(s));
    case LossKind::kCauchy:
      return -1.0 / (b2 * (1.0 + s / b2) * (1.0 + s / b2));
  }
  return 0;
}

bool Options::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  if (!(function_tolerance >= 0)) return fail("function_tolerance must be ≥ 0");
  if (!(gradient_tolerance >= 0)) return fail("gradient_tolerance must be ≥ 0");
  if (!(parameter_tolerance >= 0)) return fail("parameter_tolerance must be ≥ 0");
  if (!(initial_damping > 0)) return fail("initial_damping must be > 0");
  if (!(max_damping > initial_damping)) return fail("max_damping must exceed initial_damping");
  if (!(min_relative_decrease > 0 && min_relative_decrease < 1))
    return fail("min_relative_decrease must lie in (0, 1)");
  if (!(min_diagonal > 0)) return fail("min_diagonal must be > 0");
  if (num_threads < 1) return fail("num_threads must be at least 1");
  if (min_blocks_per_thread < 1) return fail("min_blocks_per_thread must be at least 1");
  if (loss.kind != LossKind::kNone && !(loss.scale > 0)) return fail("loss_scale must be > 0");
  return true;
}

double PriorRows::Cost(const Eigen::VectorXd& x) const {
  double cost = 0;
  for (int i = 0; i < size(); ++i) {
    const double r = (x[columns[i]] - mean[i]) * scale / sigma[i];
    cost += 0.5 * r * r;
  }
  return cost;
}

void PriorRows::Add(const Eigen::VectorXd& x, double* cost, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr) const {
  *cost += Cost(x);
  if (!jtj) return;
  for (int i = 0; i < size(); ++i) {
    const int c = columns[i];
    const double w = scale / sigma[i];
    (*jtj)(c, c) += w * w;
    (*jtr)[c] += w * w * (x[c] - mean[i]);
  }
}

bool StackResiduals(const LeastSquaresProblem& problem, const Eigen::VectorXd& x,
                    Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) {
  const int m = problem.NumBlocks(), k = problem.BlockSize(), n = problem.NumParameters();
  residuals->resize(m * k);
  if (jacobian) jacobian->resize(m * k, n);
  RowMajorMatrix block(k, n);
  for (int i = 0; i < m; ++i) {
    if (!problem.EvaluateBlock(i, x, residuals->data() + i * k, jacobian ? block.data() : nullptr))
      return false;
    if (jacobian) jacobian->middleRows(i * k, k) = block;
  }
  return residuals->allFinite() && (!jacobian || jacobian->allFinite());
}

namespace {

// Accumulates the normal equations of blocks [begin, end) in chunks, so that
// JᵀJ grows by matrix products rather than one rank-k update per block.
struct Partial {
  double cost = 0.0;
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  bool ok = true;
};

// IRLS: the cost ½Σρ(s) of `count` blocks' rows r (and J, if given), each
// group's rows scaled by √ρ'(s).
template <typename R, typename Jac>
double WeighRows(const Loss& loss, const std::vector<int>& groups, int count, R&& r, Jac* J) {
  double cost = 0;
  for (int i = 0, row = 0; i < count; ++i)
    for (int g : groups) {
      double rho = 0, drho = 1;
      loss.Evaluate(r.segment(row, g).squaredNorm(), &rho, &drho);
      cost += 0.5 * rho;
      const double w = std::sqrt(drho);
      r.segment(row, g) *= w;
      if (J) J->middleRows(row, g) *= w;
      row += g;
    }
  return cost;
}

void Accumulate(const LeastSquaresProblem& problem, const Eigen::VectorXd& x, int begin, int end,
                bool with_jacobian, const Loss& loss, Partial* out) {
  constexpr int kChunk = 64;
  const int k = problem.BlockSize(), n = problem.NumParameters();
  const std::vector<int> groups = problem.ResidualGroups();
  const bool robust = loss.kind != LossKind::kNone;
  if (with_jacobian) {
    out->jtj.setZero(n, n);
    out->jtr.setZero(n);
  }
  RowMajorMatrix jc(kChunk * k, n);
  Eigen::VectorXd rc(kChunk * k);
  for (int start = begin; start < end; start += kChunk) {
    const int count = std::min(kChunk, end - start);
    for (int i = 0; i < count; ++i) {
      double* J = with_jacobian ? jc.data() + i * k * n : nullptr;
      if (!problem.EvaluateBlock(start + i, x, rc.data() + i * k, J)) {
        out->ok = false;
        return;
      }
    }
    auto r = rc.head(count * k);
    if (!r.allFinite()) {
      out->ok = false;
      return;
    }
    if (!robust) out->cost += 0.5 * r.squaredNorm();
    else out->cost += WeighRows(loss, groups, count, r, with_jacobian ? &jc : nullptr);
    if (with_jacobian) {
      const auto J = jc.topRows(count * k);
      out->jtj.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
      out->jtr.noalias() += J.transpose() * r;
    }
  }
}

// How many threads share m blocks (options.num_threads, each at least
// min_blocks_per_thread), and `work(begin, end, t)` run on each's range.
int ThreadsFor(int m, const Options& options) {
  return std::max(1, std::min(options.num_threads, m / std::max(1, options.min_blocks_per_thread)));
}
template <class Work>
void ForBlockRanges(int m, int threads, const Work& work) {
  if (threads == 1) return work(0, m, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back(work, static_cast<int>(static_cast<long>(m) * t / threads),
                      static_cast<int>(static_cast<long>(m) * (t + 1) / threads), t);
  for (auto& th : pool) th.join();
}

bool Evaluate(const LeastSquaresProblem& problem, const Eigen::VectorXd& x, const Options& options,
              bool with_jacobian, double* cost, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr) {
  const int m = problem.NumBlocks(), threads = ThreadsFor(m, options);
  std::vector<Partial> parts(threads);
  ForBlockRanges(m, threads, [&](int begin, int end, int t) {
    Accumulate(problem, x, begin, end, with_jacobian, options.loss, &parts[t]);
  });
  *cost = 0.0;
  for (const Partial& p : parts) {
    if (!p.ok) return false;
    *cost += p.cost;
  }
  if (with_jacobian) {
    *jtj = parts[0].jtj;
    *jtr = parts[0].jtr;
    for (int t = 1; t < threads; ++t) {
      *jtj += parts[t].jtj;
      *jtr += parts[t].jtr;
    }
    *jtj = jtj->selfadjointView<Eigen::Lower>();
  }
  if (const PriorRows* prior = problem.Prior(); prior && !prior->empty())
    prior->Add(x, cost, with_jacobian ? jtj : nullptr, jtr);
  if (with_jacobian && (!jtj->allFinite() || !jtr->allFinite())) return false;
  return std::isfinite(*cost);
}

}  // namespace

bool ClusterScores(const LeastSquaresProblem& problem, const Eigen::VectorXd& x, const Options& options,
                   const std::vector<int>& cluster, int clusters, Eigen::MatrixXd* scores,
                   std::vector<Eigen::MatrixXd>* normals) {
  const int m = problem.NumBlocks(), k = problem.BlockSize(), n = problem.NumParameters(), threads = ThreadsFor(m, options);
  const std::vector<int> groups = problem.ResidualGroups();
  std::vector<Eigen::MatrixXd> parts(threads);
  std::vector<std::vector<Eigen::MatrixXd>> normal_parts(normals ? threads : 0);
  std::vector<char> ok(threads, 1);
  // In runs of up to kChunk consecutive blocks of one cluster, so that its
  // share of JᵀJ grows by matrix products as in Accumulate.
  constexpr int kChunk = 64;
  ForBlockRanges(m, threads, [&](int begin, int end, int t) {
    parts[t].setZero(n, clusters);
    if (normals) normal_parts[t].resize(clusters);
    RowMajorMatrix jc(kChunk * k, n);
    Eigen::VectorXd rc(kChunk * k);
    for (int start = begin; start < end && ok[t];) {
      const int g = cluster[start];
      int count = 0;
      for (; count < kChunk && start + count < end && cluster[start + count] == g; ++count) {
        ok[t] = problem.EvaluateBlock(start + count, x, rc.data() + count * k, jc.data() + count * k * n);
        if (!ok[t]) return;
      }
      start += count;
      auto r = rc.head(count * k);
      auto J = jc.topRows(count * k);
      ok[t] = r.allFinite() && J.allFinite();
      if (!ok[t]) return;
      if (options.loss.kind != LossKind::kNone) WeighRows(options.loss, groups, count, r, &J);
      parts[t].col(g).noalias() += J.transpose() * r;
      if (!normals) continue;
      Eigen::MatrixXd& B = normal_parts[t][g];
      if (B.size() == 0) B.setZero(n, n);
      B.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    }
  });
  for (int t = 0; t < threads; ++t)
    if (!ok[t]) return false;
  *scores = std::move(parts[0]);
  for (int t = 1; t < threads; ++t) *scores += parts[t];
  if (!normals) return true;
  normals->assign(clusters, Eigen::MatrixXd());
  for (int g = 0; g < clusters; ++g) {
    Eigen::MatrixXd& B = (*normals)[g];
    for (int t = 0; t < threads; ++t) {
      if (normal_parts[t][g].size() == 0) continue;
      if (B.size() == 0) B = std::move(normal_parts[t][g]);
      else B += normal_parts[t][g];
    }
    if (B.size() == 0) B.setZero(n, n);
    B = B.selfadjointView<Eigen::Lower>();
  }
  return true;
}

namespace {

std::string Sentence(const std::string& what, int iterations, double cost) {
  std::ostringstream out;
  out << what << " after " << iterations << " iterations (final cost " << cost << ").";
  return out.str();
}

}  // namespace

bool Linearize(const LeastSquaresProblem& problem, const Eigen::VectorXd& x,
               const Options& options, double* cost, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr) {
  return Evaluate(problem, x, options, true, cost, jtj, jtr);
}

bool EvaluateCost(const LeastSquaresProblem& problem, const Eigen::VectorXd& x,
                  const Options& options, double* cost) {
  return Evaluate(problem, x, options, false, cost, nullptr, nullptr);
}

namespace {

// Why a problem cannot be solved as posed, or empty when it can.
std::string Refusal(const LeastSquaresProblem& problem, const Eigen::VectorXd& x0, const Options& options) {
  std::string error;
  if (!options.IsValid(&error)) return "Invalid solver options: " + error + ".";
  const int n = problem.NumParameters();
  if (x0.size() != n) return "The start vector has the wrong size.";
  if (n == 0) return "There are no free parameters to estimate.";
  const int prior = problem.Prior() ? problem.Prior()->size() : 0;
  if (problem.NumBlocks() * problem.BlockSize() + prior < n) {
    std::ostringstream out;
    out << "There are fewer residuals (" << problem.NumBlocks() * problem.BlockSize() << ") than free parameters ("
        << n << "); add configurations or fix parameters.";
    return out.str();
  }
  return "";
}

// The damped step of eq. 18, (H + λ·diag)δ = −g; false when the damped
// matrix is not positive definite or the step is not finite.
bool DampedStep(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& diag, double lambda,
                Eigen::VectorXd* step) {
  Eigen::MatrixXd A = H;
  A.diagonal() += lambda * diag;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  *step = -ldlt.solve(g);
  return step->allFinite();
}

}  // namespace

// Longer than most: one loop whose state (x, H, g, λ, ν, the last verdict)
// every branch updates, kept together so that it reads as eqs. 18–19 and
// their stopping tests do.
Summary Solve(const LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
              const Options& options, const IterationCallback& callback) {
  Summary s;
  s.x = x0;
  s.message = Refusal(problem, x0, options);
  if (!s.message.empty()) return s;

  Eigen::VectorXd x = x0, g;
  Eigen::MatrixXd H;
  double cost = 0.0;
  if (!Linearize(problem, x, options, &cost, &H, &g)) {
    s.status = Status::kNumericalFailure;
    s.message = "The model cannot be evaluated at the start values (a tip behind a camera, "
                "parallel lines of sight, or a non-finite value); check the nominal rig.";
    return s;
  }
  s.initial_cost = cost;
  s.cost_history.push_back(cost);

  double lambda = options.initial_damping, nu = 2.0;
  bool last_accepted = true, trial_linearized = false;
  s.status = Status::kMaxIterations;
  // s.iterations counts the steps tried (accepted or not); a tolerance met
  // before a step is tried ends the count there.
  for (int iter = 1; iter <= options.max_iterations; ++iter) {
    s.iterations = iter - 1;
    if (cost == 0.0) {
      s.status = Status::kConverged;
      s.message = Sentence("Converged: the residual is exactly zero", s.iterations, cost);
      break;
    }
    const Eigen::VectorXd diag =
        H.diagonal().cwiseMax(options.min_diagonal * std::max(1.0, H.diagonal().maxCoeff()));
    // Gradient test in the scaled variables, where every column of J has unit
    // norm: max_i |J_iᵀr|/‖J_i‖ ≤ tol·‖r‖, i.e. r is orthogonal to each column
    // to within an angle of tol. Independent of the units of r and x.
    const Eigen::VectorXd scaled_gradient = g.array() / diag.array().sqrt();
    if (scaled_gradient.cwiseAbs().maxCoeff() <= options.gradient_tolerance * std::sqrt(2.0 * cost)) {
      s.status = Status::kConverged;
      s.message = Sentence("Converged: the gradient vanished", s.iterations, cost);
      break;
    }
    Eigen::VectorXd step;
    const bool solved = DampedStep(H, g, diag, lambda, &step);
    if (solved && step.norm() <= options.parameter_tolerance *
                                     (x.norm() + options.parameter_tolerance)) {
      s.status = Status::kConverged;
      s.message = Sentence("Converged: the parameter step fell below the tolerance", s.iterations, cost);
      break;
    }
    s.iterations = iter;
    double new_cost = 0.0;
    double rho = -1.0;
    Eigen::VectorXd x_new, g_new;
    Eigen::MatrixXd H_new;
    if (solved) {
      x_new = x + step;
      // Reduction predicted by the linear model: −(gᵀδ + ½δᵀHδ).
      const double predicted = -(g.dot(step) + 0.5 * step.dot(H * step));
      // After an accepted step the next is usually accepted too: linearise the
      // trial point at once (one pass instead of a cost pass and a Jacobian
      // pass). After a rejection, look at the cost alone first.
      trial_linearized = last_accepted;
      const bool evaluated = trial_linearized
                                 ? Linearize(problem, x_new, options, &new_cost, &H_new, &g_new)
                                 : EvaluateCost(problem, x_new, options, &new_cost);
      if (evaluated && predicted > 0) rho = (cost - new_cost) / predicted;
    }
    last_accepted = rho >= options.min_relative_decrease;
    if (last_accepted) {
      const double decrease = cost - new_cost;
      x = x_new;
      if (trial_linearized) {
        cost = new_cost;
        H.swap(H_new);
        g.swap(g_new);
      } else if (!Linearize(problem, x, options, &cost, &H, &g)) {
        s.status = Status::kNumericalFailure;
        s.message = "The model could not be linearised at an accepted step.";
        break;
      }
      ++s.accepted_steps;
      s.cost_history.push_back(cost);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      if (callback) {
        IterationInfo info{iter, cost, lambda, &x};
        if (!callback(info)) {
          s.status = Status::kDegenerate;
          s.message = "Stopped by a degeneracy guard.";
          break;
        }
      }
      if (decrease <= options.function_tolerance * (cost + decrease)) {
        s.status = Status::kConverged;
        s.message = Sentence("Converged: the relative cost decrease fell below the tolerance",
                             iter, cost);
        break;
      }
    } else {
      lambda *= nu;
      nu *= 2.0;
      if (lambda > options.max_damping) {
        s.status = Status::kConverged;
        s.message = Sentence("Converged: no step reduces the cost further at this precision",
                             iter, cost);
        break;
      }
    }
  }
  if (s.status == Status::kMaxIterations)
    s.message = Sentence("Stopped at the iteration limit without meeting a tolerance",
                         s.iterations, cost);
  s.x = x;
  s.final_cost = cost;
  s.normal_matrix = H;
  return s;
}

}  // namespace autocal::solver
