// `autocal plan CONFIG --samples S.csv --count N`: the next configurations
// planned given the samples already taken. On the fixed-camera sample,
// samples from a small workspace leave the tip weakly known along one
// direction (tests/solver/weak_tip_test.cc); twenty planned configurations
// added to them pin it, and `plan` says so. Runs the built binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <regex>

#include "config/experiment.h"
#include "config/samples_csv.h"
#include "sim/samples.h"
#include "tests/common/cli.h"
#include "tests/common/text.h"

namespace autocal {
namespace {

namespace fs = std::filesystem;

TEST(PlanGivenSamples, PinsTheWeakDirectionTheSamplesTakenLeave) {
  const fs::path dir = testing::ScratchDir("autocal_plan_given");
  const std::string config = std::string(AUTOCAL_SOURCE_DIR) + "/samples/fixed_cameras.yaml";
  config::Experiment e;
  config::InputError error;
  ASSERT_TRUE(config::LoadExperiment(config, &e, &error)) << error.Format();
  // A small workspace: joints 1-3 within ±0.3 rad and the wrist within
  // ±0.1 rad of one pose.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  const double centre[6] = {0, -1.6, 1.0, -1.58, 1.52, -0.3}, half[6] = {0.3, 0.3, 0.3, 0.1, 0.1, 0.1};
  std::vector<Eigen::VectorXd> configurations;
  for (int k = 0; k < 600; ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(e.rig.layout.NumReadings());
    for (int j = 0; j < 6; ++j) q[j] = centre[j] + half[j] * (2 * unit(rng) - 1);
    configurations.push_back(q);
  }
  const auto samples = sim::VisibleSamples(sim::SimulateSamples(e.simulation()->truth, configurations, {0.3, 1}));
  ASSERT_GT(samples.size(), 100u);
  const std::string csv = (dir / "taken.csv").string(), plan = (dir / "next.csv").string();
  std::string werror;
  ASSERT_TRUE(config::WriteSamplesCsv(csv, e.rig.layout, samples, &werror)) << werror;

  const testing::Outcome o =
      testing::RunAutocal("plan '" + config + "' --samples '" + csv + "' --count 20 --candidates 4000 --out '" + plan + "'");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("given the " + std::to_string(samples.size()) + " samples taken"), std::string::npos) << o.output;
  // "… the N samples taken know the tip to … and worst to X mm …, R times one view (weak); with the 20 planned, …
  // worst to Y mm, R' times one view"
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.output, m,
                                std::regex(R"(worst to ([0-9.e+-]+) mm along .*, ([0-9.e+-]+) times one view \(weak\); )"
                                           R"(with the 20 planned, to [0-9.e+-]+ mm \(median\) and worst to ([0-9.e+-]+) )"
                                           R"(mm, ([0-9.e+-]+) times one view)")))
      << o.output;
  const double before = std::stod(m[1]), after = std::stod(m[3]), ratio_after = std::stod(m[4]);
  std::printf("weak direction: %.3g mm given the samples, %.3g mm with the plan (%.3g times one view)\n", before, after,
              ratio_after);
  EXPECT_LT(after, 0.2 * before);
  EXPECT_LT(ratio_after, 10.0);
  EXPECT_EQ(o.output.find("still weak"), std::string::npos) << o.output;
  std::vector<model::Sample> planned;
  config::InputError input;
  ASSERT_TRUE(config::ReadSamplesCsv(plan, e.rig.layout, &planned, &input, /*readings_only=*/true)) << input.Format();
  EXPECT_EQ(planned.size(), 20u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace autocal
