#include "config/result.h"

#include <cmath>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "config/keys.h"
#include "model/camera_pose.h"

namespace autocal::config {

namespace {

void EmitNumber(YAML::Emitter& out, double v) {
  if (std::isfinite(v)) out << ShortestNumber(v);
  else out << YAML::Null;
}

}  // namespace

std::string ResultYaml(const solver::CalibrationResult& r, const ResultInfo& info) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "autocal_result" << YAML::Value << 1;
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
  out << YAML::Key << "conventions" << YAML::Value << YAML::BeginMap;
  for (size_t j = 0; j < r.rig.layout.arm.size(); ++j)
    out << YAML::Key << "arm." + std::to_string(j) << YAML::Value
        << model::ConventionNames()(r.rig.layout.arm[j]);
  for (int j = 0; j < 4; ++j)
    out << YAML::Key << "head." + std::to_string(j) << YAML::Value
        << model::ConventionNames()(r.rig.layout.head[j]);
  out << YAML::EndMap;
  // Cameras without axes (fixed by pose): the head's links hold their poses,
  // and the result names each as OpenCV extrinsics too.
  if (r.rig.layout.fixed_cameras) out << YAML::Key << "fixed_cameras" << YAML::Value << true;
  // The tip's ball (rig.tip_radius), which its predicted images depend on.
  if (r.rig.layout.tip_radius > 0) {
    out << YAML::Key << "tip_radius" << YAML::Value;
    EmitNumber(out, r.rig.layout.tip_radius);
  }
  // Markers besides the tip (rig.points), whose parameters are point.1.* …
  if (!r.rig.layout.points.empty()) out << YAML::Key << "points" << YAML::Value << YAML::Flow << r.rig.layout.points;
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginMap;
  for (const char* cam : {"left", "right"}) {
    const model::CameraLayout& cl = std::string(cam) == "left" ? r.rig.layout.left : r.rig.layout.right;
    out << YAML::Key << cam << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "dimensions" << YAML::Value << cl.dimensions;
    if (cl.width > 0) out << YAML::Key << "width" << YAML::Value << cl.width;
    if (cl.height > 0) out << YAML::Key << "height" << YAML::Value << cl.height;
    if (r.rig.layout.fixed_cameras) {
      Eigen::Vector3d rvec, tvec;
      model::ExtrinsicsOfBaseFromCamera(
          model::CameraPose(r.rig, cam, Eigen::VectorXd::Zero(r.rig.layout.NumReadings())), &rvec, &tvec);
      out << YAML::Key << "rvec" << YAML::Value << YAML::Flow << std::vector<double>{rvec.x(), rvec.y(), rvec.z()};
      out << YAML::Key << "tvec" << YAML::Value << YAML::Flow << std::vector<double>{tvec.x(), tvec.y(), tvec.z()};
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < r.rig.params.size(); ++i) {
    const model::Parameter& p = r.rig.params[i];
    out << YAML::Key << p.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "value" << YAML::Value;
    EmitNumber(out, p.value);
    out << YAML::Key << "std" << YAML::Value;
    EmitNumber(out, p.free && i < r.std_dev.size() ? r.std_dev[i] : NAN);
    out << YAML::Key << "free" << YAML::Value << p.free;
    if (info.truth) {
      out << YAML::Key << "truth" << YAML::Value;
      EmitNumber(out, info.truth->params[i].value);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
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
  // The free parameters' covariance (σ̂²(JᵀJ)⁻¹), in the order of free_parameters.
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
  if (info.validation && info.validation->ran) {
    const solver::ValidationResult& v = *info.validation;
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
  auto fail = [&](const YAML::Node& node, const std::string& msg) {
    const YAML::Mark m = node.Mark();
    *error = {path, m.line + 1, m.column + 1, msg};
    return false;
  };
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
  try {
    if (!root.IsMap() || !root["autocal_result"])
      return fail(root, "not an autocal result: the key autocal_result is missing.");
    if (!root["autocal_result"].IsScalar() || root["autocal_result"].Scalar() != "1")
      return fail(root["autocal_result"], "this autocal reads result format 1.");
    if (name) *name = root["name"] && root["name"].IsScalar() ? root["name"].Scalar() : "autocal";
    const YAML::Node conv = root["conventions"], cams = root["cameras"], params = root["parameters"];
    if (!conv || !conv.IsMap()) return fail(root, "the result has no 'conventions' mapping.");
    if (!params || !params.IsMap()) return fail(root, "the result has no 'parameters' mapping.");
    model::RigLayout layout;
    layout.arm.clear();
    for (int j = 0; j <= 65; ++j) {
      const YAML::Node c = conv["arm." + std::to_string(j)];
      if (!c) break;
      if (j == 65) return fail(c, "the result has more than 64 joints; autocal takes at most 64.");
      model::Convention cv;
      if (!model::ConventionNames().Parse(c.as<std::string>(), &cv))
        return fail(c, "unknown convention '" + c.as<std::string>() + "'; use dh or hayati.");
      layout.arm.push_back(cv);
    }
    if (layout.arm.size() < 2) return fail(conv, "the result's conventions need arm.0 and at least arm.1.");
    for (int j = 0; j < 4; ++j) {
      const YAML::Node c = conv["head." + std::to_string(j)];
      if (!c) return fail(conv, "the result's conventions lack head." + std::to_string(j) + ".");
      model::Convention cv;
      if (!model::ConventionNames().Parse(c.as<std::string>(), &cv))
        return fail(c, "unknown convention '" + c.as<std::string>() + "'; use dh or hayati.");
      layout.head[j] = cv;
    }
    if (cams && cams.IsMap()) {
      for (const char* cam : {"left", "right"}) {
        const YAML::Node c = cams[cam];
        if (!c) continue;
        model::CameraLayout& cl = std::string(cam) == "left" ? layout.left : layout.right;
        if (!c.IsMap()) return fail(c, std::string("cameras.") + cam + " must be a mapping {dimensions, width, height}.");
        if (c["dimensions"]) cl.dimensions = c["dimensions"].as<int>();
        if (c["width"]) cl.width = c["width"].as<int>();
        if (c["height"]) cl.height = c["height"].as<int>();
        if (cl.dimensions < 1 || cl.dimensions > 2 || cl.width < 0 || cl.width > 100000 || cl.height < 0 ||
            cl.height > 100000)
          return fail(c, std::string("cameras.") + cam + " has impossible dimensions (1 or 2) or size (0 to 100000 px).");
      }
    }
    layout.fixed_cameras = root["fixed_cameras"] && root["fixed_cameras"].as<bool>();
    if (root["tip_radius"]) {
      layout.tip_radius = root["tip_radius"].as<double>();
      if (!(layout.tip_radius >= 0 && layout.tip_radius < 1))
        return fail(root["tip_radius"], "tip_radius must be 0 or more and under 1.");
    }
    // A timed rig's clock offsets are parameters like any other (model/rig.h).
    layout.timed = static_cast<bool>(params["left.time_offset"]);
    if (root["points"]) {
      if (!root["points"].IsSequence() || root["points"].size() > 1000)
        return fail(root["points"], "points must be a list of marker names.");
      for (const auto& p : root["points"]) layout.points.push_back(p.as<std::string>());
    }
    if (layout.fixed_cameras) {
      for (int j = 0; j < 4; ++j)
        if (layout.head[j] != model::Convention::kDH)
          return fail(conv, "a result with fixed cameras has D-H head links; head." + std::to_string(j) + " is not.");
      layout.limits.assign(layout.NumReadings(), {-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited});
      layout.limits[layout.NumJoints()] = layout.limits[layout.NumJoints() + 1] = {0.0, 0.0};
    }
    *rig = model::Rig(layout);
    for (int i = 0; i < rig->params.size(); ++i) {
      model::Parameter& p = rig->params[i];
      const YAML::Node entry = params[p.name];
      // A result written before the clocks' drift rates (model/rig.h) has
      // none: they were 0 and fixed, as the table starts them.
      if (!entry && p.name.find(".time_drift") != std::string::npos) continue;
      if (!entry) return fail(params, "the result lacks parameter " + p.name + ".");
      const YAML::Node v = entry.IsMap() ? entry["value"] : entry;
      if (!v) return fail(entry, p.name + " has no value.");
      p.value = v.as<double>();
      if (!std::isfinite(p.value)) return fail(v, p.name + " must be a finite number.");
      if (entry.IsMap() && entry["free"]) p.free = entry["free"].as<bool>();
    }
    if (extras) {
      *extras = ResultExtras();
      extras->usable = root["usable"] && root["usable"].IsScalar() && root["usable"].Scalar() == "true";
      if (root["image_sigma"] && root["image_sigma"].IsScalar() && root["image_sigma"].Scalar() != "~" &&
          root["image_sigma"].Scalar() != "null")
        extras->image_sigma = root["image_sigma"].as<double>();
      const std::vector<int> free = rig->params.FreeIndices();
      const YAML::Node names = root["free_parameters"], cov = root["covariance"];
      if (names && cov && names.IsSequence() && cov.IsSequence() && names.size() == free.size() &&
          cov.size() == free.size()) {
        const int n = static_cast<int>(free.size());
        for (int a = 0; a < n; ++a)
          if (names[a].as<std::string>() != rig->params[free[a]].name)
            return fail(names[a], "free_parameters must list the free parameters in the rig's order.");
        extras->covariance.resize(n, n);
        for (int a = 0; a < n; ++a) {
          if (!cov[a].IsSequence() || static_cast<int>(cov[a].size()) != n)
            return fail(cov[a], "each covariance row holds one value per free parameter.");
          for (int b = 0; b < n; ++b) extras->covariance(a, b) = cov[a][b].as<double>();
        }
        if (!extras->covariance.allFinite()) return fail(cov, "the covariance must hold finite numbers.");
      }
    }
    for (const char* cam : {"left", "right"}) {
      const double f = rig->params[rig->params.CameraIndex(cam, model::kF)].value;
      const double aspect = rig->params[rig->params.CameraIndex(cam, model::kAspect)].value;
      if (!(f > 0) || !(aspect > 0))
        return fail(params, std::string(cam) + ".f and " + cam + ".aspect must be positive.");
    }
  } catch (const YAML::Exception& ex) {
    *error = {path, ex.mark.line + 1, ex.mark.column + 1, "malformed result: " + ex.msg + "."};
    return false;
  }
  return true;
}

}  // namespace autocal::config
