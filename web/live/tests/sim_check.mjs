// Checks `balancebot sim --realtime --live` (or `run --live`) with an
// independent client: Foxglove's @foxglove/ws-protocol FoxgloveClient over `ws`.
//
//   node sim_check.mjs during URL OUT.json   while the run goes on: channels,
//                                            /telemetry messages, parameter get/set
//                                            and refusals; writes what it heard to OUT.json
//   node sim_check.mjs after OUT.json DIR    once the run ended: the messages equal
//                                            DIR/telemetry.csv's rows, the change is in
//                                            the `tune` column, the MCAP's topics are advertised
//
// Exits non-zero with the reason on the first failed check.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";
import fs from "node:fs";

const { FoxgloveClient } = wsProtocol;
const [mode, a1, a2] = process.argv.slice(2);
let checks = 0;

function check(cond, what) {
  if (!cond) {
    console.error(`FAIL: ${what}`);
    process.exit(1);
  }
  checks++;
  console.log(`ok: ${what}`);
}

function withTimeout(promise, ms, what) {
  return Promise.race([promise, new Promise((_, rej) => setTimeout(() => rej(new Error(`timeout: ${what}`)), ms))]);
}

function connect(wsUrl) {
  const ws = new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const heard = { serverInfo: null, channels: [], statuses: [], params: [], messages: [] };
  const waiters = [];
  const poke = () => waiters.splice(0).forEach((w) => w());
  client.on("serverInfo", (i) => { heard.serverInfo = i; poke(); });
  client.on("advertise", (c) => { heard.channels.push(...c); poke(); });
  client.on("status", (s) => { heard.statuses.push(s); poke(); });
  client.on("parameterValues", (p) => { heard.params.push(p); poke(); });
  client.on("message", (m) => { heard.messages.push(m); poke(); });
  const until = (pred, what, ms = 8000) =>
    withTimeout(new Promise((resolve) => {
      const test = () => (pred() ? resolve(pred()) : waiters.push(test));
      test();
    }), ms, what);
  return { ws, client, heard, until };
}

const decoder = new TextDecoder();
const text = (m) => decoder.decode(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));

const EXPECTED_TOPICS = ["/events", "/pose/arc", "/pose/gyro", "/pose/icr", "/pose/odometry", "/pose/reference",
  "/pose/truth", "/safety", "/telemetry"];

async function during(url, outPath) {
  const page = new URL(url);
  const token = page.searchParams.get("token");
  const c = connect(`ws://127.0.0.1:${page.port}/?token=${token}`);
  await c.until(() => c.heard.serverInfo && c.heard.channels.length >= EXPECTED_TOPICS.length, "serverInfo and advertise");
  const topics = c.heard.channels.map((ch) => ch.topic).sort();
  check(JSON.stringify(topics) === JSON.stringify(EXPECTED_TOPICS), `channels: ${topics.join(" ")}`);
  const caps = c.heard.serverInfo.capabilities;
  check(caps.includes("parameters") && caps.includes("clientPublish"), `capabilities ${caps}`);
  const tel = c.heard.channels.find((ch) => ch.topic === "/telemetry");
  const schema = JSON.parse(tel.schema);
  check(tel.schemaEncoding === "jsonschema" && schema.properties.theta && schema.properties.tune, "/telemetry has a JSON schema with theta and tune");
  const events = c.heard.channels.find((ch) => ch.topic === "/events");
  const subTel = c.client.subscribe(tel.id);
  const subEv = c.client.subscribe(events.id);
  await c.until(() => c.heard.messages.filter((m) => m.subscriptionId === subTel).length >= 100, "100 /telemetry messages");
  check(true, "100 /telemetry messages arrived");

  // Parameters: all, then a change the configuration accepts.
  c.client.getParameters([], "all");
  const all = await c.until(() => c.heard.params.find((p) => p.id === "all"), "getParameters reply");
  const kp = all.parameters.find((p) => p.name === "control.pid.theta.kp");
  check(kp && kp.value === 2.8, `control.pid.theta.kp is ${kp && kp.value}`);  // the seed's D1 (config/seed.yaml)
  const q = all.parameters.find((p) => p.name === "control.lqr.q");
  check(q && Array.isArray(q.value) && q.value.length === 4, "control.lqr.q is a 4-vector");
  c.client.setParameters([{ name: "control.pid.theta.kp", value: 3.5 }], "set1");
  const set1 = await c.until(() => c.heard.params.find((p) => p.id === "set1"), "setParameters reply");
  check(set1.parameters[0].value === 3.5, "setParameters accepted control.pid.theta.kp = 3.5");
  const ev = await c.until(() => c.heard.messages.find((m) => m.subscriptionId === subEv && JSON.parse(text(m)).kind === "parameter"),
    "a parameter event");
  check(JSON.parse(text(ev)).changes["control.pid.theta.kp"] === 3.5, "/events says control.pid.theta.kp = 3.5");

  // Refusals: the configuration's own rule, an unknown name, a wrong length, a wrong type; nothing changes.
  const refused = async (params, id, needle) => {
    const before = c.heard.statuses.length;
    c.client.setParameters(params, id);
    const reply = await c.until(() => c.heard.params.find((p) => p.id === id), `reply to ${id}`);
    const st = await c.until(() => c.heard.statuses.slice(before).find((s) => s.level === 2), `error status for ${id}`);
    check(st.message.includes(needle), `${id} refused: ${st.message}`);
    return reply;
  };
  const r1 = await refused([{ name: "control.limits.duty_max", value: 1.5 }], "range", "duty_max");
  check(r1.parameters[0].value === 1, "duty_max unchanged (1)");
  await refused([{ name: "control.pid.theta.tf_s", value: 0.001 }], "unknown", "unknown parameter");
  await refused([{ name: "control.lqr.q", value: [1, 2, 3], type: "float64_array" }], "length", "expected 4 values");
  await refused([{ name: "control.lqr.r", value: -1 }], "negative", "control.lqr.r");
  await refused([{ name: "estimation.theta_dot_cutoff_hz", value: 0 }], "cutoff", "theta_dot_cutoff_hz");
  // A whole request with one bad item changes nothing.
  const r2 = await refused([{ name: "control.pid.theta.kd", value: 0.06 }, { name: "drive.max_speed_mps", value: -2 }], "whole", "max_speed_mps");
  check(r2.parameters.find((p) => p.name === "control.pid.theta.kd").value === 0.37, "kd unchanged by the refused request");
  // A bad frame and an oversized message: error status, still connected.
  const before = c.heard.statuses.length;
  c.ws.send("{not json");
  await c.until(() => c.heard.statuses.slice(before).find((s) => s.level === 2), "error status for a bad frame");
  c.ws.send(JSON.stringify({ op: "getParameters", parameterNames: [], id: "x".repeat(70000) }));
  await c.until(() => c.heard.statuses.slice(before).filter((s) => s.level === 2).length >= 2, "error status for an oversized message");
  c.client.getParameters(["control.pid.theta.kp"], "after");
  const after = await c.until(() => c.heard.params.find((p) => p.id === "after"), "still answering");
  check(after.parameters[0].value === 3.5, "the connection still works after bad frames");

  // Commands need the token even on loopback: a connection without it is refused.
  const anon = connect(`ws://127.0.0.1:${page.port}/`);
  await anon.until(() => anon.heard.serverInfo, "anonymous serverInfo");
  anon.client.setParameters([{ name: "control.pid.theta.kp", value: 9 }], "anon");
  const ar = await anon.until(() => anon.heard.params.find((p) => p.id === "anon"), "anonymous reply");
  check(ar.parameters[0].value === 3.5, "without the token the change is refused");
  anon.client.close();

  // Keep listening a little, then hand the messages to the "after" step.
  await new Promise((r) => setTimeout(r, 1000));
  const messages = c.heard.messages.filter((m) => m.subscriptionId === subTel).map((m) => ({ t_ns: String(m.timestamp), json: text(m) }));
  fs.writeFileSync(outPath, JSON.stringify({ messages, topics }));
  c.client.close();
  console.log(`during: ${checks} checks passed, ${messages.length} telemetry messages kept`);
}

function parseCsv(path) {
  const lines = fs.readFileSync(path, "utf8").trim().split("\n");
  const header = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const f = l.split(",");
    const row = {};
    header.forEach((h, i) => { if (f[i] !== "" && f[i] !== undefined) row[h] = Number(f[i]); });
    return row;
  });
}

async function after(heardPath, dir) {
  const heard = JSON.parse(fs.readFileSync(heardPath, "utf8"));
  const rows = parseCsv(`${dir}/telemetry.csv`);
  const byT = new Map(rows.map((r) => [r.t, r]));
  let compared = 0, missing = 0;
  for (const m of heard.messages) {
    const msg = JSON.parse(m.json);
    const row = byT.get(msg.t);
    if (!row) {
      missing++;  // a row the real-time CSV writer dropped (counted in the summary)
      continue;
    }
    const keys = Object.keys(msg);
    const rowKeys = Object.keys(row);
    if (keys.length !== rowKeys.length || keys.some((k) => row[k] !== msg[k])) {
      check(false, `message at t = ${msg.t} equals the CSV row (${keys.filter((k) => row[k] !== msg[k]).join(",")})`);
    }
    // The receive time is the row's t.
    if (BigInt(m.t_ns) !== BigInt(Math.round(msg.t * 1e9))) check(false, `time stamp of t = ${msg.t}: ${m.t_ns}`);
    compared++;
  }
  check(compared >= 100 && missing <= heard.messages.length / 100, `${compared} decoded messages equal their CSV rows, every column (${missing} rows not in the CSV)`);
  const tunes = rows.map((r) => r.tune);
  const first = tunes.indexOf(1);
  check(tunes[0] === 0 && first > 0 && tunes.slice(first).every((v) => v === 1), `tune goes 0 -> 1 at row ${first} and stays`);
  // The MCAP written from the same run has no topic the server does not advertise.
  const mcap = fs.readFileSync(`${dir}/telemetry.mcap`, "latin1");
  const mtopics = [...new Set(mcap.match(/\/(telemetry|pose\/[a-z]+)/g))].sort();
  check(mtopics.length >= 4 && mtopics.every((t) => heard.topics.includes(t)), `MCAP topics ${mtopics.join(" ")} are all advertised live`);
  console.log(`after: ${checks} checks passed`);
}

try {
  if (mode === "during") await during(a1, a2);
  else if (mode === "after") await after(a1, a2);
  else throw new Error("usage: sim_check.mjs during URL OUT.json | after OUT.json DIR");
  process.exit(0);
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
}
