#!/usr/bin/python3
"""A ROS 1 bag read by ROS's own reader (python3-rosbag), one line per message
in the form read_written.mjs prints, to compare a recording's bags across
formats:

    read_ros1.py BAG.bag > lines.txt
"""
import hashlib
import struct
import sys

import rosbag

out = []
for topic, m, _ in rosbag.Bag(sys.argv[1]).read_messages():
    s = m.header.stamp
    head = "%s %d.%09d %s" % (topic, s.secs, s.nsecs, m.header.frame_id)
    if hasattr(m, "name"):
        out.append("%s %s %s" % (head, ",".join(m.name), ",".join(struct.pack("<d", p).hex() for p in m.position)))
    else:
        data = bytes(m.data)
        kind = m.format if hasattr(m, "format") else m.encoding
        size = "x" if hasattr(m, "format") else "%dx%d" % (m.width, m.height)
        out.append("%s %s %s %d %s" % (head, kind, size, len(data), hashlib.sha256(data).hexdigest()[:16]))
print("\n".join(out))
