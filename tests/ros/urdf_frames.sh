#!/bin/sh
# robot_state_publisher on a URDF, driven by /joint_states: prints the frames
# it publishes (tests/ros/tf_frames.py). Run it through with_roscore.sh:
#
#   urdf_frames.sh URDF NAMES POSITIONS FRAMES    # comma-separated lists; frames from head_base
set -eu
rosparam set /robot_description -t "$1"
/usr/lib/robot_state_publisher/robot_state_publisher > "$ROS_HOME/robot_state_publisher.log" 2>&1 &
rsp=$!
trap 'kill $rsp 2>/dev/null; wait $rsp 2>/dev/null || true' EXIT
timeout 30 /usr/bin/python3 "$(dirname "$0")/tf_frames.py" "$2" "$3" "$4"
