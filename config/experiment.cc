#include "config/experiment.h"

#include <cmath>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace autocal::config {

std::vector<std::string> ReadingNames(const model::RigLayout& layout) {
  std::vector<std::string> names;
  for (int j = 1; j <= layout.NumJoints(); ++j) names.push_back("joint_" + std::to_string(j));
  names.push_back("cam_right");
  names.push_back("cam_left");
  return names;
}

namespace {

struct ParseFailure {
  YAML::Mark mark;
  std::string message;
};

[[noreturn]] void Fail(const YAML::Node& node, const std::string& message) {
  throw ParseFailure{node.Mark(), message};
}

std::string Join(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : ", ") + w;
  return s;
}

// Every key of `map` must be one of `allowed`.
void CheckKeys(const YAML::Node& map, const std::string& where,
               const std::vector<std::string>& allowed) {
  if (!map.IsMap()) Fail(map, where + " must be a mapping of keys to values.");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == key;
    if (!ok)
      Fail(kv.first, "unknown key '" + key + "' in " + where + DidYouMean(key, allowed) +
                         "; allowed keys are " + Join(allowed) + ".");
  }
}

// A number, or a string such as "pi/2", "-pi/4", "2*pi/3" for angles.
double Number(const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) Fail(node, what + " must be a number.");
  const std::string text = node.Scalar();
  static const std::regex pi_expr(R"(^\s*([+-]?)\s*(?:([0-9]*\.?[0-9]+)\s*\*\s*)?pi\s*(?:/\s*([0-9]*\.?[0-9]+))?\s*$)");
  std::smatch m;
  if (std::regex_match(text, m, pi_expr)) {
    double v = M_PI;
    if (m[2].matched) v *= std::stod(m[2].str());
    if (m[3].matched) v /= std::stod(m[3].str());
    return m[1].str() == "-" ? -v : v;
  }
  double v = 0;
  try {
    size_t used = 0;
    v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    Fail(node, what + " must be a number (or an angle like pi/2), not '" + text + "'.");
  }
  if (!std::isfinite(v)) Fail(node, what + " must be finite, not '" + text + "'.");
  return v;
}

int Integer(const YAML::Node& node, const std::string& what, int lo, int hi) {
  const double v = Number(node, what);
  if (v != std::floor(v) || v < lo || v > hi)
    Fail(node, what + " must be a whole number from " + std::to_string(lo) + " to " +
                   std::to_string(hi) + ".");
  return static_cast<int>(v);
}

std::string String(const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) Fail(node, what + " must be a plain string.");
  return node.Scalar();
}

bool Boolean(const YAML::Node& node, const std::string& what) {
  const std::string b = String(node, what);
  if (b != "true" && b != "false") Fail(node, what + " must be true or false, not '" + b + "'.");
  return b == "true";
}

std::vector<double> NumberList(const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence()) Fail(node, what + " must be a list of numbers, e.g. [0, 0.1, 0.2].");
  std::vector<double> out;
  for (const auto& item : node) out.push_back(Number(item, what));
  if (out.empty()) Fail(node, what + " must not be empty.");
  return out;
}

// The optional keys of one mapping, each read into its option when present;
// messages name the key as `prefix.key`.
struct OptionalKeys {
  const YAML::Node& map;
  std::string prefix;
  void Num(const char* key, double* v) const {
    if (map[key]) *v = Number(map[key], prefix + "." + key);
  }
  void Int(const char* key, int* v, int lo, int hi) const {
    if (map[key]) *v = Integer(map[key], prefix + "." + key, lo, hi);
  }
  void Flag(const char* key, bool* v) const {
    if (map[key]) *v = Boolean(map[key], prefix + "." + key);
  }
};

struct LinkSpec {
  model::Convention convention = model::Convention::kDH;
  YAML::Node node;
};

LinkSpec ParseConventionOf(const YAML::Node& link, const std::string& where) {
  if (!link.IsMap())
    Fail(link, where + " must be a mapping such as {convention: dh, a: 0.4, free: [a]}.");
  LinkSpec spec;
  spec.node = link;
  if (link["convention"]) {
    const std::string c = String(link["convention"], where + ".convention");
    auto conv = model::ParseConvention(c);
    if (!conv)
      Fail(link["convention"], "unknown convention '" + c + "' for " + where +
                                   DidYouMean(c, {"dh", "hayati"}) + "; use dh or hayati.");
    spec.convention = *conv;
  }
  return spec;
}

// Fills values and free flags of one link (or camera) from its mapping.
void ParseParameters(const YAML::Node& node, const std::string& prefix,
                     const std::vector<std::string>& names, std::vector<std::string> extra_keys,
                     model::Rig* rig) {
  std::vector<std::string> allowed = names;
  allowed.push_back("free");
  allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
  CheckKeys(node, prefix, allowed);
  for (const std::string& p : names) {
    if (!node[p]) continue;
    const int i = rig->params.Find(prefix + "." + p);
    rig->params[i].value = Number(node[p], prefix + "." + p);
  }
  if (node["free"]) {
    const YAML::Node free = node["free"];
    if (!free.IsSequence())
      Fail(free, prefix + ".free must be a list of parameter names, e.g. [theta_off, a].");
    for (const auto& item : free) {
      const std::string p = String(item, prefix + ".free");
      bool known = false;
      for (const auto& n : names) known = known || n == p;
      if (!known)
        Fail(item, "'" + p + "' is not a parameter of " + prefix + DidYouMean(p, names) +
                       "; it has " + Join(names) + ".");
      rig->params[rig->params.Find(prefix + "." + p)].free = true;
    }
  }
}

model::Rig ParseRig(const YAML::Node& rig_node) {
  CheckKeys(rig_node, "rig", {"arm", "head", "cameras"});
  for (const char* key : {"arm", "head", "cameras"})
    if (!rig_node[key]) Fail(rig_node, std::string("rig needs '") + key + "'.");
  const YAML::Node arm = rig_node["arm"], head = rig_node["head"], cams = rig_node["cameras"];
  if (!arm.IsSequence() || arm.size() < 2)
    Fail(arm, "rig.arm must be a list of at least two links: A0 (the base link, no joint) and one per joint.");
  if (!head.IsSequence() || head.size() != 4)
    Fail(head, "rig.head must be a list of exactly four links, head.0 … head.3 (paper eqs. 5–6).");
  CheckKeys(cams, "rig.cameras", {"left", "right"});
  for (const char* cam : {"left", "right"})
    if (!cams[cam]) Fail(cams, std::string("rig.cameras needs '") + cam + "'.");

  model::RigLayout layout;
  std::vector<LinkSpec> arm_specs, head_specs;
  for (size_t j = 0; j < arm.size(); ++j) {
    arm_specs.push_back(ParseConventionOf(arm[j], "arm." + std::to_string(j)));
    layout.arm.push_back(arm_specs.back().convention);
  }
  for (size_t j = 0; j < 4; ++j) {
    head_specs.push_back(ParseConventionOf(head[j], "head." + std::to_string(j)));
    layout.head[j] = head_specs.back().convention;
  }
  for (const char* cam : {"left", "right"}) {
    const YAML::Node c = cams[cam];
    if (!c.IsMap()) Fail(c, std::string("rig.cameras.") + cam + " must be a mapping such as {dimensions: 2, f: 600, free: [f]}.");
    model::CameraLayout& cl = std::string(cam) == "left" ? layout.left : layout.right;
    if (c["dimensions"]) cl.dimensions = Integer(c["dimensions"], std::string(cam) + ".dimensions", 1, 2);
    if (c["width"]) cl.width = Integer(c["width"], std::string(cam) + ".width (pixels)", 1, 100000);
    if (c["height"]) cl.height = Integer(c["height"], std::string(cam) + ".height (pixels)", 1, 100000);
  }

  model::Rig rig(layout);
  for (size_t j = 0; j < arm.size(); ++j)
    ParseParameters(arm[j], "arm." + std::to_string(j),
                    model::LinkParameterNames(layout.arm[j]), {"convention"}, &rig);
  for (size_t j = 0; j < 4; ++j)
    ParseParameters(head[j], "head." + std::to_string(j),
                    model::LinkParameterNames(layout.head[j]), {"convention"}, &rig);
  for (const char* cam : {"left", "right"})
    ParseParameters(cams[cam], cam, model::CameraParameterNames(), {"dimensions", "width", "height"}, &rig);

  // Redundant parameters (DESIGN.md §3) may not be freed.
  for (const std::string& name : model::ForbiddenFree(rig)) {
    const std::string prefix = name.substr(0, name.rfind('.'));
    YAML::Node where = prefix.rfind("head.", 0) == 0 ? head[std::stoi(prefix.substr(5))]
                                                      : cams[prefix];
    Fail(where["free"], name + " is redundant (" +
                            (prefix == "head.3" ? std::string("ã3 and α̃3 are fixed 0 by the head's convention")
                                                : std::string("a one-dimensional camera measures no v")) +
                            "); remove it from the free list.");
  }
  const int f_left = rig.params.CameraIndex("left", model::kF);
  const int f_right = rig.params.CameraIndex("right", model::kF);
  for (int i : {f_left, f_right})
    if (!(rig.params[i].value > 0)) {
      const std::string cam = i == f_left ? "left" : "right";
      Fail(cams[cam], cam + ".f must be a positive focal length (pixels, or the image unit of a one-dimensional camera).");
    }
  for (const char* cam : {"left", "right"})
    if (!(rig.params[rig.params.CameraIndex(cam, model::kAspect)].value > 0))
      Fail(cams[cam], std::string(cam) + ".aspect must be positive (f_y / f_x, usually 1).");
  return rig;
}

SimulateSpec ParseSimulate(const YAML::Node& node, const model::Rig& rig) {
  CheckKeys(node, "data.simulate", {"truth", "grid", "configurations", "random", "noise", "recording"});
  SimulateSpec spec;
  spec.truth = rig;
  if (node["truth"]) {
    const YAML::Node truth = node["truth"];
    if (!truth.IsMap()) Fail(truth, "data.simulate.truth must map parameter names to true values, e.g. {arm.1.a: 1.0}.");
    std::vector<std::string> names;
    for (const auto& p : rig.params.all()) names.push_back(p.name);
    for (const auto& kv : truth) {
      const std::string name = kv.first.as<std::string>();
      const int i = rig.params.Find(name);
      if (i < 0)
        Fail(kv.first, "'" + name + "' is not a parameter of this rig" + DidYouMean(name, names) +
                           "; names are like arm.1.theta_off, head.0.s, left.f.");
      spec.truth.params[i].value = Number(kv.second, "truth of " + name);
    }
  }
  const std::vector<std::string> readings = ReadingNames(rig.layout);
  const bool grid = static_cast<bool>(node["grid"]), list = static_cast<bool>(node["configurations"]);
  const bool random = static_cast<bool>(node["random"]);
  if (grid + list + random != 1)
    Fail(node, "data.simulate needs exactly one of 'grid' (values per reading), 'configurations' "
               "(a list of rows) or 'random' (count and ranges).");
  if (random) {
    const YAML::Node r = node["random"];
    CheckKeys(r, "data.simulate.random", {"count", "seed", "ranges", "margin", "head_hold"});
    if (!r["count"] || !r["ranges"]) Fail(r, "data.simulate.random needs 'count' and 'ranges'.");
    const int count = Integer(r["count"], "random.count", 1, 10000000);
    const std::uint64_t seed = r["seed"] ? Integer(r["seed"], "random.seed", 0, 2147483647) : 1;
    const double margin = r["margin"] ? Number(r["margin"], "random.margin") : 0.0;
    const int head_hold = r["head_hold"] ? Integer(r["head_hold"], "random.head_hold", 1, 1000000) : 1;
    const YAML::Node ranges = r["ranges"];
    CheckKeys(ranges, "data.simulate.random.ranges", readings);
    std::vector<std::pair<double, double>> lim;
    for (const std::string& name : readings) {
      if (!ranges[name]) Fail(ranges, "random.ranges needs [low, high] for '" + name + "' (use [x, x] to hold it).");
      const std::vector<double> v = NumberList(ranges[name], "random.ranges." + name);
      if (v.size() != 2 || v[0] > v[1]) Fail(ranges[name], "random.ranges." + name + " must be [low, high] with low ≤ high.");
      lim.emplace_back(v[0], v[1]);
    }
    spec.configurations = sim::RandomVisibleConfigurations(spec.truth, lim, count, seed, margin, head_hold);
    if (static_cast<int>(spec.configurations.size()) < count)
      Fail(r, "only " + std::to_string(spec.configurations.size()) + " of " + std::to_string(count) +
                  " random configurations keep the tip in view of both cameras; widen or move the ranges, or lower the count.");
  }
  if (grid) {
    const YAML::Node g = node["grid"];
    CheckKeys(g, "data.simulate.grid", readings);
    std::vector<std::vector<double>> axes;
    for (const std::string& r : readings) {
      if (!g[r]) Fail(g, "data.simulate.grid needs a list of values for '" + r + "' (use [0] to hold it still).");
      axes.push_back(NumberList(g[r], "grid." + r));
    }
    spec.configurations = sim::GridConfigurations(axes);
  } else if (list) {
    const YAML::Node c = node["configurations"];
    CheckKeys(c, "data.simulate.configurations", {"columns", "rows"});
    if (!c["columns"] || !c["rows"])
      Fail(c, "data.simulate.configurations needs 'columns' (reading names) and 'rows'.");
    std::vector<int> order;
    std::set<std::string> seen;
    if (!c["columns"].IsSequence()) Fail(c["columns"], "columns must be a list of reading names.");
    for (const auto& col : c["columns"]) {
      const std::string name = String(col, "a column name");
      int k = -1;
      for (size_t i = 0; i < readings.size(); ++i)
        if (readings[i] == name) k = static_cast<int>(i);
      if (k < 0) Fail(col, "'" + name + "' is not a reading of this rig" + DidYouMean(name, readings) + "; readings are " + Join(readings) + ".");
      if (!seen.insert(name).second) Fail(col, "column '" + name + "' appears twice.");
      order.push_back(k);
    }
    if (order.size() != readings.size())
      Fail(c["columns"], "columns must name every reading once: " + Join(readings) + ".");
    if (!c["rows"].IsSequence()) Fail(c["rows"], "rows must be a list of rows, each a list of numbers.");
    for (const auto& row : c["rows"]) {
      const std::vector<double> v = NumberList(row, "a configuration row");
      if (v.size() != order.size())
        Fail(row, "this row has " + std::to_string(v.size()) + " values but there are " +
                      std::to_string(order.size()) + " columns.");
      Eigen::VectorXd q(order.size());
      for (size_t i = 0; i < order.size(); ++i) q[order[i]] = v[i];
      spec.configurations.push_back(q);
    }
    if (spec.configurations.empty()) Fail(c["rows"], "rows must hold at least one configuration.");
  }
  if (node["recording"]) {
    const YAML::Node r = node["recording"];
    spec.render = true;
    CheckKeys(r, "data.simulate.recording",
              {"fps", "dwell", "arm_speed", "head_speed", "min_move", "log_rate", "encoder_bits",
               "encoder_noise", "clock_offset", "clock_jitter", "codec", "sensor_noise", "motion_blur",
               "flicker", "distractor", "tip_radius", "link_radius", "pointer_radius",
               "background_depth", "seed"});
    sim::RecordingOptions& o = spec.recording;
    const OptionalKeys k{r, "recording"};
    k.Num("fps", &o.fps);
    k.Num("dwell", &o.dwell);
    k.Num("arm_speed", &o.arm_speed);
    k.Num("head_speed", &o.head_speed);
    k.Num("min_move", &o.min_move);
    k.Num("log_rate", &o.log_rate);
    k.Int("encoder_bits", &o.encoder_bits, 8, 32);
    k.Num("encoder_noise", &o.encoder_noise);
    k.Num("clock_offset", &o.clock_offset);
    k.Num("clock_jitter", &o.clock_jitter);
    if (r["codec"]) {
      o.codec = String(r["codec"], "recording.codec");
      if (o.codec != "MJPG" && o.codec != "FFV1")
        Fail(r["codec"], "recording.codec must be MJPG (lossy) or FFV1 (lossless)" + DidYouMean(o.codec, {"MJPG", "FFV1"}) + ".");
    }
    k.Num("sensor_noise", &o.sensor_noise);
    k.Flag("motion_blur", &o.motion_blur);
    k.Num("flicker", &o.flicker);
    k.Flag("distractor", &o.distractor);
    k.Num("tip_radius", &o.tip_radius);
    k.Num("link_radius", &o.link_radius);
    k.Num("pointer_radius", &o.pointer_radius);
    k.Num("background_depth", &o.background_depth);
    if (r["seed"]) o.seed = Integer(r["seed"], "recording.seed", 0, 2147483647);
    std::string error;
    if (!o.IsValid(&error)) Fail(r, "data.simulate.recording: " + error + ".");
  }
  if (node["noise"]) {
    const YAML::Node n = node["noise"];
    CheckKeys(n, "data.simulate.noise", {"sigma", "seed"});
    if (n["sigma"]) {
      spec.noise.sigma = Number(n["sigma"], "noise.sigma");
      if (spec.noise.sigma < 0) Fail(n["sigma"], "noise.sigma must be ≥ 0 (image units).");
    }
    if (n["seed"]) spec.noise.seed = static_cast<std::uint64_t>(Integer(n["seed"], "noise.seed", 0, 2147483647));
  }
  return spec;
}

void ParseSolver(const YAML::Node& node, Experiment* e) {
  CheckKeys(node, "solver",
            {"residual", "max_iterations", "function_tolerance", "gradient_tolerance",
             "parameter_tolerance", "initial_damping", "collapse_ratio", "num_threads", "loss",
             "loss_scale", "reject_outliers", "outlier_threshold", "correlation_threshold"});
  solver::CalibrationOptions& c = e->calibration;
  const OptionalKeys k{node, "solver"};
  if (node["residual"]) {
    const std::string r = String(node["residual"], "solver.residual");
    if (r == "image") c.residual = model::ResidualKind::kImage;
    else if (r == "task") c.residual = model::ResidualKind::kTask;
    else Fail(node["residual"], "solver.residual must be image or task" + DidYouMean(r, {"image", "task"}) + ".");
  }
  k.Int("max_iterations", &c.solver.max_iterations, 1, 1000000);
  k.Num("function_tolerance", &c.solver.function_tolerance);
  k.Num("gradient_tolerance", &c.solver.gradient_tolerance);
  k.Num("parameter_tolerance", &c.solver.parameter_tolerance);
  k.Num("initial_damping", &c.solver.initial_damping);
  k.Num("collapse_ratio", &c.collapse_ratio);
  k.Int("num_threads", &c.solver.num_threads, 1, 256);
  if (node["loss"]) {
    const std::string l = String(node["loss"], "solver.loss");
    if (l == "none") c.solver.loss.kind = solver::LossKind::kNone;
    else if (l == "huber") c.solver.loss.kind = solver::LossKind::kHuber;
    else if (l == "cauchy") c.solver.loss.kind = solver::LossKind::kCauchy;
    else Fail(node["loss"], "solver.loss must be none, huber or cauchy" + DidYouMean(l, {"none", "huber", "cauchy"}) + ".");
  }
  k.Num("loss_scale", &c.solver.loss.scale);
  k.Flag("reject_outliers", &c.reject_outliers);
  k.Num("outlier_threshold", &c.outlier_threshold);
  k.Num("correlation_threshold", &c.correlation_threshold);
  std::string error;
  if (!c.IsValid(&error)) Fail(node, "solver settings: " + error + ".");
}

void ParseValidation(const YAML::Node& node, Experiment* e) {
  CheckKeys(node, "validation", {"folds", "seed", "generalise_ratio"});
  const OptionalKeys k{node, "validation"};
  solver::ValidationOptions& v = e->validation;
  k.Int("folds", &v.folds, 0, 1000);
  if (v.folds == 1) Fail(node["folds"], "validation.folds must be 0 (off) or at least 2.");
  int seed = static_cast<int>(v.seed);
  k.Int("seed", &seed, 0, 2147483647);
  v.seed = static_cast<unsigned>(seed);
  k.Num("generalise_ratio", &v.generalise_ratio);
  if (!(v.generalise_ratio > 0)) Fail(node["generalise_ratio"], "validation.generalise_ratio must be positive.");
}

void ParseCheck(const YAML::Node& node, Experiment* e) {
  CheckKeys(node, "check", {"null_threshold", "weak_threshold"});
  if (node["null_threshold"]) e->identifiability.null_threshold = Number(node["null_threshold"], "check.null_threshold");
  if (node["weak_threshold"]) e->identifiability.weak_threshold = Number(node["weak_threshold"], "check.weak_threshold");
  if (!(e->identifiability.null_threshold > 0 && e->identifiability.null_threshold < e->identifiability.weak_threshold && e->identifiability.weak_threshold < 1))
    Fail(node, "check thresholds must satisfy 0 < null_threshold < weak_threshold < 1.");
}

void ParseTracker(const YAML::Node& node, Experiment* e) {
  CheckKeys(node, "tracker",
            {"settle_tolerance", "settle_time", "settle_margin", "max_log_gap", "pair_tolerance", "background",
             "background_frames", "learning_time", "max_buffered_frames", "cue", "bright_threshold",
             "contrast_threshold", "min_area", "max_area", "min_fill", "max_elongation", "hue", "min_saturation",
             "min_value", "silhouette_direction", "silhouette_radius", "refine", "max_outline_gap", "circle_switch", "min_quality",
             "still_radius",
             "min_detections", "min_found_fraction", "max_spread"});
  tracker::Options& o = e->tracker;
  const OptionalKeys k{node, "tracker"};
  k.Num("settle_tolerance", &o.settle_tolerance);
  k.Num("settle_time", &o.settle_time);
  k.Num("settle_margin", &o.settle_margin);
  k.Num("max_log_gap", &o.max_log_gap);
  k.Num("pair_tolerance", &o.pair_tolerance);
  if (node["background"]) {
    const std::string b = String(node["background"], "tracker.background");
    if (!tracker::ParseBackgroundMethod(b, &o.background))
      Fail(node["background"], "tracker.background must be median, mog2, knn or cnt" +
                                   DidYouMean(b, {"median", "mog2", "knn", "cnt"}) + ".");
  }
  k.Int("background_frames", &o.background_frames, 3, 1000);
  k.Num("learning_time", &o.learning_time);
  k.Int("max_buffered_frames", &o.max_buffered_frames, 1, 100000);
  if (node["cue"]) {
    const std::string c = String(node["cue"], "tracker.cue");
    if (!tracker::ParseCue(c, &o.cue))
      Fail(node["cue"], "tracker.cue must be bright, colour or silhouette" +
                            DidYouMean(c, {"bright", "colour", "silhouette"}) + ".");
  }
  k.Int("bright_threshold", &o.bright_threshold, 0, 255);
  k.Int("contrast_threshold", &o.contrast_threshold, 1, 255);
  k.Int("min_area", &o.min_area, 1, 1 << 24);
  k.Int("max_area", &o.max_area, 1, 1 << 24);
  k.Num("min_fill", &o.min_fill);
  k.Num("max_elongation", &o.max_elongation);
  if (node["hue"]) {
    const std::vector<double> h = NumberList(node["hue"], "tracker.hue");
    if (h.size() != 2) Fail(node["hue"], "tracker.hue is [min, max] on OpenCV's 0–180 scale.");
    o.hue_min = h[0], o.hue_max = h[1];
  }
  k.Int("min_saturation", &o.min_saturation, 0, 255);
  k.Int("min_value", &o.min_value, 0, 255);
  if (node["silhouette_direction"]) {
    const std::vector<double> d = NumberList(node["silhouette_direction"], "tracker.silhouette_direction");
    if (d.size() != 2) Fail(node["silhouette_direction"], "tracker.silhouette_direction is [dx, dy] in the image.");
    o.silhouette_dx = d[0], o.silhouette_dy = d[1];
  }
  k.Num("silhouette_radius", &o.silhouette_radius);
  if (node["refine"]) {
    const std::string r = String(node["refine"], "tracker.refine");
    if (!tracker::ParseRefine(r, &o.refine))
      Fail(node["refine"], "tracker.refine must be circle or centroid" + DidYouMean(r, {"circle", "centroid"}) + ".");
  }
  k.Num("max_outline_gap", &o.max_outline_gap);
  k.Num("circle_switch", &o.circle_switch);
  k.Num("min_quality", &o.min_quality);
  k.Num("still_radius", &o.still_radius);
  k.Int("min_detections", &o.min_detections, 1, 100000);
  k.Num("min_found_fraction", &o.min_found_fraction);
  k.Num("max_spread", &o.max_spread);
  std::string error;
  if (!o.IsValid(&error)) Fail(node, "tracker settings: " + error + ".");
}

}  // namespace

std::string RecordingConfigYaml(const Experiment& e, const RecordingFiles& files) {
  const model::Rig& rig = e.rig;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "autocal" << YAML::Value << 1;
  out << YAML::Key << "name" << YAML::Value << e.name;
  out << YAML::Key << "unit" << YAML::Value << e.unit;
  auto link = [&](const std::string& chain, int j, model::Convention c) {
    const std::string p = chain + "." + std::to_string(j) + ".";
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "convention" << YAML::Value << model::ConventionName(c);
    std::vector<std::string> free;
    for (const std::string& n : model::LinkParameterNames(c)) {
      const model::Parameter& param = rig.params[rig.params.Find(p + n)];
      if (param.value != 0.0) out << YAML::Key << n << YAML::Value << param.value;
      if (param.free) free.push_back(n);
    }
    out << YAML::Key << "free" << YAML::Value << YAML::Flow << free << YAML::EndMap;
  };
  out << YAML::Key << "rig" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "arm" << YAML::Value << YAML::BeginSeq;
  for (size_t j = 0; j < rig.layout.arm.size(); ++j) link("arm", static_cast<int>(j), rig.layout.arm[j]);
  out << YAML::EndSeq << YAML::Key << "head" << YAML::Value << YAML::BeginSeq;
  for (int j = 0; j < 4; ++j) link("head", j, rig.layout.head[j]);
  out << YAML::EndSeq << YAML::Key << "cameras" << YAML::Value << YAML::BeginMap;
  for (const std::string cam : {"left", "right"}) {
    const model::CameraLayout& cl = cam == "left" ? rig.layout.left : rig.layout.right;
    out << YAML::Key << cam << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "dimensions" << YAML::Value << cl.dimensions;
    if (cl.width > 0) out << YAML::Key << "width" << YAML::Value << cl.width;
    if (cl.height > 0) out << YAML::Key << "height" << YAML::Value << cl.height;
    std::vector<std::string> free;
    for (const std::string& n : model::CameraParameterNames()) {
      const model::Parameter& param = rig.params[rig.params.Find(cam + "." + n)];
      if (param.value != (n == "aspect" ? 1.0 : 0.0)) out << YAML::Key << n << YAML::Value << param.value;
      if (param.free) free.push_back(n);
    }
    out << YAML::Key << "free" << YAML::Value << YAML::Flow << free << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "data" << YAML::Value << YAML::BeginMap << YAML::Key << "recording" << YAML::Value
      << YAML::BeginMap << YAML::Key << "left_video" << YAML::Value << files.left_video << YAML::Key
      << "right_video" << YAML::Value << files.right_video;
  if (!files.left_timestamps.empty()) out << YAML::Key << "left_timestamps" << YAML::Value << files.left_timestamps;
  if (!files.right_timestamps.empty()) out << YAML::Key << "right_timestamps" << YAML::Value << files.right_timestamps;
  out << YAML::Key << "joint_log" << YAML::Value << files.joint_log << YAML::EndMap << YAML::EndMap;
  const solver::CalibrationOptions& c = e.calibration;
  out << YAML::Key << "solver" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "residual" << YAML::Value << model::ResidualKindName(c.residual);
  out << YAML::Key << "loss" << YAML::Value << solver::LossKindName(c.solver.loss.kind);
  out << YAML::Key << "loss_scale" << YAML::Value << c.solver.loss.scale;
  out << YAML::Key << "reject_outliers" << YAML::Value << (c.reject_outliers ? "true" : "false");
  out << YAML::EndMap << YAML::EndMap;
  return "# A recording's config: the nominal rig, the files and the solver settings, as for a\n"
         "# real recording (written by autocal simulate; docs/RECORDING.md).\n" +
         std::string(out.c_str()) + "\n";
}

bool LoadExperiment(const std::string& path, Experiment* e, InputError* error) {
  *e = Experiment();
  e->path = path;
  e->name = std::filesystem::path(path).stem().string();
  YAML::Node root;
  try {
    if (!std::filesystem::exists(path)) {
      *error = {path, 0, 0, "no such config file; check the path."};
      return false;
    }
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& ex) {
    *error = {path, ex.mark.line + 1, ex.mark.column + 1,
              "YAML syntax error: " + ex.msg + "; fix the indentation or quoting there."};
    return false;
  } catch (const YAML::Exception& ex) {
    *error = {path, 0, 0, std::string("cannot read the config: ") + ex.what()};
    return false;
  }
  try {
    if (!root || root.IsNull()) {
      *error = {path, 0, 0, "the config is empty; it needs at least 'rig' and 'data' (see docs/CONFIG.md)."};
      return false;
    }
    CheckKeys(root, "the config", {"autocal", "name", "unit", "rig", "data", "solver", "check", "tracker", "validation"});
    if (root["autocal"] && Integer(root["autocal"], "autocal (the format version)", 1, 1) != 1)
      Fail(root["autocal"], "this autocal reads config format 1.");
    if (root["name"]) e->name = String(root["name"], "name");
    if (root["unit"]) e->unit = String(root["unit"], "unit");
    if (!root["rig"]) Fail(root, "the config needs a 'rig' section (arm, head, cameras).");
    e->rig = ParseRig(root["rig"]);
    if (!root["data"]) Fail(root, "the config needs a 'data' section: 'samples: FILE.csv' or 'simulate: …'.");
    const YAML::Node data = root["data"];
    CheckKeys(data, "data", {"samples", "simulate", "recording"});
    if (static_cast<bool>(data["samples"]) + static_cast<bool>(data["simulate"]) +
            static_cast<bool>(data["recording"]) != 1)
      Fail(data, "data needs exactly one of 'samples' (a CSV file), 'recording' (videos and a joint log) or 'simulate'.");
    auto resolve = [&](const YAML::Node& n, const std::string& what) {
      std::filesystem::path p = String(n, what);
      if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
      return p.lexically_normal().string();
    };
    if (data["recording"]) {
      const YAML::Node r = data["recording"];
      CheckKeys(r, "data.recording",
                {"left_video", "right_video", "left_timestamps", "right_timestamps", "joint_log", "log_offset"});
      for (const std::string k : {"left_video", "right_video", "joint_log"})
        if (!r[k]) Fail(r, "data.recording needs '" + k + "'.");
      // A stream is a video file, an image folder, camera:N or a URL; only
      // paths are resolved against the config's folder.
      auto stream = [&](const char* key) {
        const std::string v = String(r[key], std::string("data.recording.") + key);
        return tracker::KindOf(v) == tracker::SourceKind::kLive ? v : resolve(r[key], key);
      };
      auto optional = [&](const char* key) { return r[key] ? resolve(r[key], key) : std::string(); };
      e->recording = RecordingFiles{stream("left_video"), stream("right_video"), optional("left_timestamps"),
                                    optional("right_timestamps"), resolve(r["joint_log"], "joint_log")};
      if (r["log_offset"]) e->tracker.log_offset = Number(r["log_offset"], "data.recording.log_offset");
    } else if (data["samples"]) {
      std::filesystem::path p = String(data["samples"], "data.samples");
      if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
      e->samples_path = p.lexically_normal().string();
    } else {
      e->simulate = ParseSimulate(data["simulate"], e->rig);
    }
    if (root["solver"]) ParseSolver(root["solver"], e);
    if (root["check"]) ParseCheck(root["check"], e);
    if (root["tracker"]) ParseTracker(root["tracker"], e);
    if (root["validation"]) ParseValidation(root["validation"], e);
  } catch (const ParseFailure& f) {
    *error = {path, f.mark.line + 1, f.mark.column + 1, f.message};
    return false;
  } catch (const YAML::Exception& ex) {
    *error = {path, ex.mark.line + 1, ex.mark.column + 1, ex.msg + "."};
    return false;
  }
  return true;
}

}  // namespace autocal::config
