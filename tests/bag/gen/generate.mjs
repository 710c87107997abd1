// The ROS 2 bags autocal's readers are tested against (tests/bag/bag_test.cc),
// written by other people's writers: MCAP by @mcap/core (chunks uncompressed,
// zstd by @foxglove/wasm-zstd, lz4 frames by lz4js), each message CDR-encoded
// by @foxglove/rosmsg2-serialization. The .db3 (rosbag2's SQLite) is written
// by write_db3.py from db3_messages.json, the same CDR bytes.
//
//   cd tests/bag/gen && npm install && npm run generate
//
// The messages: 40 JointStates at 100 Hz from t = 5 s (two publishers: the
// arm's six joints, and the head's two, every other message), 4 JPEG-named
// CompressedImages (bytes 0, 1, 2, … ) and 4 mono8 Images (8 × 6) per camera.
// expected.json lists them all, as the test compares them field by field.
import { writeFileSync, readFileSync } from "node:fs";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import lz4 from "lz4js";

const HEADER = `builtin_interfaces/Time stamp
string frame_id`;
const TIME = `int32 sec
uint32 nanosec`;
const DEFS = {
  "sensor_msgs/msg/JointState": `std_msgs/Header header
string[] name
float64[] position
float64[] velocity
float64[] effort`,
  "sensor_msgs/msg/Image": `std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data`,
  "sensor_msgs/msg/CompressedImage": `std_msgs/Header header
string format
uint8[] data`,
};
// A ros2msg schema as rosbag2 writes it into MCAP: the type, then each dependency after a separator.
function schemaText(type) {
  const sep = "=".repeat(80);
  return `${DEFS[type]}\n${sep}\nMSG: std_msgs/Header\n${HEADER}\n${sep}\nMSG: builtin_interfaces/Time\n${TIME}\n`;
}
const writers = {};
for (const type of Object.keys(DEFS)) writers[type] = new MessageWriter(parse(schemaText(type), { ros2: true }));

const stamp = (ns) => ({ sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) });
const messages = [];  // {topic, type, ns, message}
const arm = ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"];
for (let k = 0; k < 40; ++k) {
  const ns = 5000000000n + BigInt(k) * 10000000n;
  messages.push({ topic: "/joint_states", type: "sensor_msgs/msg/JointState", ns, message: {
    header: { stamp: stamp(ns), frame_id: "" }, name: arm,
    position: arm.map((_, j) => Math.sin(0.1 * k + j) / 3), velocity: [], effort: [] } });
  if (k % 2 === 0)
    messages.push({ topic: "/joint_states", type: "sensor_msgs/msg/JointState", ns: ns + 1000n, message: {
      header: { stamp: stamp(ns + 1000n), frame_id: "" }, name: ["cam_right", "cam_left"],
      position: [-0.1 - 0.001 * k, -0.1 + 0.001 * k], velocity: [], effort: [] } });
}
for (let f = 0; f < 4; ++f) {
  const ns = 5000000000n + BigInt(f) * 100000000n + 123n;
  const bytes = Uint8Array.from({ length: 50 + f }, (_, i) => (i * 7 + f) & 0xff);
  messages.push({ topic: "/stereo/left/image_raw/compressed", type: "sensor_msgs/msg/CompressedImage", ns, message: {
    header: { stamp: stamp(ns), frame_id: "left_camera" }, format: "jpeg", data: bytes } });
  const pixels = Uint8Array.from({ length: 48 }, (_, i) => (i * 5 + 10 * f) & 0xff);
  messages.push({ topic: "/stereo/right/image_raw", type: "sensor_msgs/msg/Image", ns: ns + 7n, message: {
    header: { stamp: stamp(ns + 7n), frame_id: "right_camera" }, height: 6, width: 8, encoding: "mono8",
    is_bigendian: 0, step: 8, data: pixels } });
}
messages.sort((a, b) => (a.ns < b.ns ? -1 : a.ns > b.ns ? 1 : 0));
for (const m of messages) m.cdr = writers[m.type].writeMessage(m.message);

class Sink {
  constructor() { this.parts = []; this.size = 0n; }
  position() { return this.size; }
  async write(buffer) { this.parts.push(Buffer.from(buffer)); this.size += BigInt(buffer.byteLength); }
  bytes() { return Buffer.concat(this.parts); }
}

async function writeMcap(path, compressChunk) {
  const sink = new Sink();
  const w = new McapWriter({ writable: sink, useChunks: true, chunkSize: 1024, compressChunk });
  await w.start({ profile: "ros2", library: "autocal test fixtures (@mcap/core)" });
  const channels = {};
  for (const m of messages) {
    if (!(m.topic in channels)) {
      const schemaId = await w.registerSchema({ name: m.type, encoding: "ros2msg",
        data: new TextEncoder().encode(schemaText(m.type)) });
      channels[m.topic] = await w.registerChannel({ topic: m.topic, schemaId, messageEncoding: "cdr",
        metadata: new Map([["offered_qos_profiles", ""]]) });
    }
    await w.addMessage({ channelId: channels[m.topic], sequence: 0, logTime: m.ns + 500n, publishTime: m.ns + 500n,
      data: m.cdr });
  }
  await w.end();
  writeFileSync(path, sink.bytes());
  return sink.bytes();
}

await zstd.isLoaded;
const out = "../data/";
await writeMcap(out + "ros2_plain.mcap", undefined);
const zstdFile = await writeMcap(out + "ros2_zstd.mcap", (data) => ({ compression: "zstd", compressedData: zstd.compress(data) }));
await writeMcap(out + "ros2_lz4.mcap", (data) => {
  const dst = new Uint8Array(lz4.compressBound(data.byteLength) + 64);
  const n = lz4.compressFrame(data, dst);
  return { compression: "lz4", compressedData: dst.subarray(0, n) };
});

// A copy of the zstd file with one byte of its second chunk's compressed
// records changed: the records walked as the spec lays them out.
{
  const bytes = Buffer.from(zstdFile);
  let at = 8, chunks = 0;
  while (at + 9 <= bytes.length) {
    const op = bytes[at], len = Number(bytes.readBigUInt64LE(at + 1));
    if (op === 0x06 && ++chunks === 2) {
      const body = at + 9;
      const compressionLen = bytes.readUInt32LE(body + 28);
      const records = body + 32 + compressionLen + 8;
      bytes[records + 20] ^= 0x5a;
      break;
    }
    at += 9 + len;
  }
  writeFileSync(out + "ros2_zstd_damaged.mcap", bytes);
}

writeFileSync("db3_messages.json", JSON.stringify({
  topics: [...new Set(messages.map((m) => m.topic))].map((topic) => ({ topic, type: messages.find((m) => m.topic === topic).type })),
  messages: messages.map((m) => ({ topic: m.topic, timestamp: (m.ns + 500n).toString(), cdr: Buffer.from(m.cdr).toString("base64") })),
}));
writeFileSync(out + "expected.json", JSON.stringify(messages.map((m) => ({
  topic: m.topic, type: m.type, sec: m.message.header.stamp.sec, nanosec: m.message.header.stamp.nanosec,
  frame_id: m.message.header.frame_id, name: m.message.name, position: m.message.position,
  format: m.message.format, encoding: m.message.encoding, width: m.message.width, height: m.message.height,
  step: m.message.step, data: m.message.data ? Array.from(m.message.data) : undefined,
})), null, 1));
