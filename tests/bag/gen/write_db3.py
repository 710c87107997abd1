#!/usr/bin/python3
"""tests/bag/data/ros2.db3: rosbag2's SQLite layout (tables topics and messages)
written by Python's sqlite3 with the CDR bytes @foxglove/rosmsg2-serialization
made (db3_messages.json, from generate.mjs)."""
import base64
import json
import os
import sqlite3

here = os.path.dirname(os.path.abspath(__file__))
data = json.load(open(os.path.join(here, "db3_messages.json")))
path = os.path.join(here, "..", "data", "ros2.db3")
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
for m in data["messages"]:
    db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
               (ids[m["topic"]], int(m["timestamp"]), base64.b64decode(m["cdr"])))
db.commit()
db.close()
os.remove(os.path.join(here, "db3_messages.json"))
