#!/bin/sh
# stereo_image_proc rectifying a pair of recordings' frames with camera_info
# files (tests/ros/rectify.py). Run it through with_roscore.sh:
#
#   rectify.sh FRAMES_FOLDER LEFT_CAMERA_INFO RIGHT_CAMERA_INFO
set -eu
ROS_NAMESPACE=stereo /usr/lib/stereo_image_proc/stereo_image_proc _disparity_range:=192 > "$ROS_HOME/stereo_image_proc.log" 2>&1 &
proc=$!
trap 'kill $proc 2>/dev/null; wait $proc 2>/dev/null || true' EXIT
timeout 60 /usr/bin/python3 "$(dirname "$0")/rectify.py" "$@"
