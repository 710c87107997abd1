// The subcommands of `autocal` (docs/ARCHITECTURE.md §7), each a short composition of the
// stages in app/pipeline.h. Each returns an Outcome; main() turns it into the
// exit status (0 success, 1 the job ran but failed its own quality test, 2 bad
// usage or bad input) through Console::Finish. Only the console prints.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "app/console.h"
#include "base/outcome.h"
#include "app/pipeline.h"

namespace autocal::app {

struct RunArgs {
  std::string config;
  std::string out_dir;   // default autocal-out/<name>
  std::string residual;  // "", "image" or "task": overrides solver.residual
  std::string samples;   // a samples CSV instead of the config's data
  bool fresh = false;    // redo every stage, even when its inputs are unchanged
};
Outcome Run(const RunArgs& args, const Console& console);

struct CalibrateArgs {
  std::string config, samples, out, residual;
};
Outcome Calibrate(const CalibrateArgs& args, const Console& console);

struct SimulateArgs {
  std::string config, out;
  std::string configurations;  // a CSV with the reading columns instead of the config's configurations
  bool samples_only = false;
  bool force = false;  // overwrite an earlier recording in `out`
  std::string bag;     // "ros1", "db3" or "mcap": also write the recording as a bag of that format
};
Outcome Simulate(const SimulateArgs& args, const Console& console);

struct PredictArgs {
  std::string result, samples, out;  // result: a result YAML, or a config (its nominal rig)
  bool truth = false;                // with a config: its data.simulate truth instead
};
Outcome Predict(const PredictArgs& args, const Console& console);

struct TrackArgs {
  std::string config, out, overlay, backgrounds;
};
Outcome Track(const TrackArgs& args, const Console& console);

struct CheckArgs {
  std::string config, samples, residual;
  bool models = false;  // compare the lens models on the samples (solver/model_choice.h)
};
Outcome Check(const CheckArgs& args, const Console& console);

struct PlanArgs {
  std::string config, out;
  int count = 0;           // 0: the config's plan.count
  int candidates = 0;      // 0: the config's
  long long seed = -1;     // −1: the config's
  std::string criterion;   // "": the config's
  std::string samples;     // samples already taken: plan the next ones given them
};
Outcome Plan(const PlanArgs& args, const Console& console);

struct BagInfoArgs {
  std::vector<std::string> files;  // one bag, or a split recording's files in order
};
// `autocal bag info`: topics, types, counts, rates and the time span.
Outcome BagInfo(const BagInfoArgs& args, const Console& console);

struct BagWriteArgs {
  std::string config;  // a config with a data.recording of videos and a joint log
  std::string out;     // the bag to write (.bag, .db3, .mcap, or a ROS 2 bag's folder); its config beside it (.yaml)
  std::string format;  // "ros1", "db3" or "mcap"; "" for what `out`'s extension says
};
// `autocal bag write`: a recording of videos and a joint log as a bag with
// the default topics, and the config that reads it.
Outcome BagWrite(const BagWriteArgs& args, const Console& console);

struct ExportArgs {
  std::string result, out;
  // "RIGHT,LEFT" or "right=R,left=L" (either order); empty: no camera poses.
  std::string head_angles;
  std::string parent;  // a link of the user's robot for head_base to hang off
};
Outcome Export(const ExportArgs& args, const Console& console);
// --head-angles: "RIGHT,LEFT" or "right=R,left=L" into (cam_right, cam_left);
// false on anything else.
bool ParseHeadAngles(const std::string& text, Eigen::Vector2d* angles);

struct ImportUrdfArgs {
  std::string urdf, base, tip, out;
  std::vector<double> tip_offset;  // x, y, z in the tip link's frame; empty: its origin
};
// `autocal import urdf`: the rig.arm section of a config from a URDF.
Outcome ImportUrdf(const ImportUrdfArgs& args, const Console& console);

// The end of `run` and `live`: check identifiability, calibrate, validate,
// publish (result, exports, report) and print the summary.
Outcome CalibrateAndReport(const Job& job, const SampleSet& data, const Console& console);

// The config `autocal run` uses without an argument.
std::string DefaultConfig();

}  // namespace autocal::app
