// The data choosing the lens model (solver/model_choice.h): samples seen
// through each model's lens, fitted with every candidate; the model they
// came from is the one of least BIC, and a model too simple for them is
// named by its error held out. bench/model_choice_bench.cc counts 40 draws
// of each (docs/ACCURACY.md, "Which lens model").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "solver/model_choice.h"
#include "tests/common/lens_cases.h"

namespace autocal::solver {
namespace {

bool Has(const ModelChoice& choice, const std::string& text) {
  return std::any_of(choice.findings.begin(), choice.findings.end(),
                     [&](const std::string& s) { return s.find(text) != std::string::npos; });
}

TEST(ModelChoice, EachLensIsChosenFromItsOwnData) {
  for (const testing::LensCase& c : testing::LensCases()) {
    ASSERT_GE(c.configurations.size(), 40u) << c.label;
    for (std::uint64_t seed : {1u, 2u}) {
      const std::vector<model::Sample> samples = testing::LensSamples(c, 0.3, seed);
      const ModelChoice choice = CompareLensModels(testing::LensStart(c, samples), samples, c.experiment.calibration, 0);
      ASSERT_GE(choice.chosen, 0) << c.label << "\n" << FormatModelChoice(choice);
      EXPECT_EQ(choice.fits[choice.chosen].candidate.label, c.label)
          << "seed " << seed << "\n" << FormatModelChoice(choice);
    }
  }
}

// On the wide rational lens's samples (0.3 px fit, 0.4 px held out) the
// pinhole's polynomials cannot follow them: their fits run out of
// iterations 5–7 px off. The fisheye models converge to 10–20 px, and
// their held-out errors, as far off, say so too.
TEST(ModelChoice, AModelTooSimpleIsNamed) {
  const std::vector<testing::LensCase> cases = testing::LensCases({"rational k1–k6"});
  ASSERT_EQ(cases.size(), 1u);
  const testing::LensCase& rational = cases[0];
  const std::vector<model::Sample> samples = testing::LensSamples(rational, 0.3, 3);
  const ModelChoice choice =
      CompareLensModels(testing::LensStart(rational, samples), samples, rational.experiment.calibration, 5);
  std::printf("%s", FormatModelChoice(choice).c_str());
  ASSERT_GE(choice.chosen, 0);
  const LensFit& best = choice.fits[choice.chosen];
  EXPECT_EQ(best.candidate.label, "rational k1–k6");
  for (const LensFit& f : choice.fits) {
    if (&f == &best) continue;
    EXPECT_TRUE(Has(choice, f.candidate.label + " is too simple for these samples")) << FormatModelChoice(choice);
    if (f.usable) {
      EXPECT_GT(f.held_out_px, 5 * best.held_out_px) << f.candidate.label;
    }
  }
}

// On the default rig's samples (a pinhole with k1 k2) k3 adds nothing,
// and the comparison says so in those words. The two pinholes only: the
// other candidates, wrong for these samples, spend most of the time running
// out of iterations, and the test beside this one fits each of them.
TEST(ModelChoice, ACoefficientThatAddsNothingIsSaid) {
  const std::vector<testing::LensCase> cases = testing::LensCases({"pinhole k1 k2"});
  ASSERT_EQ(cases.size(), 1u);
  const testing::LensCase& pinhole = cases[0];
  const std::vector<model::Sample> samples = testing::LensSamples(pinhole, 0.3, 4);
  const std::vector<LensCandidate> pinholes(DefaultLensCandidates().begin(), DefaultLensCandidates().begin() + 2);
  ASSERT_EQ(pinholes[1].label, "pinhole k1 k2 k3");
  const ModelChoice choice =
      CompareLensModels(testing::LensStart(pinhole, samples), samples, pinhole.experiment.calibration, 5, pinholes);
  std::printf("%s", FormatModelChoice(choice).c_str());
  EXPECT_EQ(choice.fits[choice.chosen].candidate.label, "pinhole k1 k2");
  EXPECT_TRUE(Has(choice, "k3 adds nothing: held-out")) << FormatModelChoice(choice);
}

// The fisheye's samples fitted with its own model alone, held out in two
// folds: a wide lens's whole fit (solve, covariance, tip uncertainty, the
// held-out error) in a few seconds, so the sanitizer run sees one (the first
// two tests take minutes there; the third fits pinholes). The fit is the
// noise, 0.3 px; each half predicts the other to 0.42 px.
TEST(ModelChoice, AFisheyeFitsItsOwnSamples) {
  for (const testing::LensCase& c : testing::LensCases({"equidistant k1–k4"})) {
    const std::vector<model::Sample> samples = testing::LensSamples(c, 0.3, 5);
    std::vector<LensCandidate> own;
    for (const LensCandidate& candidate : DefaultLensCandidates())
      if (candidate.label == c.label) own.push_back(candidate);
    ASSERT_EQ(own.size(), 1u) << c.label;
    const ModelChoice choice = CompareLensModels(testing::LensStart(c, samples), samples, c.experiment.calibration, 2, own);
    ASSERT_EQ(choice.chosen, 0) << c.label << "\n" << FormatModelChoice(choice);
    const LensFit& fit = choice.fits[0];
    EXPECT_TRUE(fit.usable) << c.label << ": " << fit.failure;
    EXPECT_NEAR(fit.rms_px, 0.3, 0.05) << c.label;
    EXPECT_LT(fit.held_out_px, 0.5) << c.label;
  }
}

// The config's own lens is a candidate too, first, when none of the
// defaults is it: samples/rational_head.yaml frees k1 k2 k4 of the rational
// model; the default rig's pinhole k1 k2 is a default already.
TEST(ModelChoice, TheConfiguredLensIsACandidate) {
  auto rig_of = [](const std::string& name) {
    config::Experiment e;
    config::InputError error;
    EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + name, &e, &error))
        << error.Format();
    return e.rig;
  };
  const std::vector<LensCandidate> rational = LensCandidatesFor(rig_of("rational_head.yaml"));
  ASSERT_EQ(rational.size(), DefaultLensCandidates().size() + 1);
  EXPECT_EQ(rational[0].label, "rational k1 k2 k4 as configured");
  EXPECT_EQ(rational[0].model, model::CameraModel::kRationalOpenCv);
  EXPECT_EQ(rational[0].free, (std::vector<std::string>{"k1", "k2", "k4"}));
  EXPECT_EQ(LensCandidatesFor(rig_of("default.yaml")).size(), DefaultLensCandidates().size());
}

}  // namespace
}  // namespace autocal::solver
