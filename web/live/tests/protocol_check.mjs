// Checks balancebot's live server with an independent client: Foxglove's own
// @foxglove/ws-protocol FoxgloveClient over the `ws` WebSocket package.
//
//   node protocol_check.mjs loopback URL RECORD   (server: balancebot_live_demo --rate 20 --record RECORD)
//   node protocol_check.mjs exposed URL           (server: balancebot_live_demo --listen 0.0.0.0:0)
//
// URL is the server's "live: URL" line (http://ADDR:PORT/?token=T). Exits
// non-zero with the reason on the first failed check.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
import fs from "node:fs";

const [mode, url, recordPath] = process.argv.slice(2);
const page = new URL(url);
const token = page.searchParams.get("token");
const wsBase = `ws://127.0.0.1:${page.port}/`;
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

// A FoxgloveClient plus queues of what it heard.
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
  const until = (pred, what, ms = 5000) =>
    withTimeout(new Promise((resolve) => {
      const test = () => (pred() ? resolve(pred()) : waiters.push(test));
      test();
    }), ms, what);
  return { ws, client, heard, until };
}

// An upgrade attempt's HTTP status (101 on success).
function upgradeStatus(wsUrl) {
  return new Promise((resolve) => {
    const ws = new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    ws.on("unexpected-response", (_req, res) => { resolve(res.statusCode); ws.terminate(); });
    ws.on("open", () => { resolve(101); ws.close(); });
    ws.on("error", () => {});
  });
}

const decoder = new TextDecoder();
const text = (m) => decoder.decode(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));

async function loopback() {
  const a = connect(`${wsBase}?token=${token}`);
  await a.until(() => a.heard.serverInfo && a.heard.channels.length >= 2, "serverInfo and advertise");
  const caps = a.heard.serverInfo.capabilities;
  check(["parameters", "parametersSubscribe", "clientPublish"].every((c) => caps.includes(c)),
    `serverInfo capabilities ${JSON.stringify(caps)}`);
  const topics = a.heard.channels.map((c) => c.topic).sort();
  check(JSON.stringify(topics) === JSON.stringify(["/pose/mocap", "/telemetry"]), `channels ${topics}`);
  const tel = a.heard.channels.find((c) => c.topic === "/telemetry");
  check(tel.encoding === "json" && tel.schemaEncoding === "jsonschema" && tel.schemaName === "balancebot.Telemetry",
    "/telemetry is json with a JSON schema");
  const schema = JSON.parse(tel.schema);
  check(schema.properties.theta.type === "number", "the schema declares theta as a number");

  // Messages equal to what the C++ side published (the demo records each payload).
  const sub = a.client.subscribe(tel.id);
  await a.until(() => a.heard.messages.length >= 40, "40 telemetry messages");
  a.client.unsubscribe(sub);
  await new Promise((r) => setTimeout(r, 300));
  const recorded = new Map(fs.readFileSync(recordPath, "utf8").trim().split("\n")
    .map((line) => [JSON.parse(line).tick, line]));
  let equal = 0;
  let lastTick = -1;
  for (const m of a.heard.messages.slice(0, 40)) {
    check(m.subscriptionId === sub, "message on our subscription id") ;
    const body = text(m);
    const row = JSON.parse(body);
    if (recorded.get(row.tick) === body) equal++;
    check(row.tick > lastTick, `tick ${row.tick} in order`);
    lastTick = row.tick;
    check(Math.abs(Number(m.timestamp) / 1e9 - row.t) < 1e-6, `receive time ${m.timestamp} ns matches t = ${row.t} s`);
  }
  check(equal === 40, `40 decoded messages byte-equal to the published payloads (${equal})`);

  // Parameters.
  a.client.getParameters([], "all");
  const all = await a.until(() => a.heard.params.find((p) => p.id === "all"), "getParameters reply");
  const names = all.parameters.map((p) => p.name).sort();
  check(JSON.stringify(names) === JSON.stringify(["demo.amplitude_rad", "demo.enabled", "demo.frequency_hz", "demo.gains"]),
    `parameters ${names}`);
  a.client.subscribeParameterUpdates(["demo.frequency_hz"]);
  a.client.setParameters([{ name: "demo.frequency_hz", value: 0.25 }], "set1");
  const set1 = await a.until(() => a.heard.params.find((p) => p.id === "set1"), "setParameters reply");
  check(set1.parameters[0].name === "demo.frequency_hz" && set1.parameters[0].value === 0.25, "set demo.frequency_hz = 0.25");
  await a.until(() => a.heard.params.find((p) => p.id === undefined && p.parameters[0].value === 0.25),
    "parameter update to the subscriber");
  check(true, "subscribed parameter update received");
  const refusals = [
    [[{ name: "demo.frequency_hz", value: 50 }], "must be in [0.01, 10], got 50"],
    [[{ name: "demo.frequency_hz", value: 8 }], "quarter of the publish rate"],
    [[{ name: "demo.nope", value: 1 }], 'unknown parameter "demo.nope"'],
    [[{ name: "demo.gains", value: [1, 2] }], "expected 3 values, got 2"],
  ];
  for (const [params, reason] of refusals) {
    const before = a.heard.statuses.length;
    a.client.setParameters(params, "bad");
    const st = await a.until(() => a.heard.statuses.slice(before).find((s) => s.level === 2), `refusal of ${JSON.stringify(params)}`);
    check(st.message.includes(reason) && st.message.includes("nothing changed"), `refused: ${st.message}`);
  }
  a.client.getParameters(["demo.frequency_hz"], "after");
  const after = await a.until(() => a.heard.params.find((p) => p.id === "after"), "getParameters after refusals");
  check(after.parameters[0].value === 0.25, "refused sets changed nothing");

  // Client publish on a command topic (the demo's loop prints what it drains).
  const drive = a.client.advertise({ topic: "/cmd/drive", encoding: "json", schemaName: "balancebot.Drive" });
  await new Promise((r) => setTimeout(r, 100));
  a.client.sendMessage(drive, new TextEncoder().encode('{"v":0.1,"w":-0.2}'));

  // Without the token (loopback): read-only.
  const b = connect(wsBase);
  await b.until(() => b.heard.serverInfo, "serverInfo without token");
  // The notice is a separate message after serverInfo: wait for it rather than race it.
  await b.until(() => b.heard.statuses.some((s) => s.level === 1 && s.message.includes("token")), "warning without the token");
  check(true, "warned: connected without the token");
  b.client.setParameters([{ name: "demo.frequency_hz", value: 1 }], "anon");
  const anonSt = await b.until(() => b.heard.statuses.find((s) => s.level === 2), "anonymous set refused");
  check(anonSt.message.includes("token"), `anonymous setParameters refused: ${anonSt.message}`);
  const bDrive = b.client.advertise({ topic: "/cmd/drive", encoding: "json", schemaName: "balancebot.Drive" });
  await new Promise((r) => setTimeout(r, 100));
  b.client.sendMessage(bDrive, new TextEncoder().encode('{"v":9}'));
  await b.until(() => b.heard.statuses.filter((s) => s.level === 2).length >= 2, "anonymous command refused");
  check(b.heard.statuses.some((s) => s.message.includes("command topic")), "anonymous command publish refused");
  check(await upgradeStatus(`${wsBase}?token=${"0".repeat(32)}`) === 101,
    "a wrong token on loopback still connects read-only");
  a.client.close();
  b.client.close();
}

async function exposed() {
  check(await upgradeStatus(wsBase) === 401, "exposed: WebSocket without token refused (401)");
  // A token differing in its last digit (one in 16 real tokens ends in "0").
  const wrong = token.slice(0, -1) + (token.endsWith("0") ? "1" : "0");
  check(await upgradeStatus(`${wsBase}?token=${wrong}`) === 401, "exposed: wrong token refused (401)");
  const noTok = await fetch(`http://127.0.0.1:${page.port}/`);
  check(noTok.status === 401, "exposed: page without token refused (401)");
  const withTok = await fetch(`http://127.0.0.1:${page.port}/?token=${token}`);
  check(withTok.status === 200 && (await withTok.text()).includes("balancebot live"), "exposed: page with token served");
  const c = connect(`${wsBase}?token=${token}`);
  await c.until(() => c.heard.serverInfo && c.heard.channels.length >= 2, "exposed: serverInfo with token");
  check(true, "exposed: WebSocket with token connected");
  c.client.close();
}

try {
  if (mode === "loopback") await loopback();
  else if (mode === "exposed") await exposed();
  else throw new Error(`unknown mode ${mode}`);
  console.log(`${checks} passed, 0 failed`);
  process.exit(0);
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
}
