// The job's prologue: the config loaded with the command line's overrides,
// its output folder claimed, and a simulation's configurations planned.
#include "app/pipeline.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "app/stage_cache.h"
#include "base/numbers.h"
#include "config/samples_csv.h"
#include "model/loop.h"

namespace autocal::app {

namespace fs = std::filesystem;

Outcome ReadSamples(const std::string& path, const model::RigLayout& layout, std::vector<model::Sample>* samples,
                    bool readings_only) {
  config::InputError error;
  if (!config::ReadSamplesCsv(path, layout, samples, &error, readings_only)) return Outcome::BadInput(error.Format());
  return Outcome::Ok();
}

std::vector<Eigen::VectorXd> Readings(const std::vector<model::Sample>& samples) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(samples.size());
  for (const model::Sample& s : samples) out.push_back(s.readings);
  return out;
}

std::vector<int> Points(const std::vector<model::Sample>& samples) {
  std::vector<int> out;
  for (const model::Sample& s : samples) out.push_back(s.point);
  return out;
}

Staged<plan::Plan> PlanConfigurations(const config::Experiment& e, const plan::Options& options, const Hooks& hooks,
                                      const std::vector<model::Sample>& taken) {
  hooks.Note("planning " + std::to_string(options.count) + " configurations (" + plan::CriterionNames()(options.criterion) +
             "-optimal, from " + std::to_string(options.candidates) + " candidates" +
             (taken.empty() ? "" : ", given the " + std::to_string(taken.size()) + " samples taken") + ")…");
  Staged<plan::Plan> out;
  out.value = plan::PlanConfigurations(e.rig, options, Readings(taken), Points(taken));
  if (!out.value.summary.ok) out.outcome = Outcome::Failed(e.path + ": " + out.value.summary.message);
  return out;
}

std::string FormatPlanSummary(const plan::Summary& s, const plan::Options& o, const std::string& unit) {
  std::ostringstream out;
  out << s.message << " (" << s.visible << " seen unhidden of " << s.drawn << " drawn within the limits); "
      << plan::CriterionNames()(o.criterion) << " " << FormatNumber(s.criterion_value, 5) << ", log det " << FormatNumber(s.log_det, 5)
      << "; where the nominal rig puts them, tips in " << s.cells_left << " and " << s.cells_right << " of "
      << o.coverage_x * o.coverage_y << " image cells (left, right); joint travel " << FormatNumber(s.travel, 4)
      << " rad against " << FormatNumber(s.random_travel, 4) << " in random order; " << FormatNumber(s.seconds, 3) << " s";
  if (std::isfinite(s.tip_sigma)) {
    const bool metres = unit == "m";
    const double scale = kPlanNoise * (metres ? 1000 : 1);
    out << "\npredicted tip σ at " << kPlanNoise << " px of image noise (it scales with the noise): "
        << FormatNumber(s.tip_sigma * scale, 3) << " " << (metres ? "mm" : unit) << " (median over the candidates)";
    if (std::isfinite(s.random_tip_sigma))
      out << " against " << FormatNumber(s.random_tip_sigma * scale, 3) << " " << (metres ? "mm" : unit)
          << " for as many random candidates";
  }
  return out.str();
}

Outcome WritePlanCsv(const std::string& path, const model::Rig& nominal, const plan::Plan& plan) {
  const model::LoopModel model(nominal.layout);
  const Eigen::VectorXd values = nominal.params.Values();
  std::vector<model::Sample> rows;
  std::vector<std::pair<std::string, std::vector<double>>> extra;
  for (const char* coordinate : {"u_left", "v_left", "u_right", "v_right"}) {
    const bool v = coordinate[0] == 'v';
    const model::CameraLayout& camera = std::string(coordinate).find("left") != std::string::npos
                                            ? nominal.layout.left : nominal.layout.right;
    if (!v || camera.dimensions == 2) extra.push_back({std::string("expected_") + coordinate, {}});
  }
  extra.push_back({"configuration", {}});
  extra.push_back({"group", {}});
  for (size_t i = 0; i < plan.configurations.size(); ++i) {
    const int target = i < plan.points.size() ? plan.points[i] : 0;
    const model::Prediction p = model.Predict(values.data(), plan.configurations[i], target);
    model::Sample s;
    s.readings = plan.configurations[i];
    s.point = target;
    rows.push_back(s);
    const double uv[] = {p.uv_left[0], p.uv_left[1], p.uv_right[0], p.uv_right[1]};
    for (auto& [name, column] : extra) {
      if (name == "configuration") column.push_back(static_cast<double>(i));
      else if (name == "group") column.push_back(i < plan.head_pose.size() ? plan.head_pose[i] : 0);
      else column.push_back(uv[(name.find("right") != std::string::npos ? 2 : 0) + (name[9] == 'v' ? 1 : 0)]);
    }
  }
  std::string error;
  if (!config::WriteSamplesCsv(path, nominal.layout, rows, &error, extra,
                               "Planned configurations (autocal plan): readings in visiting order, where the nominal\n"
                               "rig expects the tip in each image, and their head-pose group. Not measurements.",
                               /*readings_only=*/true))
    return Outcome::BadInput(error);
  return Outcome::Ok();
}

std::string DefaultOutDir(const std::string& name, const std::string& command) {
  return (fs::path("autocal-out") / (command == "run" ? name : name + "-" + command)).string();
}

Outcome ClaimOutputFolder(const std::string& dir, const std::string& config_path, const std::string& name,
                          const std::string& command, bool asked, const Hooks& hooks) {
  std::error_code ec;
  const fs::path marker = fs::path(dir) / ".autocal-job";
  fs::path config = fs::weakly_canonical(config_path, ec);
  if (ec) config = fs::absolute(config_path);
  if (fs::exists(marker)) {
    std::string held_config, held_command;
    try {
      const YAML::Node node = YAML::LoadFile(marker.string());
      if (node["config"]) held_config = node["config"].as<std::string>();
      if (node["command"]) held_command = node["command"].as<std::string>();
    } catch (const YAML::Exception&) {
      // Unreadable: written by no job of ours; claimed anew below.
    }
    auto how = [](const std::string& cmd) { return cmd == "watch" ? std::string("live --watch") : cmd; };
    const bool other_config = !held_config.empty() && held_config != config.string();
    const bool other_command = !held_command.empty() && held_command != command;
    // Asked for by --out, the folder is taken over, and said so; a default
    // folder that another job holds is not.
    if ((other_config || other_command) && asked)
      hooks.Note("note: " + dir + " held the output of `autocal " + how(held_command) + " " + held_config +
                 "`; --out gives it to this job, whose files replace those of the same name");
    else if (other_config)
      return Outcome::BadInput(dir + " holds the output of `autocal " + how(held_command) + " " + held_config +
                               "`, another config whose output folder has this name; give " + config_path +
                               " its own `name:`, or pass --out with another folder (or remove " + dir + ").");
    else if (other_command)
      return Outcome::BadInput(dir + " holds the output of `autocal " + how(held_command) + "` for this config; `autocal " +
                               how(command) + "` keeps its own (by default " + DefaultOutDir(name, command) +
                               "): pass --out with another folder (or remove " + dir + ").");
    else if (!held_config.empty() && !held_command.empty())
      return Outcome::Ok();
  }
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "command" << YAML::Value << command << YAML::Key << "config" << YAML::Value
      << config.string() << YAML::EndMap;
  std::string error;
  if (!config::WriteFileAtomically(marker.string(), std::string(out.c_str()) + "\n", &error))
    return Outcome::BadInput(error);
  return Outcome::Ok();
}

Outcome LoadJob(const JobArgs& args, Job* job, const Hooks& hooks) {
  *job = Job();
  config::InputError error;
  if (!config::LoadExperiment(args.config, &job->experiment, &error)) return Outcome::BadInput(error.Format());
  if (!args.residual.empty()) model::ResidualKindNames().Parse(args.residual, &job->experiment.calibration.residual);
  job->fresh = args.fresh;
  job->command = args.command;
  job->out_dir = args.out_dir;
  if (job->out_dir.empty() && args.default_out_dir) job->out_dir = DefaultOutDir(job->experiment.name, args.command);
  if (!job->out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(job->out_dir, ec);
    if (ec) return Outcome::BadInput(job->out_dir + ": cannot create the output folder (" + ec.message() + ").");
    if (Outcome o = ClaimOutputFolder(job->out_dir, args.config, job->experiment.name, args.command,
                                      !args.out_dir.empty(), hooks);
        !o.ok())
      return o;
  }
  config::Experiment& e = job->experiment;
  auto* sim = std::get_if<config::SimulateSpec>(&e.data);
  if (!args.plan_simulation || !sim || !sim->planned || !sim->configurations.empty()) return Outcome::Ok();
  // Planned configurations: planned now, kept in <out>/plan.csv with a run.
  const std::string key = StageKey({SectionsText(e.path, {"unit", "rig", "data", "plan"})}, {});
  const std::string plan_path = job->out_dir.empty() ? "" : (fs::path(job->out_dir) / "plan.csv").string();
  if (!plan_path.empty() && StageCache(job->out_dir, job->fresh).Done("plan", key)) {
    std::vector<model::Sample> rows;
    if (ReadSamples(plan_path, e.rig.layout, &rows, /*readings_only=*/true).ok()) {
      sim->configurations = Readings(rows);
      hooks.Note("plan: reusing " + plan_path + " (rig and plan unchanged; --fresh redoes it)");
      return Outcome::Ok();
    }
  }
  const Staged<plan::Plan> planned = PlanConfigurations(e, e.plan, hooks);
  if (!planned.outcome.ok()) return planned.outcome;
  hooks.Note("plan: " + FormatPlanSummary(planned.value.summary, e.plan, e.unit));
  sim->configurations = planned.value.configurations;
  if (!plan_path.empty()) {
    if (Outcome o = WritePlanCsv(plan_path, e.rig, planned.value); !o.ok()) return o;
    std::string werr;
    if (!StageCache(job->out_dir, job->fresh).Finish("plan", key, &werr)) hooks.Note("note: " + werr);
  }
  return Outcome::Ok();
}

}  // namespace autocal::app
