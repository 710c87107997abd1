// The benches' one way to load their experiment: argv[index] or a config in
// samples/, which must simulate (data.simulate); a message on stderr if not.
#pragma once

#include <cstdio>
#include <string>

#include "config/experiment.h"

namespace autocal::bench {

inline bool LoadSimulatedExperiment(int argc, char** argv, int index, const char* default_config,
                                    config::Experiment* e) {
  const std::string path =
      argc > index ? argv[index] : std::string(AUTOCAL_SOURCE_DIR) + "/samples/" + default_config;
  config::InputError error;
  if (!config::LoadExperiment(path, e, &error)) {
    std::fprintf(stderr, "%s\n", error.Format().c_str());
    return false;
  }
  if (!e->simulation()) {
    std::fprintf(stderr, "%s: the bench needs a config with data.simulate.\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace autocal::bench
