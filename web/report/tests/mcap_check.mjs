// Reads DIR/telemetry.mcap with the reference MCAP reader (@mcap/core, zstd
// chunks decompressed by fzstd) and checks it against DIR/telemetry.csv,
// DIR/summary.json and DIR/config.yaml: schemas (names, "jsonschema" encoding,
// valid JSON schemas, the Foxglove ones equal to the npm package
// @foxglove/schemas'), channels (topics, "json" encoding), the chunks'
// compression, the summary's statistics, per-topic message counts and
// contents (/telemetry, the poses, /tf and /log), the "balancebot" metadata
// and the config.yaml and summary.json attachments.
// usage: node mcap_check.mjs DIR [zstd|none]   (the chunks' expected compression, default zstd)
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { createRequire } from "node:module";
import { decompress } from "fzstd";
import { existsSync } from "node:fs";
import { open, readFile } from "node:fs/promises";
import { join } from "node:path";
import { isDeepStrictEqual } from "node:util";
const foxglove = createRequire(import.meta.url)("@foxglove/schemas/jsonschema");

const dir = process.argv[2];
const compression = process.argv[3] ?? "zstd";
if (!dir || !["zstd", "none"].includes(compression)) { console.error("usage: node mcap_check.mjs RUN_DIR [zstd|none]"); process.exit(2); }
const decompressHandlers = { zstd: (data, size) => { const out = decompress(data); if (BigInt(out.length) !== size) throw new Error(`zstd chunk: ${out.length} bytes, expected ${size}`); return out; } };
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
// /tf follows the ground truth, else the odometry in use.
const tfCols = poseCols.get("/pose/truth") ?? poseCols.get("/pose/odometry");
if (tfCols) expected.set("/tf", expected.get(poseCols.has("/pose/truth") ? "/pose/truth" : "/pose/odometry"));
// /log: one message for the first row's safety state and for each change of mode or reason.
const transitions = [];
{
  let prev = null;
  for (const r of rows) {
    if (!finite(r, "mode", "reason")) continue;
    if (prev && prev.mode === r.mode && prev.reason === r.reason) continue;
    transitions.push({ t: r.t, mode: r.mode, reason: r.reason, prevMode: prev ? prev.mode : null });
    prev = r;
  }
}
if (transitions.length) expected.set("/log", transitions.length);
const summaryText = existsSync(join(dir, "summary.json")) ? await readFile(join(dir, "summary.json"), "utf8") : null;
const configText = existsSync(join(dir, "config.yaml")) ? await readFile(join(dir, "config.yaml"), "utf8") : null;
const summary = summaryText ? JSON.parse(summaryText) : {};
const wheelRadius = Number(/^\s*wheel_radius_m:\s*([0-9.eE+-]+)/m.exec(configText ?? "")?.[1] ?? NaN);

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
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
check(reader.header.library.startsWith("balancebot"), `header library "${reader.header.library}"`);
const schemas = [...reader.schemasById.values()];
const byName = new Map(schemas.map((s) => [s.name, s]));
const schemaOf = (topic) => topic === "/telemetry" ? "balancebot.Telemetry" : topic === "/tf" ? "foxglove.FrameTransform" : topic === "/log" ? "foxglove.Log" : "foxglove.PoseInFrame";
const wantSchemas = new Set([...expected.keys()].map(schemaOf));
check(schemas.length === wantSchemas.size, `${schemas.length} schemas, expected ${[...wantSchemas].join(" ")}`);
for (const name of wantSchemas) {
  const s = byName.get(name);
  check(s, `schema ${name} missing`);
  if (!s) continue;
  check(s.encoding === "jsonschema", `schema ${name} encoding ${s.encoding}`);
  let js = null;
  try { js = JSON.parse(new TextDecoder().decode(s.data)); } catch (e) { check(false, `schema ${name} is not JSON: ${e}`); }
  if (js) check(js.type === "object" && js.properties, `schema ${name} has no properties`);
  if (js && name === "balancebot.Telemetry") for (const h of header) check(js.properties[h], `telemetry schema lacks column ${h}`);
  if (js && name.startsWith("foxglove.")) {
    const pkg = foxglove[name.slice("foxglove.".length)];
    check(pkg && isDeepStrictEqual(js, pkg), `schema ${name} differs from @foxglove/schemas' ${name}`);
  }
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
  check(sname === schemaOf(topic), `channel ${topic} has schema ${sname}`);
}
check(topics.get("/telemetry")?.metadata.get("columns") === header.join(","), "/telemetry channel metadata columns is not the CSV header");
// Chunks: every one compressed as asked, with the uncompressed size and CRC filled in.
check(reader.chunkIndexes.length > 0, "no chunk indexes");
for (const ci of reader.chunkIndexes) {
  check(ci.compression === (compression === "none" ? "" : "zstd"), `chunk at ${ci.chunkStartOffset} compression "${ci.compression}", expected ${compression}`);
  if (compression === "zstd") check(ci.compressedSize < ci.uncompressedSize, `zstd chunk at ${ci.chunkStartOffset} is not smaller (${ci.compressedSize} of ${ci.uncompressedSize})`);
}
// Metadata "balancebot" and the attachments config.yaml and summary.json.
const metas = [];
for await (const m of reader.readMetadata()) metas.push(m);
const meta = metas.find((m) => m.name === "balancebot");
check(meta, "no balancebot metadata record");
if (meta) {
  check(meta.metadata.get("version")?.length > 0, "metadata lacks version");
  for (const k of ["scenario", "controller"]) if (typeof summary[k] === "string") check(meta.metadata.get(k) === summary[k], `metadata ${k} "${meta.metadata.get(k)}", summary.json has "${summary[k]}"`);
  if (summary.seed !== undefined) check(meta.metadata.get("seed") === String(summary.seed), `metadata seed ${meta.metadata.get("seed")}, summary.json has ${summary.seed}`);
  check(/^balancebot (sim|run|report) /.test(meta.metadata.get("command_line") ?? ""), `metadata command_line "${meta.metadata.get("command_line")}"`);
}
const attachments = new Map();
for await (const a of reader.readAttachments()) attachments.set(a.name, a);
const text = (a) => new TextDecoder().decode(a.data);
if (summaryText !== null) check(attachments.has("summary.json") && text(attachments.get("summary.json")) === summaryText && attachments.get("summary.json").mediaType === "application/json", "attachment summary.json is not DIR/summary.json");
if (configText !== null) check(attachments.has("config.yaml") && text(attachments.get("config.yaml")) === configText && attachments.get("config.yaml").mediaType === "application/yaml", "attachment config.yaml is not DIR/config.yaml");
check(reader.attachmentIndexes.length === attachments.size && reader.metadataIndexes.length === metas.length, "attachment/metadata indexes do not match the records");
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
  check(stats.attachmentCount === attachments.size && stats.metadataCount === metas.length, "statistics attachment/metadata counts");
}
const counts = new Map();
const telemetry = topics.get("/telemetry");
let k = 0, badTelemetry = 0, badPose = 0, badTf = 0, badLog = 0, tfSeen = 0, logSeen = 0;
const poseSeen = new Map();
const poseRows = new Map();  // topic -> the rows with a whole pose, in order
const tfRows = tfCols ? rows.filter((r) => finite(r, tfCols[0], tfCols[1], tfCols[2])) : [];
const quatOk = (q, psi, th) => Math.abs(q.w - Math.cos(psi / 2) * Math.cos(th / 2)) < 1e-9 && Math.abs(q.z - Math.sin(psi / 2) * Math.cos(th / 2)) < 1e-9 &&
  Math.abs(q.y - Math.cos(psi / 2) * Math.sin(th / 2)) < 1e-9 && Math.abs(q.x + Math.sin(psi / 2) * Math.sin(th / 2)) < 1e-9;
const stamp = (ts) => BigInt(ts.sec) * 1000000000n + BigInt(ts.nsec);
const events = summary.safety_log?.events;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = reader.channelsById.get(m.channelId).topic;
  counts.set(topic, (counts.get(topic) ?? 0) + 1);
  const msg = JSON.parse(new TextDecoder().decode(m.data));
  if (topic === "/tf") {
    const r = tfRows[tfSeen++];
    const [cx, cy, cpsi, cth] = tfCols;
    const th = cth && Number.isFinite(r[cth]) ? r[cth] : 0;
    if (msg.parent_frame_id !== "world" || msg.child_frame_id !== "body" || msg.translation.x !== r[cx] || msg.translation.y !== r[cy] ||
      !(Math.abs(msg.translation.z - wheelRadius) < 1e-12) || !quatOk(msg.rotation, r[cpsi], th) || stamp(msg.timestamp) !== m.logTime) badTf++;
  } else if (topic === "/log") {
    const tr = transitions[logSeen];
    const ev = events?.[logSeen];
    logSeen++;
    // The summary's own safety log names the same transitions (mode and reason names, time).
    const named = ev ? msg.message.endsWith(`${ev.mode}: ${ev.reason}`) && Math.abs(ev.t_s - tr.t) < 1e-9 : true;
    const level = tr.prevMode !== null && tr.mode === 0 && tr.prevMode !== 0 && tr.reason !== 15 ? 4 : null;  // fell back to disarmed: error
    if (!tr || !named || msg.name !== "safety" || ![2, 3, 4].includes(msg.level) || (level !== null && msg.level !== level) ||
      m.logTime !== BigInt(Math.round(tr.t * 1e9)) || stamp(msg.timestamp) !== m.logTime) { badLog++; if (badLog < 4) console.error("bad /log", JSON.stringify(msg), JSON.stringify(ev)); }
  } else if (m.channelId === telemetry.id) {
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
    if (!poseRows.has(topic)) poseRows.set(topic, rows.filter((r) => finite(r, cx, cy, cpsi)));
    const r = poseRows.get(topic)[i];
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
check(badTf === 0, `${badTf} /tf messages differ from their CSV row`);
check(badLog === 0, `${badLog} /log messages differ from the CSV's safety transitions`);
if (events) check(events.length === transitions.length, `summary.json has ${events.length} safety events, the CSV ${transitions.length} transitions`);
await fh.close();

// --- streaming reading, record by record, with CRC checks ---
const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
stream.append(await readFile(join(dir, "telemetry.mcap")));
const kinds = new Map();
let rec;
while ((rec = stream.nextRecord())) kinds.set(rec.type, (kinds.get(rec.type) ?? 0) + 1);
check(stream.done(), "stream reader did not reach the end of the file");
check((kinds.get("Message") ?? 0) === total, `stream reader saw ${kinds.get("Message")} messages, CSV gives ${total}`);
for (const t of ["Header", "Schema", "Channel", "DataEnd", "Statistics", "SummaryOffset", "Footer", "Metadata", "Attachment", "MetadataIndex", "AttachmentIndex"]) check(kinds.get(t) > 0, `no ${t} record`);

console.log(JSON.stringify({ dir, compression, attachments: [...attachments.keys()], rows: rows.length, topics: Object.fromEntries(counts), chunks: stats ? stats.chunkCount : 0, records: Object.fromEntries(kinds) }));
if (failures.length) { console.error(`${failures.length} check(s) failed`); process.exit(1); }
console.log("mcap checks passed");
