// The report's residual structure (app/report_plots.h): an effect that
// depends on a joint's angle and that the model lacks is shown far above
// what noise gives, and so is a lens's distortion the camera model leaves
// out; pure noise is not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app/report_plots.h"
#include "config/experiment.h"
#include "sim/samples.h"
#include "solver/calibration.h"

namespace autocal::app {
namespace {

enum class Effect { kNone, kWrist, kLens };

ReportInput Calibrated(Effect effect) {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml", &e, &error))
      << error.Format();
  std::vector<model::Sample> samples = sim::VisibleSamples(
      sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations, e.simulation()->noise));
  // An unmodelled effect: the marker seen 1.5 px off along u in both
  // images, varying with joint 5's angle as a viewing-angle bias would.
  if (effect == Effect::kWrist)
    for (model::Sample& s : samples) {
      s.u_left += 1.5 * std::cos(2 * s.readings[4]);
      s.u_right += 1.5 * std::cos(2 * s.readings[4]);
    }
  // A barrel lens the pinhole model lacks: each image point pulled toward
  // the image's centre (320, 240) by k1 r², r its distance over f (600 px),
  // k1 = −0.08: about 4 px two thirds of the way to the corner.
  if (effect == Effect::kLens)
    for (model::Sample& s : samples)
      for (auto [u, v] : {std::pair{&s.u_left, &s.v_left}, std::pair{&s.u_right, &s.v_right}}) {
        const double x = (*u - 320) / 600, y = (*v - 240) / 600, scale = 1 - 0.08 * (x * x + y * y);
        *u = 320 + 600 * x * scale, *v = 240 + 600 * y * scale;
      }
  ReportInput in;
  in.unit = e.unit;
  in.samples = samples;
  in.result = solver::Calibrate(e.simulation()->truth, samples, e.calibration);
  EXPECT_TRUE(in.result.IsSolutionUsable()) << in.result.message;
  return in;
}

TEST(ResidualStructure, AJointDependentEffectStandsOutAndNoiseDoesNot) {
  for (const Effect effect : {Effect::kNone, Effect::kWrist}) {
    const ReportInput in = Calibrated(effect);
    const std::vector<StructureScore> scores = ResidualStructure(in, ComputeResiduals(in));
    ASSERT_EQ(scores.size(), 8u);  // six joints, the distance from the base and from the image's centre
    const std::string line = StructureLine(scores);
    std::printf("%s: %s\n", effect == Effect::kWrist ? "with the effect" : "noise alone", line.c_str());
    EXPECT_EQ(scores[4].what, "joint 5");
    EXPECT_EQ(scores[7].what, kImageCentre);
    if (effect == Effect::kWrist) {
      EXPECT_GT(scores[4].explained, 10 * scores[4].by_chance);
      EXPECT_NE(line.find("of joint 5"), std::string::npos) << line;
      EXPECT_NE(line.find("an effect the model lacks that depends on where the arm is"), std::string::npos) << line;
    } else {
      for (const StructureScore& s : scores) EXPECT_LT(s.explained, 5 * s.by_chance) << s.what;
      EXPECT_NE(line.find("no structure beyond noise"), std::string::npos) << line;
    }
  }
}

TEST(ResidualStructure, ALensDistortionTheModelLacksIsNamed) {
  const ReportInput in = Calibrated(Effect::kLens);
  const std::vector<StructureScore> scores = ResidualStructure(in, ComputeResiduals(in));
  ASSERT_EQ(scores.size(), 8u);
  const std::string line = StructureLine(scores);
  std::printf("%s\n", line.c_str());
  EXPECT_GT(scores[7].explained, 5 * scores[7].by_chance);
  for (size_t a = 0; a < 7; ++a) EXPECT_LT(scores[a].explained, scores[7].explained) << scores[a].what;
  EXPECT_NE(line.find("radial distortion"), std::string::npos) << line;
}

}  // namespace
}  // namespace autocal::app
