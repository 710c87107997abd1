// YAML experiments: the rig (per link its convention, the nominal value of each
// parameter and which are free), the data (a samples CSV, a recording, or a
// simulation from true values), and the settings of the solver, the
// identifiability check, the tracker and validation. The schema is documented
// in docs/CONFIG.md.
//
// Every problem in a file is reported as file:line:column and a sentence with
// the fix; an unknown key is an error with a did-you-mean hint. What is loaded
// can be written back (ExperimentYaml) and loads again to the same experiment.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "config/error.h"
#include "model/rig.h"
#include "plan/options.h"
#include "live/options.h"
#include "robot/sim_robot_options.h"
#include "sim/options.h"
#include "solver/options.h"
#include "tracker/options.h"

namespace autocal::config {

// data.samples: a samples CSV (docs/FORMATS.md).
struct SamplesData {
  std::string path;       // resolved against the config's folder
  std::string joint_log;  // data.joint_log: the log the samples' t refer to (timed rigs); may be empty
};

// data.recording: videos (or image folders, or live streams) and a joint log.
// Its log_offset goes to Experiment::tracker.log_offset.
using RecordingFiles = tracker::RecordingFiles;
struct RecordingData {
  RecordingFiles files;  // paths resolved against the config's folder
};

// data.simulate: a rig with known truth.
struct SimulateSpec {
  model::Rig truth;                              // nominal rig with the true values set
  std::vector<Eigen::VectorXd> configurations;   // readings per configuration
  sim::NoiseOptions noise;                       // for samples-only simulation
  sim::RecordingOptions recording;               // for rendered recordings (data.simulate.recording)
  bool render = false;                           // data.simulate.recording is given: `run` renders video
  // data.simulate.plan: the configurations are planned (Experiment::plan)
  // before anything is simulated; empty until then (app's LoadJob plans).
  bool planned = false;
  // data.simulate.motion: samples from every frame along the path a
  // recording would take (sim/motion.h), timed, instead of one per
  // configuration; no video is rendered.
  bool motion = false;
  sim::MotionSampleOptions motion_options;
};

// The data section is exactly one of these; commands handle each (std::visit).
using Data = std::variant<SamplesData, RecordingData, SimulateSpec>;

struct Experiment {
  std::string path;        // the config file
  std::string name;        // `name:`, default the file's stem
  std::string unit = "m";  // length unit, for reports
  model::Rig rig;          // the nominal rig: the solver's start
  Data data;
  solver::CalibrationOptions calibration;        // solver:
  // solver.tip_shift: true or false as given; unset (auto), a run fits the
  // shift when the tracker measured a soft lens (tracker::SoftLens).
  std::optional<bool> tip_shift;
  solver::IdentifiabilityOptions identifiability;  // check:
  tracker::Options tracker;                      // tracker: (and data.recording.log_offset)
  solver::ValidationOptions validation;          // validation:
  plan::Options plan;                            // plan: (and data.simulate.plan:)
  live::LiveOptions live;                       // live:
  robot::SimRobotOptions sim_robot;              // sim_robot: (what `autocal sim-robot` simulates)

  const SimulateSpec* simulation() const { return std::get_if<SimulateSpec>(&data); }
  const RecordingFiles* recording() const {
    const auto* r = std::get_if<RecordingData>(&data);
    return r ? &r->files : nullptr;
  }
  const std::string* samples_file() const {
    const auto* s = std::get_if<SamplesData>(&data);
    return s ? &s->path : nullptr;
  }
};

// Loads and validates a config; on failure returns false with `error` set.
bool LoadExperiment(const std::string& path, Experiment* experiment, InputError* error);

// The whole experiment as a config: every section and every key, numbers in
// their shortest exact form, file paths relative to `folder` (where the text
// will be saved) when they lie inside it. A simulation's configurations are
// written as the explicit list they expanded to. LoadExperiment of the text
// gives the same experiment back. `comment` lines go on top as '#' lines.
std::string ExperimentYaml(const Experiment& e, const std::string& folder, const std::string& comment = "");

// A config's rig.arm section alone (what `autocal import urdf` writes): one
// flow mapping per link with `link_comments[j]` after it, `comment` on top.
std::string ArmSectionYaml(const model::Rig& rig, const std::vector<std::string>& link_comments,
                           const std::string& comment);

// The config of a recording as a user would write it for a real one: `e` with
// data.recording holding the given files (relative to the recording's folder).
std::string RecordingConfigYaml(const Experiment& e, const RecordingFiles& files);

// Every key of the option sections, by section ("solver", "tracker", "plan",
// …), for the documentation check.
std::vector<std::pair<std::string, std::vector<std::string>>> OptionKeys();

// The most configurations a config may expand to (a grid is a product).
constexpr long kMaxConfigurations = 1000000;

}  // namespace autocal::config
