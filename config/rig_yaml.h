// The rig in YAML, one form for configs and results alike (docs/CONFIG.md,
// rig:): per link its convention, values, free list and limits; per camera
// its size, intrinsics, free list and, without a head, its pose; the markers
// and the tip's radius. Internal to config/: ParseRig throws ParseFailure.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "model/rig.h"

namespace autocal::config {

// The rig of a `rig:` mapping, checked (keys, conventions, values, free
// sets); throws ParseFailure at the node at fault.
model::Rig ParseRig(const YAML::Node& rig_node);

// The rig as a `rig:` mapping that ParseRig reads back to the same rig
// (every value in its shortest exact form; a fixed camera's pose as OpenCV
// extrinsics, to 1e-12).
void EmitRig(YAML::Emitter& out, const model::Rig& rig);

// Why a camera's focal length or aspect cannot be (not positive), "" when
// they can: for the nominal rig and a simulation's truth alike.
std::string CameraValueProblem(const model::Rig& rig, const std::string& cam);

// The free parameters that, with fixed cameras, place the base frame (the
// first arm's link 0, and its link 1's theta_off and s): they move with the
// cameras' poses, so none may be free. Empty for a head's cameras.
std::vector<std::string> FreeGaugeParameters(const model::Rig& rig);

// A camera's pose, base from camera (autocal's camera frame), from a `pose:`
// mapping: OpenCV extrinsics {rvec, tvec}, or {position, look_at, up} in base
// coordinates; throws ParseFailure.
Eigen::Isometry3d PoseOf(const YAML::Node& pose, const std::string& where);

}  // namespace autocal::config
