// Leave-one-group-out validation (solver/validation.h): each group is held out
// in turn and scored on its own. On a rig whose lenses distort but whose model
// has no distortion, the fit bends the other parameters to the workspace it
// saw: shuffled k-fold folds see every workspace and do not notice, a
// workspace left out does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "config/experiment.h"
#include "model/camera_pose.h"
#include "model/loop.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/validation.h"

namespace autocal::solver {
namespace {

// The experiment's rig calibrated from `samples`, then validated leaving one
// recording (its `groups` label) out at a time; the message printed.
ValidationResult ByRecording(const config::Experiment& e, const std::vector<model::Sample>& samples,
                             const std::vector<std::string>& groups) {
  const CalibrationResult full = Calibrate(e.rig, samples, e.calibration);
  EXPECT_TRUE(full.IsSolutionUsable()) << full.message;
  ValidationOptions v;
  v.group_by = "recording";
  const ValidationResult r = CrossValidate(full, samples, e.calibration, v, &groups);
  std::printf("%s\n", r.message.c_str());
  return r;
}

TEST(GroupValidation, ALeftOutWorkspaceShowsWhatShuffledFoldsHide) {
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml", &e, &error))
      << error.Format();
  model::Rig truth = e.simulation()->truth;
  for (const char* cam : {"left", "right"}) truth.params[truth.params.Find(std::string(cam) + ".k1")].value = -0.2;
  const auto samples = sim::VisibleSamples(sim::SimulateSamples(truth, e.simulation()->configurations, e.simulation()->noise));
  // Three workspaces, by where the left camera sees the tip: its left,
  // middle and right third of the image.
  std::vector<std::string> groups;
  for (const model::Sample& s : samples)
    groups.push_back(s.u_left < 640 / 3.0 ? "left" : s.u_left > 2 * 640 / 3.0 ? "right" : "middle");
  const CalibrationResult full = Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(full.IsSolutionUsable()) << full.message;

  ValidationOptions v;
  v.folds = 5;
  const ValidationResult k_fold = CrossValidate(full, samples, e.calibration, v);
  v.group_by = "workspace";
  const ValidationResult by_group = CrossValidate(full, samples, e.calibration, v, &groups);
  ASSERT_TRUE(k_fold.ran && by_group.ran) << by_group.message;
  EXPECT_EQ(by_group.folds, 3);
  ASSERT_EQ(by_group.groups.size(), 3u);
  int counted = 0;
  for (const GroupScore& g : by_group.groups) counted += g.samples;
  EXPECT_EQ(counted, static_cast<int>(samples.size()));
  EXPECT_EQ(by_group.held_out.size(), samples.size());
  EXPECT_GT(by_group.rms_px, 1.5 * k_fold.rms_px) << k_fold.message << "\n" << by_group.message;
  EXPECT_NE(by_group.message.find("leave-one-workspace-out"), std::string::npos) << by_group.message;
  std::printf("%s\n%s\n", k_fold.message.c_str(), by_group.message.c_str());
  EXPECT_TRUE(k_fold.generalises) << k_fold.message;
  EXPECT_FALSE(by_group.generalises) << by_group.message;

  // One label for every sample: nothing to leave out, said in a sentence.
  const std::vector<std::string> same(samples.size(), "all");
  const ValidationResult none = CrossValidate(full, samples, e.calibration, v, &same);
  EXPECT_FALSE(none.ran);
  EXPECT_NE(none.message.find("same workspace"), std::string::npos) << none.message;
}

// A recording whose cameras were knocked between it and the others: its
// samples all 3 px off along u. Held out, it is not predicted, and the
// validation says its residuals are off as a whole.
TEST(GroupValidation, ARecordingOffAsAWholeIsSaidToBe) {
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml", &e, &error))
      << error.Format();
  auto samples = sim::VisibleSamples(
      sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations, e.simulation()->noise));
  std::vector<std::string> groups;
  for (size_t i = 0; i < samples.size(); ++i) {
    groups.push_back("session" + std::to_string(i % 4));
    if (i % 4 == 3) samples[i].u_left += 3, samples[i].u_right += 3;
  }
  const ValidationResult r = ByRecording(e, samples, groups);
  ASSERT_EQ(r.groups.size(), 4u);
  EXPECT_FALSE(r.groups[3].generalises);
  EXPECT_GT(r.groups[3].offset_share, 0.8);
  EXPECT_NE(r.message.find("Why recording 'session3' is not predicted"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("it is off as a whole"), std::string::npos) << r.message;
}

// A recording taken after the robot's base was moved 10 mm against both
// cameras (their poses shifted together): held out, it is off as a whole,
// and with only the cameras' poses refitted to it it fits at the noise, the
// cameras 10 mm from where the others put them, its tip error a quarter of
// what it was. The validation says so.
TEST(GroupValidation, ARecordingWhoseCamerasMovedIsRelocalised) {
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml", &e, &error))
      << error.Format();
  const model::Rig& truth = e.simulation()->truth;
  model::Rig moved = truth;
  const model::LoopModel model(truth.layout);
  const Eigen::VectorXd p = truth.params.Values(), readings = Eigen::VectorXd::Zero(truth.layout.NumReadings());
  const Eigen::Vector3d shift(0.006, 0.006, 0.006);  // the base moved by −shift: the cameras sit +shift from it
  for (const bool left : {true, false}) {
    Eigen::Isometry3d pose =
        left ? model.BaseFromLeft(p.data(), readings.data()) : model.BaseFromRight(p.data(), readings.data());
    pose.translation() += shift;
    model::SetCameraPose(pose, left ? "left" : "right", &moved);
  }
  const std::vector<Eigen::VectorXd>& configurations = e.simulation()->configurations;
  const auto ours = sim::SimulateSamples(truth, configurations, e.simulation()->noise);
  const auto theirs = sim::SimulateSamples(moved, configurations, e.simulation()->noise);
  std::vector<model::Sample> samples;
  std::vector<std::string> groups;
  for (size_t i = 0; i < ours.size(); ++i) {
    const bool session3 = i % 4 == 3;
    const sim::SimulatedSample& s = session3 ? theirs[i] : ours[i];
    if (s.visible) samples.push_back(s.sample), groups.push_back("session" + std::to_string(i % 4));
  }
  const ValidationResult r = ByRecording(e, samples, groups);
  ASSERT_EQ(r.groups.size(), 4u);
  const GroupScore& g = r.groups[3];
  EXPECT_FALSE(g.generalises);
  EXPECT_GT(g.offset_share, 0.5);
  ASSERT_TRUE(std::isfinite(g.relocalised_rms));
  EXPECT_LT(g.relocalised_rms, 1.5 * r.fit_sigma);
  for (double m : g.camera_moved) EXPECT_NEAR(m, shift.norm(), 0.3 * shift.norm());
  EXPECT_LT(g.relocalised_tip, 0.5 * g.median_tip);
  EXPECT_NE(r.message.find("the cameras or the robot's base moved between this recording and the others"),
            std::string::npos) << r.message;
  for (size_t k = 0; k < 3; ++k) EXPECT_TRUE(r.groups[k].generalises) << r.groups[k].label;
}

}  // namespace
}  // namespace autocal::solver
