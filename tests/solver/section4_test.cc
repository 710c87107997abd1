// The paper's Section 4 cases as tests of the identifiability report
// (docs/ARCHITECTURE.md §6 records what an independent implementation measured).
#include <gtest/gtest.h>

#include <set>

#include "solver/identifiability.h"
#include "tests/common/rigs.h"

namespace autocal::solver {
namespace {

using model::ResidualKind;

std::vector<model::Sample> SamplesOf(const model::Rig& rig,
                                     const std::vector<Eigen::VectorXd>& configurations) {
  const auto sims = sim::SimulateSamples(rig, configurations, {});
  return sim::VisibleSamples(sims);
}

std::set<std::string> Members(const Direction& d) {
  std::set<std::string> names;
  for (const auto& m : d.members) names.insert(m.first);
  return names;
}

double Component(const Direction& d, const std::string& name) {
  for (const auto& m : d.members)
    if (m.first == name) return m.second;
  return 0.0;
}

class Section4 : public ::testing::TestWithParam<ResidualKind> {};

// (a) Parallel head axes with D-H links: s0, s̃1, s̃2 move together (eq. 28).
TEST_P(Section4, ParallelHeadAxesGiveTheDependentGroupOfEq28) {
  const model::Rig rig = testing::Spatial3DRig(/*hayati_head1=*/false);
  const auto samples = SamplesOf(rig, testing::Spatial3DConfigurations());
  ASSERT_EQ(samples.size(), testing::Spatial3DConfigurations().size());
  const IdentifiabilityReport r = AnalyzeIdentifiability(rig, samples, GetParam());
  EXPECT_FALSE(r.Identifiable());
  EXPECT_EQ(r.rank, r.num_free - 1);
  ASSERT_GE(r.directions.size(), 1u);
  const Direction& d = r.directions.front();
  EXPECT_TRUE(d.null);
  EXPECT_FALSE(d.is_scale);
  EXPECT_EQ(Members(d), (std::set<std::string>{"arm.0.s", "head.1.s", "head.2.s"})) << r.message;
  // A shift of everything along the base z axis: arm.0.s and head.2.s with one
  // sign, head.1.s with the other.
  EXPECT_GT(Component(d, "arm.0.s") * Component(d, "head.2.s"), 0);
  EXPECT_LT(Component(d, "arm.0.s") * Component(d, "head.1.s"), 0);
  EXPECT_NE(r.message.find("head.1.s"), std::string::npos);
  EXPECT_NE(r.message.find("Hayati"), std::string::npos);  // says what to do
}

// Two null directions at once (parallel D-H head axes, and no length fixed):
// each is named by itself, the scale with all lengths and the shift along the
// parallel axes with its three offsets only, not the mixtures an SVD gives,
// and each with its own fix.
TEST_P(Section4, SimultaneousNullDirectionsAreNamedApart) {
  model::Rig rig = testing::Spatial3DRig(/*hayati_head1=*/false);
  rig.params[rig.params.Find("head.0.s")].free = true;  // no length fixed: the scale is free too
  const IdentifiabilityReport r =
      AnalyzeIdentifiability(rig, SamplesOf(rig, testing::Spatial3DConfigurations()), GetParam());
  EXPECT_EQ(r.rank, r.num_free - 2) << r.message;
  std::vector<const Direction*> nulls;
  for (const Direction& d : r.directions)
    if (d.null) nulls.push_back(&d);
  ASSERT_EQ(nulls.size(), 2u) << r.message;
  EXPECT_TRUE(nulls[0]->is_scale);
  EXPECT_EQ(nulls[0]->kind, "scale");
  EXPECT_EQ(nulls[1]->kind, "parallel axes") << r.message;
  EXPECT_EQ(Members(*nulls[1]), (std::set<std::string>{"arm.0.s", "head.1.s", "head.2.s"})) << r.message;
  EXPECT_TRUE(Members(*nulls[1]).count(nulls[1]->fix)) << nulls[1]->fix;
  EXPECT_NE(r.message.find("Null direction 1 of 2 (scale)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("Null direction 2 of 2 (parallel axes)"), std::string::npos) << r.message;
  // Fixing what the report names removes both.
  model::Rig fixed = rig;
  fixed.params[fixed.params.Find(nulls[1]->fix)].free = false;
  fixed.params[fixed.params.Find("head.0.s")].free = false;
  EXPECT_TRUE(AnalyzeIdentifiability(fixed, SamplesOf(fixed, testing::Spatial3DConfigurations()), GetParam())
                  .Identifiable());
}

TEST_P(Section4, AHayatiHead1RemovesTheGroup) {
  const model::Rig rig = testing::Spatial3DRig(/*hayati_head1=*/true);
  const IdentifiabilityReport r =
      AnalyzeIdentifiability(rig, SamplesOf(rig, testing::Spatial3DConfigurations()), GetParam());
  EXPECT_TRUE(r.Identifiable()) << r.message;
  EXPECT_EQ(r.rank, r.num_free);
  for (const Direction& d : r.directions) EXPECT_FALSE(d.null);
}

// (b) No length fixed: the loop equations scale (eq. 29); fix one length.
TEST_P(Section4, NoLengthFixedNamesTheScaleDirection) {
  model::Rig rig = testing::Spatial3DRig(/*hayati_head1=*/true);
  rig.params[rig.params.Find("head.0.s")].free = true;
  const IdentifiabilityReport r =
      AnalyzeIdentifiability(rig, SamplesOf(rig, testing::Spatial3DConfigurations()), GetParam());
  EXPECT_FALSE(r.Identifiable());
  EXPECT_EQ(r.rank, r.num_free - 1);
  ASSERT_EQ(r.directions.size(), 1u) << FormatReport(r);
  const Direction& d = r.directions.front();
  EXPECT_TRUE(d.null);
  EXPECT_TRUE(d.is_scale);
  // Every member is a length, and no angle or focal length takes part.
  for (const auto& m : d.members) {
    const int i = rig.params.Find(m.first);
    EXPECT_TRUE(rig.params[i].is_length) << m.first;
  }
  EXPECT_NE(r.message.find("fix one length"), std::string::npos) << r.message;
}

INSTANTIATE_TEST_SUITE_P(BothResiduals, Section4,
                         ::testing::Values(ResidualKind::kImage, ResidualKind::kTask),
                         [](const auto& info) { return std::string(model::ResidualKindNames()(info.param)); });

// (c) P kept in the plane perpendicular to z̃0 through both focal points (the
// planar Section 5 rig): Γ(z̃0) = 0, so the task-space column of head.1.s vanishes.
model::Rig PlanarWithHead1S(int camera_dimensions) {
  model::Rig rig = testing::PaperRig(testing::PaperTruth());
  rig.layout.left.dimensions = rig.layout.right.dimensions = camera_dimensions;
  model::Rig out(rig.layout);
  for (int i = 0; i < rig.params.size(); ++i) out.params[i] = rig.params[i];
  out.params[out.params.Find("head.1.s")].free = true;
  return out;
}

TEST(SolverSection4, NotExcitingDataLeavesHead1SUnidentifiableInTaskSpace) {
  const model::Rig rig = PlanarWithHead1S(1);
  const IdentifiabilityReport r =
      AnalyzeIdentifiability(rig, SamplesOf(rig, testing::PaperConfigurations()), ResidualKind::kTask);
  EXPECT_FALSE(r.Identifiable());
  ASSERT_EQ(r.zero_columns.size(), 1u) << FormatReport(r);
  EXPECT_EQ(r.zero_columns.front(), "head.1.s");
  EXPECT_NE(r.message.find("head.1.s changes no residual"), std::string::npos) << r.message;
}

TEST(SolverSection4, ImageSpaceWithOneDimensionalCamerasCannotSeeIt) {
  // Moving head.1.s shifts the base, the arm and the left camera together along
  // z̃0, which is the right camera's y axis. The left camera sees nothing move;
  // the right camera sees the tip move along its y axis, i.e. in v only. With
  // u-only cameras no residual changes, so head.1.s is unidentifiable here too.
  const model::Rig rig = PlanarWithHead1S(1);
  const IdentifiabilityReport r =
      AnalyzeIdentifiability(rig, SamplesOf(rig, testing::PaperConfigurations()), ResidualKind::kImage);
  EXPECT_FALSE(r.Identifiable());
  ASSERT_EQ(r.zero_columns.size(), 1u) << FormatReport(r);
  EXPECT_EQ(r.zero_columns.front(), "head.1.s");
}

TEST(SolverSection4, ImageSpaceWithTwoDimensionalCamerasIdentifiesIt) {
  // The same data measured in v as well: the shift along the right camera's y
  // axis moves v_right, so the image-space residual identifies head.1.s even
  // though the task-space residual still cannot (the triangulated point moves
  // with the arm: eq. 12's Γ(z̃0) is still 0).
  const model::Rig rig = PlanarWithHead1S(2);
  const auto samples = SamplesOf(rig, testing::PaperConfigurations());
  const IdentifiabilityReport image = AnalyzeIdentifiability(rig, samples, ResidualKind::kImage);
  EXPECT_TRUE(image.Identifiable()) << FormatReport(image);
  const IdentifiabilityReport task = AnalyzeIdentifiability(rig, samples, ResidualKind::kTask);
  EXPECT_FALSE(task.Identifiable());
  ASSERT_EQ(task.zero_columns.size(), 1u) << FormatReport(task);
  EXPECT_EQ(task.zero_columns.front(), "head.1.s");
}

}  // namespace
}  // namespace autocal::solver
