// The simulations' settings (the config's data.simulate: recording, noise
// and motion), with their option tables (base/options.h).
#pragma once

#include <cstdint>
#include <string>

#include "base/names.h"
#include "base/options.h"

namespace autocal::sim {

// data.simulate.recording: a rendered stereo recording (sim/recording.h).
struct RecordingOptions {
  double fps = 30.0;              // frames per second, both cameras
  double dwell = 0.5;             // s held still at each configuration
  double arm_speed = 3.0;         // rad/s, fastest joint's peak speed during a move
  double head_speed = 1.0;        // rad/s, camera axes' peak speed
  double min_move = 0.4;          // s, shortest move
  double log_rate = 200.0;        // Hz, joint log
  int encoder_bits = 18;          // quantisation of every reading: 2π / 2^bits
  double encoder_noise = 2e-5;    // rad, Gaussian, per logged reading
  double clock_offset = 0.013;    // s, joint-log clock minus video clock at the video's start
  double clock_drift = 0;         // s/s the joint-log clock gains (1e-5: 10 ppm): log = (video + offset)(1 + drift)
  double clock_jitter = 0.0005;   // s, Gaussian jitter of each frame time
  std::string codec = "MJPG";     // MJPG (lossy) or FFV1 (lossless)
  double sensor_noise = 0.0;      // grey levels (0–255), Gaussian per pixel: the read noise
  double shot_noise = 0.0;        // grey levels at full scale (255): the photon noise, σ² ∝ the pixel's level
  int jpeg_quality = 0;           // 1–100: each frame JPEG-compressed so by the camera before the codec; 0: not
  double vignetting = 0.0;        // share of the light lost at the image's corners (falling off as the radius²)
  double defocus = 0.0;           // px: σ of a Gaussian point-spread function (a soft lens), before the noise
  bool motion_blur = true;        // average sub-frames while moving
  double exposure = 0;            // s; 0: half a frame period. The blur spans it, centred on the frame time
  int blur_subframes = 3;         // sub-frames averaged over the exposure while moving (more: a smooth streak)
  double rolling_shutter = 0;     // s from the first row's exposure to the last's (0: global shutter)
  double flicker = 0.0;           // relative amplitude of a 100 Hz-aliased lighting flicker
  double exposure_step = 0.0;     // relative change of the exposure at exposure_step_at (a light switched on: 0.3)
  double exposure_step_at = 0.0;  // s into the recording
  double auto_exposure = 0.0;     // s: time constant of an auto-exposure loop undoing the step; 0: none
  bool distractor = false;        // a bright ball moving through the view
  double distractor_radius = 0.03;  // m; at the tip's radius it looks like a tip wherever it is seen
  double tip_radius = 0.008;      // m
  double link_radius = 0.035;     // m
  double pointer_radius = 0.002;  // m, the pointer carrying the tip
  double background_depth = 3.0;  // m, the textured room's walls on every base axis
  std::uint64_t seed = 1;
  std::string world = "none";     // the preset the imaging keys started from (ApplyWorld)

  bool IsValid(std::string* error) const;
  // The exposure's gain at time t (1 but for exposure_step).
  double ExposureGain(double t) const;
};
const Names<std::string>& CodecNames();  // "MJPG", "FFV1"
// The imaging presets of recording.world: "none" (a sharp lens, steady
// light, the codec alone), "lab", "factory", "harsh".
const Names<std::string>& WorldNames();
// Sets the imaging keys of preset `world` (WorldNames) in *o, and o->world;
// the config's own keys are read after it and override it.
void ApplyWorld(const std::string& world, RecordingOptions* o);
const OptionTable<RecordingOptions>& RecordingOptionTable();

// data.simulate.noise: samples without video (sim/samples.h).
struct NoiseOptions {
  double sigma = 0.0;      // standard deviation of each image coordinate (image units)
  std::uint64_t seed = 1;  // same seed, same samples

  // Returns true when valid; otherwise writes one sentence naming the option.
  bool IsValid(std::string* error) const;
};
const OptionTable<NoiseOptions>& NoiseOptionTable();

// data.simulate.motion: a sample from every frame along a recording's path
// (sim/motion.h).
struct MotionSampleOptions {
  double noise = 0.05;         // px per coordinate, a still tip in one frame
  double exposure = 0.004;     // s
  double blur_noise = 0.1;     // σ grows by this share of the blur length
  double max_blur = 8.0;       // px: longer streaks are dropped
  double assumed_offset = 0;   // s: the offset the samples' readings are interpolated with
  bool moving = true;          // false: only the settled configurations' samples
  double margin = 2.0;         // px inside the image
  double move_noise = 0;       // px per coordinate: an error shared by one move's frames
  std::uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};
const OptionTable<MotionSampleOptions>& MotionSampleOptionTable();

}  // namespace autocal::sim
