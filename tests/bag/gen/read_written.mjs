// autocal's ROS 2 bags read by other people's readers, one line per message
// (topic, stamp, frame, and the names with each position's IEEE bytes, or
// the image's format, size and a digest of its bytes), so that
// the same recording written as .db3, .mcap and a ROS 1 bag (read_ros1.py)
// can be compared line for line:
//
//   node read_written.mjs BAG.mcap|BAG.db3 > lines.txt
//
// MCAP: @mcap/core's indexed reader (the summary, chunk indexes and chunk
// CRCs); .db3: better-sqlite3 on rosbag2's tables. Each message is decoded
// by @foxglove/rosmsg2-serialization from the schema the file carries
// (MCAP) or from the ROS 2 definitions (.db3).
import { openSync, readSync, fstatSync } from "node:fs";
import { createHash } from "node:crypto";
import { McapIndexedReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import lz4 from "lz4js";
import Database from "better-sqlite3";

const DEFS = {
  "sensor_msgs/msg/JointState": "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort",
  "sensor_msgs/msg/Image": "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data",
  "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data",
};
const sep = "=".repeat(80);
const definition = (type) => `${DEFS[type]}\n${sep}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n${sep}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n`;

function line(topic, m) {
  const s = m.header.stamp;
  const stamp = `${s.sec}.${String(s.nanosec).padStart(9, "0")}`;
  let fields;
  const bits = (x) => { const b = Buffer.alloc(8); b.writeDoubleLE(x); return b.toString("hex"); };
  if (m.name !== undefined) fields = `${m.name.join(",")} ${Array.from(m.position, bits).join(",")}`;
  else fields = `${m.format ?? m.encoding} ${m.width ?? ""}x${m.height ?? ""} ${m.data.length} ${createHash("sha256").update(m.data).digest("hex").slice(0, 16)}`;
  return `${topic} ${stamp} ${m.header.frame_id} ${fields}`;
}

const path = process.argv[2];
const out = [];
if (path.endsWith(".mcap")) {
  await zstd.isLoaded;
  const fd = openSync(path, "r");
  const readable = {
    size: async () => BigInt(fstatSync(fd).size),
    read: async (offset, length) => {
      const b = Buffer.alloc(Number(length));
      readSync(fd, b, 0, Number(length), Number(offset));
      return b;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: {
    zstd: (data, size) => zstd.decompress(data, Number(size)),
    lz4: (data) => lz4.decompress(data),
  } });
  const readers = new Map();
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    readers.set(id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
  }
  for await (const m of reader.readMessages({ validateCrcs: true }))
    out.push(line(reader.channelsById.get(m.channelId).topic, readers.get(m.channelId).readMessage(m.data)));
} else {
  const db = new Database(path, { readonly: true });
  const topics = new Map(db.prepare("SELECT id, name, type FROM topics").all().map((t) => [t.id, t]));
  const readers = new Map([...topics.values()].map((t) => [t.id, new MessageReader(parse(definition(t.type), { ros2: true }))]));
  for (const row of db.prepare("SELECT topic_id, data FROM messages ORDER BY timestamp, id").iterate())
    out.push(line(topics.get(row.topic_id).name, readers.get(row.topic_id).readMessage(row.data)));
}
process.stdout.write(out.join("\n") + "\n");
