#include "sim/options.h"

namespace autocal::sim {

const Names<std::string>& CodecNames() {
  static const Names<std::string> names{{"MJPG", "MJPG"}, {"FFV1", "FFV1"}};
  return names;
}

const Names<std::string>& WorldNames() {
  static const Names<std::string> names{
      {"none", "none"}, {"lab", "lab"}, {"factory", "factory"}, {"harsh", "harsh"}};
  return names;
}

void ApplyWorld(const std::string& world, RecordingOptions* o) {
  o->world = world;
  if (world == "none") return;
  // A lab: an industrial camera indoors, steady light, a good lens slightly
  // off focus. A factory: mains-driven lights, a lower-quality stream, a
  // light switched on half a minute in and the camera's auto-exposure
  // taking it back, a reflection moving about. Harsh: all of it worse.
  const int level = world == "lab" ? 0 : world == "factory" ? 1 : 2;
  const double read[] = {1.5, 2.0, 3.0}, shot[] = {2.0, 3.0, 4.0}, vignetting[] = {0.15, 0.25, 0.35},
               defocus[] = {0.5, 0.7, 1.0}, flicker[] = {0.01, 0.03, 0.05}, step[] = {0, 0.2, 0.3};
  const int quality[] = {90, 80, 70};
  o->sensor_noise = read[level];
  o->shot_noise = shot[level];
  o->jpeg_quality = quality[level];
  o->vignetting = vignetting[level];
  o->defocus = defocus[level];
  o->flicker = flicker[level];
  o->exposure_step = step[level];
  o->exposure_step_at = level > 0 ? 30.0 : 0.0;
  o->auto_exposure = level > 0 ? 2.0 : 0.0;
  o->distractor = level > 0;
  if (level > 0) o->distractor_radius = 0.008;  // the tip's size: it looks like a tip wherever it is seen
}

// The keys keep the names configs have always used; docs/CONFIG.md and
// docs/RECORDING.md describe each (a test checks that they name them all).

const OptionTable<RecordingOptions>& RecordingOptionTable() {
  using O = RecordingOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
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
                  CodecNames(),
                  "MJPG (lossy) or FFV1 (lossless)")
          .Num("sensor_noise", [](O& o) -> auto& { return o.sensor_noise; },
               "grey levels, Gaussian per pixel (the read noise)")
          .Num("shot_noise", [](O& o) -> auto& { return o.shot_noise; },
               "grey levels at full scale: photon noise, its variance in proportion to the pixel's level")
          .Int("jpeg_quality", [](O& o) -> auto& { return o.jpeg_quality; }, 0, 100,
               "each frame JPEG-compressed at this quality by the camera, before the codec; 0: not")
          .Num("vignetting", [](O& o) -> auto& { return o.vignetting; },
               "share of the light lost at the image's corners, falling off with the radius squared")
          .Num("defocus", [](O& o) -> auto& { return o.defocus; },
               "px, σ of a Gaussian point-spread function (a soft lens); 0: sharp")
          .Flag("motion_blur", [](O& o) -> auto& { return o.motion_blur; }, "average sub-frames while moving")
          .Num("exposure", [](O& o) -> auto& { return o.exposure; }, "s the blur spans; 0: half a frame period")
          .Int("blur_subframes", [](O& o) -> auto& { return o.blur_subframes; }, 2, 64,
               "sub-frames averaged over the exposure while moving")
          .Num("rolling_shutter", [](O& o) -> auto& { return o.rolling_shutter; },
               "s from the first row's exposure to the last's; 0: global shutter")
          .Num("flicker", [](O& o) -> auto& { return o.flicker; }, "relative amplitude of a lighting flicker")
          .Num("exposure_step", [](O& o) -> auto& { return o.exposure_step; },
               "relative change of the exposure at exposure_step_at (0.3: 30 % brighter)")
          .Num("exposure_step_at", [](O& o) -> auto& { return o.exposure_step_at; }, "s into the recording")
          .Num("auto_exposure", [](O& o) -> auto& { return o.auto_exposure; },
               "s: time constant of an auto-exposure loop that undoes the step; 0: none")
          .Flag("distractor", [](O& o) -> auto& { return o.distractor; }, "a ball moving through the view")
          .Num("distractor_radius", [](O& o) -> auto& { return o.distractor_radius; }, "m")
          .Num("tip_radius", [](O& o) -> auto& { return o.tip_radius; }, "m")
          .Num("link_radius", [](O& o) -> auto& { return o.link_radius; }, "m")
          .Num("pointer_radius", [](O& o) -> auto& { return o.pointer_radius; }, "m, the pointer carrying the tip")
          .Num("background_depth", [](O& o) -> auto& { return o.background_depth; },
               "m, the textured room's walls on every base axis")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "same seed, same files")
          .Choice("world", [](O& o) -> auto& { return o.world; }, WorldNames(),
                  "imaging preset the keys start from: none, lab, factory or harsh (docs/RECORDING.md)");
  return table;
}

const OptionTable<NoiseOptions>& NoiseOptionTable() {
  using O = NoiseOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Num("sigma", [](O& o) -> auto& { return o.sigma; }, "image units, per coordinate")
          .Int("seed", [](O& o) -> auto& { return o.seed; }, 0, 2147483647, "same seed, same samples");
  return table;
}

const OptionTable<MotionSampleOptions>& MotionSampleOptionTable() {
  using O = MotionSampleOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Num("exposure", [](O& o) -> auto& { return o.exposure; }, "s; the tip's blur is its travel over it")
          .Num("blur_noise", [](O& o) -> auto& { return o.blur_noise; },
               "a moving frame's σ is hypot(noise.sigma, blur_noise · blur)")
          .Num("max_blur", [](O& o) -> auto& { return o.max_blur; }, "px; frames with longer streaks are dropped")
          .Num("margin", [](O& o) -> auto& { return o.margin; }, "px the tip must lie inside both images")
          .Num("move_noise", [](O& o) -> auto& { return o.move_noise; },
               "px per coordinate: an error shared by all frames of one move, drawn once a move");
  return table;
}

}  // namespace autocal::sim
