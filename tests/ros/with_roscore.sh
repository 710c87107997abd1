#!/bin/sh
# Runs a command beside a real roscore, inside a private network namespace
# (only loopback exists there: roscpp binds every interface whatever ROS_IP
# says). The tests call it as:
#
#   unshare -n tests/ros/with_roscore.sh SCRATCH_FOLDER COMMAND [ARG …]
#
# ROS's logs go to SCRATCH_FOLDER; the roscore is stopped when COMMAND ends,
# and COMMAND's exit status is the script's.
set -eu
scratch=$1
shift
ip link set lo up
export ROS_MASTER_URI=http://127.0.0.1:11311 ROS_IP=127.0.0.1 ROS_HOME="$scratch/ros"
mkdir -p "$ROS_HOME"
roscore -p 11311 > "$scratch/roscore.log" 2>&1 &
core=$!
trap 'kill $core 2>/dev/null; wait $core 2>/dev/null || true' EXIT
for i in $(seq 100); do
  rosparam list > /dev/null 2>&1 && break
  [ "$i" -eq 100 ] && { echo "roscore did not start (see $scratch/roscore.log)" >&2; exit 3; }
  sleep 0.1
done
"$@"
