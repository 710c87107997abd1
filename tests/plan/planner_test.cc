// The planner (plan/planner.h) on the default experiment's rig: limits, the
// truth's view, determinism, the incremental form, head runs, exclusions, and
// that a plan is worth having (it beats random configurations from the same
// candidates on its criterion and on image coverage).
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "config/experiment.h"
#include "model/body.h"
#include "model/loop.h"
#include "plan/planner.h"

namespace autocal::plan {
namespace {

struct PlanSetup {
  model::Rig nominal, truth;
  Options options;
};

// samples/default.yaml: a PUMA 560 within its published limits, a verging head.
PlanSetup Default() {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/default.yaml", &e, &error))
      << error.Format();
  PlanSetup s{e.rig, e.simulation() ? e.simulation()->truth : e.rig, e.plan};
  s.options.candidates = 4000;  // small, for speed; the bench uses 10⁵
  s.options.count = 30;
  return s;
}

TEST(Planner, RespectsTheLimitsAndTheTruthSeesEveryTip) {
  const PlanSetup s = Default();
  const Plan plan = PlanConfigurations(s.nominal, s.options);
  ASSERT_TRUE(plan.summary.ok) << plan.summary.message;
  ASSERT_EQ(plan.configurations.size(), 30u);
  const model::LoopModel truth(s.truth.layout);
  const Eigen::VectorXd values = s.truth.params.Values();
  for (const Eigen::VectorXd& q : plan.configurations) {
    for (int k = 0; k < q.size(); ++k) {
      EXPECT_GE(q[k], s.nominal.layout.Limit(k).first) << "reading " << k;
      EXPECT_LE(q[k], s.nominal.layout.Limit(k).second) << "reading " << k;
    }
    // Planned on the nominal rig, the tip is still in view of the true one:
    // the 20 px margin covers the nominal's error of a few mm and mrad.
    const model::Prediction p = truth.Predict(values.data(), q);
    EXPECT_TRUE(p.in_front_left && p.in_front_right);
    EXPECT_TRUE(s.truth.layout.left.InImage(p.uv_left[0], p.uv_left[1]));
    EXPECT_TRUE(s.truth.layout.right.InImage(p.uv_right[0], p.uv_right[1]));
    const model::ArmBody body = model::ArmBodyAt(s.truth, q, s.options.body);
    EXPECT_FALSE(model::TipHidden(body, truth.BaseFromLeft(values.data(), q.data()).translation()));
    EXPECT_FALSE(model::TipHidden(body, truth.BaseFromRight(values.data(), q.data()).translation()));
  }
}

TEST(Planner, TheSameSeedGivesTheSamePlanAnotherSeedAnother) {
  const PlanSetup s = Default();
  const Plan a = PlanConfigurations(s.nominal, s.options), b = PlanConfigurations(s.nominal, s.options);
  Options other = s.options;
  other.seed = s.options.seed + 1;
  const Plan c = PlanConfigurations(s.nominal, other);
  ASSERT_EQ(a.configurations.size(), b.configurations.size());
  for (size_t i = 0; i < a.configurations.size(); ++i) EXPECT_EQ(a.configurations[i], b.configurations[i]);
  EXPECT_NE(a.configurations.front(), c.configurations.front());
}

// The live loop's form: the next best configuration, one at a time, is the
// batch's greedy design (without exchange and runs, which reorder it).
TEST(Planner, IncrementalChoicesEqualTheBatchGreedyDesign) {
  PlanSetup s = Default();
  s.options.exchange_passes = 0;
  s.options.min_run = 1;
  Planner batch(s.nominal, s.options);
  ASSERT_TRUE(batch.ok()) << batch.message();
  const Plan plan = batch.Batch();
  Planner incremental(s.nominal, s.options);
  std::set<std::vector<double>> chosen;
  for (int k = 0; k < s.options.count; ++k) {
    const int next = incremental.NextBest();
    ASSERT_GE(next, 0);
    incremental.AddCandidate(next);
    const Eigen::VectorXd& q = incremental.Candidate(next);
    chosen.insert(std::vector<double>(q.data(), q.data() + q.size()));
  }
  ASSERT_EQ(plan.configurations.size(), chosen.size());
  for (const Eigen::VectorXd& q : plan.configurations)
    EXPECT_TRUE(chosen.count(std::vector<double>(q.data(), q.data() + q.size())));
}

// Configurations already visited count: the next best one differs.
TEST(Planner, VisitedConfigurationsChangeTheNextBest) {
  const PlanSetup s = Default();
  Planner planner(s.nominal, s.options);
  ASSERT_TRUE(planner.ok());
  const int first = planner.NextBest();
  planner.AddVisited(planner.Candidate(first));
  EXPECT_NE(planner.NextBest(), first);
}

TEST(Planner, BeatsRandomConfigurationsFromTheSameCandidates) {
  const PlanSetup s = Default();
  Planner planner(s.nominal, s.options);
  ASSERT_TRUE(planner.ok());
  const Plan random = planner.RandomDesign(s.options.count, 5);
  const Plan plan = planner.Batch();
  // log det of the scaled information: each unit is a factor e in the volume
  // of the confidence ellipsoid.
  EXPECT_GT(plan.summary.log_det, random.summary.log_det + 10) << plan.summary.log_det << " " << random.summary.log_det;
  EXPECT_GE(plan.summary.cells_left + plan.summary.cells_right, random.summary.cells_left + random.summary.cells_right);
  // Ordered for the robot: far less joint travel than in random order.
  EXPECT_LT(plan.summary.travel, 0.8 * plan.summary.random_travel);
  // Each criterion's own plan is at least as good on it as the D plan.
  for (Criterion c : {Criterion::kAIntrinsics, Criterion::kATip}) {
    Options o = s.options;
    o.criterion = c;
    const Plan own = PlanConfigurations(s.nominal, o);
    ASSERT_TRUE(own.summary.ok) << own.summary.message;
    EXPECT_LE(planner.Evaluate(own.configurations, c), planner.Evaluate(plan.configurations, c)) << CriterionNames()(c);
  }
}

TEST(Planner, EveryHeadPoseHoldsARunOfConfigurations) {
  PlanSetup s = Default();
  s.options.min_run = 5;
  const Plan plan = PlanConfigurations(s.nominal, s.options);
  ASSERT_TRUE(plan.summary.ok) << plan.summary.message;
  std::map<int, int> runs;  // head pose → configurations
  for (size_t i = 0; i < plan.head_pose.size(); ++i) {
    ++runs[plan.head_pose[i]];
    if (i > 0 && plan.head_pose[i] != plan.head_pose[i - 1]) {
      EXPECT_EQ(runs[plan.head_pose[i]], 1) << "head pose " << plan.head_pose[i] << " visited twice";
    }
    // The head holds still within a run: its readings are the same.
    const int n = s.nominal.layout.NumJoints();
    if (i > 0 && plan.head_pose[i] == plan.head_pose[i - 1]) {
      EXPECT_EQ(plan.configurations[i][n], plan.configurations[i - 1][n]);
      EXPECT_EQ(plan.configurations[i][n + 1], plan.configurations[i - 1][n + 1]);
    }
  }
  for (const auto& [pose, count] : runs) EXPECT_GE(count, 5) << "head pose " << pose;
}

TEST(Planner, ExclusionsAreNeverVisited) {
  PlanSetup s = Default();
  Exclusion joints;  // joint_1 between −0.5 and 0.5 rad
  const double nan = std::numeric_limits<double>::quiet_NaN();
  joints.readings.assign(s.nominal.layout.NumReadings(), {nan, nan});
  joints.readings[0] = {-0.5, 0.5};
  Exclusion box;  // a region in front of the robot's base, low down
  box.has_box = true;
  box.box_min = Eigen::Vector3d(-0.4, 0.6, -0.5);
  box.box_max = Eigen::Vector3d(0.4, 1.1, -0.2);
  s.options.exclusions = {joints, box};
  const Plan plan = PlanConfigurations(s.nominal, s.options);
  ASSERT_TRUE(plan.summary.ok) << plan.summary.message;
  for (const Eigen::VectorXd& q : plan.configurations) {
    EXPECT_FALSE(q[0] >= -0.5 && q[0] <= 0.5) << q[0];
    const model::ArmBody body = model::ArmBodyAt(s.nominal, q, s.options.body);
    for (const model::Capsule& c : body.capsules)
      for (int k = 0; k <= 8; ++k) {
        const Eigen::Vector3d p = c.a + (c.b - c.a) * (k / 8.0);
        EXPECT_FALSE((p.array() >= box.box_min.array()).all() && (p.array() <= box.box_max.array()).all());
      }
  }
}

TEST(Planner, TooFewVisibleCandidatesIsASentence) {
  PlanSetup s = Default();
  s.options.margin = 400;  // nothing is 400 px inside a 640×480 image
  Planner planner(s.nominal, s.options);
  EXPECT_FALSE(planner.ok());
  EXPECT_NE(planner.message().find("had the tip outside an image (by 400 px, plan.margin)"), std::string::npos)
      << planner.message();
  const Plan plan = planner.Batch();
  EXPECT_FALSE(plan.summary.ok);
}

}  // namespace
}  // namespace autocal::plan
