#include "config/result.h"

#include <cmath>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "config/keys.h"
#include "config/rig_yaml.h"
#include "model/camera_pose.h"

namespace autocal::config {

namespace {

void EmitNumber(YAML::Emitter& out, double v) {
  if (std::isfinite(v)) out << ShortestNumber(v);
  else out << YAML::Null;
}

// parameters: every parameter with its value, std (null when fixed), free
// flag and, when simulated, its truth.
void EmitParameters(YAML::Emitter& out, const solver::CalibrationResult& r, const model::Rig* truth) {
  out << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < r.rig.params.size(); ++i) {
    const model::Parameter& p = r.rig.params[i];
    out << YAML::Key << p.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "value" << YAML::Value;
    EmitNumber(out, p.value);
    out << YAML::Key << "std" << YAML::Value;
    EmitNumber(out, p.free && i < r.std_dev.size() ? r.std_dev[i] : NAN);
    out << YAML::Key << "free" << YAML::Value << p.free;
    if (truth) {
      out << YAML::Key << "truth" << YAML::Value;
      EmitNumber(out, truth->params[i].value);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

// The loss, the rejected samples, the strong correlations and the tip's
// uncertainty.
void EmitDiagnostics(YAML::Emitter& out, const solver::CalibrationResult& r) {
  out << YAML::Key << "loss" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "kind"
      << YAML::Value << solver::LossKindNames()(r.loss) << YAML::Key << "scale" << YAML::Value
      << r.loss_scale << YAML::EndMap;
  out << YAML::Key << "rejected" << YAML::Value << YAML::BeginSeq;
  for (const auto& rej : r.rejected) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "sample" << YAML::Value << rej.sample + 1
        << YAML::Key << "residual_norm" << YAML::Value << rej.residual_norm << YAML::Key
        << "residual" << YAML::Value << YAML::Flow
        << std::vector<double>(rej.residual.data(), rej.residual.data() + rej.residual.size())
        << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "correlations" << YAML::Value << YAML::BeginSeq;
  for (const auto& c : r.correlations)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "a" << YAML::Value << c.a << YAML::Key
        << "b" << YAML::Value << c.b << YAML::Key << "rho" << YAML::Value << c.rho << YAML::EndMap;
  out << YAML::EndSeq;
  if (r.tip_uncertainty.valid) {
    out << YAML::Key << "tip_uncertainty" << YAML::Value << YAML::Flow << YAML::BeginMap
        << YAML::Key << "median" << YAML::Value << r.tip_uncertainty.median << YAML::Key << "p95"
        << YAML::Value << r.tip_uncertainty.p95 << YAML::Key << "max" << YAML::Value
        << r.tip_uncertainty.max << YAML::EndMap;
  }
  if (!r.priors.empty()) {
    out << YAML::Key << "prior_scale" << YAML::Value << r.prior_scale;
    out << YAML::Key << "priors" << YAML::Value << YAML::BeginSeq;
    for (const solver::PriorHold& h : r.priors)
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << h.name << YAML::Key << "prior_std"
          << YAML::Value << h.prior_std << YAML::Key << "posterior_std" << YAML::Value << h.posterior_std << YAML::Key
          << "held" << YAML::Value << (h.Held() ? "prior" : h.Determined() ? "data" : "both") << YAML::EndMap;
    out << YAML::EndSeq;
  }
  const solver::WeakTipDirection& w = r.tip_uncertainty.weakest;
  if (r.tip_uncertainty.valid && w.valid && w.weak) {
    out << YAML::Key << "weak_tip_direction" << YAML::Value << YAML::BeginMap << YAML::Key << "std" << YAML::Value
        << w.std << YAML::Key << "direction" << YAML::Value << YAML::Flow << YAML::BeginSeq << w.direction.x()
        << w.direction.y() << w.direction.z() << YAML::EndSeq << YAML::Key << "sample" << YAML::Value << w.sample + 1
        << YAML::Key << "ratio" << YAML::Value << w.ratio << YAML::Key << "members" << YAML::Value << YAML::BeginSeq;
    for (const auto& [name, rho] : w.members)
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << name << YAML::Key << "rho"
          << YAML::Value << rho << YAML::EndMap;
    out << YAML::EndSeq;
    if (w.joint > 0)
      out << YAML::Key << "turn_joint" << YAML::Value << w.joint << YAML::Key << "std_after" << YAML::Value
          << w.std_after;
    out << YAML::EndMap;
  }
}

// The free parameters' covariance (σ̂²(JᵀJ)⁻¹), in the order of free_parameters.
void EmitCovariance(YAML::Emitter& out, const solver::CalibrationResult& r) {
  const int n = static_cast<int>(r.free.size());
  if (r.covariance.rows() == n && n > 0 && r.covariance.allFinite()) {
    std::vector<std::string> names;
    for (int i : r.free) names.push_back(r.rig.params[i].name);
    out << YAML::Key << "free_parameters" << YAML::Value << YAML::Flow << names;
    out << YAML::Key << "covariance" << YAML::Value << YAML::BeginSeq;
    for (int a = 0; a < n; ++a) {
      out << YAML::Flow << YAML::BeginSeq;
      for (int b = 0; b < n; ++b) out << ShortestNumber(r.covariance(a, b));
      out << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  }
}

// validation: the held-out figures and verdict, per group when grouped.
void EmitValidation(YAML::Emitter& out, const solver::ValidationResult& v) {
  out << YAML::Key << "validation" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << (v.group_by.empty() ? "k_fold" : "leave_one_group_out");
  if (!v.group_by.empty()) out << YAML::Key << "group_by" << YAML::Value << v.group_by;
  out << YAML::Key << "folds" << YAML::Value << v.folds;
  out << YAML::Key << "failed_folds" << YAML::Value << v.failed_folds;
  out << YAML::Key << "held_out_rms" << YAML::Value; EmitNumber(out, v.rms_px);
  out << YAML::Key << "fit_sigma" << YAML::Value; EmitNumber(out, v.fit_sigma);
  out << YAML::Key << "held_out_tip_median" << YAML::Value; EmitNumber(out, v.median_tip);
  out << YAML::Key << "held_out_tip_p95" << YAML::Value; EmitNumber(out, v.p95_tip);
  out << YAML::Key << "generalises" << YAML::Value << v.generalises;
  out << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << v.message;
  if (!v.groups.empty()) {
    out << YAML::Key << "groups" << YAML::Value << YAML::BeginSeq;
    for (const solver::GroupScore& g : v.groups) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "group" << YAML::Value << YAML::DoubleQuoted << g.label
          << YAML::Key << "samples" << YAML::Value << g.samples << YAML::Key << "held_out_rms" << YAML::Value;
      EmitNumber(out, g.rms_px);
      out << YAML::Key << "held_out_tip_median" << YAML::Value;
      EmitNumber(out, g.median_tip);
      out << YAML::Key << "fit_converged" << YAML::Value << !g.failed << YAML::Key << "generalises" << YAML::Value
          << g.generalises << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

}  // namespace

std::string ResultYaml(const solver::CalibrationResult& r, const ResultInfo& info) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "autocal_result" << YAML::Value << kResultFormat;
  out << YAML::Key << "name" << YAML::Value << info.name;
  out << YAML::Key << "status" << YAML::Value << solver::StatusNames()(r.status);
  out << YAML::Key << "usable" << YAML::Value << r.IsSolutionUsable();
  out << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << r.message;
  out << YAML::Key << "residual" << YAML::Value << model::ResidualKindNames()(r.residual);
  out << YAML::Key << "unit" << YAML::Value << info.unit;
  out << YAML::Key << "residual_unit" << YAML::Value
      << (r.residual == model::ResidualKind::kImage ? model::ImageUnit(r.rig.layout) : info.unit);
  out << YAML::Key << "image_unit" << YAML::Value << model::ImageUnit(r.rig.layout);
  out << YAML::Key << "iterations" << YAML::Value << r.iterations;
  out << YAML::Key << "accepted_steps" << YAML::Value << r.accepted_steps;
  out << YAML::Key << "initial_cost" << YAML::Value; EmitNumber(out, r.initial_cost);
  out << YAML::Key << "final_cost" << YAML::Value; EmitNumber(out, r.final_cost);
  out << YAML::Key << "num_residuals" << YAML::Value << r.num_residuals;
  out << YAML::Key << "rms" << YAML::Value; EmitNumber(out, r.rms);
  out << YAML::Key << "sigma" << YAML::Value; EmitNumber(out, r.sigma);
  // The image-space figures whatever residual was solved (what validation uses).
  out << YAML::Key << "num_image_residuals" << YAML::Value << r.num_image_residuals;
  out << YAML::Key << "image_rms" << YAML::Value; EmitNumber(out, r.image_rms);
  out << YAML::Key << "image_sigma" << YAML::Value; EmitNumber(out, r.image_sigma);
  // Moving-arm samples: their moves, clusters of the covariance, and how much that widened the std.
  if (r.moves > 0) {
    out << YAML::Key << "moves" << YAML::Value << r.moves;
    out << YAML::Key << "move_widening" << YAML::Value; EmitNumber(out, r.move_widening);
  }
  // The rig in the config's own form (config/rig_yaml.h), read back by the
  // same function; `parameters` below holds every value exactly, with its std.
  out << YAML::Key << "rig" << YAML::Value;
  EmitRig(out, r.rig);
  EmitParameters(out, r, info.truth);
  EmitDiagnostics(out, r);
  EmitCovariance(out, r);
  if (info.validation && info.validation->ran) EmitValidation(out, *info.validation);
  out << YAML::Key << "cost_history" << YAML::Value << YAML::Flow << r.cost_history;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

bool WriteResult(const std::string& path, const solver::CalibrationResult& result,
                 const ResultInfo& info, std::string* error) {
  return WriteFileAtomically(path, ResultYaml(result, info), error);
}

bool LoadResultRig(const std::string& path, model::Rig* rig, InputError* error, std::string* name,
                   ResultExtras* extras) {
  if (!std::filesystem::exists(path)) {
    *error = {path, 0, 0, "no such result file; give the result.yaml that calibrate wrote."};
    return false;
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& ex) {
    *error = {path, ex.mark.line + 1, ex.mark.column + 1, "YAML syntax error: " + ex.msg + "."};
    return false;
  } catch (const YAML::Exception& ex) {
    *error = {path, 0, 0, std::string("cannot read the result: ") + ex.what()};
    return false;
  }
  return ParseReporting(path, "malformed result: ", error, [&] {
    if (!root.IsMap() || !root["autocal_result"]) Fail(root, "not an autocal result: the key autocal_result is missing.");
    const long long format = Integer(root["autocal_result"], "autocal_result", 0, 1000000);
    if (format != kResultFormat)
      Fail(root["autocal_result"], "this result is in format " + std::to_string(format) + "; this autocal reads format " +
                                       std::to_string(kResultFormat) +
                                       (format < kResultFormat ? ": run calibrate (or run) again on its samples to write it anew."
                                                               : ": use the autocal that wrote it."));
    if (name) *name = root["name"] ? String(root["name"], "name") : "autocal";
    if (!root["rig"]) Fail(root, "the result has no rig section.");
    const YAML::Node params = root["parameters"];
    if (!params || !params.IsMap()) Fail(root, "the result has no 'parameters' mapping.");
    *rig = ParseRig(root["rig"]);
    // A timed rig's clocks and the tip shifts are parameters like any other
    // (model/rig.h); the rig's form (a config's) leaves them to
    // solver.time_offset and solver.tip_shift.
    model::RigLayout layout = rig->layout;
    if (params[model::ClockParameterName(model::kLeftTimeOffset)]) layout.timed = true;
    if (params[model::TipShiftParameterNames()[0]]) layout.tip_shift = true;
    if (layout.timed != rig->layout.timed || layout.tip_shift != rig->layout.tip_shift)
      *rig = model::WithLayout(*rig, layout);
    // Every value exactly as solved, and each free flag, from `parameters`.
    for (int i = 0; i < rig->params.size(); ++i) {
      model::Parameter& p = rig->params[i];
      const YAML::Node entry = params[p.name];
      if (!entry || !entry.IsMap() || !entry["value"]) Fail(params, "the result lacks parameter " + p.name + "'s value.");
      p.value = Number(entry["value"], p.name);
      if (entry["free"]) p.free = Boolean(entry["free"], p.name + ".free");
    }
    for (const char* cam : {"left", "right"}) {
      const std::string problem = CameraValueProblem(*rig, cam);
      if (!problem.empty()) Fail(params, problem);
    }
    // A free flag the rig's own form refuses is refused here too, so that
    // what loads writes back: a redundant parameter, or a fixed-camera rig's
    // base frame.
    for (const std::string& n : model::ForbiddenFree(*rig))
      Fail(params[n], n + " cannot be free: it is redundant (docs/ARCHITECTURE.md §3); set its free: false.");
    for (const std::string& n : FreeGaugeParameters(*rig))
      Fail(params[n], n + " cannot be free: with fixed cameras it places the base frame, which moves with the "
                          "cameras' poses; set its free: false.");
    if (extras) {
      *extras = ResultExtras();
      extras->usable = root["usable"] && Boolean(root["usable"], "usable");
      if (root["image_sigma"] && !root["image_sigma"].IsNull()) extras->image_sigma = Number(root["image_sigma"], "image_sigma");
      const std::vector<int> free = rig->params.FreeIndices();
      const YAML::Node names = root["free_parameters"], cov = root["covariance"];
      if (names && cov && names.IsSequence() && cov.IsSequence() && names.size() == free.size() &&
          cov.size() == free.size()) {
        const int n = static_cast<int>(free.size());
        for (int a = 0; a < n; ++a)
          if (String(names[a], "free_parameters") != rig->params[free[a]].name)
            Fail(names[a], "free_parameters must list the free parameters in the rig's order.");
        extras->covariance.resize(n, n);
        for (int a = 0; a < n; ++a) {
          if (!cov[a].IsSequence() || static_cast<int>(cov[a].size()) != n)
            Fail(cov[a], "each covariance row holds one value per free parameter.");
          for (int b = 0; b < n; ++b) extras->covariance(a, b) = Number(cov[a][b], "covariance");
        }
      }
    }
  });
}

}  // namespace autocal::config
