// Reads DIR/telemetry.mcap with the reference MCAP reader (@mcap/core) and
// checks it against DIR/telemetry.csv: schemas (names, "jsonschema" encoding,
// valid JSON schemas), channels (topics, "json" encoding), the summary's
// statistics, and per-topic message counts and contents.
// usage: node mcap_check.mjs DIR
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { open, readFile } from "node:fs/promises";
import { join } from "node:path";

const dir = process.argv[2];
if (!dir) { console.error("usage: node mcap_check.mjs RUN_DIR"); process.exit(2); }
const failures = [];
const check = (ok, msg) => { if (!ok) { failures.push(msg); console.error("FAIL: " + msg); } };

// --- the CSV, as the expectation ---
const lines = (await readFile(join(dir, "telemetry.csv"), "utf8")).split("\n").filter((l) => l.length);
const header = lines[0].split(",");
const rows = lines.slice(1).map((l) => {
  const f = l.split(",");
  const r = {};
  header.forEach((h, i) => { r[h] = f[i] === "" ? NaN : Number(f[i]); });
  return r;
});
const finite = (r, ...cs) => cs.every((c) => Number.isFinite(r[c]));
const expected = new Map([["/telemetry", rows.length]]);
const poseCols = new Map();  // topic -> [x, y, psi, theta]
const addPose = (topic, p, theta) => {
  if (![p + "x", p + "y", p + "psi"].every((c) => header.includes(c))) return;
  const n = rows.filter((r) => finite(r, p + "x", p + "y", p + "psi")).length;
  if (n === 0) return;  // no whole pose in any row: no topic
  poseCols.set(topic, [p + "x", p + "y", p + "psi", header.includes(theta) ? theta : null]);
  expected.set(topic, n);
};
addPose("/pose/truth", "true_", "true_theta");
addPose("/pose/odometry", "", "theta");
addPose("/pose/reference", "ref_", "");
for (const h of header) { const m = /^odo_(.+)_x$/.exec(h); if (m) addPose(`/pose/${m[1]}`, `odo_${m[1]}_`, "theta"); }

// --- indexed reading: summary, statistics, messages via the chunk indexes ---
const fh = await open(join(dir, "telemetry.mcap"), "r");
const size = (await fh.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buf = new Uint8Array(Number(length));
    await fh.read(buf, 0, Number(length), Number(offset));
    return buf;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });
check(reader.header.library.startsWith("balancebot"), `header library "${reader.header.library}"`);
const schemas = [...reader.schemasById.values()];
const byName = new Map(schemas.map((s) => [s.name, s]));
for (const name of ["balancebot.Telemetry", "foxglove.PoseInFrame"]) {
  const s = byName.get(name);
  check(s, `schema ${name} missing`);
  if (!s) continue;
  check(s.encoding === "jsonschema", `schema ${name} encoding ${s.encoding}`);
  let js = null;
  try { js = JSON.parse(new TextDecoder().decode(s.data)); } catch (e) { check(false, `schema ${name} is not JSON: ${e}`); }
  if (js) check(js.type === "object" && js.properties, `schema ${name} has no properties`);
  if (js && name === "balancebot.Telemetry") for (const h of header) check(js.properties[h], `telemetry schema lacks column ${h}`);
  if (js && name === "foxglove.PoseInFrame")
    check(js.properties.timestamp && js.properties.frame_id && js.properties.pose?.properties?.position &&
      js.properties.pose?.properties?.orientation, "PoseInFrame schema lacks timestamp/frame_id/pose.position/pose.orientation");
}
const channels = [...reader.channelsById.values()];
const topics = new Map(channels.map((c) => [c.topic, c]));
for (const [topic] of expected) {
  const c = topics.get(topic);
  check(c, `channel ${topic} missing`);
  if (!c) continue;
  check(c.messageEncoding === "json", `channel ${topic} encoding ${c.messageEncoding}`);
  const sname = reader.schemasById.get(c.schemaId)?.name;
  check(sname === (topic === "/telemetry" ? "balancebot.Telemetry" : "foxglove.PoseInFrame"), `channel ${topic} has schema ${sname}`);
}
check(channels.length === expected.size, `${channels.length} channels, expected ${expected.size}`);
const stats = reader.statistics;
check(stats, "no Statistics record in the summary");
const total = [...expected.values()].reduce((a, b) => a + b, 0);
if (stats) {
  check(Number(stats.messageCount) === total, `statistics: ${stats.messageCount} messages, CSV gives ${total}`);
  for (const [topic, n] of expected) {
    const c = topics.get(topic);
    if (c) check(Number(stats.channelMessageCounts.get(c.id) ?? 0n) === n, `statistics: ${topic} ${stats.channelMessageCounts.get(c.id)} messages, CSV gives ${n}`);
  }
  check(stats.schemaCount === schemas.length && stats.channelCount === channels.length, "statistics schema/channel counts");
}
const counts = new Map();
const telemetry = topics.get("/telemetry");
let k = 0, badTelemetry = 0, badPose = 0;
const poseSeen = new Map();
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = reader.channelsById.get(m.channelId).topic;
  counts.set(topic, (counts.get(topic) ?? 0) + 1);
  const msg = JSON.parse(new TextDecoder().decode(m.data));
  if (m.channelId === telemetry.id) {
    const r = rows[k++];
    for (const h of header) {
      const want = r[h];
      const got = msg[h];
      if (Number.isFinite(want) ? got !== want : got !== undefined) { badTelemetry++; break; }
    }
    if (m.logTime !== BigInt(Math.round(r.t * 1e9))) badTelemetry++;
  } else {
    const [cx, cy, cpsi, cth] = poseCols.get(topic);
    const i = poseSeen.get(topic) ?? 0;
    poseSeen.set(topic, i + 1);
    const rowsWith = rows.filter((r) => finite(r, cx, cy, cpsi));
    const r = rowsWith[i];
    const q = msg.pose.orientation;
    const th = cth && Number.isFinite(r[cth]) ? r[cth] : 0;
    // q = q_z(psi) q_y(theta): w = cos(psi/2) cos(theta/2), z = sin(psi/2) cos(theta/2)
    const okQ = Math.abs(q.w - Math.cos(r[cpsi] / 2) * Math.cos(th / 2)) < 1e-9 && Math.abs(q.z - Math.sin(r[cpsi] / 2) * Math.cos(th / 2)) < 1e-9 &&
      Math.abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1) < 1e-9;
    if (msg.frame_id !== "world" || msg.pose.position.x !== r[cx] || msg.pose.position.y !== r[cy] || !okQ ||
      BigInt(msg.timestamp.sec) * 1000000000n + BigInt(msg.timestamp.nsec) !== m.logTime) badPose++;
  }
}
for (const [topic, n] of expected) check((counts.get(topic) ?? 0) === n, `read ${counts.get(topic) ?? 0} messages on ${topic}, CSV gives ${n}`);
check(badTelemetry === 0, `${badTelemetry} /telemetry messages differ from their CSV row`);
check(badPose === 0, `${badPose} pose messages differ from their CSV row`);
await fh.close();

// --- streaming reading, record by record, with CRC checks ---
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(await readFile(join(dir, "telemetry.mcap")));
const kinds = new Map();
let rec;
while ((rec = stream.nextRecord())) kinds.set(rec.type, (kinds.get(rec.type) ?? 0) + 1);
check(stream.done(), "stream reader did not reach the end of the file");
check((kinds.get("Message") ?? 0) === total, `stream reader saw ${kinds.get("Message")} messages, CSV gives ${total}`);
for (const t of ["Header", "Schema", "Channel", "DataEnd", "Statistics", "SummaryOffset", "Footer"]) check(kinds.get(t) > 0, `no ${t} record`);

console.log(JSON.stringify({ dir, rows: rows.length, topics: Object.fromEntries(counts), chunks: stats ? stats.chunkCount : 0, records: Object.fromEntries(kinds) }));
if (failures.length) { console.error(`${failures.length} check(s) failed`); process.exit(1); }
console.log("mcap checks passed");
