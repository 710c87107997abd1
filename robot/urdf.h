// An arm from its URDF (`autocal import urdf`): the joints from a base link to
// a tip link, read with urdfdom, turned into autocal's minimal D-H/Hayati chain
// (model/axes.h) with nominal values, joint limits, a free set that the
// closed loop can identify, and the URDF joint each link stands for.
//
// Supported: revolute and continuous joints (one link each) and fixed joints
// (folded into their neighbours). Refused with a sentence: prismatic, planar
// and floating joints (autocal's links turn about their joints) and mimic
// joints (their reading is another joint's, not a reading of their own).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/axes.h"
#include "model/rig.h"

namespace autocal::robot {

struct UrdfJoint {
  std::string name;
  // The path from the base: parent link frame → joint frame, then a turn of
  // the reading about `axis` (joint frame); fixed joints have is_fixed set.
  Eigen::Isometry3d parent_from_joint = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  bool is_fixed = false;
  std::pair<double, double> limits{-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited};
};

struct UrdfChain {
  std::string robot, base, tip;
  std::vector<UrdfJoint> path;        // every joint from base to tip, in order
  Eigen::Vector3d tip_offset{0, 0, 0};  // the tracked point in the tip link's frame
  int NumMoving() const;
};

// Reads the chain base → tip. On failure returns false with one sentence.
bool ReadUrdfChain(const std::string& path, const std::string& base, const std::string& tip,
                   const Eigen::Vector3d& tip_offset, UrdfChain* chain, std::string* error);

// The tracked point in the base frame for readings of the moving joints,
// composed from the URDF's own transforms (the reference the import is
// checked against).
Eigen::Vector3d ComposeTip(const UrdfChain& chain, const Eigen::VectorXd& readings);

struct ImportedArm {
  std::vector<model::LinkValues> links;             // arm.0 … arm.N
  std::vector<std::vector<std::string>> free;       // per link, the free parameter names
  std::vector<std::pair<double, double>> limits;    // per joint (arm.1 … arm.N)
  std::vector<std::string> joint_names;             // per joint: the URDF's names
  std::vector<std::string> comments;                // per link, what it stands for
  int unit_link = -1;                               // the link whose a is fixed to set the unit

  // An arm-only rig with these links: values rounded to 1e-12 (m or rad; the
  // description's round-off is not geometry, and 0.39225 reads better than
  // 0.39225000000000004), the free set and the joint limits.
  model::Rig ToRig() const;
};

// The chain as autocal links. The free set: arm.0 and arm.1's theta_off and
// s fixed (they place the base frame, which is the URDF's base link; a head
// with camera axes frees them, docs/CONFIG.md), every other link's
// parameters free, the tip's theta_off, s and a, and the longest link length
// fixed to set the unit (paper eq. 29).
ImportedArm ImportArm(const UrdfChain& chain, double parallel_tolerance = model::kParallelTolerance);

}  // namespace autocal::robot
