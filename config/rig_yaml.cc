#include "config/rig_yaml.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include "config/sections.h"
#include "model/camera_pose.h"

namespace autocal::config {

namespace {

model::Convention ParseConventionOf(const YAML::Node& link, const std::string& where) {
  if (!link.IsMap()) Fail(link, where + " must be a mapping such as {convention: dh, a: 0.4, free: [a]}.");
  if (!link["convention"]) return model::Convention::kDH;
  const std::string c = String(link["convention"], where + ".convention");
  model::Convention conv;
  if (!model::ConventionNames().Parse(c, &conv))
    Fail(link["convention"], "unknown convention '" + c + "' for " + where +
                                 DidYouMean(c, model::ConventionNames().List()) + "; use " +
                                 model::ConventionNames().Sentence() + ".");
  return conv;
}

// <prefix>.prior: {sigma: S} (every free parameter of the block, each in
// its own unit) or {sigma: {name: S, …}}, and optionally {mean: {name: M,
// …}} (default: the value given). Only free parameters take one.
template <class CheckName>
void ParsePrior(const YAML::Node& prior, const std::string& prefix, const CheckName& check_name, model::Rig* rig) {
  const std::string where = prefix + ".prior";
  if (!prior.IsMap() || !prior["sigma"])
    Fail(prior, where + " must be a mapping such as {sigma: 0.001} (every free parameter, in its own unit) or "
                        "{sigma: {s: 0.001, alpha: 0.002}}.");
  CheckKeys(prior, where, {"sigma", "mean"});
  auto set = [&](const YAML::Node& at, const std::string& name, double sigma) {
    model::Parameter& p = rig->params[rig->params.Find(prefix + "." + name)];
    if (!(sigma > 0) || !std::isfinite(sigma))
      Fail(at, where + ".sigma of " + name + " must be a positive number (the std about the nominal value).");
    if (!p.free)
      Fail(at, where + " gives " + p.name + " a prior, but it is fixed; add " + name + " to " + prefix +
                   ".free, or remove its prior.");
    p.prior_sigma = sigma;
    p.prior_mean = p.value;
  };
  const YAML::Node sigma = prior["sigma"];
  if (sigma.IsMap()) {
    for (const auto& kv : sigma) {
      const std::string name = String(kv.first, where + ".sigma");
      check_name(kv.first, name);
      set(kv.second, name, Number(kv.second, where + ".sigma." + name));
    }
  } else {
    const double all = Number(sigma, where + ".sigma");
    bool any = false;
    for (int i = 0; i < rig->params.size(); ++i)
      if (rig->params[i].name.rfind(prefix + ".", 0) == 0 && rig->params[i].free) {
        set(sigma, rig->params[i].name.substr(prefix.size() + 1), all);
        any = true;
      }
    if (!any) Fail(sigma, where + " has no free parameter to hold; list them in " + prefix + ".free.");
  }
  if (!prior["mean"]) return;
  if (!prior["mean"].IsMap()) Fail(prior["mean"], where + ".mean must be a mapping such as {s: 0.554}.");
  for (const auto& kv : prior["mean"]) {
    const std::string name = String(kv.first, where + ".mean");
    check_name(kv.first, name);
    model::Parameter& p = rig->params[rig->params.Find(prefix + "." + name)];
    if (!p.HasPrior()) Fail(kv.first, where + ".mean gives " + p.name + " a mean but no sigma.");
    p.prior_mean = Number(kv.second, where + ".mean." + name);
  }
}

// Fills values, free flags and priors of one link (or camera) from its mapping.
void ParseParameters(const YAML::Node& node, const std::string& prefix, const std::vector<std::string>& names,
                     const std::vector<std::string>& extra_keys, model::Rig* rig) {
  std::vector<std::string> allowed = names;
  allowed.push_back("free");
  allowed.push_back("prior");
  allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
  CheckKeys(node, prefix, allowed);
  for (const std::string& p : names)
    if (node[p]) rig->params[rig->params.Find(prefix + "." + p)].value = Number(node[p], prefix + "." + p);
  auto check_name = [&](const YAML::Node& item, const std::string& p) {
    if (std::find(names.begin(), names.end(), p) == names.end())
      Fail(item, "'" + p + "' is not a parameter of " + prefix + DidYouMean(p, names) + "; it has " + Join(names) + ".");
  };
  if (node["free"]) {
    const YAML::Node free = node["free"];
    if (!free.IsSequence()) Fail(free, prefix + ".free must be a list of parameter names, e.g. [theta_off, a].");
    for (const auto& item : free) {
      const std::string p = String(item, prefix + ".free");
      check_name(item, p);
      rig->params[rig->params.Find(prefix + "." + p)].free = true;
    }
  }
  if (node["prior"]) ParsePrior(node["prior"], prefix, check_name, rig);
}


// The head of a rig with fixed cameras: four D-H links with no values, no
// limits and no free parameters; the cameras' poses fill them (ParsePose).
YAML::Node FixedHeadNode() {
  YAML::Node head(YAML::NodeType::Sequence);
  for (int j = 0; j < 4; ++j) head.push_back(YAML::Node(YAML::NodeType::Map));
  return head;
}

Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& what) {
  const std::vector<double> v = NumberList(node, what);
  if (v.size() != 3) Fail(node, what + " must be three numbers [x, y, z].");
  return {v[0], v[1], v[2]};
}


// rig.cameras.<cam>.pose: sets the camera's six pose parameters, free unless
// the pose says free: false.
void ParsePose(const YAML::Node& pose, const std::string& cam, model::Rig* rig) {
  const std::string where = "rig.cameras." + cam + ".pose";
  model::SetCameraPose(PoseOf(pose, where), cam, rig);
  const bool free = pose["free"] ? Boolean(pose["free"], where + ".free") : true;
  for (const std::string& name : model::PoseParameterNames(cam)) rig->params[rig->params.Find(name)].free = free;
}

// One parameter block (a link or a camera): the values that differ from
// neutral, then the free list.
void EmitValues(YAML::Emitter& out, const model::Rig& rig, const std::string& prefix,
                const std::vector<std::string>& names, bool camera) {
  std::vector<std::string> free;
  std::vector<const model::Parameter*> priors;
  bool moved = false;  // a prior's mean is not the value (an estimate's rig)
  for (const std::string& n : names) {
    const model::Parameter& p = rig.params[rig.params.Find(prefix + "." + n)];
    const double neutral = camera && n == "aspect" ? 1.0 : 0.0;
    if (p.value != neutral) out << YAML::Key << n << YAML::Value << ShortestNumber(p.value);
    if (p.free) free.push_back(n);
    if (p.free && p.HasPrior()) priors.push_back(&p), moved = moved || p.prior_mean != p.value;
  }
  out << YAML::Key << "free" << YAML::Value << YAML::Flow << free;
  if (priors.empty()) return;
  const size_t skip = prefix.size() + 1;
  out << YAML::Key << "prior" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "sigma" << YAML::Value
      << YAML::BeginMap;
  for (const model::Parameter* p : priors)
    out << YAML::Key << p->name.substr(skip) << YAML::Value << ShortestNumber(p->prior_sigma);
  out << YAML::EndMap;
  if (moved) {
    out << YAML::Key << "mean" << YAML::Value << YAML::BeginMap;
    for (const model::Parameter* p : priors)
      out << YAML::Key << p->name.substr(skip) << YAML::Value << ShortestNumber(p->prior_mean);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

// One link as a flow mapping: convention, values, limits (when finite), its
// joint's name (when it has one), free.
void EmitLink(YAML::Emitter& out, const model::Rig& rig, const std::string& chain, int j, model::Convention c,
              const std::pair<double, double>& lim, const std::string& joint = "") {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "convention" << YAML::Value << model::ConventionNames()(c);
  EmitValues(out, rig, chain + "." + std::to_string(j), model::LinkParameterNames(c), false);
  if (std::isfinite(lim.first) && std::isfinite(lim.second))
    out << YAML::Key << "limits" << YAML::Value << YAML::Flow << YAML::BeginSeq << ShortestNumber(lim.first)
        << ShortestNumber(lim.second) << YAML::EndSeq;
  if (!joint.empty()) out << YAML::Key << "joint" << YAML::Value << joint;
  out << YAML::EndMap;
}

// A fixed camera's pose as OpenCV extrinsics (the form `export` writes too).
void EmitPose(YAML::Emitter& out, const model::Rig& rig, const std::string& cam) {
  Eigen::Vector3d rvec, tvec;
  model::ExtrinsicsOfBaseFromCamera(model::CameraPose(rig, cam, Eigen::VectorXd::Zero(rig.layout.NumReadings())),
                                    &rvec, &tvec);
  bool free = true;
  for (const std::string& name : model::PoseParameterNames(cam)) free = free && rig.params[rig.params.Find(name)].free;
  auto list = [&](const Eigen::Vector3d& v) {
    out << YAML::Flow << YAML::BeginSeq << ShortestNumber(v.x()) << ShortestNumber(v.y()) << ShortestNumber(v.z())
        << YAML::EndSeq;
  };
  out << YAML::Key << "pose" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "rvec" << YAML::Value;
  list(rvec);
  out << YAML::Key << "tvec" << YAML::Value;
  list(tvec);
  out << YAML::Key << "free" << YAML::Value << free << YAML::EndMap;
}

}  // namespace

// A camera pose: OpenCV extrinsics or position + look_at (+ up), and `free`.
Eigen::Isometry3d PoseOf(const YAML::Node& pose, const std::string& where) {
  if (!pose.IsMap())
    Fail(pose, where + " must be a mapping: {rvec: [...], tvec: [...]} or {position: [...], look_at: [...]}.");
  CheckKeys(pose, where, {"rvec", "tvec", "position", "look_at", "up", "free"});
  const bool extrinsics = pose["rvec"] || pose["tvec"];
  const bool looking = pose["position"] || pose["look_at"] || pose["up"];
  if (extrinsics == looking)
    Fail(pose, where + " is either OpenCV extrinsics {rvec, tvec} (base in camera, as cv::solvePnP gives them) or "
                       "{position, look_at, up} in base coordinates, not both.");
  Eigen::Isometry3d base_from_camera;
  if (extrinsics) {
    for (const char* key : {"rvec", "tvec"})
      if (!pose[key]) Fail(pose, where + " needs both rvec and tvec.");
    base_from_camera = model::BaseFromCameraOfExtrinsics(Vector3(pose["rvec"], where + ".rvec"),
                                                         Vector3(pose["tvec"], where + ".tvec"));
  } else {
    for (const char* key : {"position", "look_at"})
      if (!pose[key]) Fail(pose, where + " needs position and look_at (up is optional: the base's +z).");
    const Eigen::Vector3d up = pose["up"] ? Vector3(pose["up"], where + ".up") : Eigen::Vector3d::UnitZ();
    if (!model::BaseFromCameraLookingAt(Vector3(pose["position"], where + ".position"),
                                        Vector3(pose["look_at"], where + ".look_at"), up, &base_from_camera))
      Fail(pose, where + ": the camera looks at its own position or straight along up; move look_at or give "
                         "another up.");
  }
  if (model::PoseConditioning(base_from_camera) < 1e-3)
    Fail(pose, where + ": the camera looks straight along the base's z axis, where its six pose parameters are "
                       "singular (Euler ZXZ, docs/CONFIG.md); tilt it by a degree or more, or give the base frame "
                       "another z.");
  return base_from_camera;
}

std::vector<std::string> FreeGaugeParameters(const model::Rig& rig) {
  std::vector<std::string> gauge;
  if (!rig.layout.fixed_cameras) return gauge;
  const std::string first = rig.layout.ArmPrefix(0) + ".";
  for (const model::Parameter& p : rig.params.all())
    if (p.free && (p.name.rfind(first + "0.", 0) == 0 || p.name == first + "1.theta_off" || p.name == first + "1.s"))
      gauge.push_back(p.name);
  return gauge;
}

// The camera values a rig cannot work with, as one sentence (empty when fine).
std::string CameraValueProblem(const model::Rig& rig, const std::string& cam) {
  const double f = rig.params[rig.params.CameraIndex(cam, model::kF)].value;
  const double aspect = rig.params[rig.params.CameraIndex(cam, model::kAspect)].value;
  if (!(f > 0)) return cam + ".f must be a positive focal length (pixels, or the image unit of a one-dimensional camera).";
  if (!(aspect > 0)) return cam + ".aspect must be positive (f_y / f_x, usually 1).";
  return "";
}

namespace {

// The cameras' mapping: both present, each with a pose exactly when the rig
// has no head.
void CheckCameras(const YAML::Node& cams, bool fixed) {
  CheckKeys(cams, "rig.cameras", {"left", "right"});
  for (const char* cam : {"left", "right"})
    if (!cams[cam]) Fail(cams, std::string("rig.cameras needs '") + cam + "'.");
  for (const char* cam : {"left", "right"}) {
    if (fixed && cams[cam].IsMap() && !cams[cam]["pose"])
      Fail(cams[cam], std::string("rig.cameras.") + cam +
                          " needs a pose: the rig has no head, so its cameras are fixed (eye-to-hand) and each is "
                          "given as pose: {rvec: […], tvec: […]} (OpenCV extrinsics, base in camera) or pose: "
                          "{position: […], look_at: […]} in base coordinates; or give rig.head for cameras on axes.");
    if (!fixed && cams[cam].IsMap() && cams[cam]["pose"])
      Fail(cams[cam]["pose"], std::string("rig.cameras.") + cam +
                                  ".pose is for cameras without axes; this rig has rig.head, whose links place the "
                                  "cameras. Remove rig.head for fixed cameras, or remove the pose.");
  }
}

// rig.points: markers besides the tip, each its own last link; their names.
std::vector<std::string> ParsePointNames(const YAML::Node& points) {
  std::vector<std::string> names;
  if (!points) return names;
  if (!points.IsSequence())
    Fail(points,
         "rig.points must be a list such as [{name: led1, theta_off: 2.1, s: 0.03, a: 0.08, free: [theta_off, "
         "s, a]}].");
  for (size_t k = 0; k < points.size(); ++k) {
    const YAML::Node p = points[k];
    if (!p.IsMap() || !p["name"])
      Fail(p, "each of rig.points needs a name (the samples' point column names it): {name: led1, a: 0.08, …}.");
    const std::string name = String(p["name"], "rig.points[].name");
    const bool word = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (!word || name == "tip" || std::isdigit(static_cast<unsigned char>(name[0])) ||
        std::find(names.begin(), names.end(), name) != names.end())
      Fail(p["name"], "point name '" + name +
                          "' must be a new word (letters, digits, _ or -, not starting with a "
                          "digit), and not 'tip', which is arm.N's origin.");
    names.push_back(name);
  }
  return names;
}

// A jointed link's limits, [low, high] (rad); ±∞ without them.
std::pair<double, double> LinkLimits(const YAML::Node& link, const std::string& where, bool jointed) {
  const std::pair<double, double> none{-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited};
  if (!link["limits"]) return none;
  if (!jointed) Fail(link["limits"], where + " has no joint reading, so it has no limits.");
  const std::vector<double> v = NumberList(link["limits"], where + ".limits");
  if (v.size() != 2 || !(v[0] <= v[1]) || v[1] - v[0] > 100)
    Fail(link["limits"], where + ".limits must be [low, high] with low ≤ high (rad), at most 100 rad apart.");
  return {v[0], v[1]};
}

// A jointed link's robot name for its joint (`joint: NAME`), "" without one.
std::string LinkJointName(const YAML::Node& link, const std::string& where, bool jointed) {
  if (!link["joint"]) return "";
  if (!jointed) Fail(link["joint"], where + " has no joint reading, so it names no joint.");
  const std::string name = String(link["joint"], where + ".joint");
  if (name.empty()) Fail(link["joint"], where + ".joint is empty; give the joint's name or leave the key out.");
  return name;
}

// Reading limits and joint names: on each jointed link (each arm's 1…N,
// head.1 = cam_right, head.2 = cam_left); the first arm's and the cameras' in
// layout.limits and joint_names, the others' with their arm; fixed cameras'
// readings are 0.
void ParseLimits(const std::vector<std::pair<std::string, YAML::Node>>& arms, const YAML::Node& head, bool fixed,
                 model::RigLayout* layout) {
  const int nj = layout->NumJoints();
  layout->limits.assign(nj + 2, {-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited});
  layout->joint_names.assign(nj + 2, "");
  for (int a = 0; a < static_cast<int>(arms.size()); ++a) {
    const YAML::Node& arm = arms[a].second;
    for (size_t j = 0; j < arm.size(); ++j) {
      const std::string where = layout->ArmPrefix(a) + "." + std::to_string(j);
      const auto limits = LinkLimits(arm[j], where, j > 0);
      const std::string name = LinkJointName(arm[j], where, j > 0);
      if (j == 0) continue;
      if (a == 0) layout->limits[j - 1] = limits, layout->joint_names[j - 1] = name;
      else layout->more_arms[a - 1].limits.push_back(limits), layout->more_arms[a - 1].joint_names.push_back(name);
    }
  }
  for (int j = 0; j < 4; ++j) {
    const std::string where = "head." + std::to_string(j);
    const auto limits = LinkLimits(head[j], where, j == 1 || j == 2);
    const std::string name = LinkJointName(head[j], where, j == 1 || j == 2);
    if (j == 1 || j == 2) layout->limits[j == 1 ? nj : nj + 1] = limits, layout->joint_names[j == 1 ? nj : nj + 1] = name;
  }
  if (fixed) layout->limits[nj] = layout->limits[nj + 1] = {0.0, 0.0};  // no camera axes: the readings are 0
}

// With fixed cameras the base frame is the arm's: what places it moves with
// the cameras' poses, so it may not be free.
void CheckFixedGauge(const YAML::Node& arm, const model::Rig& rig) {
  const std::vector<std::string> gauge = FreeGaugeParameters(rig);
  if (!gauge.empty())
    Fail(arm, "with fixed cameras the base frame is the " + std::string(rig.layout.NumArms() > 1 ? "first " : "") +
                  "arm's base, so " + Join(gauge) +
                  " cannot be told from a move of both cameras; fix them (remove them from free), as `autocal "
                  "import urdf` does.");
}

// Redundant parameters (docs/ARCHITECTURE.md §3) may not be freed.
void CheckRedundant(const model::Rig& rig, const YAML::Node& cams, const YAML::Node& head, const YAML::Node& points) {
  for (const std::string& name : model::ForbiddenFree(rig)) {
    const std::string prefix = name.substr(0, name.rfind('.'));
    if (prefix.rfind("point.", 0) == 0)
      Fail(points[std::stoi(prefix.substr(6)) - 1]["free"],
           name + " is redundant (a point is the origin of its link; its alpha turns nothing); remove it from free.");
    if (prefix == "head.1") Fail(cams["right"], name + " is fixed 0 for fixed cameras (their pose has six parameters).");
    const YAML::Node where = prefix == "head.3" ? head[3] : cams[prefix];
    Fail(where["free"], name + " is redundant (" +
                            (prefix == "head.3" ? std::string("ã3 and α̃3 are fixed 0 by the head's convention")
                                                : std::string("a one-dimensional camera measures no v")) +
                            "); remove it from the free list.");
  }
}

}  // namespace

// rig.arm (one arm, name "") or rig.arms ({name: links, …}, in the order
// written): each arm's name and links, checked.
std::vector<std::pair<std::string, YAML::Node>> ParseArms(const YAML::Node& rig_node) {
  if (rig_node["arm"] && rig_node["arms"])
    Fail(rig_node["arms"], "rig has both arm and arms: give one arm as rig.arm: [links], or several as rig.arms: "
                           "{left: [links], right: [links]}.");
  if (!rig_node["arm"] && !rig_node["arms"])
    Fail(rig_node, "rig needs 'arm' (a list of links) or 'arms' (several arms: {name: [links], …}).");
  std::vector<std::pair<std::string, YAML::Node>> arms;
  if (rig_node["arm"]) {
    arms.emplace_back("", rig_node["arm"]);
  } else {
    const YAML::Node node = rig_node["arms"];
    if (!node.IsMap() || node.size() == 0)
      Fail(node, "rig.arms must be a mapping of arm names to their links, such as {left: [{…}, …], right: [{…}, …]}.");
    for (const auto& kv : node) {
      const std::string name = String(kv.first, "rig.arms");
      const bool word = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                        std::all_of(name.begin(), name.end(), [](char c) {
                          return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
                        });
      if (!word) Fail(kv.first, "arm name '" + name + "' must be a word (letters, digits, _ or -, not starting with a digit).");
      for (const auto& [other, unused] : arms)
        if (other == name) Fail(kv.first, "rig.arms names '" + name + "' twice.");
      arms.emplace_back(name, kv.second);
    }
  }
  for (const auto& [name, arm] : arms) {
    const std::string where = name.empty() ? "rig.arm" : "rig.arms." + name;
    if (!arm.IsSequence() || arm.size() < 2)
      Fail(arm, where + " must be a list of at least two links: A0 (the base link, no joint) and one per joint.");
    if (arm.size() > 65)
      Fail(arm, where + " has " + std::to_string(arm.size()) + " links; autocal takes at most 64 joints.");
  }
  return arms;
}

// Per point, the arm it is on (its `arm:`, by name; the first without).
std::vector<int> ParsePointArms(const YAML::Node& points, const model::RigLayout& layout) {
  std::vector<int> arms;
  if (!points) return arms;
  for (size_t k = 0; k < points.size(); ++k) {
    const YAML::Node a = points[k]["arm"];
    if (!a) {
      arms.push_back(0);
      continue;
    }
    const std::string name = String(a, "rig.points[].arm");
    const int found = layout.NumArms() > 1 ? layout.FindArm(name) : -1;
    if (found < 0) {
      std::vector<std::string> names;
      for (int i = 0; i < layout.NumArms(); ++i) names.push_back(layout.ArmName(i));
      Fail(a, layout.NumArms() > 1 ? "'" + name + "' is not an arm of this rig" + DidYouMean(name, names) + "; it has " +
                                         Join(names) + " (rig.arms)."
                                   : std::string("a point's arm names one of rig.arms; this rig has one arm (rig.arm), "
                                                 "so remove it."));
    }
    arms.push_back(found);
  }
  return arms;
}

model::Rig ParseRig(const YAML::Node& rig_node) {
  CheckKeys(rig_node, "rig", {"arm", "arms", "head", "cameras", "points", "tip_radius"});
  const std::vector<std::pair<std::string, YAML::Node>> arms = ParseArms(rig_node);
  if (!rig_node["cameras"]) Fail(rig_node, "rig needs 'cameras'.");
  const YAML::Node arm = arms[0].second, cams = rig_node["cameras"];
  // Without rig.head the cameras are fixed and given by their poses.
  const bool fixed = !rig_node["head"];
  const YAML::Node head = fixed ? FixedHeadNode() : rig_node["head"];
  if (!head.IsSequence() || head.size() != 4)
    Fail(head, "rig.head must be a list of exactly four links, head.0 … head.3 (paper eqs. 5–6).");
  CheckCameras(cams, fixed);

  model::RigLayout layout;
  layout.fixed_cameras = fixed;
  if (rig_node["tip_radius"]) {
    layout.tip_radius = Number(rig_node["tip_radius"], "rig.tip_radius");
    if (!(layout.tip_radius >= 0 && layout.tip_radius < 1))
      Fail(rig_node["tip_radius"], "rig.tip_radius is the tip ball's radius in the rig's length unit, 0 (a point) "
                                   "or more and under 1, such as 0.008.");
  }
  layout.points = ParsePointNames(rig_node["points"]);
  const YAML::Node points = rig_node["points"];
  layout.arm_name = arms[0].first;
  for (size_t a = 1; a < arms.size(); ++a) layout.more_arms.push_back({arms[a].first, {}, {}, {}});
  for (size_t a = 0; a < arms.size(); ++a) {
    std::vector<model::Convention>& links = a == 0 ? layout.arm : layout.more_arms[a - 1].links;
    const std::string prefix = layout.ArmPrefix(static_cast<int>(a)) + ".";
    for (size_t j = 0; j < arms[a].second.size(); ++j)
      links.push_back(ParseConventionOf(arms[a].second[j], prefix + std::to_string(j)));
  }
  layout.point_arm = ParsePointArms(points, layout);
  for (size_t j = 0; j < 4; ++j) layout.head[j] = ParseConventionOf(head[j], "head." + std::to_string(j));
  for (const std::string cam : {"left", "right"}) {
    const YAML::Node c = cams[cam];
    if (!c.IsMap()) Fail(c, "rig.cameras." + cam + " must be a mapping such as {dimensions: 2, f: 600, free: [f]}.");
    model::CameraLayout& cl = cam == "left" ? layout.left : layout.right;
    if (c["dimensions"]) cl.dimensions = static_cast<int>(Integer(c["dimensions"], cam + ".dimensions", 1, 2));
    if (c["width"]) cl.width = static_cast<int>(Integer(c["width"], cam + ".width (pixels)", 1, 100000));
    if (c["height"]) cl.height = static_cast<int>(Integer(c["height"], cam + ".height (pixels)", 1, 100000));
    if (c["model"]) {
      const std::string name = String(c["model"], cam + ".model");
      if (!model::CameraModelNames().Parse(name, &cl.model))
        Fail(c["model"], "unknown camera model '" + name + "' for rig.cameras." + cam +
                             DidYouMean(name, model::CameraModelNames().List()) + "; use " +
                             model::CameraModelNames().Sentence() + " (docs/CONFIG.md, \"Camera models\").");
    }
    if (c["image_circle"]) {
      cl.image_circle = Number(c["image_circle"], cam + ".image_circle");
      if (!(cl.image_circle >= 0 && cl.image_circle < 100000))
        Fail(c["image_circle"], "rig.cameras." + cam + ".image_circle is the radius in pixels of the disc a fisheye "
                                "lens images, about the image's centre (0: the lens fills the image).");
    }
    if (cl.model != model::CameraModel::kPinholeOpenCv && cl.dimensions != 2)
      Fail(c, "rig.cameras." + cam + ": a one-dimensional camera is a pinhole; the model " +
                  model::CameraModelNames()(cl.model) + " needs dimensions: 2.");
  }

  ParseLimits(arms, head, fixed, &layout);

  model::Rig rig(layout);
  for (int a = 0; a < layout.NumArms(); ++a)
    for (size_t j = 0; j < arms[a].second.size(); ++j)
      ParseParameters(arms[a].second[j], layout.ArmPrefix(a) + "." + std::to_string(j),
                      model::LinkParameterNames(layout.ArmLinks(a)[j]), {"convention", "limits", "joint"}, &rig);
  for (size_t j = 0; j < 4; ++j)
    ParseParameters(head[j], "head." + std::to_string(j), model::LinkParameterNames(layout.head[j]),
                    {"convention", "limits", "joint"}, &rig);
  for (const char* cam : {"left", "right"})
    ParseParameters(cams[cam], cam, model::CameraParameterNames(layout.CameraOf(cam).model),
                    {"dimensions", "width", "height", "pose", "model", "image_circle"}, &rig);
  for (size_t k = 0; k < layout.points.size(); ++k)
    ParseParameters(points[k], "point." + std::to_string(k + 1), model::LinkParameterNames(model::Convention::kDH),
                    {"name", "arm"}, &rig);
  if (fixed) {
    for (const char* cam : {"left", "right"}) ParsePose(cams[cam]["pose"], cam, &rig);
    CheckFixedGauge(arm, rig);
  }

  CheckRedundant(rig, cams, head, points);
  for (const char* cam : {"left", "right"}) {
    const std::string problem = CameraValueProblem(rig, cam);
    if (!problem.empty()) Fail(cams[cam], problem);
  }
  return rig;
}

void EmitRig(YAML::Emitter& out, const model::Rig& rig) {
  const int nj = rig.layout.NumJoints();
  const std::pair<double, double> none{-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited};
  auto link = [&](const std::string& chain, int j, model::Convention c, int reading) {
    EmitLink(out, rig, chain, j, c, reading >= 0 ? rig.layout.Limit(reading) : none, rig.layout.JointName(reading));
  };
  // An arm's links, with its joints' limits.
  auto arm = [&](int a) {
    out << YAML::BeginSeq;
    for (int j = 0; j <= rig.layout.ArmJoints(a); ++j)
      EmitLink(out, rig, rig.layout.ArmPrefix(a), j, rig.layout.ArmLinks(a)[j], j > 0 ? rig.layout.ArmLimit(a, j - 1) : none,
               rig.layout.ArmJointName(a, j - 1));
    out << YAML::EndSeq;
  };
  auto values = [&](const std::string& prefix, const std::vector<std::string>& names, bool camera) {
    EmitValues(out, rig, prefix, names, camera);
  };
  out << YAML::BeginMap;
  if (rig.layout.NumArms() == 1 && rig.layout.arm_name.empty()) {
    out << YAML::Key << "arm" << YAML::Value;
    arm(0);
  } else {
    out << YAML::Key << "arms" << YAML::Value << YAML::BeginMap;
    for (int a = 0; a < rig.layout.NumArms(); ++a) {
      out << YAML::Key << rig.layout.ArmName(a) << YAML::Value;
      arm(a);
    }
    out << YAML::EndMap;
  }
  if (!rig.layout.fixed_cameras) {
    out << YAML::Key << "head" << YAML::Value << YAML::BeginSeq;
    for (int j = 0; j < 4; ++j) link("head", j, rig.layout.head[j], j == 1 ? nj : j == 2 ? nj + 1 : -1);
    out << YAML::EndSeq;
  }
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginMap;
  for (const std::string cam : {"left", "right"}) {
    const model::CameraLayout& cl = cam == "left" ? rig.layout.left : rig.layout.right;
    out << YAML::Key << cam << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "dimensions" << YAML::Value << cl.dimensions;
    if (cl.width > 0) out << YAML::Key << "width" << YAML::Value << cl.width;
    if (cl.height > 0) out << YAML::Key << "height" << YAML::Value << cl.height;
    if (cl.model != model::CameraModel::kPinholeOpenCv)
      out << YAML::Key << "model" << YAML::Value << model::CameraModelNames()(cl.model);
    if (cl.image_circle > 0) out << YAML::Key << "image_circle" << YAML::Value << ShortestNumber(cl.image_circle);
    values(cam, model::CameraParameterNames(cl.model), true);
    if (rig.layout.fixed_cameras) EmitPose(out, rig, cam);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (rig.layout.tip_radius > 0) out << YAML::Key << "tip_radius" << YAML::Value << ShortestNumber(rig.layout.tip_radius);
  if (!rig.layout.points.empty()) {
    out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
    for (size_t k = 0; k < rig.layout.points.size(); ++k) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << rig.layout.points[k];
      if (rig.layout.NumArms() > 1)
        out << YAML::Key << "arm" << YAML::Value << rig.layout.ArmName(rig.layout.TargetArm(static_cast<int>(k) + 1));
      EmitValues(out, rig, "point." + std::to_string(k + 1), model::LinkParameterNames(model::Convention::kDH), false);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

std::string ArmSectionYaml(const model::Rig& rig, const std::vector<std::string>& link_comments,
                           const std::string& comment) {
  YAML::Emitter out;
  if (!comment.empty()) out << YAML::Comment(comment) << YAML::Newline;
  out << YAML::BeginMap << YAML::Key << "rig" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "arm" << YAML::Value << YAML::BeginSeq;
  for (size_t j = 0; j < rig.layout.arm.size(); ++j) {
    EmitLink(out, rig, "arm", static_cast<int>(j), rig.layout.arm[j],
             j > 0 ? rig.layout.Limit(static_cast<int>(j) - 1)
                   : std::pair<double, double>{-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited},
             rig.layout.JointName(static_cast<int>(j) - 1));
    if (j < link_comments.size() && !link_comments[j].empty())
      out << YAML::Comment("arm." + std::to_string(j) + ": " + link_comments[j]);
  }
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace autocal::config
