// The stages after the samples: the nominal rig's identifiability check,
// the calibration, its validation, and the published result.
#include "app/pipeline.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "app/export.h"
#include "base/check.h"
#include "base/numbers.h"
#include "config/result.h"
#include "config/samples_csv.h"
#include "model/loop.h"

namespace autocal::app {

namespace fs = std::filesystem;

Staged<NominalCheck> CheckIdentifiability(const config::Experiment& e,
                                          const std::vector<Eigen::VectorXd>& configurations,
                                          const std::vector<int>& points, const Hooks& hooks) {
  // Before any data: the Jacobian at the nominal rig, with the measurements
  // the nominal rig itself predicts. A configuration only has to be
  // evaluable (the tip in front of both cameras); one the nominal rig puts
  // outside an image still tells how the parameters move the tip.
  const model::LoopModel model(e.rig.layout);
  const Eigen::VectorXd values = e.rig.params.Values();
  std::vector<model::Sample> nominal;
  int behind = 0, outside = 0, first_behind = -1;
  std::string first_camera;
  AUTOCAL_CHECK(points.empty() || points.size() == configurations.size(), "points " << points.size());
  for (size_t i = 0; i < configurations.size(); ++i) {
    const int first = points.empty() ? 0 : points[i];
    const int last = points.empty() ? e.rig.layout.NumTargets() - 1 : points[i];
    for (int point = first; point <= last; ++point) {
      const model::Prediction p = model.Predict(values.data(), configurations[i], point);
      if (!p.in_front_left || !p.in_front_right || !p.uv_left.allFinite() || !p.uv_right.allFinite()) {
        if (behind++ == 0) first_behind = static_cast<int>(i), first_camera = p.in_front_left ? "right" : "left";
        continue;
      }
      model::Sample s;
      s.readings = configurations[i];
      s.point = point;
      s.u_left = p.uv_left[0], s.v_left = p.uv_left[1], s.u_right = p.uv_right[0], s.v_right = p.uv_right[1];
      nominal.push_back(s);
      outside += !e.rig.layout.left.InImage(s.u_left, s.v_left) || !e.rig.layout.right.InImage(s.u_right, s.v_right);
    }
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
  // The data's information and the priors' (at the noise assumed): what a
  // MAP calibration from these configurations would know. The priors may
  // hold what the data leave undetermined.
  out.value.noise_sigma = e.simulation() && e.simulation()->noise.sigma > 0 ? e.simulation()->noise.sigma : 1.0;
  const double sigma = out.value.noise_sigma;
  const std::vector<int> free = rig.params.FreeIndices();
  Eigen::MatrixXd covariance;
  if (out.value.report.evaluated) {
    const solver::CalibrationProblem problem(model, rig.params, nominal, e.calibration.residual);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    if (solver::StackResiduals(problem, problem.FreeValues(), &r, &J)) {
      Eigen::MatrixXd information = J.transpose() * J;
      const bool priors = solver::AddPriorInformation(rig.params, free, sigma, &information) > 0;
      if (solver::Covariance(information, sigma * sigma, &covariance) && priors) {
        out.value.priors = solver::PriorHolds(rig.params, free, covariance);
        out.value.held_by_priors = !out.value.report.Identifiable();
      }
    }
  }
  if ((out.value.report.Identifiable() || out.value.held_by_priors) &&
      e.calibration.residual == model::ResidualKind::kImage && covariance.rows() == static_cast<int>(free.size()))
    out.value.tip = solver::TipUncertaintyOf(rig, free, covariance, nominal, 4096, sigma, e.calibration.weak_tip_ratio);
  if (!out.value.report.evaluated) out.outcome = Outcome::BadInput(e.path + ": " + out.value.report.message);
  else if (!out.value.report.Identifiable() && !out.value.held_by_priors)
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
  out.value = solver::CrossValidate(calibration, samples, e.calibration, e.validation, groups.empty() ? nullptr : &groups,
                                    e.unit);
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

}  // namespace autocal::app
