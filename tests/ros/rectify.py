#!/usr/bin/python3
"""Feeds stereo_image_proc (namespace /stereo) a pair's frames with the two
camera_info files, and prints, for each pair it rectifies, the centroid of
the bright tip in /stereo/left/image_rect and /stereo/right/image_rect:
"index left_x left_y right_x right_y" (px).

    rectify.py FRAMES_FOLDER LEFT_CAMERA_INFO RIGHT_CAMERA_INFO

FRAMES_FOLDER holds frames.txt ("index width height" per pair) and
left_<index>.gray, right_<index>.gray (mono8 rows)."""
import os
import sys
import time

import numpy
import rospy
import yaml
from sensor_msgs.msg import CameraInfo, Image

folder, left_info, right_info = sys.argv[1:4]


def camera_info(path):
    with open(path) as f:
        c = yaml.safe_load(f)
    m = CameraInfo()
    m.width, m.height = c["image_width"], c["image_height"]
    m.distortion_model = c["distortion_model"]
    m.D = c["distortion_coefficients"]["data"]
    m.K = c["camera_matrix"]["data"]
    m.R = c["rectification_matrix"]["data"]
    m.P = c["projection_matrix"]["data"]
    return m


def centroid(msg):
    """The tip's centroid: the pixels above half the image's brightest, weighted."""
    a = numpy.frombuffer(msg.data, dtype=numpy.uint8).reshape(msg.height, msg.step)[:, :msg.width].astype(float)
    a[a < a.max() / 2] = 0
    ys, xs = numpy.indices(a.shape)
    return (a * xs).sum() / a.sum(), (a * ys).sum() / a.sum()


rospy.init_node("autocal_rectify", anonymous=True, disable_signals=True)
info = {"left": camera_info(left_info), "right": camera_info(right_info)}
pubs = {s: (rospy.Publisher("/stereo/%s/image_raw" % s, Image, queue_size=5),
            rospy.Publisher("/stereo/%s/camera_info" % s, CameraInfo, queue_size=5)) for s in ("left", "right")}
got = {}
def on_rect(side):
    def callback(msg):
        got.setdefault(msg.header.stamp.to_nsec(), {})[side] = centroid(msg)
    return callback
subs = [rospy.Subscriber("/stereo/%s/image_rect" % s, Image, on_rect(s), queue_size=50) for s in ("left", "right")]
frames = [line.split() for line in open(os.path.join(folder, "frames.txt"))]
# Wait until stereo_image_proc subscribes, and we to it.
deadline = time.time() + 20
while time.time() < deadline and (any(p[0].get_num_connections() == 0 for p in pubs.values())
                                  or any(s.get_num_connections() == 0 for s in subs)):
    time.sleep(0.1)
stamps = {}
for index, width, height in frames:
    stamp = rospy.Time(1000 + int(index))
    stamps[stamp.to_nsec()] = index
    for side in ("left", "right"):
        img = Image()
        img.header.stamp, img.header.frame_id = stamp, side + "_optical"
        img.height, img.width, img.encoding, img.step = int(height), int(width), "mono8", int(width)
        img.data = open(os.path.join(folder, "%s_%s.gray" % (side, index)), "rb").read()
        ci = info[side]
        ci.header.stamp, ci.header.frame_id = stamp, side + "_optical"
        pubs[side][1].publish(ci)
        pubs[side][0].publish(img)
    time.sleep(0.15)
deadline = time.time() + 10
while time.time() < deadline and sum(len(v) == 2 for v in got.values()) < len(frames):
    time.sleep(0.1)
for ns, sides in sorted(got.items()):
    if len(sides) == 2 and ns in stamps:
        print(stamps[ns], *sides["left"], *sides["right"])
