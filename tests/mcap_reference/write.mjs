// Writes a mapping walk as the reference implementations write a ROS 2 bag: @mcap/core's McapWriter
// (chunked, uncompressed, with message and chunk indexes, statistics and summary, as `ros2 bag record`
// writes MCAP) and the CDR of @foxglove/rosmsg2-serialization from the .msg definitions below (the
// topics and messages of docs/recording-format.md, "MCAP recordings").
//
// The walk: a box room 6000 x 4000 mm with a pillar; node "kitchen" at (1000, 1000) with a station at
// (2000, 1500), node "hall" at (4500, 2000); a 1440-bin LaserScan every 500 mm with its Odometry; at
// each sweep JointState, a small mono8 image pair with their CameraInfo, and ViewFeatures (12 features
// at pixels (10 + 2i, 20) in kitchen's first view); a NodeMark after each sweep.
// Usage: node write.mjs OUT.mcap [--chunk-size BYTES]   (tests/mapping/test_mcap_reference.cpp runs it)
import { writeFileSync } from "node:fs";
import { McapWriter, TempBuffer } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";

const out = process.argv[2];
if (!out) {
  console.error("usage: node write.mjs OUT.mcap [--chunk-size BYTES]");
  process.exit(2);
}
const chunkSizeArg = process.argv.indexOf("--chunk-size");
const chunkSize = chunkSizeArg > 0 ? Number(process.argv[chunkSizeArg + 1]) : 4096;

const SEP = "=".repeat(80) + "\n";
const TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const POINT = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
const QUAT = "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const VEC3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
const deps = (...parts) => parts.map((p) => SEP + p).join("");

const schemas = {
  scan: {
    name: "sensor_msgs/msg/LaserScan",
    text:
      "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n" +
      "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n" +
      "float32[] ranges\nfloat32[] intensities\n" +
      deps(HEADER, TIME),
  },
  odom: {
    name: "nav_msgs/msg/Odometry",
    text:
      "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n" +
      "geometry_msgs/TwistWithCovariance twist\n" +
      deps(
        HEADER,
        TIME,
        "MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n",
        "MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
        POINT,
        QUAT,
        "MSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\nfloat64[36] covariance\n",
        "MSG: geometry_msgs/Twist\ngeometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
        VEC3,
      ),
  },
  joints: {
    name: "sensor_msgs/msg/JointState",
    text:
      "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n" +
      deps(HEADER, TIME),
  },
  image: {
    name: "sensor_msgs/msg/Image",
    text:
      "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n" +
      "uint32 step\nuint8[] data\n" +
      deps(HEADER, TIME),
  },
  info: {
    name: "sensor_msgs/msg/CameraInfo",
    text:
      "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n" +
      "float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n" +
      "sensor_msgs/RegionOfInterest roi\n" +
      deps(
        HEADER,
        TIME,
        "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\n" +
          "bool do_rectify\n",
      ),
  },
  features: {
    name: "hybridloc_msgs/msg/ViewFeatures",
    text:
      "std_msgs/Header header\nstring node\nuint32 station\nuint32 view\nfloat64 pan_rad\nfloat64 tilt_rad\n" +
      "uint32 descriptor_dim\nfloat32[] u_px\nfloat32[] v_px\nfloat32[] strength\n" +
      "geometry_msgs/Point[] points\nfloat32[] descriptors\n" +
      deps(HEADER, TIME, POINT),
  },
  node: {
    name: "hybridloc_msgs/msg/NodeMark",
    text: "std_msgs/Header header\nstring node\nuint32 station\nuint32 views\n" + deps(HEADER, TIME),
  },
};

const topics = [
  ["/scan", "scan"],
  ["/odom", "odom"],
  ["/pan_tilt/joint_states", "joints"],
  ["/stereo/left/image_rect", "image"],
  ["/stereo/right/image_rect", "image"],
  ["/stereo/left/camera_info", "info"],
  ["/stereo/right/camera_info", "info"],
  ["/hybridloc/features", "features"],
  ["/hybridloc/node", "node"],
];

const buffer = new TempBuffer();
const writer = new McapWriter({ writable: buffer, chunkSize });
await writer.start({ profile: "ros2", library: "@mcap/core (tests/mcap_reference/write.mjs)" });
const schemaIds = {};
const writers = {};
for (const [key, s] of Object.entries(schemas)) {
  schemaIds[key] = await writer.registerSchema({
    name: s.name,
    encoding: "ros2msg",
    data: new TextEncoder().encode(s.text),
  });
  writers[key] = new MessageWriter(parse(s.text, { ros2: true }));
}
const channels = {};
for (const [topic, key] of topics) {
  channels[topic] = {
    key,
    id: await writer.registerChannel({
      topic,
      schemaId: schemaIds[key],
      messageEncoding: "cdr",
      metadata: new Map([["offered_qos_profiles", ""]]),
    }),
    sequence: 0,
  };
}

async function publish(topic, stampNs, message) {
  const c = channels[topic];
  await writer.addMessage({
    channelId: c.id,
    sequence: c.sequence++,
    logTime: stampNs,
    publishTime: stampNs,
    data: writers[c.key].writeMessage(message),
  });
}

const header = (stampNs, frame) => ({
  stamp: { sec: Number(stampNs / 1000000000n), nanosec: Number(stampNs % 1000000000n) },
  frame_id: frame,
});

// The box room: distance from (x, y) along angle a to the walls or the pillar, mm.
const room = { x0: 0, y0: 0, x1: 6000, y1: 4000 };
const pillar = { x0: 2800, y0: 2600, x1: 3300, y1: 3100 };
function ray(x, y, a) {
  const dx = Math.cos(a);
  const dy = Math.sin(a);
  let t = 1e12;
  if (dx > 1e-12) t = Math.min(t, (room.x1 - x) / dx);
  if (dx < -1e-12) t = Math.min(t, (room.x0 - x) / dx);
  if (dy > 1e-12) t = Math.min(t, (room.y1 - y) / dy);
  if (dy < -1e-12) t = Math.min(t, (room.y0 - y) / dy);
  let enter = -1e12;
  let leave = 1e12;
  let misses = false;
  for (const [p, d, lo, hi] of [
    [x, dx, pillar.x0, pillar.x1],
    [y, dy, pillar.y0, pillar.y1],
  ]) {
    if (Math.abs(d) < 1e-12) {
      misses = misses || p < lo || p > hi;
      continue;
    }
    const a1 = (lo - p) / d;
    const b1 = (hi - p) / d;
    enter = Math.max(enter, Math.min(a1, b1));
    leave = Math.min(leave, Math.max(a1, b1));
  }
  if (!misses && enter <= leave && enter > 0) t = Math.min(t, enter);
  return t;
}

let t = 1000000000n;
async function scan(x, y, theta) {
  const stamp = t;
  const ranges = new Float32Array(1440);
  for (let i = 0; i < 1440; ++i) {
    const a = -Math.PI + (i * 2 * Math.PI) / 1440;
    ranges[i] = ray(x, y, theta + a) / 1000;
  }
  const covariance = new Float64Array(36);
  covariance[0] = -1;
  await publish("/odom", stamp, {
    header: header(stamp, "odom"),
    child_frame_id: "base_link",
    pose: {
      pose: {
        position: { x: x / 1000, y: y / 1000, z: 0 },
        orientation: { x: 0, y: 0, z: Math.sin(theta / 2), w: Math.cos(theta / 2) },
      },
      covariance,
    },
    twist: { twist: { linear: { x: 0, y: 0, z: 0 }, angular: { x: 0, y: 0, z: 0 } }, covariance: new Float64Array(36) },
  });
  await publish("/scan", stamp, {
    header: header(stamp, "base_link"),
    angle_min: -Math.PI,
    angle_max: -Math.PI + (1439 * 2 * Math.PI) / 1440,
    angle_increment: (2 * Math.PI) / 1440,
    time_increment: 0,
    scan_time: 0.1,
    range_min: 0.05,
    range_max: 30,
    ranges,
    intensities: new Float32Array(0),
  });
  t += 100000000n;
  return stamp;
}

async function view(node, station, k, pan, n, seed) {
  const stamp = t;
  t += 1000n;
  await publish("/pan_tilt/joint_states", stamp, {
    header: header(stamp, ""),
    name: ["pan", "tilt"],
    position: new Float64Array([pan, 0]),
    velocity: new Float64Array(0),
    effort: new Float64Array(0),
  });
  const [w, h] = [16, 12];
  const pixels = new Uint8Array(w * h).map((_, i) => (i * 7 + k) & 0xff);
  for (const side of ["left", "right"]) {
    await publish(`/stereo/${side}/image_rect`, stamp, {
      header: header(stamp, `stereo_${side}_optical`),
      height: h,
      width: w,
      encoding: "mono8",
      is_bigendian: 0,
      step: w,
      data: pixels,
    });
  }
  for (const side of ["left", "right"]) {
    const f = 20;
    await publish(`/stereo/${side}/camera_info`, stamp, {
      header: header(stamp, `stereo_${side}_optical`),
      height: h,
      width: w,
      distortion_model: "plumb_bob",
      d: new Float64Array(0),
      k: new Float64Array([f, 0, w / 2, 0, f, h / 2, 0, 0, 1]),
      r: new Float64Array([1, 0, 0, 0, 1, 0, 0, 0, 1]),
      p: new Float64Array([f, 0, w / 2, side === "right" ? -f * 0.12 : 0, 0, f, h / 2, 0, 0, 0, 1, 0]),
      binning_x: 0,
      binning_y: 0,
      roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false },
    });
  }
  const u = new Float32Array(n);
  const v = new Float32Array(n);
  const strength = new Float32Array(n);
  const points = [];
  const descriptors = new Float32Array(n * 36);
  for (let i = 0; i < n; ++i) {
    u[i] = 10 + 2 * i;
    v[i] = 20;
    strength[i] = 1 + i;
    points.push({ x: 2, y: 0.05 * i, z: 1 });
    for (let d = 0; d < 36; ++d) descriptors[i * 36 + d] = Math.sin(seed + 0.7 * (i * 36 + d));
  }
  await publish("/hybridloc/features", stamp, {
    header: header(stamp, "base_link"),
    node,
    station,
    view: k,
    pan_rad: pan,
    tilt_rad: 0,
    descriptor_dim: 36,
    u_px: u,
    v_px: v,
    strength,
    points,
    descriptors,
  });
}

async function mark(node, station, views, scanStamp) {
  const stamp = t;
  t += 1000n;
  await publish("/hybridloc/node", stamp, { header: header(scanStamp, "base_link"), node, station, views });
}

let s = await scan(1000, 1000, 0);
await view("kitchen", 0, 0, 0, 12, 1);
await view("kitchen", 0, 1, 3.14, 3, 2);
await mark("kitchen", 0, 2, s);
await scan(1500, 1250, 0.2);
s = await scan(2000, 1500, 0.4);
await view("kitchen", 1, 0, 0, 4, 3);
await mark("kitchen", 1, 1, s);
for (const [x, y, th] of [
  [2500, 1600, 0.3],
  [3000, 1800, 0.2],
  [3500, 1900, 0.1],
  [4000, 2000, 0],
]) {
  await scan(x, y, th);
}
s = await scan(4500, 2000, 0);
await view("hall", 0, 0, 0.5, 5, 4);
await mark("hall", 0, 1, s);
await writer.end();
writeFileSync(out, buffer.get());
