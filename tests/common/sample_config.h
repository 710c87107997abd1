// A config of samples/ loaded for a test, and the samples its simulation
// gives: the loader every test of a sample config shares.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "config/experiment.h"
#include "sim/samples.h"

namespace autocal::testing {

// samples/<name> (e.g. "fixed_cameras.yaml"); a failed load fails the test.
inline config::Experiment LoadSample(const std::string& name) {
  config::Experiment e;
  config::InputError error;
  EXPECT_TRUE(config::LoadExperiment(std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + name, &e, &error))
      << error.Format();
  return e;
}

// The visible samples of a config's simulation (truth, configurations, noise).
inline std::vector<model::Sample> SimulatedSamples(const config::Experiment& e) {
  return sim::VisibleSamples(
      sim::SimulateSamples(e.simulation()->truth, e.simulation()->configurations, e.simulation()->noise));
}

}  // namespace autocal::testing
