// The report's residual structure (app/report_plots.h): an effect that
// depends on a joint's angle and that the model lacks is shown far above
// what noise gives; pure noise is not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app/report_plots.h"
#include "config/experiment.h"
#include "sim/samples.h"
#include "solver/calibration.h"

namespace autocal::app {
namespace {

ReportInput Calibrated(bool wrist_effect) {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml", &e, &error))
      << error.Format();
  std::vector<model::Sample> samples = sim::VisibleSamples(
      sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations, e.simulation()->noise));
  // An unmodelled effect: the marker seen 1.5 px off along u in both
  // images, varying with joint 5's angle as a viewing-angle bias would.
  if (wrist_effect)
    for (model::Sample& s : samples) {
      s.u_left += 1.5 * std::cos(2 * s.readings[4]);
      s.u_right += 1.5 * std::cos(2 * s.readings[4]);
    }
  ReportInput in;
  in.unit = e.unit;
  in.samples = samples;
  in.result = solver::Calibrate(e.simulation()->truth, samples, e.calibration);
  EXPECT_TRUE(in.result.IsSolutionUsable()) << in.result.message;
  return in;
}

TEST(ResidualStructure, AJointDependentEffectStandsOutAndNoiseDoesNot) {
  for (const bool effect : {false, true}) {
    const ReportInput in = Calibrated(effect);
    const std::vector<StructureScore> scores = ResidualStructure(in, ComputeResiduals(in));
    ASSERT_EQ(scores.size(), 7u);  // six joints and the distance
    const std::string line = StructureLine(scores);
    std::printf("%s: %s\n", effect ? "with the effect" : "noise alone", line.c_str());
    EXPECT_EQ(scores[4].what, "joint 5");
    if (effect) {
      EXPECT_GT(scores[4].explained, 10 * scores[4].by_chance);
      EXPECT_NE(line.find("of joint 5"), std::string::npos) << line;
      EXPECT_NE(line.find("an effect the model lacks"), std::string::npos) << line;
    } else {
      for (const StructureScore& s : scores) EXPECT_LT(s.explained, 5 * s.by_chance) << s.what;
      EXPECT_NE(line.find("no structure beyond noise"), std::string::npos) << line;
    }
  }
}

}  // namespace
}  // namespace autocal::app
