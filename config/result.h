// The result YAML (docs/FORMATS.md): format key `autocal_result: 2`, status
// and message, residual kind, RMS figures, `rig:` in a config's own form
// (config/rig_yaml.h, read back by the same function), and `parameters:` with
// value, std (null when fixed) and free for every parameter of the rig.
// Written atomically.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "config/error.h"
#include "model/rig.h"
#include "solver/calibration.h"
#include "solver/validation.h"

namespace autocal::config {

// The format of the results this autocal writes and reads.
constexpr int kResultFormat = 2;

struct ResultInfo {
  std::string name;       // experiment name
  std::string unit = "m";
  const model::Rig* truth = nullptr;  // simulated experiments: written beside each value
  const solver::ValidationResult* validation = nullptr;  // written as `validation:` when it ran
};

std::string ResultYaml(const solver::CalibrationResult& result, const ResultInfo& info);
bool WriteResult(const std::string& path, const solver::CalibrationResult& result,
                 const ResultInfo& info, std::string* error);

// What a result holds besides the rig, for the live loop's --watch.
struct ResultExtras {
  bool usable = false;
  double image_sigma = NAN;      // px (the image unit)
  Eigen::MatrixXd covariance;    // free × free in the rig's free order; empty when the result has none
};

// A rig written as a result (a `truth.yaml` too): conventions, cameras, values.
// `name`, when not null, receives the result's experiment name; `extras` the
// status, σ̂ and covariance.
bool LoadResultRig(const std::string& path, model::Rig* rig, InputError* error,
                   std::string* name = nullptr, ResultExtras* extras = nullptr);

}  // namespace autocal::config
