// A start found from the data (solver.initialize: auto, the default).
//
// A real rig's nominal camera poses are tape-measure guesses, often hundreds of
// pixels off; LM from there can stall or fall into another minimum. Before the
// solve, each camera's pose (and, with auto_focal, its focal length) is fitted
// to the measured pixels of the nominal arm's tip positions with OpenCV's
// robust PnP (RANSAC against mistracked samples), then mapped onto the head's
// parameters (model/camera_pose.h):
//   left:  base_from_left(θ_L) = Rot(z, θ_L)·M, M = Ã2(0)·Ã3 constant, so the
//          tips turned by −θ_L are seen by one pose, M⁻¹: exact.
//   right: right_from_base(θ_R) = N·Rot(z, θ_R)·C with N = Ã0·Rot(z, θ̃1)·Trans(z, s̃1)
//          and C the rest of Ã1 (the right axis's place, kept nominal): the
//          tips moved by Rot(z, θ_R)·C are seen by one pose, N. With a Hayati
//          Ã1 (no s̃1) the shift along the right axis stays nominal.
// A camera is left as it is when any of its pose parameters is fixed (its
// pose is then known), when it is one-dimensional, or when fewer than six
// samples see it. The start is used only when it fits the data better.
#pragma once

#include <string>

#include "model/loop.h"
#include "model/rig.h"
#include "solver/calibration.h"

namespace autocal::app {

struct Start {
  model::Rig rig;                  // the start the solver gets
  double rms_nominal = 0;          // image RMS (px) of the nominal rig over the samples it can project
  double rms_start = 0;            // … of `rig`
  int unprojected_nominal = 0;     // samples the nominal rig puts behind a camera
  int unprojected_start = 0;
  int samples = 0;
  bool initialized = false;        // `rig` differs from the nominal rig
  std::string note;                // what was done, one line per camera, for a person
  // The nominal rig is far from the data: RMS over 20 px, or a tenth of the
  // samples behind a camera.
  bool NominalFarFromData() const;
};

Start FindStart(const model::Rig& nominal, const std::vector<model::Sample>& samples,
                solver::CalibrationOptions::Initialize mode, const std::string& unit = "m");

// The image RMS of a rig over the samples it can project, and how many it
// cannot (tip behind a camera).
double ImageRms(const model::Rig& rig, const std::vector<model::Sample>& samples, int* unprojected);

}  // namespace autocal::app
