// YAML experiments: the rig (per link its convention, the nominal value of each
// parameter and which are free), the data (a samples CSV, or simulated samples
// from true values, a configuration grid or list, and noise with a seed), and
// the solver settings. The schema is documented in docs/CONFIG.md.
//
// Every problem in a file is reported as file:line:column and a sentence with
// the fix; an unknown key is an error with a did-you-mean hint.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "config/error.h"
#include "model/rig.h"
#include "sim/recording.h"
#include "sim/samples.h"
#include "tracker/source.h"
#include "tracker/tracker.h"
#include "solver/calibration.h"
#include "solver/validation.h"
#include "solver/identifiability.h"

namespace autocal::config {

struct SimulateSpec {
  model::Rig truth;                              // nominal rig with the true values set
  std::vector<Eigen::VectorXd> configurations;   // readings per configuration
  sim::NoiseOptions noise;                       // for samples-only simulation
  sim::RecordingOptions recording;               // for rendered recordings (data.simulate.recording)
  bool render = false;                           // data.simulate.recording is given: `run` renders video
};

// The files of a recording (data.recording), resolved against the config's folder.
using RecordingFiles = tracker::RecordingFiles;

struct Experiment {
  std::string path;        // the config file
  std::string name;        // `name:`, default the file's stem
  std::string unit = "m";  // length unit, for reports
  model::Rig rig;          // the nominal rig: the solver's start
  std::string samples_path;              // data.samples, resolved against the config's folder
  std::optional<SimulateSpec> simulate;  // data.simulate
  std::optional<RecordingFiles> recording;  // data.recording
  solver::CalibrationOptions calibration;
  solver::IdentifiabilityOptions identifiability;
  tracker::Options tracker;  // `tracker:` (and data.recording.log_offset)
  solver::ValidationOptions validation;  // `validation:`
};

// Loads and validates a config; on failure returns false with `error` set.
bool LoadExperiment(const std::string& path, Experiment* experiment, InputError* error);

// The config of a recording as a user would write it for a real one: the
// nominal rig, data.recording with the given file names (relative to the
// config), and the solver settings.
std::string RecordingConfigYaml(const Experiment& e, const RecordingFiles& files);

// Reading names of a layout in sample order: joint_1..joint_N, cam_right, cam_left.
std::vector<std::string> ReadingNames(const model::RigLayout& layout);

}  // namespace autocal::config
