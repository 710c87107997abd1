#!/usr/bin/python3
"""rosbag2's SQLite layout (tables topics and messages) written by Python's
sqlite3 with the CDR bytes @foxglove/rosmsg2-serialization made:

    write_db3.py                      tests/bag/data/ros2.db3 from db3_messages.json (generate.mjs)
    write_db3.py --stream IN OUT.db3  from the stream recording_to_ros2.mjs writes (the bench)
"""
import base64
import json
import os
import sqlite3
import struct
import sys


def stream(path):
    """The messages of a stream file: (topic, type, ns, cdr), in order."""
    with open(path, "rb") as f:
        def field():
            (n,) = struct.unpack("<I", f.read(4))
            return f.read(n)
        while True:
            head = f.read(4)
            if not head:
                return
            topic = f.read(struct.unpack("<I", head)[0]).decode()
            type_ = field().decode()
            (ns,) = struct.unpack("<Q", f.read(8))
            yield topic, type_, ns, field()


here = os.path.dirname(os.path.abspath(__file__))
if len(sys.argv) == 4 and sys.argv[1] == "--stream":
    messages = list(stream(sys.argv[2]))
    data = {"topics": [], "messages": []}
    for topic, type_, ns, cdr in messages:
        if topic not in [t["topic"] for t in data["topics"]]:
            data["topics"].append({"topic": topic, "type": type_})
    path = sys.argv[3]
    rows = [(topic, ns, cdr) for topic, _, ns, cdr in messages]
else:
    data = json.load(open(os.path.join(here, "db3_messages.json")))
    path = os.path.join(here, "..", "data", "ros2.db3")
    rows = [(m["topic"], int(m["timestamp"]), base64.b64decode(m["cdr"])) for m in data["messages"]]
if os.path.exists(path):
    os.remove(path)
db = sqlite3.connect(path)
db.execute("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL)")
db.execute("INSERT INTO schema VALUES (3, 'humble')")
db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
           "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
           "data BLOB NOT NULL)")
db.execute("CREATE INDEX timestamp_idx ON messages (timestamp ASC)")
ids = {}
for k, t in enumerate(data["topics"], start=1):
    ids[t["topic"]] = k
    db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (k, t["topic"], t["type"]))
db.executemany("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
               ((ids[topic], ns, cdr) for topic, ns, cdr in rows))
db.commit()
db.close()
if len(sys.argv) == 1:
    os.remove(os.path.join(here, "db3_messages.json"))
