// Samples from every frame, at the samples level: the arm follows a
// recording's path (sim/recording.h), each camera frame at time t sees the
// true tip where the arm is at t on the video clock, and the joint log runs on
// its own clock, clock_offset ahead, as a recording writes it. Each frame with
// the head still and the tip in both images gives a sample with its frame
// time (a settled configuration one, as the tracker gives: its middle frame,
// at σ = noise), the log, readings interpolated at t + assumed_offset, and a noise σ
// that grows with the tip's blur (its image travel during the exposure):
//   σ = hypot(noise, blur_noise · blur)   (px per coordinate)
// The measured position is the blur streak's centre (the exposure's mean
// image position, so curved motion is measured as a camera would) plus
// Gaussian noise of that σ. Frames whose blur exceeds max_blur are dropped
// and counted. A moving frame's sample carries its move (model::Sample::move:
// the configuration moved to), and, with move_noise > 0, an error shared by
// all of one move's frames (per camera and coordinate, drawn once a move),
// as a tracker's error from the tip's shading or the background behind a
// streak is; its σ is not in the sample's sigma, which is the frame's own.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/options.h"
#include "model/loop.h"
#include "model/rig.h"
#include "model/trajectory.h"
#include "sim/recording.h"

namespace autocal::sim {


struct MotionSampleSet {
  std::vector<model::Sample> samples;  // timed, each with its sigma and weight
  std::shared_ptr<const model::JointTrajectory> log;
  int frames = 0;        // frame times along the path
  int moving = 0;        // samples from frames with the arm moving
  int settled = 0;       // samples of settled configurations (one each)
  int head_moving = 0;   // frames left out because the head moved
  int blurred = 0;       // frames dropped for blur
  int unseen = 0;        // frames with the tip outside an image or behind a camera
};

// `truth` may be timed or not; its time offsets are not used (the clocks are
// recording.clock_offset apart). fps, dwell, speeds, log rate, encoder and
// clock jitter come from `recording`.
MotionSampleSet SimulateMotionSamples(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configurations,
                                      const RecordingOptions& recording, const MotionSampleOptions& options);

}  // namespace autocal::sim
