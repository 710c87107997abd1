// The key tables of the config's option sections (config/keys.h). Internal to
// config/; docs/CONFIG.md describes every key, and a test checks it names each.
#pragma once

#include "config/keys.h"
#include "plan/options.h"
#include "live/options.h"
#include "robot/sim_robot_options.h"
#include "sim/options.h"
#include "solver/options.h"
#include "tracker/options.h"

namespace autocal::config {

const KeyTable<solver::CalibrationOptions>& SolverKeys();        // solver:
const KeyTable<solver::IdentifiabilityOptions>& IdentifiabilityKeys();  // check:
const KeyTable<tracker::Options>& TrackerKeys();                 // tracker:, but `motion`
const KeyTable<tracker::MotionOptions>& TrackerMotionKeys();     // tracker.motion:
const KeyTable<solver::ValidationOptions>& ValidationKeys();     // validation:
const KeyTable<sim::RecordingOptions>& RecordingKeys();          // data.simulate.recording:
const KeyTable<sim::NoiseOptions>& NoiseKeys();                  // data.simulate.noise:
const KeyTable<sim::MotionSampleOptions>& MotionKeys();          // data.simulate.motion:
const KeyTable<plan::Options>& PlanKeys();                       // plan: (and data.simulate.plan:), but `exclude`
const KeyTable<live::LiveOptions>& LiveKeys();                  // live:, but `stop` and `watch`
const KeyTable<live::LiveStop>& LiveStopKeys();                 // live.stop:
const KeyTable<live::WatchOptions>& WatchKeys();                // live.watch:
const KeyTable<live::RosRobotOptions>& RosRobotKeys();          // live.robot.ros:, but `joints`
const KeyTable<robot::SimRobotOptions>& SimRobotKeys();          // sim_robot:, but `faults`

}  // namespace autocal::config
