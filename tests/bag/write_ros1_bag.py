#!/usr/bin/python3
"""A ROS 1 bag of a recording that `autocal simulate` wrote, made by ROS's own
writer (python3-rosbag), not autocal's: the test of autocal's bag reader
(tests/bag/bag_test.cc) tracks it and the recording's videos and expects
the same samples.

    write_ros1_bag.py RECORDING_FOLDER OUT.bag [--joints reading=name,...] [--raw]

Each video frame becomes a sensor_msgs/CompressedImage on
/stereo/{left,right}/image_raw/compressed holding the video's own JPEG
packet (ffmpeg -c:v copy), or with --raw a mono8 sensor_msgs/Image on
/stereo/{left,right}/image_raw (decoded by ffmpeg); each joint-log row a
sensor_msgs/JointState on /joint_states. Stamps are the frame-time and
joint-log CSVs' times, read as decimals to the nanosecond.
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile

import rosbag
import rospy
from sensor_msgs.msg import CompressedImage, Image, JointState


def stamp(text):
    """A CSV time ("12.345678901") as a rospy.Time, without a float in between."""
    whole, _, frac = text.strip().partition(".")
    if len(frac) > 9:
        sys.exit("%s: finer than a nanosecond" % text)
    return rospy.Time(int(whole), int((frac + "000000000")[:9]))


def frames(video, folder, raw):
    """The video's frames: JPEG packets, or grey pixels with their size."""
    os.makedirs(folder)
    if not raw:
        subprocess.run(["ffmpeg", "-loglevel", "error", "-i", video, "-c:v", "copy", "-f", "image2",
                        os.path.join(folder, "%06d.jpg")], check=True)
        names = sorted(os.listdir(folder))
        return [open(os.path.join(folder, n), "rb").read() for n in names], None
    probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                            "stream=width,height", "-of", "csv=p=0", video], check=True, capture_output=True,
                           text=True).stdout.strip().split(",")
    width, height = int(probe[0]), int(probe[1])
    data = subprocess.run(["ffmpeg", "-loglevel", "error", "-i", video, "-f", "rawvideo", "-pix_fmt", "gray", "-"],
                          check=True, capture_output=True).stdout
    size = width * height
    return [data[k:k + size] for k in range(0, len(data), size)], (width, height)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("recording")
    ap.add_argument("out")
    ap.add_argument("--joints", default="", help="reading=name,… : JointState names for the rig's readings")
    ap.add_argument("--raw", action="store_true", help="mono8 Image messages instead of the JPEGs")
    args = ap.parse_args()
    renamed = dict(p.split("=", 1) for p in args.joints.split(",") if p)
    bag = rosbag.Bag(args.out, "w")
    with open(os.path.join(args.recording, "joints.csv")) as f:
        rows = csv.reader(f)
        header = next(rows)
        names = [renamed.get(h, h) for h in header[1:]]
        for row in rows:
            m = JointState()
            m.header.stamp = stamp(row[0])
            m.header.frame_id = "base"
            m.name = names
            m.position = [float(v) for v in row[1:]]
            bag.write("/joint_states", m, m.header.stamp)
    with tempfile.TemporaryDirectory() as tmp:
        for side in ("left", "right"):
            with open(os.path.join(args.recording, side + "_frames.csv")) as f:
                rows = list(csv.DictReader(f))
            images, size = frames(os.path.join(args.recording, side + ".avi"), os.path.join(tmp, side), args.raw)
            if len(images) != len(rows):
                sys.exit("%s: %d frames but %d frame times" % (side, len(images), len(rows)))
            for row, image in zip(rows, images):
                if size is None:
                    m = CompressedImage()
                    m.format = "jpeg"
                    topic = "/stereo/%s/image_raw/compressed" % side
                else:
                    m = Image()
                    m.width, m.height = size
                    m.step = size[0]
                    m.encoding = "mono8"
                    topic = "/stereo/%s/image_raw" % side
                m.header.stamp = stamp(row["t"])
                m.header.frame_id = side + "_camera"
                m.data = image
                bag.write(topic, m, m.header.stamp)
    bag.close()


if __name__ == "__main__":
    main()
