// `autocal check` with priors: the data alone leave the unit free (arm.2.a
// freed), the prior holds it, and check passes saying so; without the prior
// it fails naming the scale. Runs the built binary.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/common/cli.h"
#include "tests/common/text.h"

namespace autocal {
namespace {

namespace fs = std::filesystem;

TEST(PriorCheck, ThePriorHoldsWhatTheDataLeaveFreeAndCheckSaysSo) {
  const fs::path dir = testing::ScratchDir("autocal_prior_check");
  const std::string text = testing::Slurp(std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml");
  const std::string link = "a: 0.425, free: [theta_off, alpha, beta]";
  const std::string loose = testing::Replace(text, link, "a: 0.425, free: [theta_off, a, alpha, beta]");
  const std::string held =
      testing::Replace(text, link, "a: 0.425, free: [theta_off, a, alpha, beta], prior: {sigma: {a: 0.001}}");
  const std::string loose_path = testing::WriteIn(dir, "loose.yaml", loose);
  const std::string held_path = testing::WriteIn(dir, "held.yaml", held);

  const testing::Outcome without = testing::RunAutocal("check '" + loose_path + "'");
  EXPECT_EQ(without.exit_code, 1) << without.output;
  EXPECT_NE(without.output.find("overall scale is free"), std::string::npos) << without.output;

  const testing::Outcome with = testing::RunAutocal("check '" + held_path + "'");
  EXPECT_EQ(with.exit_code, 0) << with.output;
  EXPECT_NE(with.output.find("from the data alone, without the priors:"), std::string::npos) << with.output;
  EXPECT_NE(with.output.find("the priors hold what these configurations leave undetermined"), std::string::npos)
      << with.output;
  EXPECT_NE(with.output.find("the prior holds 1 (the data leave them near nominal, std prior → posterior): arm.2.a"),
            std::string::npos)
      << with.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal
