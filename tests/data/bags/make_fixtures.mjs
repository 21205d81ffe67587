// Writes the ROS 2 bag fixtures of tests/ident (bag_*_test.cc) with public
// libraries that cleggtune does not use, so that its C++ reader is tested
// against an independent writer:
//   - MCAP container: @mcap/core (Foxglove's reference TypeScript writer);
//   - zstd chunks: @foxglove/wasm-zstd (the reference zstd C library in WASM);
//   - lz4 chunks: lz4js (LZ4 frame format), checked by @foxglove/wasm-lz4;
//   - CDR (little endian): @foxglove/rosmsg2-serialization's MessageWriter on
//     definitions parsed by @foxglove/rosmsg (ros2msg); big endian: the
//     @foxglove/cdr CdrWriter (the same byte writer, CDR_BE kind) walked over
//     the same parsed definitions, checked by decoding it back with
//     rosmsg2-serialization's MessageReader;
//   - SQLite3 (rosbag2 "sqlite3" storage): Python's sqlite3 module
//     (make_db3.py), from the very CDR bytes of the MCAP copy.
//
// Usage (node >= 18, only to regenerate the committed fixtures; never at build
// or test time):   cd tests/data/bags && npm install && node make_fixtures.mjs
//
// What the data are: a simulated platform run (eq. 9 of the model,
//   B1 udot     = B3 omega^2 - B4 u + u_r
//   B2 omegadot = -B5 u omega - B6 omega + omega_r
// with the paper's B below), commanded on /cmd_vel at ~20 Hz (jittered) and
// measured on /odom (nav_msgs/msg/Odometry, twist.twist) at ~50 Hz (jittered,
// offset so that no odometry stamp ever equals a command stamp), with
// nanosecond stamps since the epoch. The command takes effect at its stamp
// (zero-order hold from that instant); the simulation integrates exactly
// across every switch (RK4, steps split at the switch instants, h <= 0.2 ms).
// Odometry header stamps are the measurement instants; the MCAP log time
// (receive time) of every message is its stamp plus a 1..4 ms latency.
// Pose fields are constant (identity) to keep the fixtures small.
//
// Three runs:
//   long  (20 s, 400 commands, 1000 odometry): Gaussian noise on u (std
//         0.003 m/s) and omega (std 0.01 rad/s);
//   short (2 s, 40 commands, 100 odometry): noise-free;
//   latency (60 s, 1200 commands, 3000 odometry, the long run's noise): the
//         commands act 72 ms after their stamps (input zero before the first
//         arrives), for the input-delay estimate of `identify`.
// Files (sizes in fixtures.json):
//   long_zstd.mcap        zstd chunks, summary with statistics and chunk indexes
//   long_nosummary.mcap   zstd chunks, no summary section, no indexes
//   latency_72ms.mcap     the latency run, zstd chunks, summary
//   long_be_stamped.mcap  big-endian CDR, commands geometry_msgs/msg/TwistStamped
//                         (header stamp = the switch instant), zstd chunks
//   short_plain.mcap      uncompressed chunks, summary
//   short_lz4.mcap        lz4 chunks, summary
//   short_sqlite/         rosbag2 bag directory: metadata.yaml + short_sqlite_0.db3
//                         (the same messages as short_plain.mcap)
//   short_truncated.mcap  short_lz4.mcap cut inside its second chunk
//   kitchen_sink.{le,be}.cdr  one message of a type with every primitive,
//                         nested types and arrays (fixed, bounded, unbounded)
//   fixtures.json         the known values the tests compare with
import { writeFileSync, mkdirSync, rmSync, statSync, readFileSync } from "node:fs";
import { execFileSync } from "node:child_process";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter, MessageReader } from "@foxglove/rosmsg2-serialization";
import { CdrWriter, EncapsulationKind } from "@foxglove/cdr";
import * as zstd from "@foxglove/wasm-zstd";
import lz4wasm from "@foxglove/wasm-lz4";
import lz4js from "lz4js";

const B = [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768];
const T0_NS = 1700000000123456789n;  // first command stamp, ns since the epoch

// ---- message definitions (as rosbag2 stores them: ros2msg, dependencies after
// "=====" lines) ----------------------------------------------------------------
const SEP = "\n================================================================================\n";
const VECTOR3 = "MSG: geometry_msgs/Vector3\n# This represents a vector in free space.\n\nfloat64 x\nfloat64 y\nfloat64 z\n";
const TWIST_BODY = "# This expresses velocity in free space broken into its linear and angular parts.\n\nVector3  linear\nVector3  angular\n";
const TIME = "MSG: builtin_interfaces/Time\n# Time indicates a specific point in time, relative to a clock's 0 point.\n\nint32 sec\nuint32 nanosec\n";
const HEADER = "MSG: std_msgs/Header\n# Standard metadata for higher-level stamped data types.\n\nbuiltin_interfaces/Time stamp\n\nstring frame_id\n";
const DEFS = {
  "geometry_msgs/msg/Twist": TWIST_BODY + SEP + VECTOR3,
  "geometry_msgs/msg/TwistStamped":
    "# A twist with reference coordinate frame and timestamp\n\nstd_msgs/Header header\nTwist twist\n" +
    SEP + HEADER + SEP + TIME + SEP + "MSG: geometry_msgs/Twist\n" + TWIST_BODY + SEP + VECTOR3,
  "nav_msgs/msg/Odometry":
    "# This represents an estimate of a position and velocity in free space.\n\n" +
    "std_msgs/Header header\n\nstring child_frame_id\n\n" +
    "geometry_msgs/PoseWithCovariance pose\n\ngeometry_msgs/TwistWithCovariance twist\n" +
    SEP + HEADER + SEP + TIME +
    SEP + "MSG: geometry_msgs/PoseWithCovariance\n\nPose pose\n\n# Row-major 6x6 covariance\nfloat64[36] covariance\n" +
    SEP + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n" +
    SEP + "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n" +
    SEP + "MSG: geometry_msgs/Quaternion\n\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n" +
    SEP + "MSG: geometry_msgs/TwistWithCovariance\n\nTwist twist\n\nfloat64[36] covariance\n" +
    SEP + "MSG: geometry_msgs/Twist\n" + TWIST_BODY + SEP + VECTOR3,
};
// A type with every primitive, nested types, fixed / bounded / unbounded
// arrays, bounded strings and constants: the alignment test of the decoder.
DEFS["cleggtune_test/msg/KitchenSink"] =
  "# alignment after every size\nint32 KONST=7\nbool flag\nint8 i8\nuint8 u8\nbyte b\nchar c\n" +
  "int16 i16\nuint16 u16\nint32 i32\nuint32 u32\nint64 i64\nuint64 u64\nfloat32 f32\nfloat64 f64\n" +
  "string name\nstring<=8 short_name\nuint8 after_string\nfloat64[3] fixed3\nint16[] seq16\nfloat64[<=4] bounded\n" +
  "string[] words\nInner inner\nInner[2] inners\nInner[] more_inners\nuint8 last_byte\nfloat64 last\n" +
  SEP + "MSG: cleggtune_test/Inner\nuint8 tag\nfloat64 value\nstring label\nint32[] counts\n";

const parsed = {};
const writers = {};
const readers = {};
for (const [name, text] of Object.entries(DEFS)) {
  parsed[name] = parse(text, { ros2: true });
  writers[name] = new MessageWriter(parsed[name]);
  readers[name] = new MessageReader(parsed[name]);
}

// Big-endian CDR: walk the parsed definitions and write with @foxglove/cdr in
// CDR_BE (same alignment rules as MessageWriter; checked by reading back).
function writeBigEndian(typeName, message) {
  const defs = parsed[typeName];
  const byName = new Map(defs.map((d) => [d.name ?? "", d]));
  const w = new CdrWriter({ kind: EncapsulationKind.CDR_BE });
  const prim = (type, v) => {
    switch (type) {
      case "bool": case "uint8": case "byte": case "char": w.uint8(Number(v)); break;
      case "int8": w.int8(v); break;
      case "int16": w.int16(v); break;
      case "uint16": w.uint16(v); break;
      case "int32": w.int32(v); break;
      case "uint32": w.uint32(v); break;
      case "int64": w.int64(BigInt(v)); break;
      case "uint64": w.uint64(BigInt(v)); break;
      case "float32": w.float32(v); break;
      case "float64": w.float64(v); break;
      case "string": w.string(v); break;
      // @foxglove/rosmsg parses builtin_interfaces/Time and Duration as the
      // primitives time / duration: {sec: int32, nanosec: uint32}.
      case "time": case "duration": w.int32(v.sec); w.uint32(v.nanosec); break;
      default: throw new Error("unsupported primitive " + type);
    }
  };
  const struct = (def, value) => {
    for (const f of def.definitions) {
      if (f.isConstant) continue;
      const v = value[f.name];
      const one = (x) => (f.isComplex ? struct(byName.get(f.type), x) : prim(f.type, x));
      if (f.isArray) {
        if (f.arrayLength === undefined) w.uint32(v.length);  // sequence (bounded or not)
        for (const x of v) one(x);
      } else {
        one(v);
      }
    }
  };
  struct(defs[0], message);
  return w.data;
}

function encode(typeName, message, bigEndian) {
  const bytes = bigEndian ? writeBigEndian(typeName, message) : writers[typeName].writeMessage(message);
  if (bigEndian) {  // the library's reader must give the message back
    const back = readers[typeName].readMessage(bytes);
    // (typed arrays, e.g. Float64Array for float64[36], compare as arrays)
    const plain = (k, v) => (typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? Array.from(v) : v);
    const a = JSON.stringify(message, plain);
    const b = JSON.stringify(back, plain);
    if (a !== b) console.error(a + "\n" + b);
    if (a !== b) throw new Error("big-endian round trip failed for " + typeName);
  }
  return new Uint8Array(bytes);
}

// ---- the simulated run --------------------------------------------------------
function mulberry32(seed) {
  return () => {
    seed |= 0; seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
function gaussian(rand) {
  const u1 = Math.max(rand(), 1e-300), u2 = rand();
  return Math.sqrt(-2 * Math.log(u1)) * Math.cos(2 * Math.PI * u2);
}

const f = (x, ur, wr) => [
  (B[2] * x[1] * x[1] - B[3] * x[0] + ur) / B[0],
  (-B[4] * x[0] * x[1] - B[5] * x[1] + wr) / B[1],
];
function rk4(x, ur, wr, dt, hmax) {
  const n = Math.max(1, Math.ceil(dt / hmax - 1e-9));
  const h = dt / n;
  for (let i = 0; i < n; i++) {
    const k1 = f(x, ur, wr);
    const k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]], ur, wr);
    const k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]], ur, wr);
    const k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]], ur, wr);
    x = [x[0] + (h / 6) * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
         x[1] + (h / 6) * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])];
  }
  return x;
}

// Times are integer nanoseconds from T0 (exact), converted to s for the ODE.
// delayNs > 0: the platform's input latency; command c acts from t_c + delayNs
// (its stamp stays t_c), and the input is zero before the first one arrives.
function makeRun({ seconds, noiseU, noiseW, seed, delayNs = 0 }) {
  const rand = mulberry32(seed);
  const commands = [];  // {t (ns from T0), u_ref, omega_ref}
  let level = 0.8;
  for (let k = 0; k * 0.05 < seconds; k++) {
    const jitter = k === 0 ? 0 : Math.round((rand() - 0.5) * 6e6);  // +-3 ms
    const t = k * 50_000_000 + jitter;
    const ts = t * 1e-9;
    if (rand() < 0.15) level = -level;
    commands.push({
      t,
      u_ref: 0.3 + 0.25 * Math.sin(2 * Math.PI * 0.2 * ts) + 0.2 * (2 * rand() - 1),
      omega_ref: level + 0.2 * (2 * rand() - 1),
    });
  }
  const odometry = [];  // {t (ns from T0), u, omega (noisy), u_true, omega_true}
  const cmdTimes = new Set(commands.map((c) => c.t));
  if (delayNs > 0) for (const c of commands) cmdTimes.add(c.t + delayNs);
  for (let j = 0; 13_000_000 + j * 20_000_000 < seconds * 1e9; j++) {
    let t;
    do { t = 13_000_000 + j * 20_000_000 + Math.round((rand() - 0.5) * 4e6); } while (cmdTimes.has(t));
    odometry.push({ t });
  }
  // Integrate across every command switch exactly (with a latency, the
  // switches are the arrivals, after a zero input until the first one).
  const inputs = delayNs > 0
    ? [{ t: 0, u_ref: 0, omega_ref: 0 }, ...commands.map((c) => ({ t: c.t + delayNs, u_ref: c.u_ref, omega_ref: c.omega_ref }))]
    : commands;
  let x = [0, 0];
  let now = 0, ci = 0;
  for (const o of odometry) {
    while (ci + 1 < inputs.length && inputs[ci + 1].t <= o.t) {
      x = rk4(x, inputs[ci].u_ref, inputs[ci].omega_ref, (inputs[ci + 1].t - now) * 1e-9, 2e-4);
      now = inputs[ci + 1].t;
      ci++;
    }
    x = rk4(x, inputs[ci].u_ref, inputs[ci].omega_ref, (o.t - now) * 1e-9, 2e-4);
    now = o.t;
    o.u_true = x[0];
    o.omega_true = x[1];
    o.u = x[0] + noiseU * gaussian(rand);
    o.omega = x[1] + noiseW * gaussian(rand);
  }
  // Receive latencies 1..4 ms (the MCAP log time / SQLite timestamp).
  for (const m of [...commands, ...odometry]) m.latency = 1_000_000 + Math.round(rand() * 3e6);
  return { commands, odometry, seconds, noiseU, noiseW, seed, delayNs };
}

const stamp = (ns) => ({ sec: Number(ns / 1_000_000_000n), nanosec: Number(ns % 1_000_000_000n) });
const vec = (x, y, z) => ({ x, y, z });
const zeros36 = () => new Array(36).fill(0);

// [{topic, type, logTime (bigint ns), data}] in log-time order.
function encodeRun(run, { bigEndian = false, stamped = false } = {}) {
  const cmdType = stamped ? "geometry_msgs/msg/TwistStamped" : "geometry_msgs/msg/Twist";
  const out = [];
  for (const c of run.commands) {
    const twist = { linear: vec(c.u_ref, 0, 0), angular: vec(0, 0, c.omega_ref) };
    const switchNs = T0_NS + BigInt(c.t);
    // Twist has no stamp: the switch instant is when the base receives it, the
    // log time. TwistStamped: its header stamp is the switch instant.
    const logTime = stamped ? switchNs + BigInt(c.latency) : switchNs;
    const msg = stamped ? { header: { stamp: stamp(switchNs), frame_id: "base_link" }, twist } : twist;
    out.push({ topic: "/cmd_vel", type: cmdType, logTime, data: encode(cmdType, msg, bigEndian) });
  }
  for (const o of run.odometry) {
    const ns = T0_NS + BigInt(o.t);
    const msg = {
      header: { stamp: stamp(ns), frame_id: "odom" },
      child_frame_id: "base_link",
      pose: { pose: { position: vec(0, 0, 0), orientation: { x: 0, y: 0, z: 0, w: 1 } }, covariance: zeros36() },
      twist: { twist: { linear: vec(o.u, 0, 0), angular: vec(0, 0, o.omega) }, covariance: zeros36() },
    };
    out.push({ topic: "/odom", type: "nav_msgs/msg/Odometry", logTime: ns + BigInt(o.latency),
               data: encode("nav_msgs/msg/Odometry", msg, bigEndian) });
  }
  out.sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  return out;
}

class FileWritable {
  constructor() { this.chunks = []; this.size = 0n; }
  position() { return this.size; }
  async write(buffer) { this.chunks.push(Buffer.from(buffer)); this.size += BigInt(buffer.byteLength); }
  bytes() { return Buffer.concat(this.chunks); }
}

const compressors = {
  none: undefined,
  zstd: (data) => {
    const c = zstd.compress(data, 19);
    if (Buffer.compare(zstd.decompress(c, data.byteLength), Buffer.from(data)) !== 0) throw new Error("zstd");
    return { compression: "zstd", compressedData: c };
  },
  lz4: (data) => {
    const c = Uint8Array.from(lz4js.compress(Array.from(data)));
    if (Buffer.compare(lz4wasm(c, data.byteLength), Buffer.from(data)) !== 0) throw new Error("lz4");
    return { compression: "lz4", compressedData: c };
  },
};

const QOS = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false";

async function writeMcap(path, messages, { compression = "none", summary = true }) {
  const writable = new FileWritable();
  const options = { writable, useChunks: true, chunkSize: 32 * 1024, compressChunk: compressors[compression] };
  if (!summary) {
    Object.assign(options, { useStatistics: false, useSummaryOffsets: false, useChunkIndex: false,
                             useMessageIndex: false, repeatSchemas: false, repeatChannels: false,
                             useAttachmentIndex: false, useMetadataIndex: false });
  }
  const w = new McapWriter(options);
  await w.start({ profile: "ros2", library: "cleggtune tests/data/bags/make_fixtures.mjs (@mcap/core)" });
  const channels = new Map();
  let sequence = 0;
  for (const m of messages) {
    if (!channels.has(m.topic)) {
      const schemaId = await w.registerSchema({ name: m.type, encoding: "ros2msg",
                                                data: new TextEncoder().encode(DEFS[m.type]) });
      channels.set(m.topic, await w.registerChannel({ schemaId, topic: m.topic, messageEncoding: "cdr",
                                                      metadata: new Map([["offered_qos_profiles", QOS]]) }));
    }
    await w.addMessage({ channelId: channels.get(m.topic), sequence: sequence++, logTime: m.logTime,
                         publishTime: m.logTime, data: m.data });
  }
  await w.end();
  const bytes = writable.bytes();
  writeFileSync(path, bytes);
  return bytes;
}

function writeSqliteBag(dir, messages) {
  rmSync(dir, { recursive: true, force: true });
  mkdirSync(dir);
  const topics = [...new Map(messages.map((m) => [m.topic, m.type])).entries()];
  const json = {
    topics: topics.map(([name, type], i) => ({ id: i + 1, name, type, serialization_format: "cdr",
                                                offered_qos_profiles: QOS })),
    messages: messages.map((m) => ({ topic_id: topics.findIndex(([n]) => n === m.topic) + 1,
                                     timestamp: m.logTime.toString(), data: Buffer.from(m.data).toString("base64") })),
  };
  const tmp = dir + "/.messages.json";
  writeFileSync(tmp, JSON.stringify(json));
  const db = dir + "/" + dir.split("/").pop() + "_0.db3";
  execFileSync("python3", ["make_db3.py", tmp, db], { stdio: "inherit" });
  rmSync(tmp);
  // metadata.yaml as `ros2 bag record` (Humble) writes it.
  const first = messages[0].logTime, last = messages[messages.length - 1].logTime;
  let meta = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n" +
    "  duration:\n    nanoseconds: " + (last - first) + "\n" +
    "  starting_time:\n    nanoseconds_since_epoch: " + first + "\n" +
    "  message_count: " + messages.length + "\n  topics_with_message_count:\n";
  for (const [name, type] of topics) {
    meta += "    - topic_metadata:\n        name: " + name + "\n        type: " + type +
      "\n        serialization_format: cdr\n        offered_qos_profiles: \"" + QOS.replace(/\n/g, "\\n") + "\"\n" +
      "      message_count: " + messages.filter((m) => m.topic === name).length + "\n";
  }
  meta += "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - " + db.split("/").pop() +
    "\n  files:\n    - path: " + db.split("/").pop() + "\n      starting_time:\n        nanoseconds_since_epoch: " + first +
    "\n      duration:\n        nanoseconds: " + (last - first) + "\n      message_count: " + messages.length + "\n";
  writeFileSync(dir + "/metadata.yaml", meta);
}

// ---- main ----------------------------------------------------------------------
await zstd.isLoaded;
await lz4wasm.isLoaded;

const long = makeRun({ seconds: 20, noiseU: 0.003, noiseW: 0.01, seed: 20240611 });
const short = makeRun({ seconds: 2, noiseU: 0, noiseW: 0, seed: 7 });
// A platform whose commands take effect 72 ms after their stamp (a typical
// cmd_vel-to-motor latency), 60 s, the long run's noise.
const latency = makeRun({ seconds: 60, noiseU: 0.003, noiseW: 0.01, seed: 20261222, delayNs: 72_000_000 });

const longLe = encodeRun(long);
await writeMcap("long_zstd.mcap", longLe, { compression: "zstd" });
await writeMcap("long_nosummary.mcap", longLe, { compression: "zstd", summary: false });
await writeMcap("long_be_stamped.mcap", encodeRun(long, { bigEndian: true, stamped: true }), { compression: "zstd" });
await writeMcap("latency_72ms.mcap", encodeRun(latency), { compression: "zstd" });
const shortLe = encodeRun(short);
await writeMcap("short_plain.mcap", shortLe, {});
const lz4Bytes = await writeMcap("short_lz4.mcap", shortLe, { compression: "lz4" });
writeSqliteBag("short_sqlite", shortLe);
// Cut inside the second chunk: find the second chunk record (opcode 0x06).
const chunkStarts = [];
for (let off = 8; off < lz4Bytes.length;) {
  const op = lz4Bytes[off];
  const len = Number(lz4Bytes.readBigUInt64LE(off + 1));
  if (op === 0x06) chunkStarts.push(off);
  if (op === 0x0f) break;  // DataEnd
  off += 9 + len;
}
const cut = chunkStarts[1] + 100;
writeFileSync("short_truncated.mcap", lz4Bytes.subarray(0, cut));

// The kitchen-sink message.
const sink = {
  flag: true, i8: -5, u8: 250, b: 7, c: 65, i16: -1234, u16: 54321, i32: -123456789, u32: 3000000000,
  i64: -1234567890123n, u64: 12345678901234567n, f32: 1.5, f64: -2.25,
  name: "odd", short_name: "abc", after_string: 9, fixed3: [1.25, -2.5, 3.75], seq16: [1, -2, 3],
  bounded: [0.5, 0.25], words: ["a", "bcd", ""],
  inner: { tag: 1, value: 10.5, label: "x", counts: [1, 2] },
  inners: [{ tag: 2, value: -1, label: "yy", counts: [] }, { tag: 3, value: 1e-3, label: "", counts: [7] }],
  more_inners: [{ tag: 4, value: 4.5, label: "zzzz", counts: [8, 9, 10] }],
  last_byte: 200, last: 6.02214076e23,
};
writeFileSync("kitchen_sink.le.cdr", encode("cleggtune_test/msg/KitchenSink", sink, false));
writeFileSync("kitchen_sink.be.cdr", encode("cleggtune_test/msg/KitchenSink", sink, true));

// The known values: counts, stamps (strings, exact ns), every command and
// every noise-free / noisy odometry value of the short run, a few of the long.
const size = (p) => statSync(p).size;
const runJson = (run, full) => ({
  seconds: run.seconds, seed: run.seed, noise_std: { u: run.noiseU, omega: run.noiseW },
  ...(run.delayNs > 0 ? { input_delay_ns: run.delayNs } : {}),
  commands: run.commands.length, odometry: run.odometry.length,
  first_command_ns: (T0_NS + BigInt(run.commands[0].t)).toString(),
  last_command_ns: (T0_NS + BigInt(run.commands.at(-1).t)).toString(),
  first_odometry_ns: (T0_NS + BigInt(run.odometry[0].t)).toString(),
  last_odometry_ns: (T0_NS + BigInt(run.odometry.at(-1).t)).toString(),
  command_t_ns: (full ? run.commands : run.commands.slice(0, 5)).map((c) => c.t),
  command_latency_ns: (full ? run.commands : run.commands.slice(0, 5)).map((c) => c.latency),
  u_ref: (full ? run.commands : run.commands.slice(0, 5)).map((c) => c.u_ref),
  omega_ref: (full ? run.commands : run.commands.slice(0, 5)).map((c) => c.omega_ref),
  odometry_t_ns: (full ? run.odometry : run.odometry.slice(0, 5)).map((o) => o.t),
  u: (full ? run.odometry : run.odometry.slice(0, 5)).map((o) => o.u),
  omega: (full ? run.odometry : run.odometry.slice(0, 5)).map((o) => o.omega),
  u_last: run.odometry.at(-1).u, omega_last: run.odometry.at(-1).omega,
});
const files = ["long_zstd.mcap", "long_nosummary.mcap", "long_be_stamped.mcap", "latency_72ms.mcap", "short_plain.mcap",
               "short_lz4.mcap", "short_sqlite/metadata.yaml", "short_sqlite/short_sqlite_0.db3",
               "short_truncated.mcap", "kitchen_sink.le.cdr", "kitchen_sink.be.cdr"];
const manifest = {
  note: "written by make_fixtures.mjs; times in ns from t0_ns (the first command stamp)",
  B, t0_ns: T0_NS.toString(), odometry_offset_ns: 13000000, integration: "RK4 split at command switches, h <= 0.2 ms",
  long: runJson(long, false), short: runJson(short, true), latency: runJson(latency, false),
  truncated: { file: "short_truncated.mcap", bytes: cut, second_chunk_offset: chunkStarts[1] },
  kitchen_sink: { definition: DEFS["cleggtune_test/msg/KitchenSink"],
                  value: JSON.parse(JSON.stringify(sink, (k, v) => (typeof v === "bigint" ? v.toString() : v))) },
  sizes: Object.fromEntries(files.map((p) => [p, size(p)])),
};
writeFileSync("fixtures.json", JSON.stringify(manifest, null, 1) + "\n");
console.log(manifest.sizes, "total", Object.values(manifest.sizes).reduce((a, b) => a + b, 0));
