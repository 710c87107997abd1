// The tips' shift along the pointer (solver.tip_shift, model/rig.h): a
// tracker that a soft lens leaves off along the pointer the same way at
// every configuration. Simulated: the fit without the shift puts it into the
// rig beyond its std; with it, the shift and the rig come back within 3 std.
// The config reads auto, true and false, refuses anything else, and writes
// what it read back; a result with the shift loads with it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/error.h"
#include "config/experiment.h"
#include "config/result.h"
#include "solver/calibration.h"
#include "tests/common/sample_config.h"

namespace autocal::solver {
namespace {

// The largest |estimate − truth| / std over the free parameters (by name),
// and which.
std::pair<double, std::string> WorstInStd(const CalibrationResult& r, const model::Rig& truth) {
  std::pair<double, std::string> worst{0, ""};
  for (int i : r.free) {
    const std::string& name = r.rig.params[i].name;
    const double z = std::abs(r.rig.params[i].value - truth.params[truth.params.Find(name)].value) / r.std_dev[i];
    if (z > worst.first) worst = {z, name};
  }
  return worst;
}

// samples/fixed_cameras.yaml with 0.1 px noise, its tips seen 0.3 px toward
// the wrist in the left image and 0.25 px in the right.
TEST(TipShift, AShiftAlongThePointerIsFittedInsteadOfBendingTheRig) {
  config::Experiment e = testing::LoadSample("fixed_cameras.yaml");
  config::SimulateSpec& sim = std::get<config::SimulateSpec>(e.data);
  sim.truth = model::WithTipShift(sim.truth);
  sim.truth.params[sim.truth.params.Find("left.tip_shift")].value = 0.3;
  sim.truth.params[sim.truth.params.Find("right.tip_shift")].value = 0.25;
  sim.noise.sigma = 0.1;
  const std::vector<model::Sample> samples = testing::SimulatedSamples(e);

  const CalibrationResult plain = Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(plain.IsSolutionUsable()) << plain.message;
  const auto [bent, bent_name] = WorstInStd(plain, sim.truth);
  std::printf("without the shift: worst %s %.2f std\n", bent_name.c_str(), bent);
  EXPECT_GT(bent, 4.0);

  const CalibrationResult r = Calibrate(model::WithTipShift(e.rig), samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  const auto [worst, name] = WorstInStd(r, sim.truth);
  const int left = r.rig.params.Find("left.tip_shift"), right = r.rig.params.Find("right.tip_shift");
  std::printf("with it: worst %s %.2f std; shifts %.3f ± %.3f, %.3f ± %.3f px\n", name.c_str(), worst,
              r.rig.params[left].value, r.std_dev[left], r.rig.params[right].value, r.std_dev[right]);
  EXPECT_LT(worst, 3.0) << name;
  EXPECT_NEAR(r.rig.params[left].value, 0.3, 3 * r.std_dev[left]);
  EXPECT_NEAR(r.rig.params[right].value, 0.25, 3 * r.std_dev[right]);
  EXPECT_LT(r.std_dev[left], 0.05);  // determined, not held by anything

  // Written and read back, the result keeps its shifts.
  const std::string path = (std::filesystem::temp_directory_path() / "autocal_tip_shift_result.yaml").string();
  std::string error;
  ASSERT_TRUE(config::WriteResult(path, r, {"tip_shift", "m"}, &error)) << error;
  model::Rig back;
  config::InputError input_error;
  ASSERT_TRUE(config::LoadResultRig(path, &back, &input_error)) << input_error.Format();
  EXPECT_TRUE(back.layout.tip_shift);
  EXPECT_EQ(back.params[back.params.Find("left.tip_shift")].value, r.rig.params[left].value);
  std::filesystem::remove(path);
}

std::string Config(const std::string& name, const std::string& solver) {
  const std::string path = (std::filesystem::temp_directory_path() / ("autocal_tip_shift_" + name)).string();
  std::ofstream(path) << "rig:\n  arm: [{}, {a: 0.4, free: [a]}]\n  head: [{}, {}, {}, {}]\n"
                      << "  cameras: {left: {f: 500}, right: {f: 500}}\n"
                      << "data: {samples: none.csv}\n"
                      << "solver: " << solver << "\n";
  return path;
}

TEST(TipShift, TheConfigReadsAutoTrueAndFalseAndWritesThemBack) {
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment(Config("auto.yaml", "{tip_shift: auto}"), &e, &error)) << error.Format();
  EXPECT_FALSE(e.tip_shift.has_value());
  EXPECT_FALSE(e.rig.layout.tip_shift);
  const std::string folder = std::filesystem::temp_directory_path().string();
  EXPECT_NE(config::ExperimentYaml(e, folder).find("tip_shift: auto"), std::string::npos);

  ASSERT_TRUE(config::LoadExperiment(Config("true.yaml", "{tip_shift: true}"), &e, &error)) << error.Format();
  EXPECT_TRUE(e.rig.layout.tip_shift);
  EXPECT_TRUE(e.rig.params[e.rig.params.Find("right.tip_shift")].free);
  EXPECT_EQ(model::ParameterUnit("right.tip_shift", "m", e.rig.layout), "image units");  // no width: no pixels
  EXPECT_NE(config::ExperimentYaml(e, folder).find("tip_shift: true"), std::string::npos);

  ASSERT_TRUE(config::LoadExperiment(Config("false.yaml", "{tip_shift: false}"), &e, &error)) << error.Format();
  ASSERT_TRUE(e.tip_shift.has_value());
  EXPECT_FALSE(*e.tip_shift);
  EXPECT_FALSE(e.rig.layout.tip_shift);
  EXPECT_NE(config::ExperimentYaml(e, folder).find("tip_shift: false"), std::string::npos);

  EXPECT_FALSE(config::LoadExperiment(Config("bad.yaml", "{tip_shift: sometimes}"), &e, &error));
  EXPECT_NE(error.Format().find("solver.tip_shift is auto"), std::string::npos) << error.Format();
  EXPECT_FALSE(config::LoadExperiment(Config("task.yaml", "{tip_shift: true, residual: task}"), &e, &error));
  EXPECT_NE(error.Format().find("parameters of the image residual"), std::string::npos) << error.Format();
}

}  // namespace
}  // namespace autocal::solver
