#!/usr/bin/python3
"""Publishes one JointState again and again until tf2 has every frame asked
for from head_base, then prints each: name, x y z, qx qy qz qw (repr: every
digit). Exit 1 when 20 s pass without them."""
import sys
import time

import rospy
import tf2_ros
from sensor_msgs.msg import JointState

rospy.init_node("autocal_tf_frames", anonymous=True, disable_signals=True)
publisher = rospy.Publisher("/joint_states", JointState, queue_size=10)
buffer = tf2_ros.Buffer()
listener = tf2_ros.TransformListener(buffer)
names, positions, frames = sys.argv[1].split(","), [float(x) for x in sys.argv[2].split(",")], sys.argv[3].split(",")
deadline = time.time() + 20
while time.time() < deadline:
    message = JointState()
    message.header.stamp = rospy.Time.now()
    message.name, message.position = names, positions
    publisher.publish(message)
    try:
        found = [buffer.lookup_transform("head_base", f, rospy.Time(0)).transform for f in frames]
    except (tf2_ros.LookupException, tf2_ros.ExtrapolationException, tf2_ros.ConnectivityException):
        time.sleep(0.05)
        continue
    for f, t in zip(frames, found):
        print(f, *(repr(v) for v in (t.translation.x, t.translation.y, t.translation.z,
                                     t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)))
    sys.exit(0)
sys.exit("robot_state_publisher gave no frames in 20 s")
