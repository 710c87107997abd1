// Levenberg–Marquardt on the normal equations, paper eqs. (18)–(19), with
// Marquardt's column scaling (λ multiplies diag(JᵀJ)), Nielsen's adaptive
// damping and a gain-ratio test for step acceptance. The normal equations are
// accumulated block by block without storing J, in parallel for large m.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/names.h"
#include "solver/options.h"
#include "solver/problem.h"

namespace autocal::solver {

enum class Status {
  kConverged,       // a tolerance was met: the solution is usable
  kMaxIterations,   // the iteration limit came first
  kDegenerate,      // stopped by a degeneracy guard (e.g. the task-space collapse)
  kNumericalFailure,// NaN, or no valid start
  kInvalidInput,    // options or problem rejected before solving
  kUnidentifiable,  // the solve ended, but the normal matrix is rank-deficient there (no covariance)
};
const Names<Status>& StatusNames();  // "converged", "max_iterations", ...

struct IterationInfo {
  int iteration = 0;
  double cost = 0.0;
  double damping = 0.0;
  const Eigen::VectorXd* x = nullptr;
};
// Called after every accepted step; return false to stop (status kDegenerate).
using IterationCallback = std::function<bool(const IterationInfo&)>;

struct Summary {
  Status status = Status::kInvalidInput;
  std::string message;               // one sentence
  double initial_cost = 0.0;         // ½Σr² at the start
  double final_cost = 0.0;
  int iterations = 0;                // steps tried
  int accepted_steps = 0;
  std::vector<double> cost_history;  // cost at the start and after each accepted step
  Eigen::VectorXd x;                 // final free parameters
  Eigen::MatrixXd normal_matrix;     // JᵀJ at x (for covariance)
  bool IsSolutionUsable() const { return status == Status::kConverged; }
};

Summary Solve(const LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
              const Options& options, const IterationCallback& callback = nullptr);

// ½Σr², JᵀJ and Jᵀr at x; false if a block is outside the domain.
bool Linearize(const LeastSquaresProblem& problem, const Eigen::VectorXd& x,
               const Options& options, double* cost, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr);
bool EvaluateCost(const LeastSquaresProblem& problem, const Eigen::VectorXd& x,
                  const Options& options, double* cost);

// Each cluster's score: column cluster[i] of `scores` (NumParameters ×
// clusters) sums block i's Jᵀr, its rows weighted by the robust loss as the
// solver weights them (√ρ'(s) per residual group) — the sums a
// cluster-robust covariance is made of. In parallel, as the normal
// equations are. With `normals`, also each cluster's share of the normal
// matrix, J̃ᵀJ̃ over its blocks (n × n, full). False outside the domain.
bool ClusterScores(const LeastSquaresProblem& problem, const Eigen::VectorXd& x, const Options& options,
                   const std::vector<int>& cluster, int clusters, Eigen::MatrixXd* scores,
                   std::vector<Eigen::MatrixXd>* normals = nullptr);

}  // namespace autocal::solver
