// What `autocal sim-robot` simulates (the config's `sim_robot:` section): the
// arm's speeds, the states' rate, the cameras' stamps and the faults, with
// the option table (base/options.h). The robot itself is robot/sim_robot.h.
#pragma once

#include <string>
#include <vector>

#include "base/names.h"
#include "base/options.h"

namespace autocal::robot {

struct Fault {
  enum class Kind { kDropFrames, kCameraOutage, kJointGap, kRefuseMove, kNeverReach, kBump };
  Kind kind = Kind::kDropFrames;
  double at = 0;        // s after the start (drop_frames, camera_outage, joint_gap, bump)
  double duration = 0;  // s (drop_frames, camera_outage, joint_gap)
  int camera = 2;       // 0 left, 1 right, 2 both (drop_frames, camera_outage)
  double fraction = 1;  // of the frames dropped (drop_frames)
  long move = 0;        // the n-th move from 1 (refuse_move, never_reach)
  std::string parameter;  // bump: a parameter name of the rig
  double delta = 0;       // bump: added to its true value
};
const Names<Fault::Kind>& FaultKindNames();  // "drop_frames", "camera_outage", …

struct SimRobotOptions {
  double state_rate = 200;   // Hz, states sent
  double joint_speed = 1.5;  // rad/s, a joint's peak speed
  double joint_accel = 6.0;  // rad/s², a joint's peak acceleration
  double head_speed = 1.0, head_accel = 4.0;  // the camera axes'
  int jpeg_quality = 95;
  // Each frame carries the middle of its exposure on the robot's clock
  // (robot::kExposureMarker); off, the cameras are like most webcams.
  bool stamp_exposure = true;
  std::vector<Fault> faults;

  bool IsValid(std::string* error) const;
};

const OptionTable<SimRobotOptions>& SimRobotOptionTable();  // sim_robot: (but faults)

}  // namespace autocal::robot
