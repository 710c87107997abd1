#!/usr/bin/python3
"""Feeds stereo_image_proc (namespace /stereo) a pair's frames with the two
camera_info files, and prints, for each pair it rectifies, the centroid of
the bright tip in /stereo/left/image_rect and /stereo/right/image_rect, and
the point /stereo/points2 gives at the left centroid (in the left rectified
frame; nan where its block matching found no disparity there):
"index left_x left_y right_x right_y x y z" (px, m).

    rectify.py FRAMES_FOLDER LEFT_CAMERA_INFO RIGHT_CAMERA_INFO

FRAMES_FOLDER holds frames.txt ("index width height" per pair) and
left_<index>.gray, right_<index>.gray (mono8 rows)."""
import os
import sys
import time

import numpy
import rospy
import yaml
from sensor_msgs import point_cloud2
from sensor_msgs.msg import CameraInfo, Image, PointCloud2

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
    """The tip's centroid: the brightness above the background's, weighted,
    over 21 x 21 pixels around the brightest (no threshold: a threshold
    biases a sampled blob's centroid by its phase on the pixel grid)."""
    a = numpy.frombuffer(msg.data, dtype=numpy.uint8).reshape(msg.height, msg.step)[:, :msg.width].astype(float)
    a -= numpy.median(a)
    y0, x0 = numpy.unravel_index(numpy.argmax(a), a.shape)
    ys, xs = numpy.indices(a.shape)
    window = (abs(ys - y0) <= 10) & (abs(xs - x0) <= 10)
    w = a * window
    return (w * xs).sum() / w.sum(), (w * ys).sum() / w.sum()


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
clouds = {}
def on_points(msg):
    clouds[msg.header.stamp.to_nsec()] = msg
subs.append(rospy.Subscriber("/stereo/points2", PointCloud2, on_points, queue_size=50))


def point_at(cloud, x, y):
    """The organised cloud's point at the pixel holding (x, y), moved at its
    depth to (x, y) itself: the cloud has a point per pixel centre, and the
    tip's centroid lies up to half a pixel from one."""
    u, v = int(round(x)), int(round(y))
    px, py, pz = next(point_cloud2.read_points(cloud, field_names=("x", "y", "z"), skip_nans=False, uvs=[(u, v)]))
    p = info["left"].P
    return px + (x - u) * pz / p[0], py + (y - v) * pz / p[5], pz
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
        # A stereo driver stamps both cameras with the left optical frame
        # (image_geometry's StereoCameraModel insists): the right's offset is
        # in its P.
        img.header.stamp, img.header.frame_id = stamp, "left_optical"
        img.height, img.width, img.encoding, img.step = int(height), int(width), "mono8", int(width)
        img.data = open(os.path.join(folder, "%s_%s.gray" % (side, index)), "rb").read()
        ci = info[side]
        ci.header.stamp, ci.header.frame_id = stamp, "left_optical"
        pubs[side][1].publish(ci)
        pubs[side][0].publish(img)
    time.sleep(0.15)
deadline = time.time() + 10
while time.time() < deadline and (sum(len(v) == 2 for v in got.values()) < len(frames) or len(clouds) < len(frames)):
    time.sleep(0.1)
for ns, sides in sorted(got.items()):
    if len(sides) == 2 and ns in stamps:
        xyz = point_at(clouds[ns], *sides["left"]) if ns in clouds else (float("nan"),) * 3
        print(stamps[ns], *sides["left"], *sides["right"], *xyz)
