#!/bin/sh
# stereo_image_proc rectifying a pair of recordings' frames with camera_info
# files (tests/ros/rectify.py). Run it through with_roscore.sh:
#
#   rectify.sh FRAMES_FOLDER LEFT_CAMERA_INFO RIGHT_CAMERA_INFO
set -eu
# The disparity range covers the default rig's tip (about 94 px). The
# prefilter's cap at its maximum (63, against 31 by default): the matcher
# first normalises each pixel against its neighbourhood and clips the result
# at the cap, and at 31 a bright tip on a dark background is clipped flat at
# its peak, which biases the sub-pixel disparity (points2 then puts the tip
# 1.1 mm from the truth, median, against 0.65 mm at 63).
ROS_NAMESPACE=stereo /usr/lib/stereo_image_proc/stereo_image_proc _disparity_range:=192 _prefilter_cap:=63 > "$ROS_HOME/stereo_image_proc.log" 2>&1 &
proc=$!
trap 'kill $proc 2>/dev/null; wait $proc 2>/dev/null || true' EXIT
timeout 60 /usr/bin/python3 "$(dirname "$0")/rectify.py" "$@"
