#include "tracker/options.h"

#include <cmath>

namespace autocal::tracker {

const Names<Cue>& CueNames() {
  static const Names<Cue> names{{Cue::kBright, "bright"}, {Cue::kColour, "colour"}, {Cue::kSilhouette, "silhouette"}};
  return names;
}

const Names<Refine>& RefineNames() {
  static const Names<Refine> names{{Refine::kCentroid, "centroid"}, {Refine::kCircle, "circle"}};
  return names;
}

const Names<BackgroundMethod>& BackgroundMethodNames() {
  using B = BackgroundMethod;
  static const Names<B> names{{B::kMedian, "median"}, {B::kMog2, "mog2"}, {B::kKnn, "knn"}, {B::kCnt, "cnt"}};
  return names;
}

bool Options::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(settle_tolerance > 0) || !(settle_time > 0) || !(max_log_gap > 0) || !(pair_tolerance > 0))
    return fail("settle_tolerance, settle_time, max_log_gap and pair_tolerance must be positive");
  if (!(settle_margin >= 0) || !(learning_time >= 0)) return fail("settle_margin and learning_time must be ≥ 0");
  if (!std::isfinite(log_offset)) return fail("log_offset must be a finite number of seconds");
  if (background_frames < 3) return fail("background_frames must be at least 3");
  if (max_buffered_frames < 1) return fail("max_buffered_frames must be at least 1");
  if (bright_threshold < 0 || bright_threshold > 255 || contrast_threshold < 1 || contrast_threshold > 255)
    return fail("bright_threshold must lie in 0–255 and contrast_threshold in 1–255");
  if (min_area < 1 || max_area < min_area) return fail("need 1 ≤ min_area ≤ max_area");
  if (!(min_fill > 0 && min_fill <= 1)) return fail("min_fill must lie in (0, 1]");
  if (!(max_elongation >= 1)) return fail("max_elongation must be at least 1");
  if (!(hue_min >= 0 && hue_min <= 180 && hue_max >= 0 && hue_max <= 180))
    return fail("hue_min and hue_max must lie in 0–180 (OpenCV's hue scale)");
  if (min_saturation < 0 || min_saturation > 255 || min_value < 0 || min_value > 255)
    return fail("min_saturation and min_value must lie in 0–255");
  if (!(std::hypot(silhouette_dx, silhouette_dy) > 0)) return fail("silhouette_direction must not be zero");
  if (!(silhouette_radius >= 0.5)) return fail("silhouette_radius must be at least 0.5 px");
  if (!(min_quality >= 0 && min_quality <= 1)) return fail("min_quality must lie in 0–1");
  if (!(still_radius > 0)) return fail("still_radius must be positive");
  if (!(circle_switch >= 0)) return fail("circle_switch must be ≥ 0");
  if (!(max_outline_gap > 0 && max_outline_gap <= 360)) return fail("max_outline_gap must lie in (0, 360] degrees");
  if (min_detections < 1) return fail("min_detections must be at least 1");
  if (!(min_found_fraction >= 0 && min_found_fraction <= 1)) return fail("min_found_fraction must lie in 0–1");
  if (!(max_spread > 0)) return fail("max_spread must be positive");
  if (motion.enabled && cue != Cue::kBright)
    return fail("motion.enabled follows a bright tip's streak: it needs cue: bright");
  if (!(motion.max_speed_px > 0)) return fail("motion.max_speed_px must be positive");
  if (!(motion.search_radius >= 3)) return fail("motion.search_radius must be at least 3 px");
  if (!(motion.max_disagreement > 0)) return fail("motion.max_disagreement must be positive");
  if (!(motion.max_touched >= 0 && motion.max_touched <= 1)) return fail("motion.max_touched must lie in 0–1");
  if (!(motion.sigma_still > 0)) return fail("motion.sigma_still must be positive");
  if (!(motion.blur_noise >= 0)) return fail("motion.blur_noise must be ≥ 0");
  if (!(motion.fit_noise >= 0)) return fail("motion.fit_noise must be ≥ 0");
  if (!(motion.max_fit_residual > 0)) return fail("motion.max_fit_residual must be positive");
  if (!(motion.detect_travel >= 0)) return fail("motion.detect_travel must be ≥ 0 (0: never)");
  if (!(motion.sigma_detected > 0)) return fail("motion.sigma_detected must be positive");
  if (!(motion.still_radius >= 0)) return fail("motion.still_radius must be ≥ 0 (0: every frame is a sample)");
  if (motion.max_buffered_frames < 0) return fail("motion.max_buffered_frames must be ≥ 0");
  return true;
}

// The keys keep the names configs have always used; docs/TRACKER.md describes
// each (a test checks that it names them all).

const OptionTable<Options>& TrackerOptionTable() {
  using O = Options;
  static const OptionTable<O> table =
      OptionTable<O>()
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
                  BackgroundMethodNames(),
                  "background model, learned per still-camera segment")
          .Int("background_frames", [](O& o) -> auto& { return o.background_frames; }, 3, 1000,
               "frames learned, evenly spaced over the learning phase")
          .Num("learning_time", [](O& o) -> auto& { return o.learning_time; },
               "s from a segment's start; 0 = the whole segment")
          .Int("max_buffered_frames", [](O& o) -> auto& { return o.max_buffered_frames; }, 1, 100000,
               "frames held while a background is learned")
          .Choice("cue", [](O& o) -> auto& { return o.cue; },
                  CueNames(),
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
                  RefineNames(),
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

const OptionTable<MotionOptions>& MotionOptionTable() {
  using O = MotionOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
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

}  // namespace autocal::tracker
