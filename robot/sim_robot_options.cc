#include "robot/sim_robot_options.h"

#include <cmath>

namespace autocal::robot {

const Names<Fault::Kind>& FaultKindNames() {
  using K = Fault::Kind;
  static const Names<K> names{{K::kDropFrames, "drop_frames"}, {K::kCameraOutage, "camera_outage"},
                              {K::kJointGap, "joint_gap"},     {K::kRefuseMove, "refuse_move"},
                              {K::kNeverReach, "never_reach"}, {K::kBump, "bump"}};
  return names;
}

bool SimRobotOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(state_rate >= 1 && state_rate <= 5000)) return fail("state_rate must lie in 1 … 5000 Hz");
  if (!(joint_speed > 0 && joint_accel > 0 && head_speed > 0 && head_accel > 0))
    return fail("joint_speed, joint_accel, head_speed and head_accel must be positive");
  if (jpeg_quality < 1 || jpeg_quality > 100) return fail("jpeg_quality must lie in 1 … 100");
  for (const Fault& f : faults) {
    if (!(f.at >= 0) || !(f.duration >= 0)) return fail("a fault's at and duration must be ≥ 0 s");
    if (!(f.fraction > 0 && f.fraction <= 1)) return fail("a fault's fraction must lie in (0, 1]");
    if ((f.kind == Fault::Kind::kRefuseMove || f.kind == Fault::Kind::kNeverReach) && f.move < 1)
      return fail("refuse_move and never_reach name a move from 1 on");
  }
  return true;
}

// The keys keep the names configs have always used; docs/LIVE.md describes
// each (a test checks that it names them all).

const OptionTable<SimRobotOptions>& SimRobotOptionTable() {
  using O = SimRobotOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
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

}  // namespace autocal::robot
