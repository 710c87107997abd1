#!/bin/sh
# The live loop's latency on a ROS robot (bench/ros_latency.cc): `autocal
# sim-robot CONFIG --ros` publishing the simulated rig's joint states and
# both cameras, and the bench subscribing as `autocal live --robot ros:///`
# does, beside a roscore in a network namespace of its own (only loopback).
#
#   bench/ros/latency.sh [CONFIG=samples/default.yaml] [SECONDS=20]
#
# Needs the benchmarks built (docs/PERFORMANCE.md) and roscore.
set -eu
here=$(cd "$(dirname "$0")/../.." && pwd)
config=$(realpath "${1:-$here/samples/default.yaml}")
seconds=${2:-20}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
unshare -n "$here/tests/ros/with_roscore.sh" "$scratch" sh -c '
  "$1/build/app/autocal" sim-robot "$2" --ros > "$ROS_HOME/sim_robot.log" 2>&1 &
  sim=$!
  trap "kill -INT $sim 2>/dev/null; wait $sim 2>/dev/null || true" EXIT
  "$1/build/bench/autocal_bench_ros_latency" "$2" "$3"
' latency "$here" "$config" "$seconds"
