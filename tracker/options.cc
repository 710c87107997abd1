#include "tracker/options.h"

#include <cmath>

namespace autocal::tracker {

const char* CueName(Cue cue) {
  switch (cue) {
    case Cue::kBright: return "bright";
    case Cue::kColour: return "colour";
    case Cue::kSilhouette: return "silhouette";
  }
  return "?";
}

bool ParseCue(const std::string& name, Cue* cue) {
  for (Cue c : {Cue::kBright, Cue::kColour, Cue::kSilhouette})
    if (name == CueName(c)) {
      *cue = c;
      return true;
    }
  return false;
}

const char* RefineName(Refine refine) { return refine == Refine::kCircle ? "circle" : "centroid"; }

bool ParseRefine(const std::string& name, Refine* refine) {
  for (Refine r : {Refine::kCentroid, Refine::kCircle})
    if (name == RefineName(r)) {
      *refine = r;
      return true;
    }
  return false;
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

}  // namespace autocal::tracker
