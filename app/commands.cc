#include "app/commands.h"

#include <chrono>
#include <cmath>
#include <csignal>
#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/export.h"
#include "app/report.h"
#include "app/stages.h"
#include "config/experiment.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "model/loop.h"
#include "sim/samples.h"
#include "solver/calibration.h"
#include "solver/identifiability.h"
#include "tracker/tracker.h"

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#ifndef AUTOCAL_SAMPLES_DIR
#define AUTOCAL_SAMPLES_DIR "samples"
#endif

namespace autocal::app {

namespace fs = std::filesystem;

std::string DefaultConfig() { return std::string(AUTOCAL_SAMPLES_DIR) + "/default.yaml"; }

namespace {

constexpr int kOk = 0, kFailed = 1, kBadInput = 2;

int Report(const config::InputError& e) {
  std::cerr << "autocal: " << e.Format() << "\n";
  return kBadInput;
}

bool Load(const std::string& path, config::Experiment* e) {
  config::InputError error;
  if (config::LoadExperiment(path, e, &error)) return true;
  Report(error);
  return false;
}

// --residual overrides solver.residual; empty leaves the config's choice.
void ApplyResidual(const std::string& residual, config::Experiment* e) {
  if (residual == "image") e->calibration.residual = model::ResidualKind::kImage;
  if (residual == "task") e->calibration.residual = model::ResidualKind::kTask;
}

// The samples of an experiment: a CSV (the override, else data.samples) or the
// visible configurations of data.simulate.
bool GetSamples(const config::Experiment& e, const std::string& override_path,
                std::vector<model::Sample>* samples, std::string* origin) {
  if (e.recording && override_path.empty()) {
    std::cerr << "autocal: " << e.path << ": this config describes a recorded video (data.recording); "
              << "turn it into samples with `autocal track " << e.path << " --out samples.csv` and pass "
              << "--samples samples.csv.\n";
    return false;
  }
  const std::string path = !override_path.empty() ? override_path : e.samples_path;
  if (!path.empty()) {
    config::InputError error;
    if (!config::ReadSamplesCsv(path, e.rig.layout, samples, &error)) {
      Report(error);
      return false;
    }
    *origin = path;
    return true;
  }
  const auto simulated = sim::SimulateSamples(e.simulate->truth, e.simulate->configurations,
                                              e.simulate->noise);
  *samples = sim::VisibleSamples(simulated);
  std::ostringstream o;
  o << "simulated: " << samples->size() << " of " << simulated.size()
    << " configurations with the tip in front of both cameras, noise σ = " << e.simulate->noise.sigma
    << ", seed " << e.simulate->noise.seed;
  *origin = o.str();
  if (samples->empty()) {
    std::cerr << "autocal: " << e.path
              << ": no simulated configuration has the tip in front of both cameras; check the "
                 "true rig's head angles and the grid.\n";
    return false;
  }
  return true;
}

std::string Num(double v, int precision = 10) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream o;
  o << std::setprecision(precision) << v;
  return o.str();
}

void PrintTable(const model::Rig& start, const solver::CalibrationResult& r,
                const model::Rig* truth) {
  std::cout << std::left << std::setw(20) << "parameter";
  if (truth) std::cout << std::right << std::setw(20) << "true";
  std::cout << std::right << std::setw(20) << "start" << std::setw(20) << "estimate"
            << std::setw(12) << "std";
  if (truth) std::cout << std::setw(12) << "|est-true|";
  std::cout << "\n";
  std::string fixed;
  for (int i = 0; i < r.rig.params.size(); ++i) {
    const model::Parameter& p = r.rig.params[i];
    if (!p.free) {
      if (p.value != 0.0 || (truth && truth->params[i].value != 0.0))
        fixed += (fixed.empty() ? "" : ", ") + p.name + " = " + Num(p.value, 6);
      continue;
    }
    std::cout << std::left << std::setw(20) << p.name << std::right;
    if (truth) std::cout << std::setw(20) << Num(truth->params[i].value, 12);
    std::cout << std::setw(20) << Num(start.params[i].value, 12) << std::setw(20)
              << Num(p.value, 12) << std::setw(12) << Num(r.std_dev[i], 3);
    if (truth) std::cout << std::setw(12) << Num(std::abs(p.value - truth->params[i].value), 3);
    std::cout << "\n";
  }
  if (!fixed.empty()) std::cout << "fixed (non-zero): " << fixed << "\n";
}

void PrintSummary(const solver::CalibrationResult& r, const std::string& unit) {
  const std::string runit = r.residual == model::ResidualKind::kImage ? "image units" : unit;
  std::cout << "status: " << solver::StatusName(r.status) << " — " << r.message << "\n"
            << "residual: " << model::ResidualKindName(r.residual) << ", " << r.num_residuals
            << " residuals, RMS " << Num(r.rms, 4) << " " << runit << ", cost "
            << Num(r.initial_cost, 4) << " → " << Num(r.final_cost, 4) << " in " << r.iterations
            << " iterations";
  if (r.loss != solver::LossKind::kNone)
    std::cout << ", " << solver::LossKindName(r.loss) << " loss at " << r.loss_scale << " " << runit;
  std::cout << "\n";
  if (!r.rejected.empty()) {
    std::cout << "rejected " << r.rejected.size() << " outlier sample(s) in " << r.rejection_rounds
              << " round(s):";
    for (size_t i = 0; i < r.rejected.size() && i < 10; ++i)
      std::cout << " #" << r.rejected[i].sample + 1 << " (" << Num(r.rejected[i].residual_norm, 3) << ")";
    if (r.rejected.size() > 10) std::cout << " … (all in the result file)";
    std::cout << "\n";
  }
  if (!r.correlations.empty()) {
    std::cout << "strongly correlated (|ρ| > 0.9): ";
    for (size_t i = 0; i < r.correlations.size() && i < 8; ++i)
      std::cout << (i ? ", " : "") << r.correlations[i].a << "~" << r.correlations[i].b << " "
                << Num(r.correlations[i].rho, 3);
    if (r.correlations.size() > 8) std::cout << ", … " << r.correlations.size() << " pairs in all";
    std::cout << "\n";
  }
  if (r.tip_uncertainty.valid) {
    const double scale = unit == "m" ? 1000.0 : 1.0;
    const std::string u = unit == "m" ? "mm" : unit;
    std::cout << "predicted tip uncertainty (1σ, base frame) over the sampled workspace: median "
              << Num(r.tip_uncertainty.median * scale, 3) << " " << u << ", 95 % "
              << Num(r.tip_uncertainty.p95 * scale, 3) << " " << u << ", max "
              << Num(r.tip_uncertainty.max * scale, 3) << " " << u << "\n";
  }
}

// Keeps an earlier result as <name>.prev.yaml rather than overwriting it silently.
bool WriteResultKeepingPrevious(const std::string& path, const solver::CalibrationResult& r,
                                const config::ResultInfo& info) {
  if (fs::exists(path)) {
    fs::path prev = path;
    prev.replace_extension(".prev.yaml");
    std::error_code ec;
    fs::rename(path, prev, ec);
    if (!ec) std::cout << "kept the earlier result as " << prev.string() << "\n";
  }
  std::string error;
  if (!config::WriteResult(path, r, info, &error)) {
    std::cerr << "autocal: " << path << ": " << error << "\n";
    return false;
  }
  return true;
}

int CheckIdentifiable(const config::Experiment& e, const std::vector<model::Sample>& samples,
                      bool print_details) {
  // Before any data: the Jacobian at the nominal rig, with measurements the
  // nominal rig itself predicts for the configurations' readings.
  std::vector<Eigen::VectorXd> configs;
  for (const auto& s : samples) configs.push_back(s.readings);
  const auto nominal = sim::VisibleSamples(sim::SimulateSamples(e.rig, configs, {}));
  if (nominal.size() < samples.size())
    std::cout << "note: at the nominal rig the tip is behind a camera in "
              << samples.size() - nominal.size() << " configuration(s); they are left out of the check\n";
  const auto report = solver::AnalyzeIdentifiability(e.rig, nominal, e.calibration.residual,
                                                     e.identifiability);
  if (print_details) std::cout << solver::FormatReport(report);
  else std::cout << "identifiability: " << report.message << "\n";
  return report.Identifiable() ? kOk : kFailed;
}

// Progress on a terminal: count, rate and time left, on one line, at most
// five times a second; nothing when stderr is not a terminal.
class ProgressLine {
 public:
  explicit ProgressLine(std::string what) : what_(std::move(what)), start_(Clock::now()), tty_(isatty(2)) {}
  void operator()(long done, long total) {
    if (!tty_) return;
    const Clock::time_point now = Clock::now();
    const bool last = total >= 0 && done >= total;
    if (!last && now - shown_ < std::chrono::milliseconds(200)) return;
    if (last && finished_) return;
    shown_ = now;
    const double s = std::chrono::duration<double>(now - start_).count();
    const double rate = done / std::max(s, 1e-9);
    if (total >= 0)
      std::fprintf(stderr, "\r%s %ld/%ld (%.0f/s, %.0f s left)   ", what_.c_str(), done, total, rate,
                   (total - done) / std::max(rate, 1e-9));
    else
      std::fprintf(stderr, "\r%s %ld (%.0f/s)   ", what_.c_str(), done, rate);
    if (last) std::fprintf(stderr, "\n"), finished_ = true;
  }
  void Finish() {
    if (tty_ && shown_ != Clock::time_point() && !finished_) std::fprintf(stderr, "\n"), finished_ = true;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string what_;
  Clock::time_point start_, shown_;
  bool tty_, finished_ = false;
};

volatile std::sig_atomic_t interrupted = 0;
extern "C" void OnInterrupt(int) { interrupted = 1; }

int SimulateRecording(const config::Experiment& e, const SimulateArgs& args) {
  const model::RigLayout& layout = e.simulate->truth.layout;
  for (const model::CameraLayout* c : {&layout.left, &layout.right})
    if (c->dimensions != 2 || c->width <= 0 || c->height <= 0) {
      std::cerr << "autocal: " << e.path << ": rendering video needs two-dimensional cameras with width "
                << "and height (rig.cameras); for this rig use --samples-only.\n";
      return kBadInput;
    }
  const fs::path dir(args.out);
  if (fs::exists(dir / "recording.yaml") && !args.force) {
    std::cerr << "autocal: " << dir.string()
              << ": already holds a recording; choose another folder or pass --force to overwrite it.\n";
    return kBadInput;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << "autocal: " << dir.string() << ": cannot create the folder (" << ec.message() << ").\n";
    return kBadInput;
  }
  sim::RecordingSummary summary;
  std::string error;
  ProgressLine progress("rendering frame pairs");
  if (!sim::WriteRecording(e.simulate->truth, e.simulate->configurations, e.simulate->recording,
                           dir.string(), &summary, &error, std::ref(progress))) {
    std::cerr << "autocal: " << e.path << ": " << error << ".\n";
    return kBadInput;
  }
  // truth.yaml: the true rig in the result format.
  solver::CalibrationResult truth;
  truth.status = solver::Status::kConverged;
  truth.message = "The true rig of a simulated recording.";
  truth.rig = e.simulate->truth;
  truth.std_dev.setConstant(truth.rig.params.size(), NAN);
  if (!config::WriteResult((dir / "truth.yaml").string(), truth, {e.name, e.unit, nullptr}, &error) ||
      !config::WriteFileAtomically((dir / "recording.yaml").string(),
                                   config::RecordingConfigYaml(e, {"left.avi", "right.avi", "left_frames.csv",
                                                                   "right_frames.csv", "joints.csv"}),
                                   &error)) {
    std::cerr << "autocal: " << error << "\n";
    return kBadInput;
  }
  int both = 0;
  for (const auto& s : summary.settled) both += s.visible_left && s.visible_right;
  std::cout << "wrote a recording to " << dir.string() << ": " << summary.frames << " frame pairs ("
            << Num(summary.duration, 3) << " s), " << summary.log_rows << " joint-log rows, "
            << summary.settled.size() << " configurations, " << both << " with the tip visible in both images\n";
  return kOk;
}

}  // namespace

namespace {

// The tracker's account of every frame and configuration, for the terminal.
std::string FormatTrackSummary(const tracker::Stats& st) {
  std::ostringstream out;
  for (const auto* c : {&st.left, &st.right}) {
    out << (c == &st.left ? "left: " : "right: ") << c->frames << " frames read, " << c->examined
        << " examined in settled windows: " << c->verdicts[0] << " with the tip";
    for (int v = 1; v < static_cast<int>(tracker::Verdict::kNumVerdicts); ++v)
      if (c->verdicts[v]) out << ", " << c->verdicts[v] << " " << tracker::VerdictName(static_cast<tracker::Verdict>(v));
    out << "; " << c->segments << " still segments";
    if (c->segments_without_background) out << " (" << c->segments_without_background << " without a background)";
    out << "\n";
  }
  out << "pairs: " << st.pairs << " left frames paired with a right frame, " << st.unpaired << " unpaired";
  if (st.log_gaps) out << ", " << st.log_gaps << " at a gap in the joint log";
  if (st.frames_outside_log) out << "; " << st.frames_outside_log << " frames outside the joint log's time span";
  out << "\n";
  for (const std::string& d : st.dropped) out << "  dropped " << d << "\n";
  out << st.settled << " settled configurations in the joint log, " << st.dropped.size() << " dropped; ";
  return out.str();
}

// The learned backgrounds as PNG files: <camera>_segment<k>.png.
bool WriteBackgrounds(const std::vector<tracker::SegmentBackground>& backgrounds, const std::string& dir,
                      std::vector<std::string>* written, std::string* error) {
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
    written->push_back(path.string());
  }
  return true;
}

// Tracks e's recording into args.out (and args.overlay, args.backgrounds when
// set); the samples also go to `samples`. Returns the exit status.
int TrackRecording(const config::Experiment& e, const TrackArgs& args, std::vector<model::Sample>* samples,
                   std::string* summary = nullptr, std::vector<Thumbnail>* thumbnails = nullptr) {
  // Ctrl-C stops the tracking cleanly: the samples of the configurations
  // finished so far are written, marked as partial.
  interrupted = 0;
  auto previous = std::signal(SIGINT, OnInterrupt);
  ProgressLine line("tracking frames");
  tracker::TrackHooks hooks;
  hooks.overlay_dir = args.overlay;
  hooks.progress = [&](const tracker::TrackProgress& p) {
    line(p.frames_done, p.frames_total);
    return !interrupted;
  };
  tracker::TrackResult result;
  std::string error;
  const bool ok = tracker::Track(*e.recording, e.rig.layout, e.tracker, &result, &error, hooks);
  line.Finish();
  std::signal(SIGINT, previous);
  if (!ok) {
    std::cerr << "autocal: " << error << "\n";
    return kBadInput;
  }
  const tracker::Stats& st = result.stats;
  samples->clear();
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  for (const char* name : {"t", "configuration", "detections", "spread_left", "spread_right", "quality_left",
                           "quality_right"})
    columns.emplace_back(name, std::vector<double>());
  for (const auto& s : result.samples) {
    samples->push_back(s.sample);
    const double values[] = {s.t, static_cast<double>(s.configuration), static_cast<double>(s.detections),
                             s.spread_left, s.spread_right, s.quality_left, s.quality_right};
    for (size_t k = 0; k < columns.size(); ++k) columns[k].second.push_back(values[k]);
  }
  const std::string comment =
      st.stopped ? "PARTIAL: tracking was stopped (Ctrl-C); only the configurations finished by then are here." : "";
  if (!config::WriteSamplesCsv(args.out, e.rig.layout, *samples, &error, columns, comment)) {
    std::cerr << "autocal: " << error << "\n";
    return kBadInput;
  }
  if (!args.backgrounds.empty()) {
    std::vector<std::string> written;
    if (!WriteBackgrounds(result.backgrounds, args.backgrounds, &written, &error)) {
      std::cerr << "autocal: " << error << "\n";
      return kBadInput;
    }
    std::cout << "wrote " << written.size() << " backgrounds to " << args.backgrounds << "\n";
  }
  const std::string text = FormatTrackSummary(st) + std::to_string(samples->size()) + " samples written to " + args.out + "\n";
  std::cout << text;
  if (summary) *summary = text;
  if (thumbnails)
    for (const auto& s : result.samples)
      if (!s.thumb_left.empty()) thumbnails->push_back({s.configuration, s.thumb_left, s.thumb_right});
  if (!args.overlay.empty()) std::cout << "overlay videos in " << args.overlay << "\n";
  if (st.stopped) {
    std::cerr << "autocal: stopped by Ctrl-C; " << args.out << " holds the " << samples->size()
              << " samples finished so far (marked PARTIAL).\n";
    return kFailed;
  }
  if (samples->empty()) std::cerr << "autocal: no configuration gave a sample; the summary above says why.\n";
  return samples->empty() ? kFailed : kOk;
}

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
  std::sort(out.begin(), out.end(), [](const Thumbnail& a, const Thumbnail& b) { return a.configuration < b.configuration; });
  return out;
}

}  // namespace

int Run(const RunArgs& args) {
  const std::string path = args.config.empty() ? DefaultConfig() : args.config;
  if (args.config.empty()) std::cout << "autocal run: the built-in default experiment " << path << "\n";
  config::Experiment e;
  if (!Load(path, &e)) return kBadInput;
  ApplyResidual(args.residual, &e);
  const fs::path out_dir = args.out_dir.empty() ? fs::path("autocal-out") / e.name : fs::path(args.out_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "autocal: " << out_dir.string() << ": cannot create the output folder (" << ec.message() << ").\n";
    return kBadInput;
  }
  const Stages stages(out_dir.string(), args.fresh);
  const model::Rig* truth = e.simulate ? &e.simulate->truth : nullptr;
  std::string werr;

  // Stage 1, simulated video: render the recording, then take the path of a
  // real one (its recording.yaml, with this config's settings).
  config::Experiment work = e;
  if (e.simulate && e.simulate->render) {
    const fs::path rec = out_dir / "recording";
    const std::string key = StageKey({SectionsText(path, {"unit", "rig", "data"})}, {});
    if (stages.Done("simulate", key) && fs::exists(rec / "recording.yaml")) {
      std::cout << "simulate: reusing the recording in " << rec.string() << " (config unchanged; --fresh redoes it)\n";
    } else {
      stages.Forget("simulate");
      const int status = SimulateRecording(e, {path, rec.string(), false, true});
      if (status != kOk) return status;
      if (!stages.Finish("simulate", key, &werr)) std::cerr << "autocal: " << werr << " (the stage will be redone)\n";
    }
    if (!Load((rec / "recording.yaml").string(), &work)) return kBadInput;
    work.name = e.name;
    work.calibration = e.calibration;
    work.identifiability = e.identifiability;
    work.tracker = e.tracker;
    work.validation = e.validation;
  }

  // Stage 2: the samples, tracked from a recording or read or simulated.
  std::vector<model::Sample> samples;
  std::string origin, tracking;
  std::vector<Thumbnail> thumbnails;
  if (work.recording) {
    origin = (out_dir / "samples.csv").string();
    const config::RecordingFiles& f = *work.recording;
    const std::string key = StageKey({SectionsText(path, {"rig", "data", "tracker"}), ReadText(work.path)},
                                     {f.left_video, f.right_video, f.left_timestamps, f.right_timestamps, f.joint_log});
    const fs::path keep = out_dir / ".stages" / "track.files";  // the summary and thumbnails
    config::InputError error;
    if (stages.Done("track", key) && config::ReadSamplesCsv(origin, work.rig.layout, &samples, &error)) {
      std::cout << "track: reusing " << origin << " (recording and settings unchanged; --fresh redoes it)\n";
      tracking = ReadText((keep / "summary.txt").string());
      thumbnails = LoadThumbnails(keep);
    } else {
      stages.Forget("track");
      const int status = TrackRecording(work, {path, origin, "", (out_dir / "backgrounds").string()}, &samples,
                                        &tracking, &thumbnails);
      if (status != kOk) return status;
      SaveThumbnails(thumbnails, keep);
      if (!config::WriteFileAtomically((keep / "summary.txt").string(), tracking, &werr) ||
          !stages.Finish("track", key, &werr))
        std::cerr << "autocal: " << werr << " (the stage will be redone)\n";
    }
  } else {
    if (!GetSamples(work, "", &samples, &origin)) return kBadInput;
    if (work.simulate && !config::WriteSamplesCsv((out_dir / "samples.csv").string(), work.rig.layout, samples, &werr)) {
      std::cerr << "autocal: " << werr << "\n";
      return kBadInput;
    }
  }
  std::cout << "experiment " << e.name << ": " << work.rig.params.NumFree() << " free parameters, " << samples.size()
            << " samples (" << origin << ")\n";

  // Stage 3: identifiability, calibration, validation.
  if (CheckIdentifiable(work, samples, false) != kOk) {
    std::cout << "not calibrating: fix the free set first (autocal check " << path << " shows the details)\n";
    return kFailed;
  }
  const solver::CalibrationResult r = solver::Calibrate(work.rig, samples, work.calibration);
  PrintTable(work.rig, r, truth);
  PrintSummary(r, e.unit);
  if (truth && r.IsSolutionUsable()) {
    double worst = 0;
    std::string worst_name;
    for (int i : r.free) {
      const double err = std::abs(r.rig.params[i].value - truth->params[i].value);
      if (err > worst) worst = err, worst_name = r.rig.params[i].name;
    }
    std::cout << "largest error against the truth: " << Num(worst, 3) << " (" << worst_name << ")\n";
  }
  ReportInput report;
  report.name = e.name, report.unit = e.unit, report.config_path = path;
  report.samples = samples;
  report.result = r;
  report.truth = truth;
  report.null_threshold = work.identifiability.null_threshold;
  report.weak_threshold = work.identifiability.weak_threshold;
  report.tracking = tracking;
  report.thumbnails = thumbnails;
  if (r.IsSolutionUsable()) {
    report.identifiability = solver::AnalyzeIdentifiability(r.rig, samples, work.calibration.residual,
                                                            work.identifiability);
    if (work.validation.folds >= 2) std::cout << "validating (" << work.validation.folds << " folds)…\n";
    report.validation = solver::CrossValidate(r, samples, work.calibration, work.validation);
  } else {
    report.validation.message = "not validated: the calibration did not converge.";
  }
  const std::string result_path = (out_dir / "result.yaml").string();
  if (!WriteResultKeepingPrevious(result_path, r, {e.name, e.unit, truth})) return kBadInput;
  report.files.push_back("result.yaml");
  if (r.IsSolutionUsable()) {
    std::vector<std::string> written;
    if (!WriteExports(r.rig, (out_dir / "export").string(), e.name, nullptr, &written, &werr)) {
      std::cerr << "autocal: " << werr << "\n";
      return kBadInput;
    }
    report.files.push_back("export/ (OpenCV and ROS camera files, link tables, URDF)");
  }
  if (fs::exists(out_dir / "samples.csv")) report.files.push_back("samples.csv");
  if (fs::exists(out_dir / "recording")) report.files.push_back("recording/ (the simulated recording)");
  if (fs::exists(out_dir / "backgrounds")) report.files.push_back("backgrounds/ (learned backgrounds)");
  std::vector<std::string> written;
  if (!WriteReport(report, out_dir.string(), &written, &werr)) {
    std::cerr << "autocal: " << werr << "\n";
    return kBadInput;
  }

  // The short summary.
  std::cout << "\n== " << e.name << " ==\n" << ShortSummary(report);
  if (truth && r.IsSolutionUsable()) {
    double worst = 0;
    std::string worst_name;
    for (int i : r.free) {
      const double z = std::abs(r.rig.params[i].value - truth->params[i].value) / r.std_dev[i];
      if (z > worst) worst = z, worst_name = r.rig.params[i].name;
    }
    std::cout << "against the truth: every free parameter within " << Num(worst, 3) << " std (worst " << worst_name
              << ")\n";
  }
  std::cout << "files: " << (out_dir / "report.html").string() << ", " << (out_dir / "summary.md").string() << ", "
            << result_path << ", " << (out_dir / "export").string() << "\n";
  if (!r.IsSolutionUsable()) return kFailed;
  if (report.validation.ran && !report.validation.generalises) return kFailed;
  return kOk;
}

int Calibrate(const CalibrateArgs& args) {
  config::Experiment e;
  if (!Load(args.config, &e)) return kBadInput;
  ApplyResidual(args.residual, &e);
  std::vector<model::Sample> samples;
  std::string origin;
  if (!GetSamples(e, args.samples, &samples, &origin)) return kBadInput;
  const solver::CalibrationResult r = solver::Calibrate(e.rig, samples, e.calibration);
  if (r.status == solver::Status::kInvalidInput) {
    std::cerr << "autocal: " << args.config << ": " << r.message << "\n";
    return kBadInput;
  }
  PrintTable(e.rig, r, nullptr);
  PrintSummary(r, e.unit);
  if (!WriteResultKeepingPrevious(args.out, r, {e.name, e.unit, nullptr})) return kBadInput;
  std::cout << "result: " << args.out << "\n";
  return r.IsSolutionUsable() ? kOk : kFailed;
}

int Simulate(const SimulateArgs& args) {
  config::Experiment e;
  if (!Load(args.config, &e)) return kBadInput;
  if (!e.simulate) {
    std::cerr << "autocal: " << args.config
              << ": simulate needs a data.simulate section (true values, configurations, noise).\n";
    return kBadInput;
  }
  if (!args.samples_only) return SimulateRecording(e, args);
  std::vector<model::Sample> samples;
  std::string origin;
  if (!GetSamples(e, "", &samples, &origin)) return kBadInput;
  std::string error;
  if (!config::WriteSamplesCsv(args.out, e.rig.layout, samples, &error)) {
    std::cerr << "autocal: " << error << "\n";
    return kBadInput;
  }
  std::cout << "wrote " << samples.size() << " samples to " << args.out << " (" << origin << ")\n";
  return kOk;
}

int Predict(const PredictArgs& args) {
  model::Rig rig;
  config::InputError error;
  if (!config::LoadResultRig(args.result, &rig, &error)) return Report(error);
  // Only the readings are needed; image columns, if present, are ignored.
  std::vector<model::Sample> rows;
  if (!config::ReadSamplesCsv(args.samples, rig.layout, &rows, &error, /*readings_only=*/true))
    return Report(error);
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd values = rig.params.Values();
  std::ostringstream out;
  out << std::setprecision(17);
  const std::vector<std::string> names = config::ReadingNames(rig.layout);
  for (const auto& n : names) out << n << ",";
  out << "u_left,v_left,u_right,v_right,tip_x,tip_y,tip_z,in_front_left,in_front_right\n";
  for (const model::Sample& s : rows) {
    const model::Prediction p = loop.Predict(values.data(), s.readings);
    for (int k = 0; k < s.readings.size(); ++k) out << s.readings[k] << ",";
    out << p.uv_left[0] << "," << p.uv_left[1] << "," << p.uv_right[0] << "," << p.uv_right[1]
        << "," << p.tip_in_base.x() << "," << p.tip_in_base.y() << "," << p.tip_in_base.z() << ","
        << p.in_front_left << "," << p.in_front_right << "\n";
  }
  std::string werr;
  if (!config::WriteFileAtomically(args.out, out.str(), &werr)) {
    std::cerr << "autocal: " << werr << "\n";
    return kBadInput;
  }
  std::cout << "wrote " << rows.size() << " predictions to " << args.out << "\n";
  return kOk;
}

int Track(const TrackArgs& args) {
  config::Experiment e;
  if (!Load(args.config, &e)) return kBadInput;
  if (!e.recording) {
    std::cerr << "autocal: " << args.config << ": track needs a data.recording section (videos, timestamps, joint log).\n";
    return kBadInput;
  }
  std::vector<model::Sample> samples;
  return TrackRecording(e, args, &samples);
}

int Export(const ExportArgs& args) {
  model::Rig rig;
  config::InputError error;
  std::string name;
  if (!config::LoadResultRig(args.result, &rig, &error, &name)) return Report(error);
  Eigen::Vector2d angles;
  if (!args.head_angles.empty()) angles << args.head_angles[0], args.head_angles[1];
  std::vector<std::string> written;
  std::string werr;
  if (!WriteExports(rig, args.out, name,
                    args.head_angles.empty() ? nullptr : &angles, &written, &werr)) {
    std::cerr << "autocal: " << werr << "\n";
    return kBadInput;
  }
  for (const auto& w : written) std::cout << "wrote " << w << "\n";
  return kOk;
}

int Check(const CheckArgs& args) {
  config::Experiment e;
  if (!Load(args.config, &e)) return kBadInput;
  ApplyResidual(args.residual, &e);
  std::vector<model::Sample> samples;
  if (!args.samples.empty() || !e.samples_path.empty()) {
    std::string origin;
    if (!GetSamples(e, args.samples, &samples, &origin)) return kBadInput;
  } else {
    for (const auto& q : e.simulate->configurations) {
      model::Sample s;
      s.readings = q;
      samples.push_back(s);
    }
  }
  std::cout << "check " << e.name << " (" << model::ResidualKindName(e.calibration.residual)
            << " residual, " << samples.size() << " configurations, at the nominal rig)\n";
  return CheckIdentifiable(e, samples, true);
}

}  // namespace autocal::app
