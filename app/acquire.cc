// The job's samples: read from a file, simulated, or rendered and tracked,
// with the reuse of finished rendering and tracking; and the configurations
// a check judges before any data.
#include "app/pipeline.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "app/stage_cache.h"
#include "base/numbers.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "sim/motion.h"
#include "sim/samples.h"
#include "bag/bag.h"
#include "tracker/bag_source.h"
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
               [&] {
                 std::vector<std::string> inputs{f.left_video, f.right_video, f.left_timestamps, f.right_timestamps,
                                                 f.joint_log};
                 inputs.insert(inputs.end(), f.bag.files.begin(), f.bag.files.end());
                 return inputs;
               }());
  const fs::path keep = out_dir / ".stages" / "track.files";  // the summary and thumbnails
  Staged<SampleSet> out;
  out.value.work = work;
  out.value.origin = samples_path;
  out.value.file = samples_path;
  std::string error;
  // The lenses' blur beside the summary (an older run's stage lacks it: tracked again).
  double blur[2];
  std::istringstream lens(ReadText((keep / "lens.txt").string()));
  const bool lens_kept = static_cast<bool>(lens >> blur[0] >> blur[1]);
  if (cache.Done("track", key) && lens_kept &&
      ReadSamples(samples_path, work.rig.layout, &out.value.samples).ok()) {
    hooks.Note("track: reusing " + samples_path + " (recording and settings unchanged; --fresh redoes it)");
    out.value.tracking = ReadText((keep / "summary.txt").string());
    out.value.lens_blur[0] = blur[0], out.value.lens_blur[1] = blur[1];
    out.value.thumbnails = LoadThumbnails(keep);
    return out;
  }
  cache.Forget("track");
  out = TrackRecording(work, {samples_path, "", (out_dir / "backgrounds").string()}, hooks);
  if (!out.outcome.ok()) return out;
  out.value.file = samples_path;
  SaveThumbnails(out.value.thumbnails, keep);
  std::ostringstream kept_lens;
  kept_lens << std::setprecision(17) << out.value.lens_blur[0] << " " << out.value.lens_blur[1] << "\n";
  if (!config::WriteFileAtomically((keep / "summary.txt").string(), out.value.tracking, &error) ||
      !config::WriteFileAtomically((keep / "lens.txt").string(), kept_lens.str(), &error) ||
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
    const std::string text = config::RecordingConfigYaml(e, config::RecordingFiles::InFolder(""));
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
// refers to: attached to every sample with a t.
Outcome AttachJointLog(const config::Experiment& e, const config::RecordingFiles& files,
                       std::vector<model::Sample>* samples) {
  int timed = 0;
  for (const model::Sample& s : *samples) timed += s.t == s.t;
  if (timed == 0) return Outcome::Ok();
  const std::string joint_log = files.LogName();
  if (joint_log.empty())
    return Outcome::BadInput(e.path + ": solver.time_offset interpolates the joint log at each sample's t, so it "
                                      "needs the log the samples were taken from: give it as data.joint_log next "
                                      "to data.samples (docs/CONFIG.md).");
  auto log = std::make_shared<model::JointTrajectory>();
  std::string error;
  if (!tracker::ReadJointLog(files, e.rig.layout, log.get(), &error)) return Outcome::BadInput(error);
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

// data.simulate's samples: rendered and tracked with data.simulate.recording
// (and an output folder), else drawn from the true rig, settled or from every
// frame of a move; written to <out>/samples.csv (and the joint log beside).
Staged<SampleSet> SimulatedSamples(const Job& job, const config::SimulateSpec& sim, const Hooks& hooks) {
  const config::Experiment& e = job.experiment;
  Staged<SampleSet> out;
  out.value.work = e;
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
}

}  // namespace

Staged<SampleSet> AcquireSamples(const Job& job, const std::string& samples_file, const Hooks& hooks) {
  const config::Experiment& e = job.experiment;
  Staged<SampleSet> out;
  out.value.work = e;
  // The joint log a file's timed samples refer to: data.joint_log, or the
  // recording's.
  config::RecordingFiles joint_log;
  if (const auto* d = std::get_if<config::SamplesData>(&e.data)) joint_log.joint_log = d->joint_log;
  if (const auto* d = std::get_if<config::RecordingData>(&e.data)) joint_log = d->files;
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
          [&](const config::SimulateSpec& sim) { return SimulatedSamples(job, sim, hooks); },
      },
      e.data);
  // Tracked samples of a timed rig: the recording's joint log.
  if (got.outcome.ok() && e.rig.layout.timed && !got.value.samples.empty() && !got.value.samples.front().log) {
    const config::RecordingFiles* files = got.value.work.recording();
    got.outcome = AttachJointLog(e, files ? *files : config::RecordingFiles(), &got.value.samples);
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
    out.value.points = Points(rows);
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
            out.value.origin = "where the joint log " + d.files.LogName() + " settles, before any tracking";
            if (!tracker::SettledConfigurations(d.files, e.rig.layout, e.tracker, &out.value.configurations, &error))
              out.outcome = Outcome::BadInput(error);
            else if (out.value.configurations.empty())
              out.outcome = Outcome::BadInput(d.files.LogName() +
                                              ": the joint log never settles (every reading still for "
                                              "tracker.settle_time), so it holds no configuration to check; check "
                                              "tracker.settle_tolerance and settle_time.");
            return out;
          },
      },
      e.data);
}

Outcome RenderRecording(const config::Experiment& e, const std::string& dir_name, bool force, const Hooks& hooks,
                        const std::string& bag_format) {
  bag::Format format = bag::Format::kRos1;
  std::string error;
  // ROS 1: one file; ROS 2: a bag folder as `ros2 bag record` writes one.
  const std::string bag_name = bag_format == "ros1" ? "recording.bag" : "recording_bag";
  if (!bag_format.empty() && !bag::WriteFormat(bag_name, bag_format, &format, &error))
    return Outcome::BadInput("--bag " + bag_format + ": the bag formats autocal writes are ros1, db3 and mcap.");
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
  const config::RecordingFiles files = config::RecordingFiles::InFolder("");
  if (!config::WriteResult((dir / "truth.yaml").string(), truth, {e.name, e.unit, nullptr}, &error) ||
      !config::WriteFileAtomically((dir / "recording.yaml").string(), config::RecordingConfigYaml(e, files), &error))
    return Outcome::BadInput(error);
  if (!bag_format.empty()) {
    // The bag twin: the same frames (the videos' own JPEGs) and log rows, stamped.
    config::RecordingFiles twin;
    twin.bag.files = {bag_name};
    const Progress bag_progress = hooks.ProgressOf("writing the bag");
    if (!tracker::WriteRecordingBag(config::RecordingFiles::InFolder(dir.string()), layout, (dir / bag_name).string(),
                                    format, twin.bag, &error, [&](long done, long total) { bag_progress(done, total); }) ||
        !config::WriteFileAtomically((dir / "recording_bag.yaml").string(), config::RecordingConfigYaml(e, twin),
                                     &error))
      return Outcome::BadInput(error);
  }
  int both = 0;
  for (const auto& s : summary.settled) both += s.visible_left && s.visible_right;
  std::ostringstream note;
  note << "wrote a recording to " << dir.string() << ": " << summary.frames << " frame pairs ("
       << FormatNumber(summary.duration, 3) << " s), " << summary.log_rows << " joint-log rows, " << summary.settled.size()
       << " configurations, " << both << " with the tip visible in both images";
  if (!bag_format.empty()) note << "; and as a bag, " << bag_name << " (config: recording_bag.yaml)";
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
  if (!tracker::Track(*files, e.rig, e.tracker, &result, &error, track_hooks))
    return {out.value, Outcome::BadInput(error)};
  // A camera learns a soft lens or its fall-off from its tips: the tips
  // before it had were found as through a sharp, even lens, and some
  // configurations may have been lost to that. Once more from the start,
  // knowing the lens; kept if it gives more samples.
  if (!result.stats.stopped && !result.stats.dropped.empty() &&
      (result.stats.left.lens.Informative() || result.stats.right.lens.Informative())) {
    hooks.Note("track: " + std::to_string(result.samples.size()) + " samples, " +
               std::to_string(result.stats.dropped.size()) + " configurations dropped; the tips showed the lens " +
               "soft or falling off only as they came: tracking again from the start, knowing it");
    const Progress again = hooks.ProgressOf("tracking frames again");
    tracker::TrackHooks second_hooks = track_hooks;
    second_hooks.progress = [&](const tracker::TrackProgress& p) { return again(p.frames_done, p.frames_total); };
    second_hooks.start_left = result.stats.left.lens, second_hooks.start_right = result.stats.right.lens;
    tracker::TrackResult second;
    std::string second_error;
    const bool ran = tracker::Track(*files, e.rig, e.tracker, &second, &second_error, second_hooks);
    const bool better = ran && !second.stats.stopped && second.samples.size() > result.samples.size();
    hooks.Note("track: the second pass gives " + (ran ? std::to_string(second.samples.size()) + " samples" :
                                                         "none (" + second_error + ")") +
               (second.stats.stopped ? " (stopped)" : "") + "; " + (better ? "kept" : "the first pass is kept"));
    if (better) result = std::move(second);
  }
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
  out.value.lens_blur[0] = st.left.lens.blur, out.value.lens_blur[1] = st.right.lens.blur;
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

