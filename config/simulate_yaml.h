// The `data.simulate` section of a config, and the plan's keys it shares
// with a top-level `plan:`. Internal to config/ (docs/CONFIG.md describes
// the keys).
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "config/experiment.h"

namespace autocal::config {

// data.simulate: the true rig, the configurations (one of grid,
// configurations, random or plan), noise, and what is rendered.
SimulateSpec ParseSimulate(const YAML::Node& node, const model::Rig& rig, const std::string& config_path,
                           plan::Options* plan);

// The plan's keys (a top-level `plan:` or data.simulate.plan), over what was
// read before.
void ParsePlan(const YAML::Node& node, const std::string& where, const model::Rig& rig, plan::Options* o);

}  // namespace autocal::config
