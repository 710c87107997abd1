#include "live/options.h"

namespace autocal::live {

// The keys keep the names configs have always used; docs/LIVE.md describes
// each (a test checks that it names them all).

const OptionTable<LiveOptions>& LiveOptionTable() {
  using O = LiveOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Text("robot", [](O& o) -> auto& { return o.robot; },
                "tcp://HOST:PORT of the robot protocol, or ros:/// (or a map {ros: {…}}: a ROS 1 robot)")
          .Text("left", [](O& o) -> auto& { return o.left; }, "the left camera: camera:N, a URL, a GStreamer pipeline")
          .Text("right", [](O& o) -> auto& { return o.right; }, "the right camera")
          .Num("dwell", [](O& o) -> auto& { return o.dwell; }, "s (robot clock) still at each configuration")
          .Num("move_timeout", [](O& o) -> auto& { return o.move_timeout; },
               "s (robot clock) before a move counts as not reached")
          .Num("connect_timeout", [](O& o) -> auto& { return o.connect_timeout; }, "s to reach robot and cameras")
          .Int("head_run", [](O& o) -> auto& { return o.head_run; }, 0, 100000,
               "configurations per head pose (0: plan.min_run)")
          .Flag("window", [](O& o) -> auto& { return o.window; }, "show the overlay in a window");
  return table;
}

const OptionTable<LiveStop>& LiveStopOptionTable() {
  using O = LiveStop;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Num("tip_std", [](O& o) -> auto& { return o.tip_std; },
               "stop at this predicted tip uncertainty (1σ, median, length units)")
          .Int("max_configurations", [](O& o) -> auto& { return o.max_configurations; }, 1, 1000000,
               "stop after this many configurations")
          .Num("max_time", [](O& o) -> auto& { return o.max_time; }, "s: stop after this long");
  return table;
}

const OptionTable<WatchOptions>& WatchOptionTable() {
  using O = WatchOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Num("alarm_probability", [](O& o) -> auto& { return o.alarm_probability; },
               "a residual less likely than this under the model's noise is a drift alarm")
          .Int("explain_samples", [](O& o) -> auto& { return o.explain_samples; }, 1, 1000,
               "samples after an alarm that name the parameter group that moved")
          .Int("recalibrate_after", [](O& o) -> auto& { return o.recalibrate_after; }, 0, 100000,
               "samples after an alarm before recalibrating (0: plan.count)");
  return table;
}

const OptionTable<RosRobotOptions>& RosRobotOptionTable() {
  using O = RosRobotOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .Text("joint_states", [](O& o) -> auto& { return o.joint_states; }, "sensor_msgs/JointState topic")
          .Text("left_image", [](O& o) -> auto& { return o.left_image; },
                "the left camera's Image topic (or CompressedImage on its /compressed)")
          .Text("right_image", [](O& o) -> auto& { return o.right_image; }, "the right camera's")
          .Text("command", [](O& o) -> auto& { return o.command; }, "trajectory_msgs/JointTrajectory topic of the arm")
          .Text("head_command", [](O& o) -> auto& { return o.head_command; },
                "the camera axes' JointTrajectory topic (empty: command)")
          .Num("tolerance", [](O& o) -> auto& { return o.tolerance; }, "rad: a move is reached this close to its target")
          .Num("settle", [](O& o) -> auto& { return o.settle; }, "s: … held over this long")
          .Num("speed", [](O& o) -> auto& { return o.speed; }, "rad/s: a move's time_from_start from its travel");
  return table;
}

}  // namespace autocal::live
