#include "app/commands.h"

#include "bag/bag.h"

#include "base/numbers.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "app/export.h"
#include "app/initialize.h"
#include "app/pipeline.h"
#include "app/report.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "model/loop.h"
#include "plan/planner.h"
#include "solver/model_choice.h"
#include "robot/urdf.h"
#include "tracker/bag_source.h"
#include "tracker/tracker.h"

#ifndef AUTOCAL_SAMPLES_DIR
#define AUTOCAL_SAMPLES_DIR "samples"
#endif

namespace autocal::app {

namespace fs = std::filesystem;

std::string DefaultConfig() { return std::string(AUTOCAL_SAMPLES_DIR) + "/default.yaml"; }

namespace {

// Start, estimate and std of every free parameter (and the truth when known).
std::string FormatTable(const model::Rig& start, const solver::CalibrationResult& r, const model::Rig* truth,
                        const std::string& unit) {
  std::ostringstream out;
  out << std::left << std::setw(20) << "parameter" << std::setw(6) << "unit";
  if (truth) out << std::right << std::setw(20) << "true";
  out << std::right << std::setw(20) << "start" << std::setw(20) << "estimate" << std::setw(12) << "std";
  if (truth) out << std::setw(12) << "|est-true|";
  out << "\n";
  std::string fixed;
  for (int i = 0; i < r.rig.params.size(); ++i) {
    const model::Parameter& p = r.rig.params[i];
    if (!p.free) {
      if (p.value != 0.0 || (truth && truth->params[i].value != 0.0))
        fixed += (fixed.empty() ? "" : ", ") + p.name + " = " + FormatNumber(p.value, 6);
      continue;
    }
    out << std::left << std::setw(20) << p.name << std::setw(6) << model::ParameterUnit(p.name, unit, r.rig.layout)
        << std::right;
    if (truth) out << std::setw(20) << FormatNumber(truth->params[i].value, 12);
    out << std::setw(20) << FormatNumber(start.params[i].value, 12) << std::setw(20) << FormatNumber(p.value, 12) << std::setw(12)
        << FormatNumber(r.std_dev[i], 3);
    if (truth) out << std::setw(12) << FormatNumber(std::abs(p.value - truth->params[i].value), 3);
    out << "\n";
  }
  if (!fixed.empty()) out << "fixed (non-zero): " << fixed << "\n";
  return out.str();
}

const model::Rig* TruthOf(const config::Experiment& e) { return e.simulation() ? &e.simulation()->truth : nullptr; }

// The free parameter furthest from the truth: absolutely, or in its std.
std::pair<double, std::string> WorstAgainstTruth(const solver::CalibrationResult& r, const model::Rig& truth,
                                                 bool in_std) {
  double worst = 0;
  std::string name;
  for (int i : r.free) {
    double err = std::abs(model::ParameterDifference(truth.params[i].name, r.rig.params[i].value, truth.params[i].value));
    if (in_std) err /= r.std_dev[i];
    if (err > worst) worst = err, name = r.rig.params[i].name;
  }
  return {worst, name};
}

}  // namespace

namespace {

// The start the solver gets (app/initialize.h), said to the user: the fit of
// the nominal rig and of the start found from the data, what moved, and a
// warning when the nominal rig is far from the data.
config::Experiment WithStart(const config::Experiment& e, const std::vector<model::Sample>& samples,
                             const Console& console, bool* nominal_far = nullptr, bool* initialized = nullptr) {
  const Start start = FindStart(e.rig, samples, e.calibration.initialize, e.unit);
  if (nominal_far) *nominal_far = start.NominalFarFromData();
  if (initialized) *initialized = start.initialized;
  auto fit = [&](double rms, int unprojected) {
    std::string s = "RMS " + FormatNumber(rms, 4) + " " + model::ImageUnit(e.rig.layout);
    if (unprojected > 0) s += ", " + std::to_string(unprojected) + " samples behind a camera";
    return s;
  };
  std::string text = "start: nominal rig " + fit(start.rms_nominal, start.unprojected_nominal);
  if (start.initialized) text += " → " + fit(start.rms_start, start.unprojected_start) + " after initialisation";
  text += "\n";
  std::istringstream lines(start.note);
  for (std::string line; std::getline(lines, line);) text += "  " + line + "\n";
  if (start.NominalFarFromData())
    text += std::string("warning: the nominal rig is far from the data; check the rig's camera poses, lengths and "
                        "units") +
            (e.calibration.initialize == solver::CalibrationOptions::Initialize::kNone
                 ? " (solver.initialize: auto finds a start from the data)"
                 : start.initialized ? "; the start found from the data is used" : "") +
            ".\n";
  console.Print(text);
  config::Experiment out = e;
  out.rig = start.rig;
  return out;
}

}  // namespace

Outcome CalibrateAndReport(const Job& job, const SampleSet& data, const Console& console) {
  const Hooks hooks = console.StageHooks();
  const config::Experiment& e = job.experiment;
  const model::Rig* truth = TruthOf(e);
  // Weighted by their sigma (σ_ref/σ, model::WeightBySigma) however they
  // came: tracked now, read back from samples.csv, or from the live loop.
  std::vector<model::Sample> samples = data.samples;
  model::WeightBySigma(&samples);
  // A soft lens shifts the tracked tips along the pointer: with
  // solver.tip_shift unset (auto) the shift is fitted, else it is cautioned.
  config::Experiment base = data.work;
  const double* blur = data.lens_blur;
  const bool soft = tracker::SoftLens(blur[0], blur[1]);
  if (soft && !base.tip_shift && base.calibration.residual == model::ResidualKind::kImage)
    base.rig = model::WithTipShift(base.rig);
  const std::string lens_note = tracker::SoftLensNote(blur[0], blur[1], base.rig.layout.tip_shift);
  console.Line("experiment " + e.name + ": " + std::to_string(base.rig.params.NumFree()) + " free parameters, " +
               std::to_string(samples.size()) + " samples (" + data.origin + ")");
  if (!lens_note.empty()) console.Line((base.rig.layout.tip_shift ? "note: " : "caution: ") + lens_note);
  bool nominal_far = false;
  const config::Experiment work = WithStart(base, samples, console, &nominal_far);

  const Staged<NominalCheck> check = CheckIdentifiability(work, Readings(samples), Points(samples), hooks);
  if (check.value.report.evaluated) console.Line("identifiability: " + check.value.report.message);
  if (check.outcome.exit == Exit::kFailed && (check.value.FarFromTheData() || nominal_far)) {
    // Measured samples decide: the calibration's own rank test at the
    // estimate refuses a free set the data cannot determine.
    console.Line("note: the nominal rig is too far from the data for its linearisation to judge identifiability; "
                 "calibrating, and judging identifiability at the estimate instead");
  } else if (!check.outcome.ok()) {
    return check.outcome;
  }

  const Staged<solver::CalibrationResult> cal = CalibrateSamples(work, samples);
  if (cal.value.status == solver::Status::kInvalidInput) return cal.outcome;
  const solver::CalibrationResult& r = cal.value;
  console.Print(FormatTable(work.rig, r, truth, e.unit) + solver::BriefReport(r, e.unit));
  if (truth && r.IsSolutionUsable()) {
    const auto [worst, name] = WorstAgainstTruth(r, *truth, false);
    console.Line("largest error against the truth: " + FormatNumber(worst, 3) + " " +
                 model::ParameterUnit(name, e.unit, r.rig.layout) + " (" + name + ")");
  }

  ReportInput report;
  report.name = e.name, report.unit = e.unit, report.config_path = e.path;
  report.command = job.command;
  report.coverage_x = e.plan.coverage_x, report.coverage_y = e.plan.coverage_y;
  report.samples = samples;
  report.result = r;
  report.truth = truth;
  report.null_threshold = work.identifiability.null_threshold;
  report.weak_threshold = work.identifiability.weak_threshold;
  report.tracking = data.tracking;
  if (!lens_note.empty()) (base.rig.layout.tip_shift ? report.notes : report.cautions).push_back(lens_note);
  report.thumbnails = data.thumbnails;
  if (r.IsSolutionUsable())
    report.identifiability = solver::AnalyzeIdentifiability(r.rig, samples, work.calibration.residual,
                                                            work.identifiability);
  const Staged<solver::ValidationResult> validation = ValidateCalibration(work, r, samples, hooks, data.file);
  if (validation.outcome.exit == Exit::kBadInput) return validation.outcome;
  report.validation = validation.value;
  if (work.identifiability.models && r.IsSolutionUsable()) {
    console.Line("comparing lens models (check.models)…");
    report.lens_models = solver::CompareLensModels(
        r.rig, samples, work.calibration, work.validation.folds > 1 ? work.validation.folds : 5,
        solver::LensCandidatesFor(r.rig), [&](const std::string& label) { console.Line("  fitting " + label + "…"); });
    console.Print(solver::FormatModelChoice(report.lens_models));
  }
  if (Outcome o = Publish(job, &report, hooks); !o.ok()) return o;

  const fs::path out_dir(job.out_dir);
  std::string text = "\n== " + e.name + " ==\n" + ShortSummary(report);
  if (truth && r.IsSolutionUsable()) {
    const auto [worst, name] = WorstAgainstTruth(r, *truth, true);
    text += "against the truth: every free parameter within " + FormatNumber(worst, 3) + " std (worst " + name + ")\n";
  }
  text += "files: " + (out_dir / "report.html").string() + ", " + (out_dir / "summary.md").string() + ", " +
          (out_dir / "result.yaml").string() + (r.IsSolutionUsable() ? ", " + (out_dir / "export").string() : "") +
          "\n";
  console.Print(text);
  if (!cal.outcome.ok()) return cal.outcome;
  return validation.outcome;
}

Outcome Run(const RunArgs& args, const Console& console) {
  const std::string path = args.config.empty() ? DefaultConfig() : args.config;
  if (args.config.empty()) console.Line("autocal run: the built-in default experiment " + path);
  Job job;
  JobArgs job_args(path, args.residual);
  job_args.out_dir = args.out_dir;
  job_args.default_out_dir = true;
  job_args.fresh = args.fresh;
  if (Outcome o = LoadJob(job_args, &job, console.StageHooks()); !o.ok()) return o;
  const Staged<SampleSet> data = AcquireSamples(job, args.samples, console.StageHooks());
  if (!data.outcome.ok()) return data.outcome;
  return CalibrateAndReport(job, data.value, console);
}

Outcome Calibrate(const CalibrateArgs& args, const Console& console) {
  Job job;
  JobArgs job_args(args.config, args.residual);
  job_args.plan_simulation = args.samples.empty();  // samples given: the simulation's configurations are not used
  if (Outcome o = LoadJob(job_args, &job, console.StageHooks()); !o.ok()) return o;
  const Hooks hooks = console.StageHooks();
  const Staged<SampleSet> data = AcquireSamples(job, args.samples, hooks);
  if (!data.outcome.ok()) return data.outcome;
  const config::Experiment e = WithStart(job.experiment, data.value.samples, console);
  const Staged<solver::CalibrationResult> cal = CalibrateSamples(e, data.value.samples);
  if (cal.value.status == solver::Status::kInvalidInput) return cal.outcome;
  console.Print(FormatTable(e.rig, cal.value, nullptr, e.unit) + solver::BriefReport(cal.value, e.unit));
  if (Outcome o = WriteResultKeepingPrevious(args.out, cal.value, e, nullptr, hooks); !o.ok()) return o;
  console.Line("result: " + args.out);
  return cal.outcome;
}

Outcome Simulate(const SimulateArgs& args, const Console& console) {
  Job job;
  JobArgs job_args(args.config);
  job_args.plan_simulation = args.configurations.empty();  // --configurations replaces the planned ones
  if (Outcome o = LoadJob(job_args, &job, console.StageHooks()); !o.ok()) return o;
  const config::Experiment& e = job.experiment;
  if (!e.simulation())
    return Outcome::BadInput(args.config +
                             ": simulate needs a data.simulate section (true values, configurations, noise).");
  if (!args.configurations.empty()) {
    std::vector<model::Sample> rows;
    config::InputError error;
    if (!config::ReadSamplesCsv(args.configurations, e.rig.layout, &rows, &error, /*readings_only=*/true))
      return Outcome::BadInput(error.Format());
    auto& spec = std::get<config::SimulateSpec>(job.experiment.data);
    spec.configurations = Readings(rows);
    spec.planned = false;
  }
  const Hooks hooks = console.StageHooks();
  if (!args.samples_only) return RenderRecording(e, args.out, args.force, hooks, args.bag);
  if (!args.bag.empty()) return Outcome::BadInput("--bag writes a recording as a bag; --samples-only writes no recording.");
  const Staged<SampleSet> data = AcquireSamples(job, "", hooks);
  if (!data.outcome.ok()) return data.outcome;
  std::string error;
  const model::JointTrajectory* log = data.value.samples.empty() ? nullptr : data.value.samples[0].log.get();
  if (!WriteSimulatedSamples(args.out, e.rig.layout, data.value.samples, log, &error)) return Outcome::BadInput(error);
  console.Line("wrote " + std::to_string(data.value.samples.size()) + " samples to " + args.out + " (" +
               data.value.origin + ")");
  if (log) console.Line("wrote their joint log to " + JointLogBeside(args.out));
  return Outcome::Ok();
}

// The rig `predict` uses: a result's, or a config's nominal (or true) rig.
Outcome PredictionRig(const PredictArgs& args, model::Rig* rig) {
  config::InputError error;
  bool is_result = false;
  {
    std::ifstream in(args.result);
    for (std::string line; in && std::getline(in, line);)
      if (line.rfind("autocal_result:", 0) == 0) is_result = true;
  }
  if (is_result) {
    if (args.truth) return Outcome::BadInput("--truth is for a config with data.simulate, not a result.");
    if (!config::LoadResultRig(args.result, rig, &error)) return Outcome::BadInput(error.Format());
    return Outcome::Ok();
  }
  config::Experiment e;
  if (!config::LoadExperiment(args.result, &e, &error)) return Outcome::BadInput(error.Format());
  if (args.truth && !e.simulation())
    return Outcome::BadInput(args.result + " has no data.simulate, so no truth to predict with; drop --truth.");
  *rig = args.truth ? e.simulation()->truth : e.rig;
  return Outcome::Ok();
}

Outcome Predict(const PredictArgs& args, const Console& console) {
  model::Rig rig;
  config::InputError error;
  if (Outcome o = PredictionRig(args, &rig); !o.ok()) return o;
  // Only the readings are needed; image columns, if present, are ignored.
  std::vector<model::Sample> rows;
  if (!config::ReadSamplesCsv(args.samples, rig.layout, &rows, &error, /*readings_only=*/true))
    return Outcome::BadInput(error.Format());
  const model::LoopModel loop(rig.layout);
  const Eigen::VectorXd values = rig.params.Values();
  std::ostringstream out;
  out << std::setprecision(17);
  for (const auto& n : rig.layout.ReadingNames()) out << n << ",";
  out << "u_left,v_left,u_right,v_right,tip_x,tip_y,tip_z,in_front_left,in_front_right\n";
  for (const model::Sample& s : rows) {
    const model::Prediction p = loop.Predict(values.data(), s.readings, s.point);
    for (int k = 0; k < s.readings.size(); ++k) out << s.readings[k] << ",";
    out << p.uv_left[0] << "," << p.uv_left[1] << "," << p.uv_right[0] << "," << p.uv_right[1] << ","
        << p.tip_in_base.x() << "," << p.tip_in_base.y() << "," << p.tip_in_base.z() << "," << p.in_front_left << ","
        << p.in_front_right << "\n";
  }
  std::string werr;
  if (!config::WriteFileAtomically(args.out, out.str(), &werr)) return Outcome::BadInput(werr);
  console.Line("wrote " + std::to_string(rows.size()) + " predictions to " + args.out);
  return Outcome::Ok();
}

Outcome BagInfo(const BagInfoArgs& args, const Console& console) {
  bag::Info info;
  std::string error;
  if (!bag::ReadInfo(args.files, &info, &error)) return Outcome::BadInput(error);
  std::ostringstream out;
  out << (info.files.size() == 1 ? info.files.front() : std::to_string(info.files.size()) + " files") << ": "
      << info.format << ", " << FormatNumber(info.bytes / 1e6, 4) << " MB, " << info.messages << " messages over "
      << FormatFixed(info.end - info.begin) << " s (" << FormatFixed(info.begin, 3) << "–" << FormatFixed(info.end, 3)
      << " s, record time)\n";
  size_t topic_width = 5, type_width = 4;
  for (const bag::TopicInfo& t : info.topics)
    topic_width = std::max(topic_width, t.topic.size()), type_width = std::max(type_width, t.type.size());
  out << std::left << std::setw(static_cast<int>(topic_width) + 2) << "topic" << std::setw(static_cast<int>(type_width) + 2)
      << "type" << std::right << std::setw(9) << "messages" << std::setw(10) << "rate (Hz)"
      << "  span (s)\n";
  for (const bag::TopicInfo& t : info.topics) {
    const double span = t.last - t.first;
    out << std::left << std::setw(static_cast<int>(topic_width) + 2) << t.topic
        << std::setw(static_cast<int>(type_width) + 2) << t.type << std::right << std::setw(9) << t.count
        << std::setw(10) << (t.count > 1 && span > 0 ? FormatNumber((t.count - 1) / span, 4) : "-") << "  "
        << FormatFixed(t.first, 3) << "–" << FormatFixed(t.last, 3) << "\n";
  }
  if (!info.damage.empty()) out << "damaged: " << info.damage << "\n";
  std::string text = out.str();
  text.pop_back();
  console.Line(text);
  return Outcome::Ok();
}

Outcome BagWrite(const BagWriteArgs& args, const Console& console) {
  Job job;
  if (Outcome o = LoadJob(JobArgs(args.config), &job, console.StageHooks()); !o.ok()) return o;
  const config::Experiment& e = job.experiment;
  const config::RecordingFiles* files = e.recording();
  if (!files || files->FromBag())
    return Outcome::BadInput(args.config + ": bag write needs a data.recording of videos and a joint log.");
  std::string error;
  bag::Format format;
  if (!bag::WriteFormat(args.out, args.format, &format, &error)) return Outcome::BadInput(error);
  fs::path named(args.out);
  if (named.filename().empty()) named = named.parent_path();  // a folder given as "name/"
  const fs::path config_out = fs::path(named).replace_extension(".yaml");
  if (fs::exists(config_out) && fs::equivalent(config_out, args.config))
    return Outcome::BadInput(args.out + ": its config would be " + config_out.string() +
                             ", the config being read; choose another name for the bag.");
  config::RecordingFiles twin;
  twin.bag.files = {args.out};
  const Progress progress = console.StageHooks().ProgressOf("writing the bag");
  if (!tracker::WriteRecordingBag(*files, e.rig.layout, args.out, format, twin.bag, &error,
                                  [&](long done, long total) { progress(done, total); }))
    return Outcome::BadInput(error);
  twin.bag.files = {fs::absolute(named).string()};
  config::Experiment written = e;
  written.data = config::RecordingData{twin};
  if (!config::WriteFileAtomically(config_out.string(),
                                   config::ExperimentYaml(written, fs::absolute(config_out).parent_path().string(),
                                                          "The config of " + fs::path(args.out).filename().string() +
                                                              " (written by autocal bag write)."),
                                   &error))
    return Outcome::BadInput(error);
  console.Line("wrote " + args.out + " and its config " + config_out.string());
  return Outcome::Ok();
}

Outcome Track(const TrackArgs& args, const Console& console) {
  Job job;
  if (Outcome o = LoadJob(JobArgs(args.config), &job, console.StageHooks()); !o.ok()) return o;
  return TrackRecording(job.experiment, {args.out, args.overlay, args.backgrounds}, console.StageHooks()).outcome;
}

bool ParseHeadAngles(const std::string& text, Eigen::Vector2d* angles) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  if (parts.size() != 2) return false;
  bool named[2] = {false, false};
  bool seen[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    std::string value = parts[k];
    int slot = k;  // unnamed: right first
    if (const size_t eq = value.find('='); eq != std::string::npos) {
      const std::string name = value.substr(0, eq);
      if (name != "right" && name != "left") return false;
      slot = name == "right" ? 0 : 1;
      named[k] = true;
      value = value.substr(eq + 1);
    }
    if (seen[slot]) return false;
    seen[slot] = true;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v)) return false;
    (*angles)[slot] = v;
  }
  return named[0] == named[1];  // both named or neither
}

Outcome Export(const ExportArgs& args, const Console& console) {
  model::Rig rig;
  config::InputError error;
  std::string name;
  if (!config::LoadResultRig(args.result, &rig, &error, &name)) return Outcome::BadInput(error.Format());
  Eigen::Vector2d angles;
  if (!args.head_angles.empty() && !ParseHeadAngles(args.head_angles, &angles))
    return Outcome::BadInput("--head-angles takes the two camera axes' readings in radians, right camera first "
                             "(RIGHT,LEFT, for example -0.1,-0.12) or named (right=-0.1,left=-0.12); not '" +
                             args.head_angles + "'.");
  std::vector<std::string> written;
  std::string werr;
  if (!WriteExports(rig, args.out, name, args.head_angles.empty() ? nullptr : &angles, &written, &werr, args.parent))
    return Outcome::BadInput(werr);
  for (const auto& w : written) console.Line("wrote " + w);
  return Outcome::Ok();
}

Outcome ImportUrdf(const ImportUrdfArgs& args, const Console& console) {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (!args.tip_offset.empty()) offset << args.tip_offset[0], args.tip_offset[1], args.tip_offset[2];
  if (!offset.allFinite())
    return Outcome::BadInput("--tip-offset must be three finite numbers x,y,z (m, in the tip link's frame), for "
                             "example 0.02,0.1,0.");
  robot::UrdfChain chain;
  std::string error;
  if (!robot::ReadUrdfChain(args.urdf, args.base, args.tip, offset, &chain, &error)) return Outcome::BadInput(error);
  const robot::ImportedArm arm = robot::ImportArm(chain);
  const model::Rig rig = arm.ToRig();
  std::ostringstream head;
  head << "rig.arm of " << chain.robot << " from " << args.urdf << ", " << chain.base << " → " << chain.tip
       << " (tracked point at " << offset.x() << ", " << offset.y() << ", " << offset.z() << " in " << chain.tip
       << "), written by `autocal import urdf`.\n"
       << "The base frame is " << chain.base << ": arm.0 and arm.1's theta_off and s are fixed because they place it; "
       << "with cameras on a head\n(camera axes), free arm.0's parameters and arm.1's theta_off and s (docs/CONFIG.md). "
       << "Add rig.head or camera poses and rig.cameras.";
  std::string text = config::ArmSectionYaml(rig, arm.comments, head.str());
  if (!config::WriteFileAtomically(args.out, text, &error)) return Outcome::BadInput(error);
  int hayati = 0;
  for (const auto& v : arm.links) hayati += v.convention == model::Convention::kHayati;
  console.Line("wrote " + args.out + ": " + std::to_string(chain.NumMoving()) + " joints of " + chain.robot + " as " +
               std::to_string(arm.links.size()) + " links (" + std::to_string(hayati) +
               " Hayati, for parallel axes); " +
               std::to_string(chain.path.size() - chain.NumMoving()) + " fixed joint" +
               (chain.path.size() - chain.NumMoving() == 1 ? "" : "s") + " folded in");
  if (arm.links.back().a < 1e-9)
    console.Line("warning: the tracked point lies on the last joint's axis, so that joint does not move it and its "
                 "link is not identifiable; give --tip-offset a component off the axis.");
  return Outcome::Ok();
}

// What a plan adds to samples already taken, at the nominal rig: the tip's
// worst direction (and its median uncertainty) before and after.
std::string WeakDirectionChange(const NominalCheck& before, const NominalCheck& after, size_t taken, size_t planned,
                                const std::string& at, const std::string& unit) {
  std::ostringstream out;
  const solver::WeakTipDirection& b = before.tip.weakest;
  const solver::WeakTipDirection& a = after.tip.weakest;
  out << at << " and " << FormatNumber(before.noise_sigma, 3) << " px of noise: ";
  if (!before.report.Identifiable() && !before.held_by_priors)
    out << "the " << taken << " samples taken leave parameters undetermined";
  else if (before.tip.valid && b.valid)
    out << "the " << taken << " samples taken know the tip to " << solver::TipLength(before.tip.median, unit)
        << " (median), and worst to " << solver::TipLength(b.std, unit) << " along (" << FormatNumber(b.direction.x(), 2)
        << ", " << FormatNumber(b.direction.y(), 2) << ", " << FormatNumber(b.direction.z(), 2) << "), "
        << FormatNumber(b.ratio, 3) << " times one view" << (b.weak ? " (weak)" : "");
  else
    out << "the " << taken << " samples taken give no tip uncertainty";
  out << "; with the " << planned << " planned, ";
  if (after.tip.valid && a.valid)
    out << "to " << solver::TipLength(after.tip.median, unit) << " (median) and worst to " << solver::TipLength(a.std, unit)
        << ", " << FormatNumber(a.ratio, 3) << " times one view" << (a.weak ? " (still weak)" : "");
  else
    out << "still undetermined";
  return out.str();
}

Outcome Plan(const PlanArgs& args, const Console& console) {
  Job job;
  JobArgs job_args(args.config);
  job_args.plan_simulation = false;  // planned below, with the command line's settings
  if (Outcome o = LoadJob(job_args, &job); !o.ok()) return o;
  config::Experiment e = job.experiment;
  // Samples already taken: the plan builds on their configurations, and
  // measured ones (with image columns) give a start found from the data
  // (solver.initialize), where the plan is made, as `check` judges there.
  std::vector<model::Sample> taken;
  std::string at = "at the nominal rig";
  if (!args.samples.empty()) {
    std::vector<model::Sample> measured;
    config::InputError unused;
    if (config::ReadSamplesCsv(args.samples, e.rig.layout, &measured, &unused)) {
      bool initialized = false;
      e = WithStart(job.experiment, measured, console, nullptr, &initialized);
      if (initialized) at = "at the start found from the samples";
      taken = measured;
    } else if (Outcome o = ReadSamples(args.samples, e.rig.layout, &taken, /*readings_only=*/true); !o.ok()) {
      return o;
    }
  }
  plan::Options options = e.plan;
  if (args.count > 0) options.count = args.count;
  if (args.candidates > 0) options.candidates = args.candidates;
  if (args.seed >= 0) options.seed = static_cast<std::uint64_t>(args.seed);
  if (!args.criterion.empty() && !plan::CriterionNames().Parse(args.criterion, &options.criterion))
    return Outcome::BadInput("--criterion must be " + plan::CriterionNames().Sentence() + ", not '" + args.criterion +
                             "'.");
  if (options.candidates < options.count) options.candidates = std::max(options.candidates, 20 * options.count);
  std::string error;
  if (!options.IsValid(&error)) return Outcome::BadInput(args.config + ": plan settings: " + error + ".");
  const Staged<plan::Plan> planned = PlanConfigurations(e, options, console.StageHooks(), taken);
  if (!planned.outcome.ok()) return planned.outcome;
  if (Outcome o = WritePlanCsv(args.out, e.rig, planned.value); !o.ok()) return o;
  console.Line(FormatPlanSummary(planned.value.summary, options, e.unit));
  console.Line("wrote " + args.out + " (readings in visiting order; data.simulate.configurations: FILE reads it)");
  // A plan is only as good as what `check` says of it: a design whose
  // criterion is finite only through the planner's ridge leaves parameters
  // undetermined. Said in check's own words, and the job fails (exit 1).
  // With samples taken, of them and the plan together, and what the plan
  // does to their weak direction.
  std::vector<Eigen::VectorXd> configurations = Readings(taken);
  std::vector<int> points = Points(taken);
  configurations.insert(configurations.end(), planned.value.configurations.begin(), planned.value.configurations.end());
  points.insert(points.end(), planned.value.points.begin(), planned.value.points.end());
  if (!taken.empty()) {
    const Staged<NominalCheck> before = CheckIdentifiability(e, Readings(taken), Points(taken), {});
    const Staged<NominalCheck> after = CheckIdentifiability(e, configurations, points, {});
    console.Line(WeakDirectionChange(before.value, after.value, taken.size(), planned.value.configurations.size(), at,
                                     e.unit));
  }
  const Staged<NominalCheck> check = CheckIdentifiability(e, configurations, points, {});
  if (check.outcome.exit == Exit::kBadInput) return check.outcome;
  if (!check.outcome.ok()) {
    console.Print(solver::FormatReport(check.value.report));
    return Outcome::Failed(e.path + ": the " + std::to_string(planned.value.configurations.size()) +
                           " planned configurations do not determine every free parameter (what `autocal check` says "
                           "of them is above); fix the parameters named, or widen the limits that hold them.");
  }
  return Outcome::Ok();
}

namespace {

// check --models: the config's samples calibrated as the config says, then
// refitted with each lens model from that estimate.
Outcome CheckModels(const Job& job, const std::string& samples_file, const Console& console) {
  const Hooks hooks = console.StageHooks();
  const Staged<SampleSet> data = AcquireSamples(job, samples_file, hooks);
  if (!data.outcome.ok()) return data.outcome;
  const std::vector<model::Sample>& samples = data.value.samples;
  const config::Experiment e = WithStart(job.experiment, samples, console);
  const Staged<solver::CalibrationResult> cal = CalibrateSamples(e, samples);
  if (cal.value.status == solver::Status::kInvalidInput) return cal.outcome;
  const model::Rig& start = cal.value.IsSolutionUsable() ? cal.value.rig : e.rig;
  const int folds = e.validation.folds > 1 ? e.validation.folds : 5;
  console.Line("comparing lens models on " + std::to_string(samples.size()) + " samples (" + data.value.origin +
               "), each fitted from the config's estimate and validated in " + std::to_string(folds) + " folds:");
  const solver::ModelChoice choice = solver::CompareLensModels(
      start, samples, e.calibration, folds, solver::LensCandidatesFor(start),
      [&](const std::string& label) { console.Line("  fitting " + label + "…"); });
  console.Print(solver::FormatModelChoice(choice));
  return choice.chosen >= 0 ? Outcome::Ok() : Outcome::Failed("no lens model fitted the samples");
}

}  // namespace

Outcome Check(const CheckArgs& args, const Console& console) {
  Job job;
  JobArgs job_args(args.config, args.residual);
  job_args.plan_simulation = args.samples.empty();
  if (Outcome o = LoadJob(job_args, &job, console.StageHooks()); !o.ok()) return o;
  if (args.models) return CheckModels(job, args.samples, console);
  const Staged<ConfigurationSet> planned = PlannedConfigurations(job, args.samples);
  if (!planned.outcome.ok()) return planned.outcome;
  // Measured samples (a samples file with image columns) give a start found
  // from the data, and the check is made there.
  config::Experiment e = job.experiment;
  std::string at = "at the nominal rig";
  const std::string file = !args.samples.empty() ? args.samples : e.samples_file() ? *e.samples_file() : "";
  std::vector<model::Sample> measured;
  config::InputError unused;
  if (!file.empty() && config::ReadSamplesCsv(file, e.rig.layout, &measured, &unused)) {
    bool initialized = false;
    e = WithStart(job.experiment, measured, console, nullptr, &initialized);
    if (initialized) at = "at the start found from the samples";
  }
  console.Line("check " + e.name + " (" + model::ResidualKindNames()(e.calibration.residual) + " residual, " +
               std::to_string(planned.value.configurations.size()) + " configurations " + planned.value.origin +
               ", " + at + ")");
  const Staged<NominalCheck> check =
      CheckIdentifiability(e, planned.value.configurations, planned.value.points, console.StageHooks());
  if (check.value.report.evaluated) {
    if (!check.value.priors.empty()) console.Line("from the data alone, without the priors:");
    console.Print(solver::FormatReport(check.value.report));
  }
  if (check.value.held_by_priors)
    console.Line("the priors hold what these configurations leave undetermined: a calibration is determined, the "
                 "parameters the prior holds staying near nominal");
  if (const std::string priors = solver::PriorSentence(check.value.priors, e.rig.layout, e.unit); !priors.empty())
    console.Line("priors (at " + FormatNumber(check.value.noise_sigma, 3) + " px of noise): " + priors);
  if (const std::string weak = solver::WeakTipSentence(check.value.tip, e.unit); !weak.empty())
    console.Line("weak direction (at " + FormatNumber(check.value.noise_sigma, 3) + " px of noise): " + weak);
  if (check.outcome.exit == Exit::kFailed && check.value.FarFromTheData())
    console.Line("note: the nominal rig puts the tip outside the images in most configurations, so this check at "
                 "the nominal rig may not hold for the real rig; with samples, `autocal run` judges identifiability "
                 "at the estimate.");
  return check.outcome;
}

}  // namespace autocal::app
