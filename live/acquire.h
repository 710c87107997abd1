// The live loop's acquisition (`autocal live`, docs/LIVE.md): the robot
// calibrates itself. It plans the next configuration (the planner's
// incremental form, a run of them per head pose), commands it, lets the arm
// and the image settle, and the online tracker (tracker/stream.h) turns each
// settled window into a sample, handed at once to a sink that keeps it (a
// samples file, flushed). After every sample the online calibration
// re-solves (live/online.h), or with a watched result the drift watch tests
// it (live/drift_watch.h); the loop stops at the target, a limit, Ctrl-C or
// the robot's end. What it returns is calibrated and reported by the stages
// `run` uses.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/names.h"
#include "base/outcome.h"
#include "live/options.h"
#include "live/robot.h"
#include "model/rig.h"
#include "plan/options.h"
#include "solver/calibration.h"
#include "tracker/options.h"
#include "tracker/sample_set.h"
#include "tracker/tracker.h"

namespace autocal::live {

// Why the loop stopped.
enum class StopReason {
  kTargetMet,         // the predicted tip uncertainty reached live.stop.tip_std
  kMaxConfigurations,
  kMaxTime,
  kStopped,           // Ctrl-C
  kDisconnected,      // the robot went away
  kPlannerExhausted,  // no candidate configuration left
  kRefusedInARow,     // the robot refused or did not reach 20 moves in a row
};
const Names<StopReason>& StopReasonNames();  // a phrase each, for the summary line

// A session's rig, settings and where its samples go.
struct LiveJob {
  model::Rig rig;                          // the nominal rig: the planner's and the first solve's
  std::string config;                      // the config's path, for messages
  std::string unit = "m";                  // the length unit, for messages
  solver::CalibrationOptions calibration;  // the online solves'
  tracker::Options tracker;                // log_offset is the robot's clock offset, measured here
  plan::Options plan;
  LiveOptions live;
  // Samples of an earlier session (resumed: untimed, their moves numbered).
  std::vector<model::Sample> resumed;
  // Keeps a new sample (the drift epoch its `recording`); false with `error`.
  std::function<bool(const tracker::TrackedSample&, int epoch, std::string* error)> keep;
  std::string kept_where;                  // where `keep` keeps them, for messages
  // --watch: the result watched, its covariance and σ̂, and what to do with
  // a recalibration (write it; returns where). Off when `watched_covariance`
  // is empty.
  model::Rig watched;
  Eigen::MatrixXd watched_covariance;
  double watched_sigma = 0;
  std::string watched_path;
  std::function<std::string(const solver::CalibrationResult&)> publish;
  bool watching() const { return watched_covariance.size() > 0; }
};

// The session: robot connected, cameras captured, configurations planned
// and visited until a stop. The value holds every sample (resumed ones too),
// the tracker's summary, the detection crops, and the robot's clock offset;
// this session's samples of the moving arm keep their frame time and the
// joint log taken (Sample::t, log) for a timed rig's final solve. Failed on
// Ctrl-C (the samples are kept) and when no sample came; bad input when the
// robot cannot be reached.
Staged<tracker::SampleSet> AcquireLive(const LiveJob& job, Robot& robot, const Hooks& hooks);

}  // namespace autocal::live
