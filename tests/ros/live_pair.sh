#!/bin/sh
# `autocal sim-robot CONFIG --ros` serving the simulated robot, and `autocal
# live CONFIG --robot ros:///` calibrating it through ROS. Run it through
# with_roscore.sh:
#
#   live_pair.sh AUTOCAL CONFIG "SIM_ROBOT_ARGS" [LIVE_ARGS …]
#
# sim-robot's output goes to $ROS_HOME/sim_robot.log; live's is the script's,
# and so is its exit status. sim-robot is stopped (Ctrl-C) when live ends.
set -eu
autocal=$1 config=$2 sim_args=$3
shift 3
# shellcheck disable=SC2086
"$autocal" sim-robot "$config" --ros $sim_args > "$ROS_HOME/sim_robot.log" 2>&1 &
sim=$!
trap 'kill -INT $sim 2>/dev/null; wait $sim 2>/dev/null || true' EXIT
"$autocal" live "$config" --robot ros:/// "$@"
