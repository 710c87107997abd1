// The subcommands of `autocal` (DESIGN.md §5). Each returns the process exit
// status: 0 success, 1 the job ran but failed its own quality test, 2 bad usage
// or bad input. Only app/ prints.
#pragma once

#include <string>
#include <vector>

namespace autocal::app {

struct RunArgs {
  std::string config;
  std::string out_dir;   // default autocal-out/<name>
  std::string residual;  // "", "image" or "task": overrides solver.residual
  bool fresh = false;    // redo every stage, even when its inputs are unchanged
};
int Run(const RunArgs& args);

struct CalibrateArgs {
  std::string config, samples, out, residual;
};
int Calibrate(const CalibrateArgs& args);

struct SimulateArgs {
  std::string config, out;
  bool samples_only = false;
  bool force = false;  // overwrite an earlier recording in `out`
};
int Simulate(const SimulateArgs& args);

struct PredictArgs {
  std::string result, samples, out;
};
int Predict(const PredictArgs& args);

struct TrackArgs {
  std::string config, out, overlay, backgrounds;
};
int Track(const TrackArgs& args);

struct CheckArgs {
  std::string config, samples, residual;
};
int Check(const CheckArgs& args);

struct ExportArgs {
  std::string result, out;
  std::vector<double> head_angles;  // cam_right, cam_left; empty: no camera poses
};
int Export(const ExportArgs& args);

// The config `autocal run` uses without an argument.
std::string DefaultConfig();

}  // namespace autocal::app
