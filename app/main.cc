// autocal: calibrate a robot arm and its stereo head together, without a target
// (Bennett, Geiger & Hollerbach 1991). This file only parses the command line;
// app/commands.cc does the work.
#include <exception>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/live.h"
#include "model/loop.h"
#include "plan/options.h"
#include "base/check.h"

int main(int argc, char** argv) {
  using namespace autocal;
  using namespace autocal::app;
  CLI::App app{"autocal: target-free calibration of a robot arm and its stereo head.\n"
               "Exit status: 0 success, 1 the job ran but failed its quality test, "
               "2 bad usage or bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "autocal 0.1.0");

  RunArgs run;
  auto* run_cmd = app.add_subcommand(
      "run", "The whole job for a config: data (a recording is tracked, a simulated one rendered first; or a "
             "samples CSV) → identifiability check → calibrate → validate → report and exports. Without CONFIG, "
             "the built-in default experiment.");
  run_cmd->add_option("config", run.config, "experiment YAML (default: " + DefaultConfig() + ")");
  run_cmd->add_option("--out", run.out_dir, "output folder (default autocal-out/<name>)");
  run_cmd->add_option("--samples", run.samples, "a samples CSV to calibrate instead of the config's data");
  run_cmd->add_flag("--fresh", run.fresh, "redo every stage (simulate, track) even when its inputs are unchanged");
  run_cmd->add_option("--residual", run.residual, "override solver.residual")
      ->check(CLI::IsMember(model::ResidualKindNames().List()));

  CalibrateArgs cal;
  auto* cal_cmd = app.add_subcommand("calibrate", "Estimate the free parameters from samples.");
  cal_cmd->add_option("config", cal.config, "experiment YAML")->required();
  cal_cmd->add_option("--samples", cal.samples, "samples CSV (default: the config's data)");
  cal_cmd->add_option("--out", cal.out, "result YAML to write")->required();
  cal_cmd->add_option("--residual", cal.residual, "override solver.residual")
      ->check(CLI::IsMember(model::ResidualKindNames().List()));

  SimulateArgs sim;
  auto* sim_cmd = app.add_subcommand("simulate", "Simulate data from the config's true rig.");
  sim_cmd->add_option("config", sim.config, "experiment YAML with data.simulate")->required();
  sim_cmd->add_option("--out", sim.out, "the recording folder (with --samples-only: the samples CSV)")->required();
  sim_cmd->add_flag("--samples-only", sim.samples_only, "write only samples.csv (no video)");
  sim_cmd->add_option("--configurations", sim.configurations,
                      "a CSV with the reading columns (e.g. what `plan` writes) instead of the config's");
  sim_cmd->add_flag("--force", sim.force, "overwrite an earlier recording in the folder");

  PredictArgs pred;
  auto* pred_cmd = app.add_subcommand(
      "predict", "Image coordinates and tip position predicted by a result for each row's angles.");
  pred_cmd->add_option("result", pred.result, "result YAML, or a config (its nominal rig)")->required();
  pred_cmd->add_flag("--truth", pred.truth, "with a config: predict with its data.simulate truth");
  pred_cmd->add_option("--samples", pred.samples, "CSV with the reading columns")->required();
  pred_cmd->add_option("--out", pred.out, "CSV to write")->required();

  CheckArgs check;
  auto* check_cmd = app.add_subcommand(
      "check", "Identifiability of the free parameters at the nominal rig, before any data.");
  check_cmd->add_option("config", check.config, "experiment YAML")->required();
  check_cmd->add_option("--samples", check.samples, "take the configurations from this CSV");
  check_cmd->add_option("--residual", check.residual, "override solver.residual")
      ->check(CLI::IsMember(model::ResidualKindNames().List()));

  TrackArgs track;
  auto* track_cmd = app.add_subcommand(
      "track", "Recorded stereo video + joint log (data.recording) → samples CSV (docs/TRACKER.md).");
  track_cmd->add_option("config", track.config, "config with data.recording (e.g. a recording.yaml)")->required();
  track_cmd->add_option("--out", track.out, "samples CSV to write")->required();
  track_cmd->add_option("--overlay", track.overlay,
                        "folder for left_overlay.avi and right_overlay.avi: mask, candidates, tip and verdict of "
                        "every examined frame");
  track_cmd->add_option("--backgrounds", track.backgrounds, "folder for the learned backgrounds (PNG)");

  PlanArgs plan;
  auto* plan_cmd = app.add_subcommand(
      "plan", "Choose the configurations to visit, from the nominal rig, for identifiability and image coverage "
              "(docs/PLAN.md).");
  plan_cmd->add_option("config", plan.config, "experiment YAML (its rig, limits and plan section)")->required();
  plan_cmd->add_option("--out", plan.out, "configurations CSV to write")->required();
  plan_cmd->add_option("--count", plan.count, "configurations to choose (default: plan.count)")
      ->check(CLI::Range(1, plan::kMaxCount));
  plan_cmd->add_option("--criterion", plan.criterion, plan::CriterionNames().Sentence() + " (default: plan.criterion)")
      ->check(CLI::IsMember(plan::CriterionNames().List()));
  plan_cmd->add_option("--candidates", plan.candidates, "candidate configurations (default: plan.candidates)")
      ->check(CLI::Range(1, plan::kMaxCandidates));
  plan_cmd->add_option("--seed", plan.seed, "random seed (default: plan.seed)")->check(CLI::Range(0LL, 2147483647LL));

  LiveArgs live;
  auto* live_cmd = app.add_subcommand(
      "live", "The live loop: plan, move the robot, track, re-solve after every sample, stop at the target, then "
              "validate, report and export (docs/LIVE.md). With --watch, test every sample against a result "
              "and recalibrate on drift.");
  live_cmd->add_option("config", live.config, "experiment YAML (rig, plan, live sections)")->required();
  live_cmd->add_option("--robot", live.robot, "tcp://HOST:PORT of the robot (default: live.robot)");
  live_cmd->add_option("--left", live.left, "left camera: camera:N, a URL or a GStreamer pipeline (default: live.left)");
  live_cmd->add_option("--right", live.right, "right camera (default: live.right)");
  live_cmd->add_option("--out", live.out_dir, "output folder (default autocal-out/<name>); samples.csv there resumes");
  live_cmd->add_option("--watch", live.watch, "a result to watch for drift instead of calibrating anew");
  live_cmd->add_option("--max-configurations", live.max_configurations, "override live.stop.max_configurations")
      ->check(CLI::Range(1, 1000000));
  live_cmd->add_option("--max-time", live.max_time, "override live.stop.max_time (s)")->check(CLI::Range(1.0, 1e7));

  SimRobotArgs simrobot;
  auto* simrobot_cmd = app.add_subcommand(
      "sim-robot", "Serve the config's true rig in real time over loopback (slower when its renders cannot keep up: "
                   "it waits for them): the robot protocol on 127.0.0.1:PORT, the cameras as MJPEG on PORT+1 "
                   "(/left.mjpg, /right.mjpg), faults from sim_robot:.");
  simrobot_cmd->add_option("config", simrobot.config, "experiment YAML with data.simulate")->required();
  simrobot_cmd->add_option("--port", simrobot.port, "the robot protocol's port; the cameras use PORT+1 (0: any free)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65534));
  simrobot_cmd->add_option("--duration", simrobot.duration, "seconds of the simulation to serve (default: until Ctrl-C)")
      ->check(CLI::Range(0.0, 1e7));

  ExportArgs exp;
  auto* exp_cmd = app.add_subcommand(
      "export", "Write a result as OpenCV and ROS camera files, link tables, a URDF fragment and "
                "(with --head-angles) the camera poses.");
  exp_cmd->add_option("result", exp.result, "result YAML")->required();
  exp_cmd->add_option("--out", exp.out, "folder to write into")->required();
  exp_cmd->add_option("--head-angles", exp.head_angles,
                      "the camera axes' readings (rad), right camera first: RIGHT,LEFT or right=R,left=L "
                      "(the samples' cam_right, cam_left); writes the camera poses at them");

  ImportUrdfArgs urdf;
  auto* import_cmd = app.add_subcommand("import", "Bring in what a lab already has: `import urdf` writes rig.arm.");
  import_cmd->require_subcommand(1);
  auto* urdf_cmd = import_cmd->add_subcommand(
      "urdf", "The arm of a URDF as a config's rig.arm: the minimal D-H/Hayati chain from --base to --tip, nominal "
              "values, joint limits and an identifiable free set, each link commented with its URDF joint.");
  urdf_cmd->add_option("urdf", urdf.urdf, "the robot's URDF (expand a xacro first)")->required();
  urdf_cmd->add_option("--base", urdf.base, "the link the arm stands on (the base frame)")->required();
  urdf_cmd->add_option("--tip", urdf.tip, "the link that carries the tracked point")->required();
  urdf_cmd->add_option("--tip-offset", urdf.tip_offset, "x,y,z of the tracked point in the tip link's frame")
      ->delimiter(',')
      ->expected(3);
  urdf_cmd->add_option("--out", urdf.out, "YAML to write (the rig.arm section)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  // The one place an outcome becomes the exit status. Anything thrown is a
  // bug or the machine running out: it fails the job (1) with a sentence,
  // never a signal.
  const Console console;
  try {
    Outcome outcome = Outcome::BadInput("no command given; see autocal --help.");
    if (*run_cmd) outcome = Run(run, console);
    else if (*cal_cmd) outcome = Calibrate(cal, console);
    else if (*sim_cmd) outcome = Simulate(sim, console);
    else if (*pred_cmd) outcome = Predict(pred, console);
    else if (*check_cmd) outcome = Check(check, console);
    else if (*exp_cmd) outcome = Export(exp, console);
    else if (*track_cmd) outcome = Track(track, console);
    else if (*plan_cmd) outcome = Plan(plan, console);
    else if (*live_cmd) outcome = Live(live, console);
    else if (*simrobot_cmd) outcome = SimRobotCommand(simrobot, console);
    else if (*urdf_cmd) outcome = ImportUrdf(urdf, console);
    return console.Finish(outcome);
  } catch (const autocal::InternalError& e) {
    return console.Finish(Outcome::Failed(e.what()));
  } catch (const std::bad_alloc&) {
    return console.Finish(Outcome::Failed("out of memory; the input is too large for this machine."));
  } catch (const std::exception& e) {
    return console.Finish(Outcome::Failed(std::string("internal error (a bug in autocal, please report it): ") +
                                          e.what()));
  }
}
