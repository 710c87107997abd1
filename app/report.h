// The run's report: PNG plots, a self-contained report.html (plots embedded,
// opens offline) and summary.md, written into the output folder.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "model/loop.h"
#include "model/rig.h"
#include "solver/calibration.h"
#include "solver/identifiability.h"
#include "solver/model_choice.h"
#include "solver/validation.h"
#include "tracker/sample_set.h"

namespace autocal::app {

using tracker::Thumbnail;

struct ReportInput {
  std::string name, unit, config_path;
  std::string command = "run";               // what made it: "run" or "live", in the title
  int coverage_x = 8, coverage_y = 6;        // the planner's coverage grid (plan.coverage_x, coverage_y)
  std::vector<model::Sample> samples;
  solver::CalibrationResult result;
  const model::Rig* truth = nullptr;         // simulated rigs
  solver::IdentifiabilityReport identifiability;  // at the estimate
  double null_threshold = 1e-9, weak_threshold = 1e-6;  // its thresholds (check:)
  solver::ValidationResult validation;
  std::string tracking;                      // the tracker's summary, when the samples were tracked
  std::vector<std::string> cautions;         // what the tracking saw that the std do not hold
  std::vector<std::string> notes;            // what the tracking saw that the fit models (a soft lens's tip shift)
  solver::ModelChoice lens_models;           // check.models: every lens model fitted (no fits: not asked)
  std::vector<Thumbnail> thumbnails;
  std::vector<std::string> files;            // other outputs, relative to the folder
};

// The summary's key lines (status, RMS, held-out error, weakest parameters),
// also printed by `run`.
std::string ShortSummary(const ReportInput& in);

// Writes plots/*.png, report.html and summary.md into `dir`, each atomically.
bool WriteReport(const ReportInput& in, const std::string& dir, std::vector<std::string>* written,
                 std::string* error);

}  // namespace autocal::app
