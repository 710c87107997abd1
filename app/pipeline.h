// The stages of autocal's job (docs/ARCHITECTURE.md §1, app/): load the job, acquire its
// samples (read, simulate, render and track), check identifiability at the
// nominal rig, calibrate, validate, publish (result, exports, report). Each
// stage returns its value with an Outcome and reports only through Hooks; the
// commands in app/commands.cc are compositions of these, and so is the live
// loop, which acquires its samples from a robot instead of a file.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/outcome.h"
#include "app/report.h"
#include "config/experiment.h"
#include "plan/planner.h"
#include "solver/calibration.h"
#include "solver/identifiability.h"
#include "solver/validation.h"

namespace autocal::app {

struct JobArgs {
  JobArgs(std::string config_file, std::string residual_override = "")
      : config(std::move(config_file)), residual(std::move(residual_override)) {}
  std::string config;    // the config file
  std::string residual;  // "", "image" or "task": overrides solver.residual
  std::string out_dir;   // the job's output folder; "" for commands that write single files
  bool default_out_dir = false;  // with out_dir empty: DefaultOutDir(name, command)
  bool fresh = false;    // redo every reusable stage (render, track)
  // What the job is: "run", "live" or "watch" (live --watch). Its output
  // folder is claimed for it (ClaimOutputFolder), and it names the report.
  std::string command = "run";
  // Plan data.simulate's configurations when they are to be planned; the
  // commands that use only its truth (live, sim-robot) do not need them.
  bool plan_simulation = true;
};

// A loaded job: the experiment with the command line's overrides applied.
struct Job {
  config::Experiment experiment;
  std::string out_dir;  // created by LoadJob when not empty
  bool fresh = false;
  std::string command = "run";
};

// The prologue of every command that reads a config. A simulation whose
// configurations are planned (data.simulate.plan) is planned here, and with an
// output folder the plan is kept there (plan.csv) and reused while the rig,
// the data and the plan section are unchanged.
Outcome LoadJob(const JobArgs& args, Job* job, const Hooks& hooks = {});

// A job's default output folder: autocal-out/<name> for `run`,
// autocal-out/<name>-live and -watch for `live` and `live --watch`, so that
// each keeps its own samples, result and report.
std::string DefaultOutDir(const std::string& name, const std::string& command);

// Makes `dir` the output of `command` on `config_path` (its experiment
// `name`), recorded in dir/.autocal-job. A default folder (`asked` false)
// that holds another config's output, or another command's, is refused (bad
// input) with what holds it and the way out; one given by --out is taken
// over with a note. No job overwrites another's files unasked.
Outcome ClaimOutputFolder(const std::string& dir, const std::string& config_path, const std::string& name,
                          const std::string& command, bool asked, const Hooks& hooks);

// The planner on e's nominal rig with `options`, building on the samples
// `taken` (their configurations' information counts; none: a fresh
// design); failed when it cannot find enough configurations. docs/PLAN.md.
Staged<plan::Plan> PlanConfigurations(const config::Experiment& e, const plan::Options& options, const Hooks& hooks,
                                      const std::vector<model::Sample>& taken = {});

// A plan as a configurations CSV (the samples format): the readings, the
// head-pose group, and the image coordinates the nominal rig expects there.
// `data.simulate.configurations: FILE` reads it back.
Outcome WritePlanCsv(const std::string& path, const model::Rig& nominal, const plan::Plan& plan);
// For a person: how many, from how many candidates, coverage, travel, time;
// then the predicted tip σ of the plan and of random candidates at
// kPlanNoise px of image noise (`unit` the config's length unit).
std::string FormatPlanSummary(const plan::Summary& summary, const plan::Options& options, const std::string& unit);
// The image noise (px per coordinate) the plan's tip σ is quoted at: a
// conservative figure for a tracked tip (docs/ACCURACY.md).
inline constexpr double kPlanNoise = 0.05;

// Samples with where they came from (tracker/sample_set.h), and the
// experiment they belong to: a rendered recording's own config, or the job's.
struct SampleSet : tracker::SampleSet {
  config::Experiment work;
};

// The job's samples: `samples_file` when given, else the config's data —
// a samples CSV, a simulation, or a recording (tracked into the job's output
// folder; without one, the user is told to track it first). A simulation with
// data.simulate.recording is rendered into <out>/recording and then tracked
// like a real recording. Rendering and tracking are reused while their inputs
// are unchanged (unless job.fresh).
Staged<SampleSet> AcquireSamples(const Job& job, const std::string& samples_file, const Hooks& hooks);

// Where simulated timed samples' joint log is written: samples.csv →
// samples.joints.csv.
std::string JointLogBeside(const std::string& samples_csv);
// Writes simulated samples and, when `log` is not null, their joint log
// beside them.
bool WriteSimulatedSamples(const std::string& path, const model::RigLayout& layout,
                           const std::vector<model::Sample>& samples, const model::JointTrajectory* log,
                           std::string* error);

// The configurations identifiability is judged on before any data: the
// readings of `samples_file` or data.samples, the simulation's
// configurations, or the settled configurations of a recording's joint log.
struct ConfigurationSet {
  std::vector<Eigen::VectorXd> configurations;
  // The point seen at each, when they come from samples (a samples file's
  // `point` column); empty: every configuration sees every point, as a
  // simulation gives them.
  std::vector<int> points;
  std::string origin;  // for a person: where they come from
};
Staged<ConfigurationSet> PlannedConfigurations(const Job& job, const std::string& samples_file);

// Identifiability at the nominal rig over the configurations, with the image
// coordinates the nominal rig predicts. Fails (exit 1) when the free set is not
// identifiable; bad input (exit 2) when the nominal rig puts the tip behind a
// camera everywhere, so that nothing can be evaluated.
struct NominalCheck {
  solver::IdentifiabilityReport report;
  int configurations = 0;
  int behind = 0;   // the tip behind a camera at the nominal rig: left out
  int outside = 0;  // the tip in front but outside an image: kept
  // What a calibration from these configurations would know of the tip
  // (image-space residual, identifiable free set): its covariance from the
  // Jacobian at the nominal rig, at noise_sigma px; the weakest direction's
  // ratio to one view does not depend on that σ.
  solver::TipUncertainty tip;
  double noise_sigma = 1;
  // With priors: what each holds at noise_sigma (solver/prior.h), and
  // whether they hold what the data alone leave undetermined (the check
  // then passes: a MAP calibration is determined).
  std::vector<solver::PriorHold> priors;
  bool held_by_priors = false;
  // The nominal rig puts most tips outside the images: it is far from the
  // real rig, and its linearisation says little about the real one.
  bool FarFromTheData() const { return 2 * outside > configurations - behind; }
};
// `points` (one per configuration, or empty: every point at each) says which
// of the rig's points each configuration sees.
Staged<NominalCheck> CheckIdentifiability(const config::Experiment& e,
                                          const std::vector<Eigen::VectorXd>& configurations,
                                          const std::vector<int>& points, const Hooks& hooks);

// Calibration from the nominal rig. Bad input when the solver refuses the
// problem, failed when the result is not usable.
Staged<solver::CalibrationResult> CalibrateSamples(const config::Experiment& e,
                                                   const std::vector<model::Sample>& samples);

// k-fold validation of a usable calibration; failed when it does not generalise.
// validation.group_by reads its labels from `samples_file` (bad input when
// there is none, or it lacks the column).
Staged<solver::ValidationResult> ValidateCalibration(const config::Experiment& e,
                                                     const solver::CalibrationResult& calibration,
                                                     const std::vector<model::Sample>& samples, const Hooks& hooks,
                                                     const std::string& samples_file = "");

// Writes `result` to `path` atomically; an earlier file is kept as <name>.prev.yaml.
Outcome WriteResultKeepingPrevious(const std::string& path, const solver::CalibrationResult& result,
                                   const config::Experiment& e, const model::Rig* truth, const Hooks& hooks,
                                   const solver::ValidationResult* validation = nullptr);

// Publishes a finished job into job.out_dir: result.yaml (the earlier one kept),
// the exports when the result is usable, and the report.
Outcome Publish(const Job& job, ReportInput* report, const Hooks& hooks);

// Renders data.simulate's recording into `dir` (videos, logs, truth.yaml,
// recording.yaml). Refuses to overwrite a recording unless `force`. With a
// `bag_format` ("ros1") it also writes the recording's bag twin,
// recording.bag with the default topics, and its config, recording_bag.yaml.
Outcome RenderRecording(const config::Experiment& e, const std::string& dir, bool force, const Hooks& hooks,
                        const std::string& bag_format = "");

// Tracks e's recording into `samples_path` (and the overlay and backgrounds
// folders when not empty). Ctrl-C stops it cleanly: the samples finished so
// far are written, marked PARTIAL, and the outcome is a failure.
struct TrackOutputs {
  std::string samples_path, overlay_dir, backgrounds_dir;
};
Staged<SampleSet> TrackRecording(const config::Experiment& e, const TrackOutputs& outputs, const Hooks& hooks);

// The readings of each sample.
std::vector<Eigen::VectorXd> Readings(const std::vector<model::Sample>& samples);
// Each sample's point (model::Sample::point).
std::vector<int> Points(const std::vector<model::Sample>& samples);
// A samples CSV read for this rig (only the readings' columns with
// `readings_only`); bad input with the file's message.
Outcome ReadSamples(const std::string& path, const model::RigLayout& layout, std::vector<model::Sample>* samples,
                    bool readings_only = false);

}  // namespace autocal::app
