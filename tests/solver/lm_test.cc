// The Levenberg–Marquardt core on small problems with known answers.
#include <gtest/gtest.h>

#include "solver/lm.h"

namespace autocal::solver {
namespace {

// Fits y = a·exp(b·t) to exact data: a zero-residual problem with a curved valley.
class ExpFit final : public LeastSquaresProblem {
 public:
  ExpFit(double a, double b, int m) : a_(a), b_(b), m_(m) {}
  int NumParameters() const override { return 2; }
  int NumBlocks() const override { return m_; }
  int BlockSize() const override { return 1; }
  bool EvaluateBlock(int i, const Eigen::VectorXd& x, double* r, double* J) const override {
    const double t = 3.0 * i / m_;
    const double e = std::exp(x[1] * t);
    r[0] = x[0] * e - a_ * std::exp(b_ * t);
    if (J) {
      J[0] = e;
      J[1] = x[0] * t * e;
    }
    return true;
  }

 private:
  double a_, b_;
  int m_;
};

// Rosenbrock as least squares: r = (10(y − x²), 1 − x).
class Rosenbrock final : public LeastSquaresProblem {
 public:
  int NumParameters() const override { return 2; }
  int NumBlocks() const override { return 1; }
  int BlockSize() const override { return 2; }
  bool EvaluateBlock(int, const Eigen::VectorXd& x, double* r, double* J) const override {
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    if (J) {
      J[0] = -20 * x[0];
      J[1] = 10;
      J[2] = -1;
      J[3] = 0;
    }
    return true;
  }
};

TEST(SolverLm, FitsAnExponentialExactly) {
  ExpFit problem(2.0, -1.5, 30);
  const Summary s = Solve(problem, Eigen::Vector2d(1.0, 0.0), Options());
  ASSERT_EQ(s.status, Status::kConverged) << s.message;
  EXPECT_NEAR(s.x[0], 2.0, 1e-10);
  EXPECT_NEAR(s.x[1], -1.5, 1e-10);
  EXPECT_LT(s.final_cost, 1e-20);
  EXPECT_EQ(s.cost_history.front(), s.initial_cost);
  EXPECT_EQ(s.cost_history.back(), s.final_cost);
  for (size_t i = 1; i < s.cost_history.size(); ++i)
    EXPECT_LE(s.cost_history[i], s.cost_history[i - 1]);  // accepted steps never increase it
}

TEST(SolverLm, SolvesRosenbrockFromTheClassicStart) {
  Rosenbrock problem;
  const Summary s = Solve(problem, Eigen::Vector2d(-1.2, 1.0), Options());
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_NEAR(s.x[0], 1.0, 1e-9);
  EXPECT_NEAR(s.x[1], 1.0, 1e-9);
}

TEST(SolverLm, ReportsTheIterationLimit) {
  Rosenbrock problem;
  Options o;
  o.max_iterations = 2;
  const Summary s = Solve(problem, Eigen::Vector2d(-1.2, 1.0), o);
  EXPECT_EQ(s.status, Status::kMaxIterations);
  EXPECT_FALSE(s.IsSolutionUsable());
  EXPECT_NE(s.message.find("iteration limit"), std::string::npos);
}

TEST(SolverLm, ParallelAccumulationEqualsSerial) {
  ExpFit problem(2.0, -1.5, 10000);
  Options serial, parallel;
  serial.num_threads = 1;
  parallel.num_threads = 2;
  parallel.min_blocks_per_thread = 100;
  double c1, c2;
  Eigen::MatrixXd H1, H2;
  Eigen::VectorXd g1, g2;
  const Eigen::Vector2d x(1.0, 0.3);
  ASSERT_TRUE(Linearize(problem, x, serial, &c1, &H1, &g1));
  ASSERT_TRUE(Linearize(problem, x, parallel, &c2, &H2, &g2));
  EXPECT_NEAR(c1, c2, 1e-12 * c1);
  EXPECT_LT((H1 - H2).norm(), 1e-12 * H1.norm());
  EXPECT_LT((g1 - g2).norm(), 1e-12 * g1.norm());
}

// The clusters' scores and shares of the normal matrix add up to Jᵀr and
// JᵀJ, also with the robust loss's weights and with a cluster split between
// the threads' ranges (the covariance's jackknife leaves each out of them).
TEST(SolverLm, ClusterScoresAndNormalsSumToTheNormalEquations) {
  ExpFit problem(2.0, -1.5, 1001);
  const Eigen::Vector2d x(1.0, 0.3);
  for (const LossKind loss : {LossKind::kNone, LossKind::kHuber}) {
    Options options;
    options.num_threads = 2;
    options.min_blocks_per_thread = 100;
    options.loss.kind = loss;
    options.loss.scale = 0.05;
    std::vector<int> cluster(problem.NumBlocks());
    for (int i = 0; i < problem.NumBlocks(); ++i) cluster[i] = (i / 7) % 5;  // cluster 1 spans the threads' seam
    double cost;
    Eigen::MatrixXd H, scores;
    Eigen::VectorXd g;
    std::vector<Eigen::MatrixXd> normals;
    ASSERT_TRUE(Linearize(problem, x, options, &cost, &H, &g));
    ASSERT_TRUE(ClusterScores(problem, x, options, cluster, 5, &scores, &normals));
    ASSERT_EQ(normals.size(), 5u);
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(2, 2);
    for (const Eigen::MatrixXd& B : normals) {
      ASSERT_EQ(B.rows(), 2);
      EXPECT_LT((B - B.transpose()).norm(), 1e-12 * B.norm());
      sum += B;
    }
    EXPECT_LT((sum - H).norm(), 1e-10 * H.norm());
    EXPECT_LT((scores.rowwise().sum() - g).norm(), 1e-10 * g.norm());
    // Cluster 3 alone, by hand.
    Eigen::Matrix2d B3 = Eigen::Matrix2d::Zero();
    for (int i = 0; i < problem.NumBlocks(); ++i) {
      if (cluster[i] != 3) continue;
      double r, J[2];
      problem.EvaluateBlock(i, x, &r, J);
      const Eigen::Vector2d j(J[0], J[1]);
      B3 += j * j.transpose();
    }
    if (loss == LossKind::kNone) {
      EXPECT_LT((normals[3] - B3).norm(), 1e-12 * B3.norm());
    }
  }
}

TEST(SolverLm, RejectsInvalidOptionsWithAMessage) {
  Options o;
  o.initial_damping = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("initial_damping"), std::string::npos);
  Rosenbrock problem;
  const Summary s = Solve(problem, Eigen::Vector2d(0, 0), o);
  EXPECT_EQ(s.status, Status::kInvalidInput);
  EXPECT_NE(s.message.find("initial_damping"), std::string::npos);
}

TEST(SolverLm, RefusesFewerResidualsThanParameters) {
  ExpFit problem(1, 1, 1);
  const Summary s = Solve(problem, Eigen::Vector2d(0, 0), Options());
  EXPECT_EQ(s.status, Status::kInvalidInput);
  EXPECT_NE(s.message.find("fewer residuals"), std::string::npos);
}

}  // namespace
}  // namespace autocal::solver
