// A nonlinear least-squares problem as the solver sees it: m blocks of equal
// size (one block per configuration), each with a residual and its Jacobian
// with respect to the n free parameters. The cost is ½·Σ‖r_i‖² (paper eq. 18's
// criterion with λ = 0).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace autocal::solver {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A Gaussian prior on some of the free parameters as pseudo-observations:
// one row (x_c − mean)·scale/sigma per entry, outside any robust loss. With
// `scale` the data's σ̂ a row weighs as a measurement of that parameter with
// std sigma, so that σ̂²(JᵀJ + W)⁻¹ is the MAP estimate's covariance and a
// direction the data leave free keeps the prior's std.
struct PriorRows {
  std::vector<int> columns;    // into the free parameters
  Eigen::VectorXd mean, sigma;  // per row
  double scale = 1;

  int size() const { return static_cast<int>(columns.size()); }
  bool empty() const { return columns.empty(); }
  // ½Σ row² at x.
  double Cost(const Eigen::VectorXd& x) const;
  // Adds the rows' cost and, when jtj is not null, their JᵀJ (diagonal) and Jᵀr.
  void Add(const Eigen::VectorXd& x, double* cost, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr) const;
};

class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual int NumParameters() const = 0;
  virtual int NumBlocks() const = 0;
  virtual int BlockSize() const = 0;
  // Residual (BlockSize values) and, when `jacobian` is not null, its Jacobian
  // (BlockSize × NumParameters, row-major) at x. Returns false when x is outside
  // the model's domain for this block (e.g. the tip behind a camera).
  virtual bool EvaluateBlock(int block, const Eigen::VectorXd& x, double* residual,
                             double* jacobian) const = 0;
  // The rows of a block fall into groups to which a robust loss applies
  // separately (e.g. one group per camera); sizes add up to BlockSize().
  virtual std::vector<int> ResidualGroups() const { return {BlockSize()}; }
  // Rows beyond the blocks that the solver adds to every cost and normal
  // matrix (a prior); none by default. StackResiduals leaves them out.
  virtual const PriorRows* Prior() const { return nullptr; }
};

// All blocks stacked: r (m·k) and J (m·k × n). For analysis, not the solver's hot
// path. Returns false if any block is outside the domain.
bool StackResiduals(const LeastSquaresProblem& problem, const Eigen::VectorXd& x,
                    Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian);

}  // namespace autocal::solver
