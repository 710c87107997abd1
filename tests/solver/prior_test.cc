// Priors (rig `prior:`): a parameter the data leave undetermined is held at
// its nominal value with the prior's std, and the result says so; one the
// data determine goes where the data put it, its std well below the prior's.
// The config reads a prior, refuses one on a fixed parameter, and writes it
// back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/error.h"
#include "config/experiment.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/prior.h"
#include "tests/common/sample_config.h"

namespace autocal::solver {
namespace {

config::Experiment FixedCameras() { return testing::LoadSample("fixed_cameras.yaml"); }
std::vector<model::Sample> Samples(const config::Experiment& e) { return testing::SimulatedSamples(e); }

// The largest |estimate − truth| / std over the free parameters.
double WorstInStd(const CalibrationResult& r, const model::Rig& truth) {
  double worst = 0;
  for (int i : r.free)
    worst = std::max(worst, std::abs(r.rig.params[i].value - truth.params[i].value) / r.std_dev[i]);
  return worst;
}

TEST(Prior, HoldsTheUnitsNullDirectionAtNominalAndSaysSo) {
  config::Experiment e = FixedCameras();
  const auto samples = Samples(e);
  // arm.2.a sets the unit (paper eq. 29): freed, every length scales with it.
  const int a2 = e.rig.params.Find("arm.2.a");
  e.rig.params[a2].free = true;
  const CalibrationResult loose = Calibrate(e.rig, samples, e.calibration);
  EXPECT_EQ(loose.status, Status::kUnidentifiable) << loose.message;

  e.rig.params[a2].prior_sigma = 0.001;  // 1 mm about the nominal 0.425 m
  e.rig.params[a2].prior_mean = e.rig.params[a2].value;
  const CalibrationResult r = Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  std::printf("%s", BriefReport(r, e.unit).c_str());
  EXPECT_NEAR(r.rig.params[a2].value, 0.425, 0.003);
  ASSERT_EQ(r.priors.size(), 1u);
  EXPECT_EQ(r.priors[0].name, "arm.2.a");
  EXPECT_TRUE(r.priors[0].Held()) << r.priors[0].Ratio();
  EXPECT_NEAR(r.priors[0].posterior_std, 0.001, 0.0001);
  EXPECT_GT(r.prior_scale, 0.2);  // the rows are in units of the fit's σ̂ (0.3 px noise)
  EXPECT_NEAR(r.prior_scale, r.sigma, 0.01 * r.sigma);
  const std::string sentence = PriorSentence(r.priors, r.rig.layout, e.unit);
  EXPECT_NE(sentence.find("the prior holds 1"), std::string::npos) << sentence;
  EXPECT_NE(sentence.find("arm.2.a (0.001 → "), std::string::npos) << sentence;
  EXPECT_NE(BriefReport(r, e.unit).find("priors: "), std::string::npos);
  // The truth is within the covariance that includes the prior.
  EXPECT_LT(WorstInStd(r, e.simulation()->truth), 3.0);
}

TEST(Prior, TheDataOverruleAPriorOnWhatTheyDetermine) {
  config::Experiment e = FixedCameras();
  const auto samples = Samples(e);
  const CalibrationResult plain = Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(plain.IsSolutionUsable()) << plain.message;
  // A wide prior on the pointer's offset, about a nominal 5 mm off.
  const int a6 = e.rig.params.Find("arm.6.a");
  e.rig.params[a6].prior_sigma = 0.01;
  e.rig.params[a6].prior_mean = e.rig.params[a6].value + 0.005;
  const CalibrationResult r = Calibrate(e.rig, samples, e.calibration);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  ASSERT_EQ(r.priors.size(), 1u);
  EXPECT_TRUE(r.priors[0].Determined()) << r.priors[0].Ratio();
  // The estimate moves by far less than a std toward the prior's mean.
  EXPECT_LT(std::abs(r.rig.params[a6].value - plain.rig.params[a6].value), 0.2 * plain.std_dev[a6]);
  EXPECT_NE(PriorSentence(r.priors, r.rig.layout, e.unit).find("the data determine 1 of the 1"), std::string::npos);
}

TEST(Prior, TheSentenceNamesEightAndCountsTheRest) {
  std::vector<PriorHold> holds;
  for (int k = 0; k < 10; ++k) holds.push_back({"arm." + std::to_string(k) + ".a", 0.001, 0.0005});  // shared
  model::RigLayout layout;
  const std::string sentence = PriorSentence(holds, layout, "m");
  EXPECT_NE(sentence.find("prior and data share 10: arm.0.a (0.001 → 0.0005 m)"), std::string::npos) << sentence;
  EXPECT_NE(sentence.find("arm.7.a (0.001 → 0.0005 m), and 2 more (result.yaml: priors)"), std::string::npos) << sentence;
  EXPECT_EQ(sentence.find("arm.8.a"), std::string::npos) << sentence;
}

std::string WriteConfig(const std::string& name, const std::string& arm1) {
  const std::string path = (std::filesystem::temp_directory_path() / ("autocal_prior_test_" + name)).string();
  std::ofstream(path) << "rig:\n  arm:\n    - {}\n    - " << arm1 << "\n"
                      << "  head: [{}, {}, {}, {}]\n  cameras: {left: {f: 500}, right: {f: 500}}\n"
                      << "data: {samples: none.csv}\n";
  return path;
}

TEST(Prior, TheConfigReadsItRefusesOneOnAFixedParameterAndWritesItBack) {
  config::Experiment e;
  config::InputError error;
  const std::string path = WriteConfig("ok.yaml", "{a: 0.4, alpha: 0.1, free: [a, alpha], prior: {sigma: {a: 0.002}}}");
  ASSERT_TRUE(config::LoadExperiment(path, &e, &error)) << error.Format();
  const model::Parameter& a = e.rig.params[e.rig.params.Find("arm.1.a")];
  EXPECT_EQ(a.prior_sigma, 0.002);
  EXPECT_EQ(a.prior_mean, 0.4);
  EXPECT_FALSE(e.rig.params[e.rig.params.Find("arm.1.alpha")].HasPrior());
  // One number holds every free parameter of the link.
  ASSERT_TRUE(config::LoadExperiment(WriteConfig("all.yaml", "{a: 0.4, free: [a, alpha], prior: {sigma: 0.003}}"), &e,
                                     &error))
      << error.Format();
  EXPECT_EQ(e.rig.params[e.rig.params.Find("arm.1.alpha")].prior_sigma, 0.003);
  // An estimate written back keeps the nominal mean, not its value.
  e.rig.params[e.rig.params.Find("arm.1.a")].value = 0.41;
  config::Experiment back;
  const std::string yaml = config::ExperimentYaml(e, std::filesystem::temp_directory_path().string());
  EXPECT_NE(yaml.find("prior: {sigma: {a: 0.003, alpha: 0.003}, mean: {a: 0.4, alpha: 0}}"), std::string::npos) << yaml;

  EXPECT_FALSE(config::LoadExperiment(WriteConfig("fixed.yaml", "{a: 0.4, free: [alpha], prior: {sigma: {a: 0.002}}}"),
                                      &e, &error));
  EXPECT_NE(error.Format().find("arm.1.a a prior, but it is fixed"), std::string::npos) << error.Format();
  EXPECT_FALSE(config::LoadExperiment(WriteConfig("bad.yaml", "{a: 0.4, free: [a], prior: {sigma: {a: -1}}}"), &e,
                                      &error));
  EXPECT_NE(error.Format().find("must be a positive number"), std::string::npos) << error.Format();
  EXPECT_FALSE(config::LoadExperiment(WriteConfig("typo.yaml", "{a: 0.4, free: [a], prior: {sigma: {b: 1}}}"), &e,
                                      &error));
  EXPECT_NE(error.Format().find("'b' is not a parameter of arm.1"), std::string::npos) << error.Format();
}

}  // namespace
}  // namespace autocal::solver
