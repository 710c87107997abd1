#include "config/simulate_yaml.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "config/rig_yaml.h"
#include "config/samples_csv.h"
#include "config/sections.h"
#include "model/body.h"
#include "model/camera_pose.h"
#include "sim/samples.h"

namespace autocal::config {

namespace {

void CheckCount(const YAML::Node& node, double count) {
  if (count > kMaxConfigurations)
    Fail(node, "this gives " + ShortestNumber(count) + " configurations; autocal takes at most " +
                   std::to_string(kMaxConfigurations) + " (use fewer values per reading).");
}

plan::Exclusion ParseExclusion(const YAML::Node& x, const std::vector<std::string>& readings) {
  CheckKeys(x, "plan.exclude", {"readings", "box"});
  plan::Exclusion out;
  if (static_cast<bool>(x["readings"]) == static_cast<bool>(x["box"]))
    Fail(x, "an exclusion is either {readings: {joint_2: [low, high], …}} or {box: {min: [x, y, z], max: [x, y, z]}}.");
  if (x["readings"]) {
    CheckKeys(x["readings"], "plan.exclude.readings", readings);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.readings.assign(readings.size(), {nan, nan});
    for (size_t k = 0; k < readings.size(); ++k) {
      const YAML::Node r = x["readings"][readings[k]];
      if (!r) continue;
      const std::vector<double> v = NumberList(r, "plan.exclude.readings." + readings[k]);
      if (v.size() != 2 || !(v[0] <= v[1])) Fail(r, "an excluded range is [low, high] with low ≤ high.");
      out.readings[k] = {v[0], v[1]};
    }
  } else {
    const YAML::Node b = x["box"];
    CheckKeys(b, "plan.exclude.box", {"min", "max"});
    for (const char* key : {"min", "max"}) {
      if (!b[key]) Fail(b, std::string("plan.exclude.box needs '") + key + "': [x, y, z] in base coordinates.");
      const std::vector<double> v = NumberList(b[key], std::string("plan.exclude.box.") + key);
      if (v.size() != 3) Fail(b[key], "a box corner is [x, y, z].");
      (std::string(key) == "min" ? out.box_min : out.box_max) = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    if (!(out.box_min.array() <= out.box_max.array()).all()) Fail(b, "plan.exclude.box needs min ≤ max on every axis.");
    out.has_box = true;
  }
  return out;
}

// The sentence for a rig whose tip sits inside its own links: which link, and
// which pointer is too short.
std::string TipInsideTheArm(const model::Rig& truth) {
  return "in most configurations the tip lies inside the arm's own body (closer than the links' radius, " +
         ShortestNumber(model::BodyOptions().link_radius) + ", to a link's axis): the pointer that carries it (arm." +
         std::to_string(truth.layout.NumJoints()) +
         ") is too short to reach out of the links, a bad rig for rendering and for planning.";
}

// data.simulate.truth: parameter names to true values over the rig's, a
// fixed camera's pose first (left.pose, right.pose) so that single head.*
// values can still override it.
void ParseTruth(const YAML::Node& truth, const model::Rig& rig, model::Rig* out) {
  if (!truth.IsMap()) Fail(truth, "data.simulate.truth must map parameter names to true values, e.g. {arm.1.a: 1.0}.");
  std::vector<std::string> names;
  for (const auto& p : rig.params.all()) names.push_back(p.name);
  for (const char* cam : {"left", "right"}) {
    const YAML::Node pose = truth[std::string(cam) + ".pose"];
    if (!pose) continue;
    if (!rig.layout.fixed_cameras)
      Fail(pose, std::string("data.simulate.truth.") + cam + ".pose is for fixed cameras (a rig without rig.head).");
    model::SetCameraPose(PoseOf(pose, std::string("data.simulate.truth.") + cam + ".pose"), cam, out);
  }
  for (const auto& kv : truth) {
    const std::string name = String(kv.first, "a parameter name in data.simulate.truth");
    if (rig.layout.fixed_cameras && (name == "left.pose" || name == "right.pose")) continue;
    const int i = rig.params.Find(name);
    if (i < 0)
      Fail(kv.first, "'" + name + "' is not a parameter of this rig" + DidYouMean(name, names) +
                         "; names are like arm.1.theta_off, head.0.s, left.f.");
    out->params[i].value = Number(kv.second, "truth of " + name);
  }
  for (const char* cam : {"left", "right"}) {
    const std::string problem = CameraValueProblem(*out, cam);
    if (!problem.empty()) Fail(truth, "the true " + problem);
  }
}

// data.simulate.random: `count` configurations drawn within `ranges`, each
// with the tip in view of both cameras (and outside the arm's links).
std::vector<Eigen::VectorXd> RandomConfigurations(const YAML::Node& r, const model::Rig& truth) {
  const std::vector<std::string> readings = truth.layout.ReadingNames();
  CheckKeys(r, "data.simulate.random", {"count", "seed", "ranges", "margin", "head_hold", "reject_collisions"});
  if (!r["count"] || !r["ranges"]) Fail(r, "data.simulate.random needs 'count' and 'ranges'.");
  const int count = static_cast<int>(Integer(r["count"], "random.count", 1, 100000));
  const std::uint64_t seed = r["seed"] ? Integer(r["seed"], "random.seed", 0, 2147483647) : 1;
  const double margin = r["margin"] ? Number(r["margin"], "random.margin") : 0.0;
  const int head_hold = r["head_hold"] ? static_cast<int>(Integer(r["head_hold"], "random.head_hold", 1, 1000000)) : 1;
  const YAML::Node ranges = r["ranges"];
  CheckKeys(ranges, "data.simulate.random.ranges", readings);
  std::vector<std::pair<double, double>> lim;
  for (const std::string& name : readings) {
    const auto limit = truth.layout.Limit(static_cast<int>(lim.size()));
    if (!ranges[name] && limit.first == limit.second) {  // a reading the rig holds (a fixed camera's)
      lim.push_back(limit);
      continue;
    }
    if (!ranges[name]) Fail(ranges, "random.ranges needs [low, high] for '" + name + "' (use [x, x] to hold it).");
    const std::vector<double> v = NumberList(ranges[name], "random.ranges." + name);
    if (v.size() != 2 || v[0] > v[1])
      Fail(ranges[name], "random.ranges." + name + " must be [low, high] with low ≤ high.");
    if (v[0] < limit.first || v[1] > limit.second)
      Fail(ranges[name], "random.ranges." + name + " [" + ShortestNumber(v[0]) + ", " + ShortestNumber(v[1]) +
                             "] leaves the rig's limits [" + ShortestNumber(limit.first) + ", " +
                             ShortestNumber(limit.second) + "]; keep it inside them (the rig's `limits`).");
    lim.emplace_back(v[0], v[1]);
  }
  const bool collisions = r["reject_collisions"] ? Boolean(r["reject_collisions"], "random.reject_collisions") : true;
  std::vector<Eigen::VectorXd> out =
      sim::RandomVisibleConfigurations(truth, lim, count, seed, margin, head_hold, collisions);
  if (collisions && static_cast<int>(out.size()) < count) {
    // A tip inside a link in most draws is a rig whose pointer is too short.
    const auto kept = sim::RandomVisibleConfigurations(truth, lim, count, seed, margin, head_hold, false);
    if (kept.size() > 2 * out.size())
      Fail(r, TipInsideTheArm(truth) + " Lengthen it (its a or s), or set random.reject_collisions: "
                                       "false to keep such configurations.");
  }
  if (static_cast<int>(out.size()) < count)
    Fail(r, "only " + std::to_string(out.size()) + " of " + std::to_string(count) +
                " random configurations keep the tip in view of both cameras; widen or move the ranges, or lower "
                "the count.");
  return out;
}

// data.simulate.grid: every combination of a list of values per reading.
std::vector<Eigen::VectorXd> GridConfigurations(const YAML::Node& g, const model::RigLayout& layout) {
  const std::vector<std::string> readings = layout.ReadingNames();
  CheckKeys(g, "data.simulate.grid", readings);
  std::vector<std::vector<double>> axes;
  double count = 1;
  for (const std::string& r : readings) {
    const auto held = layout.Limit(static_cast<int>(axes.size()));
    if (!g[r] && held.first == held.second) {  // a reading the rig holds (a fixed camera's)
      axes.push_back({held.first});
      continue;
    }
    if (!g[r]) Fail(g, "data.simulate.grid needs a list of values for '" + r + "' (use [0] to hold it still).");
    axes.push_back(NumberList(g[r], "grid." + r));
    count *= static_cast<double>(axes.back().size());
  }
  CheckCount(g, count);
  return sim::GridConfigurations(axes);
}

// data.simulate.configurations as a file: a CSV with the reading columns,
// e.g. what `autocal plan` writes.
std::vector<Eigen::VectorXd> CsvConfigurations(const YAML::Node& node, const model::RigLayout& layout,
                                               const std::string& config_path) {
  const std::string path = ConfigPath(node, "data.simulate.configurations", config_path);
  std::vector<model::Sample> rows;
  InputError error;
  if (!ReadSamplesCsv(path, layout, &rows, &error, /*readings_only=*/true))
    Fail(node, "data.simulate.configurations: " + error.Format());
  CheckCount(node, static_cast<double>(rows.size()));
  std::vector<Eigen::VectorXd> out;
  for (const model::Sample& r : rows) out.push_back(r.readings);
  return out;
}

// data.simulate.configurations in the config: {columns: [names], rows: […]}.
std::vector<Eigen::VectorXd> ListedConfigurations(const YAML::Node& c, const model::RigLayout& layout) {
  const std::vector<std::string> readings = layout.ReadingNames();
  CheckKeys(c, "data.simulate.configurations", {"columns", "rows"});
  if (!c["columns"] || !c["rows"]) Fail(c, "data.simulate.configurations needs 'columns' (reading names) and 'rows'.");
  std::vector<int> order;
  std::set<std::string> seen;
  if (!c["columns"].IsSequence()) Fail(c["columns"], "columns must be a list of reading names.");
  for (const auto& col : c["columns"]) {
    const std::string name = String(col, "a column name");
    const auto it = std::find(readings.begin(), readings.end(), name);
    if (it == readings.end())
      Fail(col, "'" + name + "' is not a reading of this rig" + DidYouMean(name, readings) + "; readings are " +
                    Join(readings) + ".");
    if (!seen.insert(name).second) Fail(col, "column '" + name + "' appears twice.");
    order.push_back(static_cast<int>(it - readings.begin()));
  }
  if (order.size() != readings.size())
    Fail(c["columns"], "columns must name every reading once: " + Join(readings) + ".");
  if (!c["rows"].IsSequence()) Fail(c["rows"], "rows must be a list of rows, each a list of numbers.");
  CheckCount(c["rows"], static_cast<double>(c["rows"].size()));
  std::vector<Eigen::VectorXd> out;
  for (const auto& row : c["rows"]) {
    const std::vector<double> v = NumberList(row, "a configuration row");
    if (v.size() != order.size())
      Fail(row, "this row has " + std::to_string(v.size()) + " values but there are " + std::to_string(order.size()) +
                    " columns.");
    Eigen::VectorXd q(order.size());
    for (size_t i = 0; i < order.size(); ++i) q[order[i]] = v[i];
    out.push_back(q);
  }
  if (out.empty()) Fail(c["rows"], "rows must hold at least one configuration.");
  return out;
}

// A bad rig: the tip inside the arm's own links in most configurations (the
// listed ones, or for a plan 200 drawn within the limits).
void CheckTipOutsideTheArm(const YAML::Node& node, const SimulateSpec& spec) {
  const model::RigLayout& layout = spec.truth.layout;
  std::vector<Eigen::VectorXd> probe = spec.configurations;
  if (spec.planned) {
    std::vector<std::pair<double, double>> lim;
    for (int k = 0; k < layout.NumReadings(); ++k) {
      auto l = layout.Limit(k);
      if (!std::isfinite(l.first) || !std::isfinite(l.second)) l = {-model::RigLayout::kPi, model::RigLayout::kPi};
      lim.push_back(l);
    }
    std::mt19937_64 rng(1);
    for (int k = 0; k < 200; ++k) {
      Eigen::VectorXd q(lim.size());
      for (size_t i = 0; i < lim.size(); ++i)
        q[i] = lim[i].first + (lim[i].second - lim[i].first) * std::uniform_real_distribution<double>(0, 1)(rng);
      probe.push_back(q);
    }
  }
  int inside = 0;
  for (const Eigen::VectorXd& q : probe)
    for (int a = 0; a < spec.truth.layout.NumArms(); ++a)
      inside += model::TipInsideLink(model::ArmBodyAt(spec.truth, q, model::BodyOptions(), a)) >= 0;
  inside /= spec.truth.layout.NumArms();
  if (probe.size() >= 5 && 2 * inside > static_cast<int>(probe.size()))
    Fail(node, TipInsideTheArm(spec.truth) + " Lengthen it (its a or s).");
}

}  // namespace

SimulateSpec ParseSimulate(const YAML::Node& node, const model::Rig& rig, const std::string& config_path,
                           plan::Options* plan) {
  CheckKeys(node, "data.simulate",
            {"truth", "grid", "configurations", "random", "plan", "noise", "recording", "motion"});
  SimulateSpec spec;
  spec.truth = rig;
  if (node["truth"]) ParseTruth(node["truth"], rig, &spec.truth);
  const bool grid = static_cast<bool>(node["grid"]), list = static_cast<bool>(node["configurations"]);
  const bool random = static_cast<bool>(node["random"]), planned = static_cast<bool>(node["plan"]);
  if (grid + list + random + planned != 1)
    Fail(node, "data.simulate needs exactly one of 'grid' (values per reading), 'configurations' "
               "(a list of rows, or a CSV file), 'random' (count and ranges) or 'plan' (planned configurations).");
  if (planned) {
    ParsePlan(node["plan"], "data.simulate.plan", rig, plan);
    spec.planned = true;
  }
  if (random) spec.configurations = RandomConfigurations(node["random"], spec.truth);
  if (grid) spec.configurations = GridConfigurations(node["grid"], rig.layout);
  else if (list && node["configurations"].IsScalar())
    spec.configurations = CsvConfigurations(node["configurations"], rig.layout, config_path);
  else if (list) spec.configurations = ListedConfigurations(node["configurations"], rig.layout);
  // The rendered ball is the rig's (rig.tip_radius) unless the recording
  // names its own: one key for one ball.
  if (rig.layout.tip_radius > 0) spec.recording.tip_radius = rig.layout.tip_radius;
  if (node["recording"]) {
    spec.render = true;
    // The preset first, so that the recording's own keys override it.
    const YAML::Node world = node["recording"]["world"];
    std::string preset;
    if (world && world.IsScalar() && sim::WorldNames().Parse(world.Scalar(), &preset))
      sim::ApplyWorld(preset, &spec.recording);
    RecordingKeys().ReadValid(node["recording"], "data.simulate.recording", &spec.recording);
  }
  if (node["noise"]) NoiseKeys().ReadValid(node["noise"], "data.simulate.noise", &spec.noise);
  if (node["motion"]) {
    // Samples from every frame, on the recording's path and clocks; nothing
    // is rendered (the tracker's motion samples are docs/TRACKER.md's).
    MotionKeys().ReadValid(node["motion"], "data.simulate.motion", &spec.motion_options);
    spec.motion = true;
    spec.render = false;
    if (!rig.layout.timed)
      Fail(node["motion"], "samples from the moving arm are timed against the joint log: add "
                           "'solver: {time_offset: {free: true}}' (docs/CONFIG.md), or drop data.simulate.motion.");
  }
  // The true clock offsets and drift rates are the recording's, unless the
  // truth names them.
  if (rig.layout.timed)
    for (const std::string& name : model::ClockParameterNames())
      if (!node["truth"] || !node["truth"][name])
        spec.truth.params[spec.truth.params.Find(name)].value =
            name.find("drift") != std::string::npos ? spec.recording.clock_drift : spec.recording.clock_offset;
  if (!random) CheckTipOutsideTheArm(node, spec);
  return spec;
}

void ParsePlan(const YAML::Node& node, const std::string& where, const model::Rig& rig, plan::Options* o) {
  PlanKeys().ReadValid(node, where, o, {"exclude"});
  if (!node["exclude"]) return;
  if (!node["exclude"].IsSequence())
    Fail(node["exclude"], where + ".exclude must be a list of {readings: …} or {box: …} regions.");
  o->exclusions.clear();
  for (const auto& x : node["exclude"]) o->exclusions.push_back(ParseExclusion(x, rig.layout.ReadingNames()));
}

}  // namespace autocal::config
