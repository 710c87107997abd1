#include "app/pipeline.h"

#include "base/numbers.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "app/export.h"
#include "app/stages.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "model/loop.h"
#include "plan/planner.h"
#include "sim/motion.h"
#include "sim/samples.h"
#include "tracker/tracker.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The named top-level sections of a YAML file, re-emitted: a stage key that
// ignores the sections (and comments) the stage does not read.
std::string SectionsText(const std::string& path, const std::vector<std::string>& sections) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    YAML::Emitter out;
    out << YAML::BeginMap;
    for (const std::string& s : sections)
      if (root[s]) out << YAML::Key << s << YAML::Value << root[s];
    out << YAML::EndMap;
    return out.c_str();
  } catch (const YAML::Exception&) {
    return ReadText(path);  // loaded before, so this does not happen; the whole text is a safe key
  }
}

Outcome ReadSamples(const std::string& path, const model::RigLayout& layout, std::vector<model::Sample>* samples,
                    bool readings_only = false) {
  config::InputError error;
  if (!config::ReadSamplesCsv(path, layout, samples, &error, readings_only)) return Outcome::BadInput(error.Format());
  return Outcome::Ok();
}

// The learned backgrounds as PNG files: <camera>_segment<k>.png.
bool WriteBackgrounds(const std::vector<tracker::SegmentBackground>& backgrounds, const std::string& dir,
                      int* written, std::string* error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    *error = dir + ": cannot create the folder (" + ec.message() + ").";
    return false;
  }
  for (const auto& b : backgrounds) {
    if (b.image.empty()) continue;
    const fs::path path = fs::path(dir) / (b.camera + "_segment" + std::to_string(b.segment) + ".png");
    std::vector<uchar> png;
    if (!cv::imencode(".png", b.image, png)) {
      *error = path.string() + ": cannot encode the background.";
      return false;
    }
    if (!config::WriteFileAtomically(path.string(), std::string(png.begin(), png.end()), error)) return false;
    ++*written;
  }
  return true;
}

// Thumbnails kept with the tracking stage, so that a rerun that reuses it
// still shows them in the report.
void SaveThumbnails(const std::vector<Thumbnail>& thumbs, const fs::path& dir) {
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  for (const Thumbnail& t : thumbs) {
    cv::imwrite((dir / (std::to_string(t.configuration) + "_left.png")).string(), t.left);
    cv::imwrite((dir / (std::to_string(t.configuration) + "_right.png")).string(), t.right);
  }
}

std::vector<Thumbnail> LoadThumbnails(const fs::path& dir) {
  std::vector<Thumbnail> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t at = name.find("_left.png");
    if (at == std::string::npos || at + 9 != name.size()) continue;
    const fs::path right = dir / (name.substr(0, at) + "_right.png");
    out.push_back({std::atoi(name.c_str()), cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE),
                   cv::imread(right.string(), cv::IMREAD_GRAYSCALE)});
  }
  std::sort(out.begin(), out.end(),
            [](const Thumbnail& a, const Thumbnail& b) { return a.configuration < b.configuration; });
  return out;
}

// A run's tracking of a recording into <out>/samples.csv, reused while the
// recording and the settings are unchanged.
Staged<SampleSet> TrackReusing(const Job& job, const config::Experiment& work, const Hooks& hooks) {
  const fs::path out_dir(job.out_dir);
  const StageCache cache(job.out_dir, job.fresh);
  const std::string samples_path = (out_dir / "samples.csv").string();
  const config::RecordingFiles& f = *work.recording();
  const std::string key =
      StageKey({SectionsText(job.experiment.path, {"rig", "data", "tracker"}), ReadText(work.path)},
               {f.left_video, f.right_video, f.left_timestamps, f.right_timestamps, f.joint_log});
  const fs::path keep = out_dir / ".stages" / "track.files";  // the summary and thumbnails
  Staged<SampleSet> out;
  out.value.work = work;
  out.value.origin = samples_path;
  out.value.file = samples_path;
  std::string error;
  if (cache.Done("track", key) &&
      ReadSamples(samples_path, work.rig.layout, &out.value.samples).ok()) {
    hooks.Note("track: reusing " + samples_path + " (recording and settings unchanged; --fresh redoes it)");
    out.value.tracking = ReadText((keep / "summary.txt").string());
    out.value.thumbnails = LoadThumbnails(keep);
    return out;
  }
  cache.Forget("track");
  out = TrackRecording(work, {samples_path, "", (out_dir / "backgrounds").string()}, hooks);
  if (!out.outcome.ok()) return out;
  out.value.file = samples_path;
  SaveThumbnails(out.value.thumbnails, keep);
  if (!config::WriteFileAtomically((keep / "summary.txt").string(), out.value.tracking, &error) ||
      !cache.Finish("track", key, &error))
    hooks.Note("note: " + error + " (the stage will be redone)");
  return out;
}

// A run's rendering of data.simulate's recording into <out>/recording, reused
// while the rig and the data are unchanged; then its recording.yaml, loaded as
// for a real recording.
Staged<config::Experiment> RenderReusing(const Job& job, const Hooks& hooks) {
  const config::Experiment& e = job.experiment;
  const fs::path rec = fs::path(job.out_dir) / "recording";
  const StageCache cache(job.out_dir, job.fresh);
  const std::string key = StageKey({SectionsText(e.path, {"unit", "rig", "data", "plan"})}, {});
  Staged<config::Experiment> out;
  std::string error;
  if (cache.Done("simulate", key) && fs::exists(rec / "recording.yaml")) {
    hooks.Note("simulate: reusing the recording in " + rec.string() + " (config unchanged; --fresh redoes it)");
    // Its settings follow this config's (tracker, solver, …) although the
    // videos are reused.
    const std::string text = config::RecordingConfigYaml(e, {"left.avi", "right.avi", "left_frames.csv",
                                                             "right_frames.csv", "joints.csv"});
    if (ReadText((rec / "recording.yaml").string()) != text &&
        !config::WriteFileAtomically((rec / "recording.yaml").string(), text, &error))
      return {{}, Outcome::BadInput(error)};
  } else {
    cache.Forget("simulate");
    const Outcome rendered = RenderRecording(e, rec.string(), true, hooks);
    if (!rendered.ok()) return {{}, rendered};
    if (!cache.Finish("simulate", key, &error)) hooks.Note("note: " + error + " (the stage will be redone)");
  }
  config::InputError load_error;
  if (!config::LoadExperiment((rec / "recording.yaml").string(), &out.value, &load_error))
    return {{}, Outcome::BadInput(load_error.Format())};
  out.value.name = e.name;
  return out;
}

}  // namespace

std::vector<Eigen::VectorXd> Readings(const std::vector<model::Sample>& samples) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(samples.size());
  for (const model::Sample& s : samples) out.push_back(s.readings);
  return out;
}

Staged<plan::Plan> PlanConfigurations(const config::Experiment& e, const plan::Options& options, const Hooks& hooks) {
  hooks.Note("planning " + std::to_string(options.count) + " configurations (" + plan::CriterionNames()(options.criterion) +
             "-optimal, from " + std::to_string(options.candidates) + " candidates)…");
  Staged<plan::Plan> out;
  out.value = plan::PlanConfigurations(e.rig, options);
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
    const model::Prediction p = model.Predict(values.data(), plan.configurations[i]);
    model::Sample s;
    s.readings = plan.configurations[i];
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

namespace {

std::string NoDataSentence(const config::Experiment& e) {
  return e.path + " has no data section; give the samples with --samples FILE.csv, or add 'data: {samples: "
                  "FILE.csv}' to the config.";
}

}  // namespace

std::string JointLogBeside(const std::string& samples_csv) {
  fs::path p(samples_csv);
  return (p.parent_path() / (p.stem().string() + ".joints.csv")).string();
}

bool WriteSimulatedSamples(const std::string& path, const model::RigLayout& layout,
                           const std::vector<model::Sample>& samples, const model::JointTrajectory* log,
                           std::string* error) {
  if (!config::WriteSamplesCsv(path, layout, samples, error)) return false;
  if (!log) return true;
  std::ostringstream text;
  text << std::setprecision(17);
  const std::vector<std::string> cols = config::SampleColumns(layout);
  text << "t";
  for (int k = 0; k < layout.NumReadings(); ++k) text << "," << cols[k];
  text << "\n";
  for (int k = 0; k < log->size(); ++k) {
    text << log->times()[k];
    for (int i = 0; i < log->rows()[k].size(); ++i) text << "," << log->rows()[k][i];
    text << "\n";
  }
  return config::WriteFileAtomically(JointLogBeside(path), text.str(), error);
}

namespace {

// A timed rig's samples take their readings from the joint log their t
// refers to (issue 14): attached to every sample with a t.
Outcome AttachJointLog(const config::Experiment& e, const std::string& joint_log, std::vector<model::Sample>* samples) {
  int timed = 0;
  for (const model::Sample& s : *samples) timed += s.t == s.t;
  if (timed == 0) return Outcome::Ok();
  if (joint_log.empty())
    return Outcome::BadInput(e.path + ": solver.time_offset interpolates the joint log at each sample's t, so it "
                                      "needs the log the samples were taken from: give it as data.joint_log next "
                                      "to data.samples (docs/CONFIG.md).");
  auto log = std::make_shared<model::JointTrajectory>();
  std::string error;
  if (!tracker::ReadJointLog(joint_log, e.rig.layout, log.get(), &error)) return Outcome::BadInput(error);
  const double start = e.rig.params[e.rig.params.Find(model::ClockParameterName(model::kLeftTimeOffset))].value;
  int inside = 0, outside = 0, first_outside = -1, last_outside = -1;
  for (size_t i = 0; i < samples->size(); ++i) {
    model::Sample& s = (*samples)[i];
    if (!(s.t == s.t)) continue;
    s.log = log;
    if (s.t + start >= log->begin() && s.t + start <= log->end()) {
      ++inside;
    } else {
      if (outside++ == 0) first_outside = static_cast<int>(i);
      last_outside = static_cast<int>(i);
    }
  }
  const std::string span = "the joint log runs from " + FormatNumber(log->begin(), 10) + " to " + FormatNumber(log->end(), 10) + " s";
  if (inside == 0)
    return Outcome::BadInput(joint_log + ": " + span + ", and no sample's t plus the start offset (" + FormatNumber(start, 6) +
                             " s) falls inside it; the samples' t are on another clock, or this is another "
                             "recording's log.");
  // A sample the log does not span has no readings to take: refused, not
  // left for the solver to fail on.
  if (outside > 0)
    return Outcome::BadInput(joint_log + ": " + span + ", and " + std::to_string(outside) + " of the " +
                             std::to_string(inside + outside) + " timed samples fall outside it (the first sample " +
                             std::to_string(first_outside + 1) + " at t + offset " +
                             FormatNumber((*samples)[first_outside].t + start, 10) + " s" +
                             (last_outside > first_outside ? ", the last sample " + std::to_string(last_outside + 1) : "") +
                             "); give the whole log the samples were taken with, or leave those samples out.");
  return Outcome::Ok();
}

}  // namespace

Staged<SampleSet> AcquireSamples(const Job& job, const std::string& samples_file, const Hooks& hooks) {
  const config::Experiment& e = job.experiment;
  Staged<SampleSet> out;
  out.value.work = e;
  // The joint log a file's timed samples refer to: data.joint_log, or the
  // recording's.
  std::string joint_log;
  if (const auto* d = std::get_if<config::SamplesData>(&e.data)) joint_log = d->joint_log;
  if (const auto* d = std::get_if<config::RecordingData>(&e.data)) joint_log = d->files.joint_log;
  auto read = [&](const std::string& path) {
    out.value.origin = path;
    out.value.file = path;
    out.outcome = ReadSamples(path, e.rig.layout, &out.value.samples);
    if (out.outcome.ok() && e.rig.layout.timed) out.outcome = AttachJointLog(e, joint_log, &out.value.samples);
    return out;
  };
  if (!samples_file.empty()) return read(samples_file);
  Staged<SampleSet> got = std::visit(
      Overloaded{
          [&](const config::SamplesData& d) {
            if (d.path.empty())
              return Staged<SampleSet>{out.value, Outcome::BadInput(NoDataSentence(e))};
            return read(d.path);
          },
          [&](const config::RecordingData&) {
            if (job.out_dir.empty())
              return Staged<SampleSet>{
                  out.value, Outcome::BadInput(e.path + ": this config describes a recorded video (data.recording); "
                                               "turn it into samples with `autocal track " + e.path +
                                               " --out samples.csv` and pass --samples samples.csv.")};
            return TrackReusing(job, e, hooks);
          },
          [&](const config::SimulateSpec& sim) {
            if (sim.render && !job.out_dir.empty()) {
              Staged<config::Experiment> work = RenderReusing(job, hooks);
              if (!work.outcome.ok()) return Staged<SampleSet>{out.value, work.outcome};
              return TrackReusing(job, work.value, hooks);
            }
            std::ostringstream o;
            std::shared_ptr<const model::JointTrajectory> log;
            if (sim.motion) {
              sim::MotionSampleOptions mo = sim.motion_options;
              mo.noise = sim.noise.sigma;
              mo.seed = sim.noise.seed;
              mo.assumed_offset = e.rig.params[e.rig.params.Find(model::ClockParameterName(model::kLeftTimeOffset))].value;
              const sim::MotionSampleSet set = sim::SimulateMotionSamples(sim.truth, sim.configurations, sim.recording, mo);
              out.value.samples = set.samples;
              log = set.log;
              o << "simulated from every frame: " << set.samples.size() << " samples (" << set.settled
                << " settled configurations, " << set.moving << " frames of the moving arm) of " << set.frames
                << " frames at " << sim.recording.fps << " fps; " << set.blurred << " dropped for blur over "
                << mo.max_blur << " px, " << set.head_moving << " with the head moving, " << set.unseen
                << " with the tip out of view; noise σ = " << sim.noise.sigma << " px still, growing with blur; "
                << "joint log " << sim.recording.clock_offset * 1000 << " ms ahead of the cameras; seed "
                << sim.noise.seed;
            } else {
              const auto simulated = sim::SimulateSamples(sim.truth, sim.configurations, sim.noise);
              out.value.samples = sim::VisibleSamples(simulated);
              o << "simulated: " << out.value.samples.size() << " of " << simulated.size()
                << " configurations with the tip in front of both cameras, noise σ = " << sim.noise.sigma
                << ", seed " << sim.noise.seed;
            }
            out.value.origin = o.str();
            if (out.value.samples.empty())
              out.outcome = Outcome::BadInput(e.path +
                                              ": no simulated configuration has the tip in front of both cameras "
                                              "and inside both images; check the true rig's head and the "
                                              "configurations.");
            std::string error;
            if (out.outcome.ok() && !job.out_dir.empty() &&
                !WriteSimulatedSamples((fs::path(job.out_dir) / "samples.csv").string(), e.rig.layout,
                                       out.value.samples, log.get(), &error))
              out.outcome = Outcome::BadInput(error);
            return out;
          },
      },
      e.data);
  // Tracked samples of a timed rig: the recording's joint log.
  if (got.outcome.ok() && e.rig.layout.timed && !got.value.samples.empty() && !got.value.samples.front().log) {
    const config::RecordingFiles* files = got.value.work.recording();
    got.outcome = AttachJointLog(e, files ? files->joint_log : std::string(), &got.value.samples);
  }
  return got;
}

Staged<ConfigurationSet> PlannedConfigurations(const Job& job, const std::string& samples_file) {
  const config::Experiment& e = job.experiment;
  Staged<ConfigurationSet> out;
  auto from_file = [&](const std::string& path) {
    std::vector<model::Sample> rows;
    out.outcome = ReadSamples(path, e.rig.layout, &rows, /*readings_only=*/true);
    out.value.configurations = Readings(rows);
    out.value.origin = "from " + path;
    return out;
  };
  if (!samples_file.empty()) return from_file(samples_file);
  return std::visit(
      Overloaded{
          [&](const config::SamplesData& d) {
            if (d.path.empty()) return Staged<ConfigurationSet>{out.value, Outcome::BadInput(NoDataSentence(e))};
            return from_file(d.path);
          },
          [&](const config::SimulateSpec& sim) {
            out.value.configurations = sim.configurations;
            out.value.origin = "of data.simulate";
            return out;
          },
          [&](const config::RecordingData& d) {
            std::string error;
            out.value.origin = "where the joint log " + d.files.joint_log + " settles, before any tracking";
            if (!tracker::SettledConfigurations(d.files.joint_log, e.rig.layout, e.tracker, &out.value.configurations,
                                                &error))
              out.outcome = Outcome::BadInput(error);
            else if (out.value.configurations.empty())
              out.outcome = Outcome::BadInput(d.files.joint_log +
                                              ": the joint log never settles (every reading still for "
                                              "tracker.settle_time), so it holds no configuration to check; check "
                                              "tracker.settle_tolerance and settle_time.");
            return out;
          },
      },
      e.data);
}

Staged<NominalCheck> CheckIdentifiability(const config::Experiment& e,
                                          const std::vector<Eigen::VectorXd>& configurations, const Hooks& hooks) {
  // Before any data: the Jacobian at the nominal rig, with the measurements
  // the nominal rig itself predicts. A configuration only has to be
  // evaluable (the tip in front of both cameras); one the nominal rig puts
  // outside an image still tells how the parameters move the tip.
  const model::LoopModel model(e.rig.layout);
  const Eigen::VectorXd values = e.rig.params.Values();
  std::vector<model::Sample> nominal;
  int behind = 0, outside = 0, first_behind = -1;
  std::string first_camera;
  for (size_t i = 0; i < configurations.size(); ++i) {
    const model::Prediction p = model.Predict(values.data(), configurations[i]);
    if (!p.in_front_left || !p.in_front_right || !p.uv_left.allFinite() || !p.uv_right.allFinite()) {
      if (behind++ == 0) first_behind = static_cast<int>(i), first_camera = p.in_front_left ? "right" : "left";
      continue;
    }
    model::Sample s;
    s.readings = configurations[i];
    s.u_left = p.uv_left[0], s.v_left = p.uv_left[1], s.u_right = p.uv_right[0], s.v_right = p.uv_right[1];
    nominal.push_back(s);
    outside += !e.rig.layout.left.InImage(s.u_left, s.v_left) || !e.rig.layout.right.InImage(s.u_right, s.v_right);
  }
  Staged<NominalCheck> out;
  out.value.configurations = static_cast<int>(configurations.size());
  out.value.behind = behind;
  out.value.outside = outside;
  if (nominal.empty()) {
    std::ostringstream m;
    m << e.path << ": at the nominal rig the tip is behind a camera in all " << configurations.size()
      << " configurations (the first, configuration " << first_behind + 1 << ", behind the " << first_camera
      << " camera), so nothing can be evaluated there; correct the nominal head (rig.head: the cameras look along "
         "their −z axis) or the camera-axis readings.";
    out.outcome = Outcome::BadInput(m.str());
    return out;
  }
  if (behind)
    hooks.Note("note: at the nominal rig the tip is behind a camera in " + std::to_string(behind) +
               " configuration(s); they are left out of the check");
  if (outside)
    hooks.Note("note: at the nominal rig the tip falls outside an image in " + std::to_string(outside) + " of " +
               std::to_string(nominal.size()) +
               " configurations: the nominal rig is far from the real one, or those configurations would not be "
               "seen; they are kept in the check");
  // The clocks' offsets and drift rates move only samples of the moving
  // arm, which settled configurations are not: they are judged once the
  // samples are in (the solve names them if the samples leave them
  // undetermined).
  model::Rig rig = e.rig;
  std::string timed;
  int num_timed = 0;
  for (const std::string& name : model::ClockParameterNames())
    if (const int i = rig.params.Find(name); i >= 0 && rig.params[i].free) {
      rig.params[i].free = false;
      timed += (timed.empty() ? "" : ", ") + name;
      ++num_timed;
    }
  if (num_timed > 0)
    hooks.Note("note: " + timed + (num_timed > 1 ? " are" : " is") +
               " identifiable only from samples of the moving arm (its image velocity moves with the clock); "
               "this check is of the settled configurations, so they are judged with the samples");
  out.value.report = solver::AnalyzeIdentifiability(rig, nominal, e.calibration.residual, e.identifiability);
  if (!out.value.report.evaluated) out.outcome = Outcome::BadInput(e.path + ": " + out.value.report.message);
  else if (!out.value.report.Identifiable())
    out.outcome = Outcome::Failed("the free parameters of " + e.path +
                                  " are not identifiable from these configurations; fix the free set first "
                                  "(autocal check " + e.path + " shows the details).");
  return out;
}

Staged<solver::CalibrationResult> CalibrateSamples(const config::Experiment& e,
                                                   const std::vector<model::Sample>& samples) {
  Staged<solver::CalibrationResult> out;
  out.value = solver::Calibrate(e.rig, samples, e.calibration);
  if (out.value.status == solver::Status::kInvalidInput)
    out.outcome = Outcome::BadInput(e.path + ": " + out.value.message);
  else if (!out.value.IsSolutionUsable())
    out.outcome = Outcome::Failed("the calibration is not usable (" + std::string(solver::StatusNames()(out.value.status)) +
                                  "): " + out.value.message);
  return out;
}

Staged<solver::ValidationResult> ValidateCalibration(const config::Experiment& e,
                                                     const solver::CalibrationResult& calibration,
                                                     const std::vector<model::Sample>& samples, const Hooks& hooks,
                                                     const std::string& samples_file) {
  Staged<solver::ValidationResult> out;
  if (!calibration.IsSolutionUsable()) {
    out.value.message = "not validated: the calibration is not usable.";
    return out;
  }
  std::vector<std::string> groups;
  if (!e.validation.group_by.empty()) {
    if (samples_file.empty()) {
      out.outcome = Outcome::BadInput(e.path + ": validation.group_by: " + e.validation.group_by +
                                      " reads that column of the samples file, and these samples were simulated "
                                      "without one; pass --samples FILE.csv with the column, or remove the key.");
      return out;
    }
    config::InputError error;
    if (!config::ReadSampleColumn(samples_file, e.validation.group_by, &groups, &error)) {
      out.outcome = Outcome::BadInput(error.Format());
      return out;
    }
    if (groups.size() != samples.size()) {
      out.outcome = Outcome::BadInput(samples_file + ": " + std::to_string(groups.size()) + " rows for " +
                                      std::to_string(samples.size()) + " samples; the file changed while it was read.");
      return out;
    }
    if (std::all_of(groups.begin(), groups.end(), [&](const std::string& g) { return g == groups.front(); }))
      return {{}, Outcome::BadInput(e.path + ": validation.group_by: " + e.validation.group_by + " leaves one group out at "
                                    "a time, and every sample of " + samples_file + " has the same " +
                                    e.validation.group_by + " ('" + (groups.empty() ? "" : groups.front()) +
                                    "'), so none can be left out; group by a column with at least two values, or "
                                    "remove the key for k-fold validation.")};
    hooks.Note("validating (leaving out one " + e.validation.group_by + " at a time)…");
  } else if (e.validation.folds >= 2) {
    hooks.Note("validating (" + std::to_string(e.validation.folds) + " folds)…");
  }
  out.value = solver::CrossValidate(calibration, samples, e.calibration, e.validation, groups.empty() ? nullptr : &groups);
  if (out.value.ran && !out.value.error_within)
    out.outcome = Outcome::Failed("the calibration does not generalise to held-out configurations: " + out.value.message);
  else if (out.value.ran && !out.value.generalises)
    out.outcome = Outcome::Failed("the calibration could not be validated in full: " + out.value.message);
  return out;
}

Outcome WriteResultKeepingPrevious(const std::string& path, const solver::CalibrationResult& result,
                                   const config::Experiment& e, const model::Rig* truth, const Hooks& hooks,
                                   const solver::ValidationResult* validation) {
  if (fs::exists(path)) {
    fs::path prev = path;
    prev.replace_extension(".prev.yaml");
    std::error_code ec;
    fs::rename(path, prev, ec);
    if (!ec) hooks.Note("kept the earlier result as " + prev.string());
  }
  std::string error;
  if (!config::WriteResult(path, result, {e.name, e.unit, truth, validation}, &error))
    return Outcome::BadInput(path + ": " + error);
  return Outcome::Ok();
}

Outcome Publish(const Job& job, ReportInput* report, const Hooks& hooks) {
  const fs::path out_dir(job.out_dir);
  const solver::CalibrationResult& r = report->result;
  const config::Experiment& e = job.experiment;
  const Outcome written =
      WriteResultKeepingPrevious((out_dir / "result.yaml").string(), r, e, report->truth, hooks, &report->validation);
  if (!written.ok()) return written;
  report->files.push_back("result.yaml");
  std::string error;
  const fs::path exports = out_dir / "export";
  if (r.IsSolutionUsable()) {
    std::vector<std::string> exported;
    if (!WriteExports(r.rig, exports.string(), e.name, nullptr, &exported, &error))
      return Outcome::BadInput(error);
    report->files.push_back("export/ (OpenCV and ROS camera files, link tables, URDF)");
  } else if (fs::exists(exports)) {
    // An earlier run's exports do not belong beside a result that is not
    // usable; they are kept, under a name that says whose they are.
    std::error_code ec;
    const fs::path prev = out_dir / "export.prev";
    fs::remove_all(prev, ec);
    fs::rename(exports, prev, ec);
    if (ec) return Outcome::BadInput(exports.string() + ": cannot move the earlier exports aside (" + ec.message() + ").");
    hooks.Note("moved the earlier run's exports to " + prev.string() + ": this result is not usable, so none are written");
    report->files.push_back("export.prev/ (the earlier run's exports)");
  }
  if (fs::exists(out_dir / "samples.csv")) report->files.push_back("samples.csv");
  if (fs::exists(out_dir / "recording")) report->files.push_back("recording/ (the simulated recording)");
  if (fs::exists(out_dir / "backgrounds")) report->files.push_back("backgrounds/ (learned backgrounds)");
  std::vector<std::string> plots;
  if (!WriteReport(*report, out_dir.string(), &plots, &error)) return Outcome::BadInput(error);
  return Outcome::Ok();
}

Outcome RenderRecording(const config::Experiment& e, const std::string& dir_name, bool force, const Hooks& hooks) {
  const config::SimulateSpec* sim = e.simulation();
  if (!sim) return Outcome::BadInput(e.path + ": rendering needs a data.simulate section (true values, configurations).");
  const model::RigLayout& layout = sim->truth.layout;
  for (const model::CameraLayout* c : {&layout.left, &layout.right})
    if (c->dimensions != 2 || c->width <= 0 || c->height <= 0)
      return Outcome::BadInput(e.path + ": rendering video needs two-dimensional cameras with width and height "
                                        "(rig.cameras); for this rig use --samples-only.");
  const fs::path dir(dir_name);
  if (fs::exists(dir / "recording.yaml") && !force)
    return Outcome::BadInput(dir.string() + ": already holds a recording; choose another folder or pass --force to "
                                            "overwrite it.");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Outcome::BadInput(dir.string() + ": cannot create the folder (" + ec.message() + ").");
  sim::RecordingSummary summary;
  std::string error;
  const Progress progress = hooks.ProgressOf("rendering frame pairs");
  if (!sim::WriteRecording(sim->truth, sim->configurations, sim->recording, dir.string(), &summary, &error,
                           [&](int done, int total) { progress(done, total); }))
    return Outcome::BadInput(e.path + ": " + error + ".");
  for (const std::string& w : summary.warnings) hooks.Note("warning: " + w);
  // truth.yaml: the true rig in the result format.
  solver::CalibrationResult truth;
  truth.status = solver::Status::kConverged;
  truth.message = "The true rig of a simulated recording.";
  truth.rig = sim->truth;
  truth.std_dev.setConstant(truth.rig.params.size(), NAN);
  if (!config::WriteResult((dir / "truth.yaml").string(), truth, {e.name, e.unit, nullptr}, &error) ||
      !config::WriteFileAtomically(
          (dir / "recording.yaml").string(),
          config::RecordingConfigYaml(e, {"left.avi", "right.avi", "left_frames.csv", "right_frames.csv", "joints.csv"}),
          &error))
    return Outcome::BadInput(error);
  int both = 0;
  for (const auto& s : summary.settled) both += s.visible_left && s.visible_right;
  std::ostringstream note;
  note << "wrote a recording to " << dir.string() << ": " << summary.frames << " frame pairs ("
       << FormatNumber(summary.duration, 3) << " s), " << summary.log_rows << " joint-log rows, " << summary.settled.size()
       << " configurations, " << both << " with the tip visible in both images";
  hooks.Note(note.str());
  return Outcome::Ok();
}

Staged<SampleSet> TrackRecording(const config::Experiment& e, const TrackOutputs& outputs, const Hooks& hooks) {
  Staged<SampleSet> out;
  out.value.work = e;
  out.value.origin = outputs.samples_path;
  const config::RecordingFiles* files = e.recording();
  if (!files)
    return {out.value, Outcome::BadInput(e.path + ": track needs a data.recording section (videos, timestamps, joint "
                                                  "log).")};
  const Progress progress = hooks.ProgressOf("tracking frames");
  tracker::TrackHooks track_hooks;
  track_hooks.overlay_dir = outputs.overlay_dir;
  track_hooks.progress = [&](const tracker::TrackProgress& p) { return progress(p.frames_done, p.frames_total); };
  tracker::TrackResult result;
  std::string error;
  if (!tracker::Track(*files, e.rig.layout, e.tracker, &result, &error, track_hooks))
    return {out.value, Outcome::BadInput(error)};
  const tracker::Stats& st = result.stats;
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  for (const char* name :
       {"t", "configuration", "detections", "spread_left", "spread_right", "quality_left", "quality_right"})
    columns.emplace_back(name, std::vector<double>());
  for (const auto& s : result.samples) {
    out.value.samples.push_back(s.sample);
    const double values[] = {s.t, static_cast<double>(s.configuration), static_cast<double>(s.detections),
                             s.spread_left, s.spread_right, s.quality_left, s.quality_right};
    for (size_t k = 0; k < columns.size(); ++k) columns[k].second.push_back(values[k]);
    if (!s.thumb_left.empty()) out.value.thumbnails.push_back({s.configuration, s.thumb_left, s.thumb_right});
  }
  const std::string comment =
      st.stopped ? "PARTIAL: tracking was stopped (Ctrl-C); only the configurations finished by then are here." : "";
  if (!config::WriteSamplesCsv(outputs.samples_path, e.rig.layout, out.value.samples, &error, columns, comment))
    return {out.value, Outcome::BadInput(error)};
  if (!outputs.backgrounds_dir.empty()) {
    int written = 0;
    if (!WriteBackgrounds(result.backgrounds, outputs.backgrounds_dir, &written, &error))
      return {out.value, Outcome::BadInput(error)};
    hooks.Note("wrote " + std::to_string(written) + " backgrounds to " + outputs.backgrounds_dir);
  }
  // Each dropped configuration has one short line above; the whole story
  // (every camera's frame counts by verdict) goes beside the samples.
  std::string dropped_note;
  if (!st.dropped.empty()) {
    fs::path dropped_path = outputs.samples_path;
    dropped_path.replace_extension(".dropped.csv");
    std::ostringstream csv;
    csv << "configuration,t_begin,t_end,reason,detail\n";
    auto quoted = [](std::string text) {
      for (size_t at = 0; (at = text.find('"', at)) != std::string::npos; at += 2) text.insert(at, "\"");
      return "\"" + text + "\"";
    };
    csv << std::setprecision(10);
    for (const tracker::DroppedConfiguration& d : st.dropped)
      csv << d.configuration << "," << d.t_begin << "," << d.t_end << "," << quoted(d.brief) << "," << quoted(d.detail)
          << "\n";
    if (!config::WriteFileAtomically(dropped_path.string(), csv.str(), &error)) return {out.value, Outcome::BadInput(error)};
    dropped_note = "why each configuration was dropped, in full: " + dropped_path.string() + "\n";
  }
  out.value.tracking = tracker::FormatStats(st) + std::to_string(out.value.samples.size()) + " samples written to " +
                       outputs.samples_path + "\n" + dropped_note;
  hooks.Note(out.value.tracking.substr(0, out.value.tracking.size() - 1));
  if (!outputs.overlay_dir.empty()) hooks.Note("overlay videos in " + outputs.overlay_dir);
  if (st.stopped)
    out.outcome = Outcome::Failed("stopped by Ctrl-C; " + outputs.samples_path + " holds the " +
                                  std::to_string(out.value.samples.size()) +
                                  " samples finished so far (marked PARTIAL).");
  else if (out.value.samples.empty())
    out.outcome = Outcome::Failed("no configuration gave a sample; the summary above says why.");
  return out;
}

}  // namespace autocal::app
