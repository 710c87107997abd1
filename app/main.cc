// autocal: calibrate a robot arm and its stereo head together, without a target
// (Bennett, Geiger & Hollerbach 1991). This file only parses the command line;
// app/commands.cc does the work.
#include <exception>
#include <functional>
#include <iostream>
#include <memory>
#include <new>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/live.h"
#include "model/loop.h"
#include "plan/options.h"
#include "base/check.h"

namespace {

using namespace autocal;
using namespace autocal::app;

// A subcommand as parsed: its CLI node, and how it runs once chosen. Each
// Add* declares one subcommand's options over arguments it owns.
struct Command {
  CLI::App* cmd;
  std::function<Outcome(const Console&)> run;
};

Command AddRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The whole job for a config: data (a recording is tracked, a simulated one rendered first; or a "
             "samples CSV) → identifiability check → calibrate → validate → report and exports. Without CONFIG, "
             "the built-in default experiment.");
  cmd->add_option("config", a->config, "experiment YAML (default: " + DefaultConfig() + ")");
  cmd->add_option("--out", a->out_dir, "output folder (default autocal-out/<name>)");
  cmd->add_option("--samples", a->samples, "a samples CSV to calibrate instead of the config's data");
  cmd->add_flag("--fresh", a->fresh, "redo every stage (simulate, track) even when its inputs are unchanged");
  cmd->add_option("--residual", a->residual, "override solver.residual")
      ->check(CLI::IsMember(model::ResidualKindNames().List()));
  return {cmd, [a](const Console& console) { return Run(*a, console); }};
}

Command AddCalibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand("calibrate", "Estimate the free parameters from samples.");
  cmd->add_option("config", a->config, "experiment YAML")->required();
  cmd->add_option("--samples", a->samples, "samples CSV (default: the config's data)");
  cmd->add_option("--out", a->out, "result YAML to write")->required();
  cmd->add_option("--residual", a->residual, "override solver.residual")
      ->check(CLI::IsMember(model::ResidualKindNames().List()));
  return {cmd, [a](const Console& console) { return Calibrate(*a, console); }};
}

Command AddSimulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate data from the config's true rig.");
  cmd->add_option("config", a->config, "experiment YAML with data.simulate")->required();
  cmd->add_option("--out", a->out, "the recording folder (with --samples-only: the samples CSV)")->required();
  cmd->add_flag("--samples-only", a->samples_only, "write only samples.csv (no video)");
  cmd->add_option("--configurations", a->configurations,
                      "a CSV with the reading columns (e.g. what `plan` writes) instead of the config's");
  cmd->add_flag("--force", a->force, "overwrite an earlier recording in the folder");
  cmd->add_option("--bag", a->bag, "also write the recording as a bag: ros1 (recording.bag), db3 or mcap (the ROS 2 bag folder "
                  "recording_bag/); its config is recording_bag.yaml")
      ->check(CLI::IsMember({"ros1", "db3", "mcap"}));
  return {cmd, [a](const Console& console) { return Simulate(*a, console); }};
}

// `bag info` and `bag write`: one Command that runs whichever was given.
Command AddBag(CLI::App& app) {
  auto info = std::make_shared<BagInfoArgs>();
  auto write = std::make_shared<BagWriteArgs>();
  CLI::App* bag_cmd = app.add_subcommand(
      "bag", "ROS bags: `bag info` lists what one holds; `bag write` turns a video recording into one.");
  bag_cmd->require_subcommand(1);
  CLI::App* info_cmd = bag_cmd->add_subcommand(
      "info", "The bag's topics with their message types, counts, rates and time spans.");
  info_cmd->add_option("bag", info->files,
                       "the bag (.bag, .db3, .mcap), a split recording's files in order, or a ROS 2 bag's folder")
      ->required();
  CLI::App* write_cmd = bag_cmd->add_subcommand(
      "write", "A recording of videos and a joint log as a bag (the default topics), with its config beside it.");
  write_cmd->add_option("config", write->config, "config with a data.recording of videos (e.g. a recording.yaml)")
      ->required();
  write_cmd->add_option("--out", write->out,
                        "the bag to write: .bag (ROS 1), .db3 or .mcap (ROS 2), or a ROS 2 bag's folder with "
                        "--format; its config gets the same name in .yaml")
      ->required();
  write_cmd->add_option("--format", write->format, "ros1, db3 or mcap (default: what --out's extension says)")
      ->check(CLI::IsMember({"ros1", "db3", "mcap"}));
  return {bag_cmd, [info, write, info_cmd](const Console& console) {
            return *info_cmd ? BagInfo(*info, console) : BagWrite(*write, console);
          }};
}

Command AddPredict(CLI::App& app) {
  auto a = std::make_shared<PredictArgs>();
  CLI::App* cmd = app.add_subcommand(
      "predict", "Image coordinates and tip position predicted by a result for each row's angles.");
  cmd->add_option("result", a->result, "result YAML, or a config (its nominal rig)")->required();
  cmd->add_flag("--truth", a->truth, "with a config: predict with its data.simulate truth");
  cmd->add_option("--samples", a->samples, "CSV with the reading columns")->required();
  cmd->add_option("--out", a->out, "CSV to write")->required();
  return {cmd, [a](const Console& console) { return Predict(*a, console); }};
}

Command AddCheck(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Identifiability of the free parameters at the nominal rig, before any data.");
  cmd->add_option("config", a->config, "experiment YAML")->required();
  cmd->add_option("--samples", a->samples, "take the configurations from this CSV");
  cmd->add_option("--residual", a->residual, "override solver.residual")
      ->check(CLI::IsMember(model::ResidualKindNames().List()));
  cmd->add_flag("--models", a->models,
                "with the config's samples (or --samples): fit every lens model to them and say which the data "
                "supports, by held-out error and BIC (docs/CONFIG.md, \"Which lens model\")");
  return {cmd, [a](const Console& console) { return Check(*a, console); }};
}

Command AddTrack(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Recorded stereo video + joint log (data.recording) → samples CSV (docs/TRACKER.md).");
  cmd->add_option("config", a->config, "config with data.recording (e.g. a recording.yaml)")->required();
  cmd->add_option("--out", a->out, "samples CSV to write")->required();
  cmd->add_option("--overlay", a->overlay,
                        "folder for left_overlay.avi and right_overlay.avi: mask, candidates, tip and verdict of "
                        "every examined frame");
  cmd->add_option("--backgrounds", a->backgrounds, "folder for the learned backgrounds (PNG)");
  return {cmd, [a](const Console& console) { return Track(*a, console); }};
}

Command AddPlan(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Choose the configurations to visit, from the nominal rig, for identifiability and image coverage "
              "(docs/PLAN.md).");
  cmd->add_option("config", a->config, "experiment YAML (its rig, limits and plan section)")->required();
  cmd->add_option("--out", a->out, "configurations CSV to write")->required();
  cmd->add_option("--count", a->count, "configurations to choose (default: the config's plan.count)")
      ->check(CLI::Range(1, plan::kMaxCount));
  cmd->add_option("--criterion", a->criterion, plan::CriterionNames().Sentence() + " (default: the config's plan.criterion)")
      ->check(CLI::IsMember(plan::CriterionNames().List()));
  cmd->add_option("--candidates", a->candidates, "candidate configurations (default: the config's plan.candidates)")
      ->check(CLI::Range(1, plan::kMaxCandidates));
  cmd->add_option("--seed", a->seed, "random seed (default: the config's plan.seed)")->check(CLI::Range(0LL, 2147483647LL));
  cmd->add_option("--samples", a->samples,
                  "samples already taken (a samples CSV): plan the --count configurations that add most to them, and "
                  "say what they do to the weak direction");
  return {cmd, [a](const Console& console) { return Plan(*a, console); }};
}

Command AddLive(CLI::App& app) {
  auto a = std::make_shared<LiveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "live", "The live loop: plan, move the robot, track, re-solve after every sample, stop at the target, then "
              "validate, report and export (docs/LIVE.md). With --watch, test every sample against a result "
              "and recalibrate on drift.");
  cmd->add_option("config", a->config, "experiment YAML (rig, plan, live sections)")->required();
  cmd->add_option("--robot", a->robot,
                  "tcp://HOST:PORT of the robot, or ros:/// for a ROS 1 robot on live.robot.ros's topics (default: "
                  "the config's live.robot)");
  cmd->add_option("--left", a->left, "left camera: camera:N, a URL or a GStreamer pipeline (default: the config's live.left)");
  cmd->add_option("--right", a->right, "right camera (default: the config's live.right)");
  cmd->add_option("--out", a->out_dir, "output folder (default autocal-out/<name>); samples.csv there resumes");
  cmd->add_option("--watch", a->watch, "a result to watch for drift instead of calibrating anew");
  cmd->add_option("--max-configurations", a->max_configurations, "override the config's live.stop.max_configurations")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--max-time", a->max_time, "override the config's live.stop.max_time (s)")->check(CLI::Range(1.0, 1e7));
  return {cmd, [a](const Console& console) { return Live(*a, console); }};
}

Command AddSimRobot(CLI::App& app) {
  auto a = std::make_shared<SimRobotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sim-robot", "Serve the config's true rig in real time over loopback (slower when its renders cannot keep up: "
                   "it waits for them): the robot protocol on 127.0.0.1:PORT, the cameras as MJPEG on PORT+1 "
                   "(/left.mjpg, /right.mjpg), faults from sim_robot:.");
  cmd->add_option("config", a->config, "experiment YAML with data.simulate")->required();
  cmd->add_option("--port", a->port, "the robot protocol's port; the cameras use PORT+1 (0: any free)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65534));
  cmd->add_option("--duration", a->duration, "seconds of the simulation to serve (default: until Ctrl-C)")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_flag("--ros", a->ros,
                "serve it as a ROS 1 robot instead (ROS_MASTER_URI's master): joint states, the cameras' "
                "CompressedImage topics and the JointTrajectory command topic of live.robot.ros");
  cmd->add_flag("--raw-images", a->raw_images, "with --ros: sensor_msgs/Image (mono8, bgr8) instead of CompressedImage");
  cmd->add_option("--stamp-delay", a->stamp_delay,
                  "with --ros: seconds added to each image's stamp after its exposure's middle, as a camera driver "
                  "that stamps at readout")
      ->check(CLI::Range(-1.0, 1.0));
  return {cmd, [a](const Console& console) { return SimRobotCommand(*a, console); }};
}

Command AddExport(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a result as OpenCV and ROS camera files, link tables, a URDF fragment and "
                "(with --head-angles) the camera poses.");
  cmd->add_option("result", a->result, "result YAML")->required();
  cmd->add_option("--out", a->out, "folder to write into")->required();
  cmd->add_option("--head-angles", a->head_angles,
                      "the camera axes' readings (rad), right camera first: RIGHT,LEFT or right=R,left=L "
                      "(the samples' cam_right, cam_left); writes the camera poses at them");
  cmd->add_option("--parent", a->parent,
                  "a link of your robot's URDF that head_base (autocal's base: import urdf's --base) hangs off");
  return {cmd, [a](const Console& console) { return Export(*a, console); }};
}

Command AddImportUrdf(CLI::App& app) {
  auto a = std::make_shared<ImportUrdfArgs>();
  CLI::App* import_cmd = app.add_subcommand("import", "Bring in what a lab already has: `import urdf` writes rig.arm.");
  import_cmd->require_subcommand(1);
  CLI::App* cmd = import_cmd->add_subcommand(
      "urdf", "The arm of a URDF as a config's rig.arm: the minimal D-H/Hayati chain from --base to --tip, nominal "
              "values, joint limits and an identifiable free set, each link commented with its URDF joint.");
  cmd->add_option("urdf", a->urdf, "the robot's URDF (expand a xacro first)")->required();
  cmd->add_option("--base", a->base, "the link the arm stands on (the base frame)")->required();
  cmd->add_option("--tip", a->tip, "the link that carries the tracked point")->required();
  cmd->add_option("--tip-offset", a->tip_offset, "x,y,z of the tracked point in the tip link's frame")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--out", a->out, "YAML to write (the rig.arm section)")->required();
  return {cmd, [a](const Console& console) { return ImportUrdf(*a, console); }};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"autocal: target-free calibration of a robot arm and its stereo head.\n"
               "Exit status: 0 success, 1 the job ran but failed its quality test, "
               "2 bad usage or bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "autocal 0.1.0");
  // In the order --help lists them.
  const std::vector<Command> commands{AddRun(app),  AddCalibrate(app), AddSimulate(app), AddPredict(app),
                                      AddCheck(app), AddTrack(app),    AddPlan(app),     AddLive(app),
                                      AddSimRobot(app), AddExport(app), AddImportUrdf(app), AddBag(app)};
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
    for (const Command& c : commands)
      if (*c.cmd) outcome = c.run(console);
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
