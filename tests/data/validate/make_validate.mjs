// Converts `cleggtune simulate` run logs (src/report/run_output.cc, RunLogColumns)
// into closed-loop recordings as a robot would record them (ROS 2 MCAP, zstd
// chunks, ros2msg schemas, little-endian CDR), with public libraries that
// cleggtune does not use, so that its readers are tested against an
// independent writer (the same packages and versions as tests/data/bags):
//   - MCAP container: @mcap/core; zstd chunks: @foxglove/wasm-zstd;
//   - CDR: @foxglove/rosmsg2-serialization's MessageWriter on definitions
//     parsed by @foxglove/rosmsg (ros2 mode), each message read back with its
//     MessageReader and compared.
//
// Usage (node >= 18; only to regenerate the committed fixtures, never at build
// or test time; make_fixtures.sh runs simulate and then this):
//   node make_validate.mjs NAME=path/to/SMC_Clegg.csv ...
// writes NAME.mcap for each and fixtures.json (with the truths of truth_NAME.yaml).
//
// Topics (sample k of the log, t_k = k Ts, stamped T0 + t_k in ns since the epoch):
//   /odom                    nav_msgs/msg/Odometry, header.stamp = T0 + t_k:
//                            pose.pose.position.x/y = the log's x, y (the model's
//                            point `a` ahead of the wheel axis, docs/deploy.md),
//                            orientation = the quaternion of psi about z,
//                            twist.twist.linear.x = u + n_u, angular.z = omega + n_omega
//                            (n Gaussian, the odometry velocity noise below; the
//                            pose carries no noise)
//   /joint_states            sensor_msgs/msg/JointState, names joint1..3,
//                            position = theta1..3 (velocity, effort empty)
//   /cmd_vel                 geometry_msgs/msg/Twist: linear.x = U_u, angular.z = U_omega
//                            (the command the controller sent at t_k, before any latency)
//   /arm_controller/commands std_msgs/msg/Float64MultiArray: data = U_dth1..3
//   /ee_target               geometry_msgs/msg/PointStamped: point = hd (the reference)
// The MCAP log time (and publish time) of every message is T0 + t_k too: the
// stamped topics' header stamp, and for the two command topics, which have
// no header, the instant the controller sent them (what a reader takes as
// their stamp). validate reads the header stamps and the commands' log
// times, so either way the recording's times are the simulate log's.
import { writeFileSync, readFileSync, statSync } from "node:fs";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter, MessageReader } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";

const T0_NS = 1766400000000000000n;  // 2025-12-22T10:40:00Z, the first sample's stamp
// Odometry velocity noise (std, m/s and rad/s): the robust noise scale that
// results/identify_platform/identified.yaml reports for its odometry
// (measurement_noise u_sigma_robust, omega_sigma_robust), rounded.
const NOISE = { u: 0.0033, omega: 0.0069 };
const SEEDS = { inside: 20261222, outside: 20261223 };

// ---- message definitions (as rosbag2 stores them) ----------------------------
const SEP = "\n================================================================================\n";
const VECTOR3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
const TWIST_BODY = "Vector3  linear\nVector3  angular\n";
const TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const POINT = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
const DEFS = {
  "geometry_msgs/msg/Twist": TWIST_BODY + SEP + VECTOR3,
  "nav_msgs/msg/Odometry":
    "std_msgs/Header header\nstring child_frame_id\n" +
    "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n" +
    SEP + HEADER + SEP + TIME +
    SEP + "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n" +
    SEP + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n" +
    SEP + POINT +
    SEP + "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n" +
    SEP + "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n" +
    SEP + "MSG: geometry_msgs/Twist\n" + TWIST_BODY + SEP + VECTOR3,
  "sensor_msgs/msg/JointState":
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n" +
    SEP + HEADER + SEP + TIME,
  "std_msgs/msg/Float64MultiArray":
    "MultiArrayLayout  layout\nfloat64[]         data\n" +
    SEP + "MSG: std_msgs/MultiArrayLayout\nMultiArrayDimension[] dim\nuint32 data_offset\n" +
    SEP + "MSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n",
  "geometry_msgs/msg/PointStamped": "std_msgs/Header header\nPoint point\n" + SEP + HEADER + SEP + TIME + SEP + POINT,
};
const writers = {}, readers = {};
for (const [name, text] of Object.entries(DEFS)) {
  const parsed = parse(text, { ros2: true });
  writers[name] = new MessageWriter(parsed);
  readers[name] = new MessageReader(parsed);
}
const plain = (k, v) => (typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? Array.from(v) : v);
function encode(type, message) {
  const bytes = writers[type].writeMessage(message);
  const back = readers[type].readMessage(bytes);
  if (JSON.stringify(message, plain) !== JSON.stringify(back, plain)) throw new Error("round trip failed for " + type);
  return new Uint8Array(bytes);
}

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

// ---- the run log -----------------------------------------------------------------
function readLog(path) {
  const lines = readFileSync(path, "utf8").split("\n").filter((l) => l.length > 0);
  const header = lines[0].split(",");
  const col = Object.fromEntries(header.map((h, i) => [h, i]));
  for (const c of ["t", "hd_x", "hd_y", "hd_z", "U_u", "U_omega", "U_dth1", "U_dth2", "U_dth3",
                   "x", "y", "psi", "u", "omega", "theta1", "theta2", "theta3"])
    if (!(c in col)) throw new Error(path + ": no column " + c);
  // Number() reads the shortest round-trip decimals of the log back to the very doubles.
  const rows = lines.slice(1).map((l) => l.split(",").map(Number));
  return { col, rows, get: (k, c) => rows[k][col[c]] };
}

const stamp = (ns) => ({ sec: Number(ns / 1_000_000_000n), nanosec: Number(ns % 1_000_000_000n) });
const vec = (x, y, z) => ({ x, y, z });
const zeros36 = () => new Float64Array(36);

function recording(log, seed) {
  const rand = mulberry32(seed);
  const out = [];
  const noisy = [];  // the twist written, per sample
  for (let k = 0; k < log.rows.length; k++) {
    const g = (c) => log.get(k, c);
    // t_k in ns: the log's t is k Ts to the last bit; round to whole ns.
    const ns = T0_NS + BigInt(Math.round(g("t") * 1e9));
    const header = (frame) => ({ stamp: stamp(ns), frame_id: frame });
    const psi = g("psi");
    const u = g("u") + NOISE.u * gaussian(rand), omega = g("omega") + NOISE.omega * gaussian(rand);
    noisy.push([u, omega]);
    out.push({ topic: "/cmd_vel", type: "geometry_msgs/msg/Twist", logTime: ns,
               msg: { linear: vec(g("U_u"), 0, 0), angular: vec(0, 0, g("U_omega")) } });
    out.push({ topic: "/arm_controller/commands", type: "std_msgs/msg/Float64MultiArray", logTime: ns,
               msg: { layout: { dim: [{ label: "joints", size: 3, stride: 3 }], data_offset: 0 },
                      data: new Float64Array([g("U_dth1"), g("U_dth2"), g("U_dth3")]) } });
    out.push({ topic: "/odom", type: "nav_msgs/msg/Odometry", logTime: ns,
               msg: { header: header("odom"), child_frame_id: "base_link",
                      pose: { pose: { position: vec(g("x"), g("y"), 0),
                                      orientation: { x: 0, y: 0, z: Math.sin(psi / 2), w: Math.cos(psi / 2) } },
                              covariance: zeros36() },
                      twist: { twist: { linear: vec(u, 0, 0), angular: vec(0, 0, omega) }, covariance: zeros36() } } });
    out.push({ topic: "/joint_states", type: "sensor_msgs/msg/JointState", logTime: ns,
               msg: { header: header("base_link"), name: ["joint1", "joint2", "joint3"],
                      position: new Float64Array([g("theta1"), g("theta2"), g("theta3")]),
                      velocity: new Float64Array(0), effort: new Float64Array(0) } });
    out.push({ topic: "/ee_target", type: "geometry_msgs/msg/PointStamped", logTime: ns,
               msg: { header: header("odom"), point: vec(g("hd_x"), g("hd_y"), g("hd_z")) } });
  }
  return { messages: out, noisy };
}

class MemoryWritable {
  constructor() { this.chunks = []; this.size = 0n; }
  position() { return this.size; }
  async write(buffer) { this.chunks.push(Buffer.from(buffer)); this.size += BigInt(buffer.byteLength); }
  bytes() { return Buffer.concat(this.chunks); }
}
const zstdChunk = (data) => {
  const c = zstd.compress(data, 19);
  if (Buffer.compare(zstd.decompress(c, data.byteLength), Buffer.from(data)) !== 0) throw new Error("zstd");
  return { compression: "zstd", compressedData: c };
};
const QOS = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false";

async function writeMcap(path, messages) {
  const writable = new MemoryWritable();
  const w = new McapWriter({ writable, useChunks: true, chunkSize: 256 * 1024, compressChunk: zstdChunk });
  await w.start({ profile: "ros2", library: "cleggtune tests/data/validate/make_validate.mjs (@mcap/core)" });
  const channels = new Map();
  let sequence = 0;
  for (const m of messages) {
    if (!channels.has(m.topic)) {
      const schemaId = await w.registerSchema({ name: m.type, encoding: "ros2msg", data: new TextEncoder().encode(DEFS[m.type]) });
      channels.set(m.topic, await w.registerChannel({ schemaId, topic: m.topic, messageEncoding: "cdr",
                                                      metadata: new Map([["offered_qos_profiles", QOS]]) }));
    }
    await w.addMessage({ channelId: channels.get(m.topic), sequence: sequence++, logTime: m.logTime,
                         publishTime: m.logTime, data: encode(m.type, m.msg) });
  }
  await w.end();
  writeFileSync(path, writable.bytes());
}

// The truth of truth_NAME.yaml: plant.B and plant.input_delay (read from the
// YAML lines themselves: the files are flat, one key per line).
function truth(name) {
  const text = readFileSync("truth_" + name + ".yaml", "utf8");
  const B = JSON.parse(text.match(/^  B: (\[[^\]]*\])/m)[1]);
  const delay = Number(text.match(/^  input_delay: ([0-9.e+-]+)/m)[1]);
  return { study: "truth_" + name + ".yaml", B, input_delay: delay };
}

await zstd.isLoaded;
const manifest = {
  note: "written by make_validate.mjs from `cleggtune simulate truth_NAME.yaml` logs; stamps are t0_ns + t * 1e9",
  t0_ns: T0_NS.toString(),
  model: "results/identify_platform/identified.yaml",
  controller: "results/robust_paper_pick/smc_clegg_knee.yaml (SMC+Clegg), its plant's B replaced by the truth's",
  odometry_noise_std: NOISE,
  pose_point: "the model's q: x, y of the point plant.a = 0.13 m ahead of the wheel axis, psi the heading",
  fixtures: {},
};
const SAMPLE_ROWS = [0, 1, 100, 1500, 2999, -1];
for (const arg of process.argv.slice(2)) {
  const [name, path] = arg.split("=");
  const log = readLog(path);
  const { messages, noisy } = recording(log, SEEDS[name]);
  await writeMcap(name + ".mcap", messages);
  const n = log.rows.length;
  const rows = SAMPLE_ROWS.map((k) => (k < 0 ? n + k : k)).map((k) => {
    const r = { k };
    for (const c of ["t", "hd_x", "hd_y", "hd_z", "U_u", "U_omega", "U_dth1", "U_dth2", "U_dth3",
                     "x", "y", "psi", "u", "omega", "theta1", "theta2", "theta3"]) r[c] = log.get(k, c);
    r.odom_u = noisy[k][0];
    r.odom_omega = noisy[k][1];
    return r;
  });
  manifest.fixtures[name] = {
    file: name + ".mcap", bytes: statSync(name + ".mcap").size, truth: truth(name), seed: SEEDS[name],
    samples: n, sample_time: log.get(1, "t") - log.get(0, "t"), duration: log.get(n - 1, "t"),
    messages_per_topic: n, rows,
  };
}
writeFileSync("fixtures.json", JSON.stringify(manifest, null, 1) + "\n");
console.log(Object.fromEntries(Object.entries(manifest.fixtures).map(([k, v]) => [k, v.bytes])));
