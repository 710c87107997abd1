// Calibration of a rig from samples: the closed-loop least-squares problem over
// the free parameters, solved by Levenberg–Marquardt (eqs. 18–19), with the
// covariance (CᵀC)⁻¹σ̂² and the guard against the task-space collapse
// (docs/ARCHITECTURE.md §6: eq. 13 is zero for f → ∞ and all lengths → 0, whatever the data).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/loop.h"
#include "model/rig.h"
#include "solver/lm.h"
#include "solver/options.h"
#include "solver/prior.h"
#include "solver/problem.h"
#include "solver/tip_uncertainty.h"

namespace autocal::solver {

// The loop residual of every sample as a least-squares problem in the free
// parameters of a rig.
class CalibrationProblem final : public LeastSquaresProblem {
 public:
  CalibrationProblem(const model::LoopModel& model, const model::ParameterTable& table,
                     const std::vector<model::Sample>& samples, model::ResidualKind kind);

  int NumParameters() const override { return static_cast<int>(free_.size()); }
  int NumBlocks() const override { return static_cast<int>(samples_.size()); }
  int BlockSize() const override { return model_.ResidualSize(kind_); }
  bool EvaluateBlock(int block, const Eigen::VectorXd& x, double* residual,
                     double* jacobian) const override;
  std::vector<int> ResidualGroups() const override;  // one group per camera (image space)
  // The free parameters' priors (model::Parameter::prior_sigma), their rows
  // in units of `scale` (SetPriorScale; 1 at first).
  const PriorRows* Prior() const override { return &prior_; }
  void SetPriorScale(double scale) { prior_.scale = scale; }

  Eigen::VectorXd FreeValues() const;                        // x from the table
  Eigen::VectorXd FullValues(const Eigen::VectorXd& x) const;  // table values with x
  const std::vector<int>& free() const { return free_; }
  // The first sample the model cannot evaluate at x, with the reason; −1 if none.
  int FirstInvalidSample(const Eigen::VectorXd& x, std::string* reason) const;

 private:
  const model::LoopModel& model_;
  Eigen::VectorXd full_;
  std::vector<int> free_;
  std::vector<int> column_of_;
  const std::vector<model::Sample>& samples_;
  model::ResidualKind kind_;
  PriorRows prior_;
};


struct RejectedSample {
  int sample = 0;                // index into the input samples (0-based)
  double residual_norm = 0;      // ‖r‖ of the sample at the final estimate
  Eigen::VectorXd residual;      // its rows, u_left [v_left] u_right [v_right] (or x y z)
};

struct Correlation {
  std::string a, b;
  double rho = 0;
};

struct CalibrationResult {
  Status status = Status::kInvalidInput;
  std::string message;
  model::Rig rig;                  // the estimate (start values where not free)
  std::vector<int> free;           // indices into rig.params
  Eigen::VectorXd std_dev;         // per table entry; NaN where fixed or undetermined
  Eigen::MatrixXd covariance;      // free × free, (CᵀC)⁻¹σ̂² (under a loss σ_ψ²(JᵀJ)⁻¹), widened for moves (moves)
  // Moves of the arm whose samples (model::Sample::move) share much of their
  // tracking error, which σ̂²A⁻¹ would count as independent: the covariance
  // is σ̂²A⁻¹ widened by move_widening, the median over the parameters of
  // their std from the delete-one-cluster jackknife (each settled sample with
  // the halves of the moves at it) over σ̂²A⁻¹'s
  // (solver/covariance.h, WidenForMoves), never below 1. moves 0: none, and the
  // covariance is σ̂²A⁻¹.
  int moves = 0;
  double move_widening = 1;
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;               // LM steps tried, over every solve (outlier rejection repeats it)
  int accepted_steps = 0;           // of which accepted: cost_history has a point after each
  std::vector<double> cost_history;  // the cost at each solve's start and after each accepted step
  int num_residuals = 0;
  double rms = 0;                  // sqrt(Σr²/N) of the residual solved (image units, or length for task space)
  // σ̂, the scale of the covariance: sqrt(Σr²/(N − n)) of the residual
  // solved, or with a robust loss the M-estimator's σ_ψ (solver/covariance.h,
  // CovarianceUnderLoss).
  double sigma = 0;
  // The image-space figures at the estimate, whatever residual was solved:
  // the ones validation and the report compare (model::ImageUnit). Equal to
  // rms and sigma after an image-space fit.
  int num_image_residuals = 0;
  double image_rms = NAN, image_sigma = NAN;
  Eigen::MatrixXd normal_matrix;   // free × free JᵀJ at the estimate (the information, before σ̂²)
  model::ResidualKind residual = model::ResidualKind::kImage;
  LossKind loss = LossKind::kNone;
  double loss_scale = 0;
  std::vector<RejectedSample> rejected;  // empty unless reject_outliers found some
  int rejection_rounds = 0;
  std::vector<Correlation> correlations;  // |ρ| > correlation_threshold, strongest first
  double correlation_threshold = 0.9;
  TipUncertainty tip_uncertainty;
  // With priors (model::Parameter::prior_sigma): the σ̂ their rows were
  // scaled by (0 without), and what each holds (solver/prior.h).
  double prior_scale = 0;
  std::vector<PriorHold> priors;
  bool IsSolutionUsable() const { return status == Status::kConverged; }
};

// A result is usable only when the solve converged and the covariance exists:
// a rank-deficient normal matrix at the estimate gives Status::kUnidentifiable,
// with the null directions named and the fix said.
CalibrationResult Calibrate(const model::Rig& start, const std::vector<model::Sample>& samples,
                            const CalibrationOptions& options);

// The fit's figures in one line, as every output prints them: RMS and σ̂ of
// the image residuals (and the residual solved, for task space), the scale
// of the std when a robust loss makes it differ from σ̂, counts, iterations,
// and the widening for moves' shared errors.
std::string FitFigures(const CalibrationResult& result, const std::string& length_unit);

// A few lines for a person: status, residual and RMS (in `length_unit` for the
// task-space residual, model::ImageUnit for image space), costs, rejected
// samples, strong correlations and the predicted tip uncertainty.
std::string BriefReport(const CalibrationResult& result, const std::string& length_unit);

// RMS and σ̂ of the image-space residual of `samples` at `rig` (NaN when a
// sample cannot be projected); `free` is the number of parameters estimated.
void ImageFigures(const model::Rig& rig, const std::vector<model::Sample>& samples, int free, int* count,
                  double* rms, double* sigma);

// Covariance (JᵀJ)⁻¹σ̂² of the free parameters, computed in column-scaled
// variables; false (and NaN) when JᵀJ is numerically singular.
bool Covariance(const Eigen::MatrixXd& jtj, double sigma2, Eigen::MatrixXd* covariance);

}  // namespace autocal::solver
