// The paper's Section 5 example (docs/ARCHITECTURE.md §6): recovered to 1e-8 from φ0 with
// the image-space residual; the task-space residual collapses from φ0 (reported
// as a failure) and converges from 30 % of φ0's offset.
#include <gtest/gtest.h>

#include "solver/calibration.h"
#include "solver/identifiability.h"
#include "tests/common/rigs.h"

namespace autocal::solver {
namespace {

using testing::PaperOrder;
using testing::PaperRig;
using testing::PaperStart;
using testing::PaperTruth;

double MaxError(const model::Rig& rig) {
  double worst = 0;
  for (size_t i = 0; i < PaperOrder().size(); ++i)
    worst = std::max(worst, std::abs(rig.params[rig.params.Find(PaperOrder()[i])].value - PaperTruth()[i]));
  return worst;
}

model::Rig StartAt(double fraction) {
  std::vector<double> v;
  for (size_t i = 0; i < PaperTruth().size(); ++i)
    v.push_back(PaperTruth()[i] + fraction * (PaperStart()[i] - PaperTruth()[i]));
  return PaperRig(v);
}

TEST(SolverSection5, HasEightyOneConfigurationsAllInView) {
  EXPECT_EQ(testing::PaperSamples().size(), 81u);
}

TEST(SolverSection5, ImageSpaceRecoversEveryParameterFromPhi0) {
  const auto samples = testing::PaperSamples();
  CalibrationOptions o;
  o.residual = model::ResidualKind::kImage;
  const CalibrationResult r = Calibrate(PaperRig(PaperStart()), samples, o);
  ASSERT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT(MaxError(r.rig), 1e-8);
  // head.0.s was fixed and stays at 0.1; it has no std.
  const int s0 = r.rig.params.Find("head.0.s");
  EXPECT_EQ(r.rig.params[s0].value, 0.1);
  EXPECT_TRUE(std::isnan(r.std_dev[s0]));
  EXPECT_EQ(r.free.size(), 12u);
  EXPECT_LT(r.final_cost, 1e-25);
}

TEST(SolverSection5, TaskSpaceFromPhi0EndsInTheReportedCollapse) {
  const auto samples = testing::PaperSamples();
  CalibrationOptions o;
  o.residual = model::ResidualKind::kTask;
  const CalibrationResult r = Calibrate(PaperRig(PaperStart()), samples, o);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_FALSE(r.IsSolutionUsable());
  EXPECT_NE(r.message.find("collapsed"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("residual: image"), std::string::npos) << r.message;  // the fix
}

TEST(SolverSection5, TaskSpaceWithoutTheGuardConvergesToAWrongZero) {
  // Why the guard exists: unguarded, LM "converges" with tiny cost to shrunken lengths.
  const auto samples = testing::PaperSamples();
  CalibrationOptions o;
  o.residual = model::ResidualKind::kTask;
  o.collapse_ratio = 1e-12;
  const CalibrationResult r = Calibrate(PaperRig(PaperStart()), samples, o);
  EXPECT_GT(MaxError(r.rig), 0.5);
  EXPECT_LT(std::abs(r.rig.params[r.rig.params.Find("arm.1.a")].value), 0.2);
}

TEST(SolverSection5, TaskSpaceFromThirtyPercentOfTheOffsetConverges) {
  const auto samples = testing::PaperSamples();
  CalibrationOptions o;
  o.residual = model::ResidualKind::kTask;
  const CalibrationResult r = Calibrate(StartAt(0.3), samples, o);
  ASSERT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT(MaxError(r.rig), 1e-8);
}

TEST(SolverSection5, IllConditionedButIdentifiableAtTheTruth) {
  // docs/ARCHITECTURE.md §6: the Jacobian's condition number at the truth is about 3·10^5.
  const auto report = AnalyzeIdentifiability(PaperRig(PaperTruth()), testing::PaperSamples(),
                                             model::ResidualKind::kImage);
  EXPECT_TRUE(report.Identifiable()) << report.message;
  EXPECT_EQ(report.rank, 12);
  EXPECT_GT(report.raw_condition_number, 1e5);
  EXPECT_LT(report.raw_condition_number, 1e6);
}

TEST(SolverSection5, NoisyDataGivesStdThatCoversTheError) {
  // With noise the estimate is off by about its std: |error| < 5σ for every parameter.
  model::Rig truth = PaperRig(PaperTruth());
  const auto samples = sim::VisibleSamples(
      sim::SimulateSamples(truth, testing::PaperConfigurations(), {1e-6, 7}));
  const CalibrationResult r = Calibrate(PaperRig(PaperStart()), samples, CalibrationOptions());
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  EXPECT_NEAR(r.sigma, 1e-6, 3e-7);
  for (int i : r.free) {
    const double err = std::abs(r.rig.params[i].value - truth.params[i].value);
    EXPECT_LT(err, 5 * r.std_dev[i]) << r.rig.params[i].name;
  }
}

}  // namespace
}  // namespace autocal::solver
