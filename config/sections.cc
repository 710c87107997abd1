#include "config/sections.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <regex>

namespace autocal::config {

[[noreturn]] void Fail(const YAML::Node& node, const std::string& message) {
  throw ParseFailure{node.Mark(), message};
}

std::string Join(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : ", ") + w;
  return s;
}

void CheckKeys(const YAML::Node& map, const std::string& where, const std::vector<std::string>& allowed) {
  if (!map.IsMap()) Fail(map, where + " must be a mapping of keys to values.");
  std::vector<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) Fail(kv.first, "a key in " + where + " must be a plain name.");
    const std::string key = kv.first.Scalar();
    // YAML readers keep the first of two equal keys and drop the second in
    // silence: a setting written twice is an error here.
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      Fail(kv.first, "'" + key + "' appears twice in " + where + "; keep one (the first would be used silently).");
    seen.push_back(key);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      Fail(kv.first, "unknown key '" + key + "' in " + where + DidYouMean(key, allowed) + "; allowed keys are " +
                         Join(allowed) + ".");
  }
}

double Number(const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) Fail(node, what + " must be a number.");
  const std::string text = node.Scalar();
  static const std::regex pi_expr(
      R"(^\s*([+-]?)\s*(?:([0-9]*\.?[0-9]+)\s*\*\s*)?pi\s*(?:/\s*([0-9]*\.?[0-9]+))?\s*$)");
  std::smatch m;
  double v = 0;
  if (text.size() < 64 && std::regex_match(text, m, pi_expr)) {
    v = M_PI;
    if (m[2].matched) v *= std::stod(m[2].str());
    if (m[3].matched) v /= std::stod(m[3].str());
    if (m[1].str() == "-") v = -v;
  } else {
    // std::from_chars takes no leading '+', no spaces and no hex: plain decimals.
    const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (text.empty() || ec == std::errc::invalid_argument || ptr != end)
      Fail(node, what + " must be a number (or an angle like pi/2), not '" + text + "'.");
    // Out of range is an overflow (refused) or an underflow to a subnormal or
    // zero, which ShortestNumber can write: take strtod's value then.
    if (ec == std::errc::result_out_of_range) v = std::strtod(std::string(begin, end).c_str(), nullptr);
  }
  if (!std::isfinite(v)) Fail(node, what + " must be finite, not '" + text + "'.");
  return v;
}

long long Integer(const YAML::Node& node, const std::string& what, long long lo, long long hi) {
  const double v = Number(node, what);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    Fail(node, what + " must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ".");
  return static_cast<long long>(v);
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

std::string ShortestNumber(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

// The tables. Keys keep the names configs have always used; docs/CONFIG.md
// describes each (a test checks that it names them all).

const KeyTable<solver::CalibrationOptions>& SolverKeys() {
  using O = solver::CalibrationOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Choice("residual", [](O& o) -> auto& { return o.residual; },
                  std::vector<std::pair<std::string, model::ResidualKind>>{{"image", model::ResidualKind::kImage},
                                                                          {"task", model::ResidualKind::kTask}},
                  "image (projected tip minus measured pixels) or task (eq. 13, triangulated minus modelled tip)")
          .Int("max_iterations", [](O& o) -> auto& { return o.solver.max_iterations; }, 1, 1000000,
               "LM steps tried, accepted or not")
          .Num("function_tolerance", [](O& o) -> auto& { return o.solver.function_tolerance; },
               "stop when the relative cost decrease of an accepted step is below this")
          .Num("gradient_tolerance", [](O& o) -> auto& { return o.solver.gradient_tolerance; },
               "stop when the residual is within this angle (rad) of orthogonal to every column")
          .Num("parameter_tolerance", [](O& o) -> auto& { return o.solver.parameter_tolerance; },
               "stop when the step is below this relative to the parameters")
          .Num("initial_damping", [](O& o) -> auto& { return o.solver.initial_damping; },
               "λ at the first step, relative to diag(JᵀJ)")
          .Num("collapse_ratio", [](O& o) -> auto& { return o.collapse_ratio; },
               "task-space collapse guard: stop when the free lengths shrink below this fraction")
          .Int("num_threads", [](O& o) -> auto& { return o.solver.num_threads; }, 1, 256,
               "threads for the normal equations")
          .Choice("loss", [](O& o) -> auto& { return o.solver.loss.kind; },
                  std::vector<std::pair<std::string, solver::LossKind>>{{"none", solver::LossKind::kNone},
                                                                       {"huber", solver::LossKind::kHuber},
                                                                       {"cauchy", solver::LossKind::kCauchy}},
                  "robust loss per camera observation")
          .Num("loss_scale", [](O& o) -> auto& { return o.solver.loss.scale; }, "the loss's scale, residual units")
          .Flag("reject_outliers", [](O& o) -> auto& { return o.reject_outliers; },
                "iterative MAD rejection of samples")
          .Num("outlier_threshold", [](O& o) -> auto& { return o.outlier_threshold; },
               "rejection threshold in robust standard deviations")
          .Int("max_rejection_rounds", [](O& o) -> auto& { return o.max_rejection_rounds; }, 1, 1000,
               "rounds of rejection at most")
          .Num("correlation_threshold", [](O& o) -> auto& { return o.correlation_threshold; },
               "|ρ| above this is reported")
          .Choice("initialize", [](O& o) -> auto& { return o.initialize; },
                  std::vector<std::pair<std::string, O::Initialize>>{{"auto", O::Initialize::kAuto},
                                                                     {"auto_focal", O::Initialize::kAutoFocal},
                                                                     {"none", O::Initialize::kNone}},
                  "the start: camera poses (and focal lengths) found from the data, or the nominal rig as it is");
  return table;
}

const KeyTable<solver::IdentifiabilityOptions>& IdentifiabilityKeys() {
  using O = solver::IdentifiabilityOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("null_threshold", [](O& o) -> auto& { return o.null_threshold; },
               "relative singular value of a null direction")
          .Num("weak_threshold", [](O& o) -> auto& { return o.weak_threshold; },
               "relative singular value of a weak direction")
          .Num("member_threshold", [](O& o) -> auto& { return o.member_threshold; },
               "|component| of a direction for a parameter to be named in it");
  return table;
}

const KeyTable<tracker::Options>& TrackerKeys() {
  using O = tracker::Options;
  using tracker::BackgroundMethod;
  using tracker::Cue;
  using tracker::Refine;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("settle_tolerance", [](O& o) -> auto& { return o.settle_tolerance; },
               "rad: readings within this of their value 25 ms earlier are still")
          .Num("settle_time", [](O& o) -> auto& { return o.settle_time; }, "s: shortest settled run")
          .Num("settle_margin", [](O& o) -> auto& { return o.settle_margin; },
               "s dropped at both ends of a settled run")
          .Num("max_log_gap", [](O& o) -> auto& { return o.max_log_gap; },
               "s: a longer gap between log rows invalidates the time between")
          .Num("pair_tolerance", [](O& o) -> auto& { return o.pair_tolerance; },
               "s: largest time difference of a left and a right frame paired")
          .Choice("background", [](O& o) -> auto& { return o.background; },
                  std::vector<std::pair<std::string, BackgroundMethod>>{{"median", BackgroundMethod::kMedian},
                                                                       {"mog2", BackgroundMethod::kMog2},
                                                                       {"knn", BackgroundMethod::kKnn},
                                                                       {"cnt", BackgroundMethod::kCnt}},
                  "background model, learned per still-camera segment")
          .Int("background_frames", [](O& o) -> auto& { return o.background_frames; }, 3, 1000,
               "frames learned, evenly spaced over the learning phase")
          .Num("learning_time", [](O& o) -> auto& { return o.learning_time; },
               "s from a segment's start; 0 = the whole segment")
          .Int("max_buffered_frames", [](O& o) -> auto& { return o.max_buffered_frames; }, 1, 100000,
               "frames held while a background is learned")
          .Choice("cue", [](O& o) -> auto& { return o.cue; },
                  std::vector<std::pair<std::string, Cue>>{
                      {"bright", Cue::kBright}, {"colour", Cue::kColour}, {"silhouette", Cue::kSilhouette}},
                  "how the tip is told apart from the rest of the foreground")
          .Int("bright_threshold", [](O& o) -> auto& { return o.bright_threshold; }, 0, 255,
               "grey level a tip pixel reaches (bright cue)")
          .Int("contrast_threshold", [](O& o) -> auto& { return o.contrast_threshold; }, 1, 255,
               "grey levels above or away from the background")
          .Int("min_area", [](O& o) -> auto& { return o.min_area; }, 1, 1 << 24, "pixels of a tip blob, at least")
          .Int("max_area", [](O& o) -> auto& { return o.max_area; }, 1, 1 << 24, "pixels of a tip blob, at most")
          .Num("min_fill", [](O& o) -> auto& { return o.min_fill; }, "blob area over bounding-box area")
          .Num("max_elongation", [](O& o) -> auto& { return o.max_elongation; }, "bounding-box aspect ratio")
          .Pair("hue", [](O& o) -> auto& { return o.hue_min; }, [](O& o) -> auto& { return o.hue_max; },
                "[min, max] on OpenCV's 0–180 hue scale (colour cue)")
          .Int("min_saturation", [](O& o) -> auto& { return o.min_saturation; }, 0, 255, "colour cue, 0–255")
          .Int("min_value", [](O& o) -> auto& { return o.min_value; }, 0, 255, "colour cue, 0–255")
          .Pair("silhouette_direction", [](O& o) -> auto& { return o.silhouette_dx; },
                [](O& o) -> auto& { return o.silhouette_dy; }, "[dx, dy]: image direction of the tip")
          .Num("silhouette_radius", [](O& o) -> auto& { return o.silhouette_radius; },
               "px around the extremal point averaged for the tip")
          .Choice("refine", [](O& o) -> auto& { return o.refine; },
                  std::vector<std::pair<std::string, Refine>>{{"circle", Refine::kCircle},
                                                             {"centroid", Refine::kCentroid}},
                  "sub-pixel refinement of a bright tip")
          .Num("max_outline_gap", [](O& o) -> auto& { return o.max_outline_gap; },
               "degrees: a tip whose outline misses a wider arc is rejected")
          .Num("circle_switch", [](O& o) -> auto& { return o.circle_switch; },
               "px: the circle's centre replaces the centroid beyond this")
          .Num("min_quality", [](O& o) -> auto& { return o.min_quality; }, "detections of lower quality are rejected")
          .Num("still_radius", [](O& o) -> auto& { return o.still_radius; },
               "px: the tip stays within this through a settled configuration")
          .Int("min_detections", [](O& o) -> auto& { return o.min_detections; }, 1, 100000,
               "paired detections per settled configuration")
          .Num("min_found_fraction", [](O& o) -> auto& { return o.min_found_fraction; },
               "of a configuration's frames, per camera, with the tip found")
          .Num("max_spread", [](O& o) -> auto& { return o.max_spread; },
               "px: a larger median deviation of a configuration's detections drops it");
  return table;
}

const KeyTable<solver::ValidationOptions>& ValidationKeys() {
  using O = solver::ValidationOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Int("folds", [](O& o) -> auto& { return o.folds; }, 0, 1000, "k of k-fold; 0 turns validation off")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "which configurations go to which fold")
          .Num("generalise_ratio", [](O& o) -> auto& { return o.generalise_ratio; },
               "held-out RMS over the fit's image-space σ̂ above this: does not generalise")
          .Text("group_by", [](O& o) -> auto& { return o.group_by; },
                "a samples column: leave one group out instead of k-fold, scored per group");
  return table;
}

const KeyTable<sim::RecordingOptions>& RecordingKeys() {
  using O = sim::RecordingOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("fps", [](O& o) -> auto& { return o.fps; }, "frames per second, both cameras")
          .Num("dwell", [](O& o) -> auto& { return o.dwell; }, "s held still at each configuration")
          .Num("arm_speed", [](O& o) -> auto& { return o.arm_speed; }, "rad/s, fastest joint's peak speed")
          .Num("head_speed", [](O& o) -> auto& { return o.head_speed; }, "rad/s, camera axes' peak speed")
          .Num("min_move", [](O& o) -> auto& { return o.min_move; }, "s, shortest move")
          .Num("log_rate", [](O& o) -> auto& { return o.log_rate; }, "Hz, joint log")
          .Int("encoder_bits", [](O& o) -> auto& { return o.encoder_bits; }, 8, 32,
               "quantisation of every reading: 2π / 2^bits")
          .Num("encoder_noise", [](O& o) -> auto& { return o.encoder_noise; }, "rad, Gaussian, per logged reading")
          .Num("clock_offset", [](O& o) -> auto& { return o.clock_offset; }, "s, joint-log clock minus video clock")
          .Num("clock_drift", [](O& o) -> auto& { return o.clock_drift; },
               "s/s the joint-log clock gains on the video clock")
          .Num("clock_jitter", [](O& o) -> auto& { return o.clock_jitter; }, "s, Gaussian jitter of each frame time")
          .Choice("codec", [](O& o) -> auto& { return o.codec; },
                  std::vector<std::pair<std::string, std::string>>{{"MJPG", "MJPG"}, {"FFV1", "FFV1"}},
                  "MJPG (lossy) or FFV1 (lossless)")
          .Num("sensor_noise", [](O& o) -> auto& { return o.sensor_noise; }, "grey levels, Gaussian per pixel")
          .Flag("motion_blur", [](O& o) -> auto& { return o.motion_blur; }, "average sub-frames while moving")
          .Num("exposure", [](O& o) -> auto& { return o.exposure; }, "s the blur spans; 0: half a frame period")
          .Int("blur_subframes", [](O& o) -> auto& { return o.blur_subframes; }, 2, 64,
               "sub-frames averaged over the exposure while moving")
          .Num("rolling_shutter", [](O& o) -> auto& { return o.rolling_shutter; },
               "s from the first row's exposure to the last's; 0: global shutter")
          .Num("flicker", [](O& o) -> auto& { return o.flicker; }, "relative amplitude of a lighting flicker")
          .Flag("distractor", [](O& o) -> auto& { return o.distractor; }, "a ball moving through the view")
          .Num("distractor_radius", [](O& o) -> auto& { return o.distractor_radius; }, "m")
          .Num("tip_radius", [](O& o) -> auto& { return o.tip_radius; }, "m")
          .Num("link_radius", [](O& o) -> auto& { return o.link_radius; }, "m")
          .Num("pointer_radius", [](O& o) -> auto& { return o.pointer_radius; }, "m, the pointer carrying the tip")
          .Num("background_depth", [](O& o) -> auto& { return o.background_depth; },
               "m, the textured room's walls on every base axis")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "same seed, same files");
  return table;
}

const KeyTable<sim::NoiseOptions>& NoiseKeys() {
  using O = sim::NoiseOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("sigma", [](O& o) -> auto& { return o.sigma; }, "image units, per coordinate")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "same seed, same samples");
  return table;
}

const KeyTable<tracker::MotionOptions>& TrackerMotionKeys() {
  using O = tracker::MotionOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Flag("enabled", [](O& o) -> auto& { return o.enabled; }, "samples from the frames of the moving arm too")
          .Num("max_speed_px", [](O& o) -> auto& { return o.max_speed_px; },
               "px: a longer streak (beyond its width) is dropped as blurred")
          .Num("search_radius", [](O& o) -> auto& { return o.search_radius; },
               "px searched around the predicted position, plus the travel since the last frame")
          .Num("max_disagreement", [](O& o) -> auto& { return o.max_disagreement; },
               "px: the forward and backward passes further apart drop the frame")
          .Num("max_touched", [](O& o) -> auto& { return o.max_touched; },
               "share of the ring around a streak unlike the background that drops the frame")
          .Num("sigma_still", [](O& o) -> auto& { return o.sigma_still; }, "px, one frame's noise for a still tip, as it weighs")
          .Num("blur_noise", [](O& o) -> auto& { return o.blur_noise; },
               "a frame's sigma = hypot(sigma_still, blur_noise * streak, fit_noise * fit residual)")
          .Num("fit_noise", [](O& o) -> auto& { return o.fit_noise; },
               "px per grey level of the template fit's RMS residual, in a frame's sigma")
          .Num("max_fit_residual", [](O& o) -> auto& { return o.max_fit_residual; },
               "grey levels: a template fit with a larger RMS residual drops the frame")
          .Num("detect_travel", [](O& o) -> auto& { return o.detect_travel; },
               "px per frame: a slower tip is placed by the settled detector, not the template (0: never)")
          .Num("sigma_detected", [](O& o) -> auto& { return o.sigma_detected; },
               "px, a frame's sigma when both cameras' tips were placed by the settled detector")
          .Num("still_radius", [](O& o) -> auto& { return o.still_radius; },
               "px: a frame whose tip lies this near its move's still tip in both cameras is no sample (0: every frame is)")
          .Int("max_buffered_frames", [](O& o) -> auto& { return o.max_buffered_frames; }, 0, 100000,
               "moving-arm frames held per camera until their move is followed");
  return table;
}

const KeyTable<sim::MotionSampleOptions>& MotionKeys() {
  using O = sim::MotionSampleOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("exposure", [](O& o) -> auto& { return o.exposure; }, "s; the tip's blur is its travel over it")
          .Num("blur_noise", [](O& o) -> auto& { return o.blur_noise; },
               "a moving frame's σ is hypot(noise.sigma, blur_noise · blur)")
          .Num("max_blur", [](O& o) -> auto& { return o.max_blur; }, "px; frames with longer streaks are dropped")
          .Num("margin", [](O& o) -> auto& { return o.margin; }, "px the tip must lie inside both images")
          .Num("move_noise", [](O& o) -> auto& { return o.move_noise; },
               "px per coordinate: an error shared by all frames of one move, drawn once a move");
  return table;
}

const KeyTable<plan::Options>& PlanKeys() {
  using O = plan::Options;
  using plan::Criterion;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Int("count", [](O& o) -> auto& { return o.count; }, 1, 100000, "configurations to choose")
          .Choice("criterion", [](O& o) -> auto& { return o.criterion; },
                  std::vector<std::pair<std::string, Criterion>>{{"d", Criterion::kD},
                                                                {"a_intrinsics", Criterion::kAIntrinsics},
                                                                {"a_tip", Criterion::kATip},
                                                                {"nai", Criterion::kNoiseAmplification}},
                  "what the design optimises (docs/PLAN.md)")
          .Int("candidates", [](O& o) -> auto& { return o.candidates; }, 1, 2000000,
               "visible candidate configurations to choose from")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "same seed, same plan")
          .Num("margin", [](O& o) -> auto& { return o.margin; }, "px the tip stays inside both images")
          .Num("min_tip_px", [](O& o) -> auto& { return o.min_tip_px; }, "px: the tip's apparent radius, at least")
          .Num("max_tip_px", [](O& o) -> auto& { return o.max_tip_px; }, "px: the tip's apparent radius, at most")
          .Int("head_poses", [](O& o) -> auto& { return o.head_poses; }, 1, 10000,
               "distinct head poses among the candidates")
          .Int("min_run", [](O& o) -> auto& { return o.min_run; }, 1, 100000,
               "configurations per still head, at least")
          .Int("max_run", [](O& o) -> auto& { return o.max_run; }, 1, 100000,
               "configurations per still head, at most")
          .Int("coverage_x", [](O& o) -> auto& { return o.coverage_x; }, 1, 100, "image coverage grid, columns")
          .Int("coverage_y", [](O& o) -> auto& { return o.coverage_y; }, 1, 100, "image coverage grid, rows")
          .Num("coverage_share", [](O& o) -> auto& { return o.coverage_share; },
               "a cell takes at most this times its even share")
          .Int("exchange_passes", [](O& o) -> auto& { return o.exchange_passes; }, 0, 100,
               "exchange passes after the greedy design")
          .Int("num_threads", [](O& o) -> auto& { return o.num_threads; }, 1, 256, "threads")
          .Num("link_radius", [](O& o) -> auto& { return o.body.link_radius; }, "m, for the occlusion test")
          .Num("pointer_radius", [](O& o) -> auto& { return o.body.pointer_radius; }, "m")
          .Num("tip_radius", [](O& o) -> auto& { return o.body.tip_radius; }, "m");
  return table;
}

const KeyTable<robot::LiveOptions>& LiveKeys() {
  using O = robot::LiveOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Text("robot", [](O& o) -> auto& { return o.robot; }, "tcp://HOST:PORT of the robot protocol")
          .Text("left", [](O& o) -> auto& { return o.left; }, "the left camera: camera:N, a URL, a GStreamer pipeline")
          .Text("right", [](O& o) -> auto& { return o.right; }, "the right camera")
          .Num("dwell", [](O& o) -> auto& { return o.dwell; }, "s (robot clock) still at each configuration")
          .Num("move_timeout", [](O& o) -> auto& { return o.move_timeout; },
               "s (robot clock) before a move counts as not reached")
          .Num("connect_timeout", [](O& o) -> auto& { return o.connect_timeout; }, "s to reach robot and cameras")
          .Int("head_run", [](O& o) -> auto& { return o.head_run; }, 0, 100000,
               "configurations per head pose (0: plan.min_run)")
          .Flag("window", [](O& o) -> auto& { return o.window; }, "show the overlay in a window");
  return table;
}

const KeyTable<robot::LiveStop>& LiveStopKeys() {
  using O = robot::LiveStop;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("tip_std", [](O& o) -> auto& { return o.tip_std; },
               "stop at this predicted tip uncertainty (1σ, median, length units)")
          .Int("max_configurations", [](O& o) -> auto& { return o.max_configurations; }, 1, 1000000,
               "stop after this many configurations")
          .Num("max_time", [](O& o) -> auto& { return o.max_time; }, "s: stop after this long");
  return table;
}

const KeyTable<robot::WatchOptions>& WatchKeys() {
  using O = robot::WatchOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("alarm_probability", [](O& o) -> auto& { return o.alarm_probability; },
               "a residual less likely than this under the model's noise is a drift alarm")
          .Int("explain_samples", [](O& o) -> auto& { return o.explain_samples; }, 1, 1000,
               "samples after an alarm that name the parameter group that moved")
          .Int("recalibrate_after", [](O& o) -> auto& { return o.recalibrate_after; }, 0, 100000,
               "samples after an alarm before recalibrating (0: plan.count)");
  return table;
}

const KeyTable<robot::SimRobotOptions>& SimRobotKeys() {
  using O = robot::SimRobotOptions;
  static const KeyTable<O> table =
      KeyTable<O>()
          .Num("state_rate", [](O& o) -> auto& { return o.state_rate; }, "Hz: states sent")
          .Num("joint_speed", [](O& o) -> auto& { return o.joint_speed; }, "rad/s: a joint's peak speed")
          .Num("joint_accel", [](O& o) -> auto& { return o.joint_accel; }, "rad/s²: a joint's peak acceleration")
          .Num("head_speed", [](O& o) -> auto& { return o.head_speed; }, "rad/s: the camera axes' peak speed")
          .Num("head_accel", [](O& o) -> auto& { return o.head_accel; }, "rad/s²")
          .Int("jpeg_quality", [](O& o) -> auto& { return o.jpeg_quality; }, 1, 100, "of the MJPEG frames")
          .Flag("stamp_exposure", [](O& o) -> auto& { return o.stamp_exposure; },
                "each frame carries its exposure time on the robot's clock (docs/ROBOT_PROTOCOL.md)");
  return table;
}

}  // namespace autocal::config
