// A recording that `autocal simulate` wrote (videos, frame times, joint log)
// as ROS 2 bags made by other people's writers, for bench/bag/bag_bench.sh:
// MCAP by @mcap/core with zstd (@foxglove/wasm-zstd) or lz4 (lz4js) chunks,
// every message CDR-encoded by @foxglove/rosmsg2-serialization; and, for the
// .db3, the same CDR messages in a plain stream that write_db3.py --stream
// puts into rosbag2's SQLite tables. Frames are the videos' own JPEGs
// (ffmpeg -c:v copy), stamps the CSVs' times to the nanosecond.
//
//   node recording_to_ros2.mjs RECORDING_FOLDER OUT_STEM     # OUT_STEM_zstd.mcap, OUT_STEM_lz4.mcap, OUT_STEM.stream
import { execFileSync } from "node:child_process";
import { closeSync, mkdtempSync, openSync, readdirSync, readFileSync, rmSync, writeSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import lz4 from "lz4js";

const [folder, stem] = process.argv.slice(2);
const sep = "=".repeat(80);
const HEADER = `${sep}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n${sep}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n`;
const DEFS = {
  "sensor_msgs/msg/JointState": "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
  "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
};
const writers = Object.fromEntries(Object.entries(DEFS).map(([t, d]) => [t, new MessageWriter(parse(d + HEADER, { ros2: true }))]));
const ns = (text) => {  // "12.345678901" → 12345678901n, no float in between
  const [whole, frac = ""] = text.trim().split(".");
  return BigInt(whole) * 1000000000n + BigInt((frac + "000000000").slice(0, 9));
};
const stamp = (t) => ({ sec: Number(t / 1000000000n), nanosec: Number(t % 1000000000n) });
const csv = (file) => readFileSync(join(folder, file), "utf8").trim().split("\n").map((l) => l.split(","));

// Every message, in stamp order: [ns, topic, type, cdr].
const messages = [];
const log = csv("joints.csv");
const names = log[0].slice(1);
for (const row of log.slice(1)) {
  const t = ns(row[0]);
  messages.push([t, "/joint_states", "sensor_msgs/msg/JointState", writers["sensor_msgs/msg/JointState"].writeMessage({
    header: { stamp: stamp(t), frame_id: "base" }, name: names, position: row.slice(1).map(Number), velocity: [], effort: [] })]);
}
const tmp = mkdtempSync(join(tmpdir(), "autocal_frames_"));
for (const side of ["left", "right"]) {
  const dir = join(tmp, side);
  execFileSync("mkdir", ["-p", dir]);
  execFileSync("ffmpeg", ["-loglevel", "error", "-i", join(folder, side + ".avi"), "-c:v", "copy", "-f", "image2", join(dir, "%06d.jpg")]);
  const frames = readdirSync(dir).sort();
  const times = csv(side + "_frames.csv").slice(1);
  if (frames.length !== times.length) throw new Error(`${side}: ${frames.length} frames, ${times.length} times`);
  frames.forEach((f, k) => {
    const t = ns(times[k][1]);
    messages.push([t, `/stereo/${side}/image_raw/compressed`, "sensor_msgs/msg/CompressedImage",
      writers["sensor_msgs/msg/CompressedImage"].writeMessage({ header: { stamp: stamp(t), frame_id: side + "_camera" },
        format: "jpeg", data: readFileSync(join(dir, f)) })]);
  });
}
rmSync(tmp, { recursive: true });
messages.sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));

class FileSink {
  constructor(path) { this.fd = openSync(path, "w"); this.size = 0n; }
  position() { return this.size; }
  async write(b) { writeSync(this.fd, b); this.size += BigInt(b.byteLength); }
  close() { closeSync(this.fd); }
}
async function mcap(path, compressChunk) {
  const sink = new FileSink(path);
  const w = new McapWriter({ writable: sink, useChunks: true, compressChunk });
  await w.start({ profile: "ros2", library: "@mcap/core (autocal bench)" });
  const channels = {};
  for (const [t, topic, type, cdr] of messages) {
    if (!(topic in channels)) {
      const schemaId = await w.registerSchema({ name: type, encoding: "ros2msg", data: new TextEncoder().encode(DEFS[type] + HEADER) });
      channels[topic] = await w.registerChannel({ topic, schemaId, messageEncoding: "cdr", metadata: new Map() });
    }
    await w.addMessage({ channelId: channels[topic], sequence: 0, logTime: t, publishTime: t, data: cdr });
  }
  await w.end();
  sink.close();
}
await zstd.isLoaded;
await mcap(`${stem}_zstd.mcap`, (d) => ({ compression: "zstd", compressedData: zstd.compress(d) }));
await mcap(`${stem}_lz4.mcap`, (d) => {
  const out = new Uint8Array(lz4.compressBound(d.byteLength) + 64);
  return { compression: "lz4", compressedData: out.subarray(0, lz4.compressFrame(d, out)) };
});
// The stream for write_db3.py: per message, topic length (u32) topic, type length (u32) type, ns (u64), cdr length (u32) cdr.
const fd = openSync(`${stem}.stream`, "w");
for (const [t, topic, type, cdr] of messages) {
  const head = Buffer.alloc(4);
  for (const s of [topic, type]) { head.writeUInt32LE(Buffer.byteLength(s)); writeSync(fd, head); writeSync(fd, Buffer.from(s)); }
  const tb = Buffer.alloc(8); tb.writeBigUInt64LE(t); writeSync(fd, tb);
  head.writeUInt32LE(cdr.byteLength); writeSync(fd, head); writeSync(fd, cdr);
}
closeSync(fd);
