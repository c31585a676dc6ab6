// balancebot's built-in ground station: a client of the Foxglove WebSocket
// protocol (foxglove.websocket.v1), the same the server offers Foxglove Studio.
// It plots /telemetry (uPlot), draws the top view (odometry, reference, truth or
// motion capture), shows /safety and /events, sends commands on the /cmd/...
// client topics (arm, mission, controller, drive, save) and tunes the server's
// parameters. The token of the page's address (?token=...) is passed on to
// the WebSocket; commands need it. Works with any server of the protocol:
// whatever is not advertised stays empty.
"use strict";
(function () {
  const SUBPROTOCOL = "foxglove.websocket.v1";
  const $ = (id) => document.getElementById(id);
  const decoder = new TextDecoder();
  const encoder = new TextEncoder();
  const MODES = ["disarmed", "soft_start", "armed", "rc_hold"];
  const REASONS = ["startup", "picked_up", "arm_command", "soft_start_done", "tip_over", "saturated", "imu_stale",
    "sensor_nonfinite", "imu_stuck", "estimate_disagrees", "rc_link_lost", "rc_timeout", "rc_link_restored",
    "battery_low", "battery_implausible", "disarm_command", "bias_not_ready", "not_upright", "fault_active",
    "deadline_overrun"];
  const COMMAND_TOPICS = ["/cmd/arm", "/cmd/mission", "/cmd/controller", "/cmd/drive", "/cmd/save"];
  const PLOTS = [
    { title: "theta (rad)", fields: ["theta", "ref_theta"] },
    { title: "theta_dot (rad/s)", fields: ["theta_dot"] },
    { title: "phi (rad)", fields: ["phi", "ref_phi"] },
    { title: "psi (rad)", fields: ["psi", "ref_psi"] },
    { title: "duty", fields: ["u_left", "u_right"] },
    { title: "battery (V)", fields: ["battery_v"] },
    { title: "tick duration (ms)", fields: ["tick_duration"], scale: 1e3 },
  ];
  const COLORS = ["#1565c0", "#9e9e9e", "#e65100"];

  // State the page exposes for tests and the console (window.bbLive).
  const live = { connected: false, rows: 0, last: null, events: [], params: {}, channels: {}, sent: 0, driveSent: 0, plots: [] };
  window.bbLive = live;

  const channels = new Map(); // id -> {topic, schemaName, count, row}
  const byTopic = new Map();  // topic -> id
  const subs = new Map();     // subscription id -> channel id
  const clientIds = new Map(); // topic -> client channel id
  let ws = null;
  let nextSub = 1;
  let plots = [];
  let data = [];  // per plot: [xs, ys...]
  let trail = { odo: [], ref: [], truth: [] };
  let dirty = false;
  const token = new URLSearchParams(location.search).get("token");

  function log(level, text) {
    const li = document.createElement("li");
    li.className = "level" + level;
    li.textContent = new Date().toLocaleTimeString() + "  " + text;
    $("log").prepend(li);
    while ($("log").children.length > 200) $("log").lastChild.remove();
  }

  function addEvent(kind, text, t) {
    live.events.push({ kind, text, t });
    if (live.events.length > 500) live.events.shift();
    const li = document.createElement("li");
    li.className = kind;
    li.textContent = (typeof t === "number" ? t.toFixed(2) + " s  " : "") + kind + ": " + text;
    $("events").prepend(li);
    while ($("events").children.length > 200) $("events").lastChild.remove();
  }

  // ---- plots ------------------------------------------------------------
  // Y-axis labels: as many decimals as the tick step needs (uPlot's default
  // keeps at most 3, so -0.0005 and -0.001 both read "-0.001"), on an axis
  // as wide as its longest label (uPlot's fixed 50 px cut the minus sign off
  // "-0.002", which then read "0.002").
  function stepDecimals(incr) {
    for (let d = 0; d < 12; d++) {
      const s = incr * 10 ** d;
      if (Math.abs(s - Math.round(s)) < 1e-6 * Math.max(1, s)) return d;
    }
    return 12;
  }
  function axisValues(u, splits, axisIdx, space, incr) {
    const d = stepDecimals(incr);
    return splits.map((v) => (v == null ? "" : (Math.abs(v) < incr / 2 ? 0 : v).toFixed(d)));
  }
  function axisSize(u, values, axisIdx, cycleNum) {
    const axis = u.axes[axisIdx];
    if (cycleNum > 1) return axis._size;
    let w = 0;
    if (values) {
      u.ctx.font = axis.font[0];
      for (const v of values) w = Math.max(w, u.ctx.measureText(v).width);
    }
    return Math.ceil(axis.ticks.size + axis.gap + w / devicePixelRatio + 4);
  }

  function makePlots() {
    const el = $("plots");
    el.textContent = "";
    plots = [];
    data = [];
    for (const p of PLOTS) {
      const div = document.createElement("div");
      el.append(div);
      const d = [[]].concat(p.fields.map(() => []));
      data.push(d);
      plots.push(new uPlot({
        title: p.title,
        width: 360,
        height: 170,
        scales: { x: { time: false } },
        axes: [{}, { values: axisValues, size: axisSize }],
        legend: { show: true },
        series: [{ label: "t (s)" }].concat(p.fields.map((f, i) => ({ label: f, stroke: COLORS[i], width: 1.2 }))),
      }, d, div));
    }
    live.plots = plots;
  }

  function onTelemetry(row) {
    live.rows++;
    live.last = row;
    const t = row.t;
    const windowS = Number($("window").value);
    PLOTS.forEach((p, k) => {
      const d = data[k];
      d[0].push(t);
      p.fields.forEach((f, i) => {
        const v = row[f];
        d[i + 1].push(typeof v === "number" ? v * (p.scale || 1) : null);
      });
      let drop = 0;
      while (drop < d[0].length && t - d[0][drop] > windowS) drop++;
      if (drop) for (const a of d) a.splice(0, drop);
    });
    const push = (arr, x, y) => {
      if (typeof x !== "number" || typeof y !== "number") return;
      const l = arr[arr.length - 1];
      if (!l || Math.hypot(l[0] - x, l[1] - y) > 0.002) arr.push([x, y]);
      if (arr.length > 5000) arr.shift();
    };
    push(trail.odo, row.x, row.y);
    push(trail.ref, row.ref_x, row.ref_y);
    push(trail.truth, row.true_x, row.true_y);
    if (typeof row.mode === "number") showSafety(row.mode, row.reason, row.warn);
    $("clock").textContent = "t = " + t.toFixed(2) + " s";
    dirty = true;
  }

  function showSafety(mode, reason, warn) {
    const m = MODES[mode] || String(mode), r = REASONS[reason] || String(reason);
    const w = [];
    if (warn & 1) w.push("battery_low");
    if (warn & 2) w.push("bias_not_ready");
    if (warn & 4) w.push("soft_start");
    $("mode").textContent = m;
    $("reason").textContent = r;
    $("warnings").textContent = w.length ? w.join(", ") : "none";
    $("safety").textContent = "safety: " + m + " (" + r + ")";
    $("safety").className = "safety " + (mode ? "armed" : (reason === 0 || reason === 15 ? "" : "tripped"));
  }

  function drawTop() {
    const c = $("topview"), g = c.getContext("2d");
    g.clearRect(0, 0, c.width, c.height);
    const all = trail.odo.concat(trail.ref, trail.truth);
    let x0 = -0.5, x1 = 0.5, y0 = -0.5, y1 = 0.5;
    for (const [x, y] of all) {
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
    const span = Math.max(x1 - x0, y1 - y0) * 1.1, cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    const s = c.width / span;
    // REP-103 top view: x up the page... x to the right, y up.
    const px = (x) => c.width / 2 + (x - cx) * s, py = (y) => c.height / 2 - (y - cy) * s;
    g.strokeStyle = "#eee";
    g.beginPath();
    for (let v = Math.ceil(cx - span / 2); v <= cx + span / 2; v += 0.5) { g.moveTo(px(v), 0); g.lineTo(px(v), c.height); }
    for (let v = Math.ceil(cy - span / 2); v <= cy + span / 2; v += 0.5) { g.moveTo(0, py(v)); g.lineTo(c.width, py(v)); }
    g.stroke();
    const line = (arr, color) => {
      if (!arr.length) return;
      g.strokeStyle = color;
      g.lineWidth = 1.5;
      g.beginPath();
      arr.forEach(([x, y], i) => (i ? g.lineTo(px(x), py(y)) : g.moveTo(px(x), py(y))));
      g.stroke();
    };
    line(trail.ref, COLORS[1]);
    line(trail.truth, COLORS[2]);
    line(trail.odo, COLORS[0]);
    const r = live.last;
    if (r && typeof r.x === "number" && typeof r.psi === "number") {
      g.fillStyle = COLORS[0];
      g.beginPath();
      const X = px(r.x), Y = py(r.y), a = -r.psi;
      g.moveTo(X + 10 * Math.cos(a), Y + 10 * Math.sin(a));
      g.lineTo(X + 5 * Math.cos(a + 2.4), Y + 5 * Math.sin(a + 2.4));
      g.lineTo(X + 5 * Math.cos(a - 2.4), Y + 5 * Math.sin(a - 2.4));
      g.fill();
    }
  }

  function frame() {
    if (dirty) {
      plots.forEach((p, k) => p.setData(data[k]));
      drawTop();
      dirty = false;
    }
    pollGamepad();
    requestAnimationFrame(frame);
  }

  // ---- protocol ---------------------------------------------------------
  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }

  function publish(topic, obj) {
    const id = clientIds.get(topic);
    if (!id || !ws || ws.readyState !== WebSocket.OPEN) return false;
    const body = encoder.encode(JSON.stringify(obj));
    const buf = new Uint8Array(5 + body.length);
    buf[0] = 1;
    new DataView(buf.buffer).setUint32(1, id, true);
    buf.set(body, 5);
    ws.send(buf);
    live.sent++;
    return true;
  }

  function subscribeTopic(topic) {
    const cid = byTopic.get(topic);
    if (cid === undefined) return;
    const id = nextSub++;
    subs.set(id, cid);
    send({ op: "subscribe", subscriptions: [{ id, channelId: cid }] });
  }

  function onAdvertise(list) {
    for (const c of list) {
      const row = document.createElement("tr");
      row.innerHTML = "<td class=num></td><td></td><td></td><td class=num>0</td>";
      row.children[0].textContent = c.id;
      row.children[1].textContent = c.topic;
      row.children[2].textContent = c.schemaName;
      $("channels").tBodies[0].append(row);
      channels.set(c.id, { topic: c.topic, schemaName: c.schemaName, count: 0, row });
      byTopic.set(c.topic, c.id);
      live.channels[c.topic] = 0;
      if (["/telemetry", "/safety", "/events"].includes(c.topic)) subscribeTopic(c.topic);
    }
  }

  function onBinary(buf) {
    const view = new DataView(buf);
    if (view.byteLength < 13 || view.getUint8(0) !== 1) return;
    const cid = subs.get(view.getUint32(1, true));
    const ch = channels.get(cid);
    if (!ch) return;
    ch.count++;
    live.channels[ch.topic] = ch.count;
    if (ch.count < 20 || ch.count % 10 === 0) ch.row.children[3].textContent = ch.count;
    let msg;
    try {
      msg = JSON.parse(decoder.decode(new Uint8Array(buf, 13)));
    } catch (e) {
      return;
    }
    if (ch.topic === "/telemetry") onTelemetry(msg);
    else if (ch.topic === "/safety") {
      addEvent("safety", msg.mode_name + " (" + msg.reason_name + ")" + (msg.warnings && msg.warnings.length ? ", " + msg.warnings.join(", ") : ""), msg.t);
    } else if (ch.topic === "/events") {
      addEvent(msg.kind, msg.text, msg.t);
      if (msg.kind === "parameter" || msg.kind === "error") send({ op: "getParameters", parameterNames: [], id: "refresh" });
    }
  }

  function onParameters(list) {
    const body = $("params").tBodies[0];
    for (const p of list) {
      live.params[p.name] = p.value;
      let row = body.querySelector('tr[data-name="' + p.name + '"]');
      if (!row) {
        row = document.createElement("tr");
        row.dataset.name = p.name;
        row.innerHTML = "<td></td><td><input></td><td><button>Set</button></td>";
        row.children[0].textContent = p.name;
        row.querySelector("button").addEventListener("click", () => setParameter(p.name, row));
        row.querySelector("input").addEventListener("keydown", (e) => { if (e.key === "Enter") setParameter(p.name, row); });
        body.append(row);
      }
      const input = row.querySelector("input");
      if (document.activeElement !== input) input.value = Array.isArray(p.value) ? p.value.join(", ") : String(p.value);
    }
  }

  function setParameter(name, row) {
    const text = row.querySelector("input").value.trim();
    const old = live.params[name];
    let value;
    if (Array.isArray(old)) value = text.split(/[\s,]+/).filter((s) => s.length).map(Number);
    else if (typeof old === "boolean") value = text === "true" || text === "1";
    else value = Number(text);
    lastSet = { op: "setParameters", parameters: [{ name, value, type: Array.isArray(old) ? "float64_array" : undefined }], id: "set-" + name };
    send(lastSet);
  }

  // A change the server refuses until confirmed (gains whose closed loop is
  // unstable): the operator reads the reason and may apply it anyway.
  let lastSet = null;
  function offerConfirm(message) {
    const request = lastSet;
    lastSet = null;
    if (!request || !message.includes('"confirm": true')) return;
    if (window.confirm(message + "\n\nApply it anyway?")) send(Object.assign({}, request, { confirm: true }));
  }

  function connect() {
    const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/" +
      (token ? "?token=" + encodeURIComponent(token) : "");
    ws = new WebSocket(url, [SUBPROTOCOL]);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => {
      live.connected = true;
      $("state").textContent = "connected";
      $("state").className = "state open";
      const chans = COMMAND_TOPICS.map((topic, i) => ({ id: i + 1, topic, encoding: "json", schemaName: "balancebot.Command" }));
      chans.forEach((c) => clientIds.set(c.topic, c.id));
      send({ op: "advertise", channels: chans });
      send({ op: "getParameters", parameterNames: [], id: "initial" });
      send({ op: "subscribeParameterUpdates", parameterNames: [] });
    };
    ws.onclose = (e) => {
      live.connected = false;
      $("state").textContent = "closed (" + e.code + ")";
      $("state").className = "state closed";
    };
    ws.onmessage = (e) => {
      if (typeof e.data !== "string") return onBinary(e.data);
      const m = JSON.parse(e.data);
      if (m.op === "serverInfo") {
        $("server").textContent = m.name;
        if (!(m.capabilities || []).includes("clientPublish")) clientIds.clear();
      } else if (m.op === "advertise") onAdvertise(m.channels);
      else if (m.op === "parameterValues") onParameters(m.parameters);
      else if (m.op === "status") {
        log(m.level, m.message);
        if (m.level >= 2) addEvent("error", m.message);
        if (m.level >= 2 && /^setParameters: /.test(m.message)) offerConfirm(m.message);
      }
    };
  }

  // ---- commands and driving --------------------------------------------
  $("arm").addEventListener("click", () => publish("/cmd/arm", { arm: true }));
  $("disarm").addEventListener("click", () => publish("/cmd/arm", { arm: false }));
  $("start").addEventListener("click", () => publish("/cmd/mission", { action: "start" }));
  $("stop").addEventListener("click", () => publish("/cmd/mission", { action: "stop" }));
  $("switch").addEventListener("click", () => publish("/cmd/controller", { controller: $("controller").value }));
  $("save").addEventListener("click", () => publish("/cmd/save", {}));
  $("window").addEventListener("change", () => (dirty = true));

  const keys = new Set();
  const KEYMAP = { ArrowUp: "f", KeyW: "f", ArrowDown: "b", KeyS: "b", ArrowLeft: "l", KeyA: "l", ArrowRight: "r", KeyD: "r" };
  const typing = (e) => e.target && (e.target.tagName === "INPUT" || e.target.tagName === "SELECT");
  window.addEventListener("keydown", (e) => {
    if (typing(e) || !KEYMAP[e.code]) return;
    keys.add(KEYMAP[e.code]);
    e.preventDefault();
  });
  window.addEventListener("keyup", (e) => {
    if (!KEYMAP[e.code]) return;
    keys.delete(KEYMAP[e.code]);
  });
  window.addEventListener("blur", () => keys.clear());

  let pad = { forward: 0, turn: 0 };
  function pollGamepad() {
    pad = { forward: 0, turn: 0 };
    const pads = navigator.getGamepads ? navigator.getGamepads() : [];
    for (const gp of pads) {
      if (!gp || gp.axes.length < 2) continue;
      const dz = (v) => (Math.abs(v) < 0.12 ? 0 : v);
      pad = { forward: -dz(gp.axes[1]), turn: -dz(gp.axes[0]) };
      break;
    }
  }

  // While a key is held or the stick is deflected, a drive command every 50 ms
  // (the server's deadman holds the robot 0.5 s after the last one); on release
  // one zero command, then nothing: the loop holds.
  let driving = false;
  setInterval(() => {
    const speed = Number($("speed").value);
    let f = (keys.has("f") ? 1 : 0) - (keys.has("b") ? 1 : 0);
    let t = (keys.has("l") ? 1 : 0) - (keys.has("r") ? 1 : 0);
    f = Math.max(-1, Math.min(1, f * speed + pad.forward));
    t = Math.max(-1, Math.min(1, t * speed + pad.turn));
    const active = f !== 0 || t !== 0;
    if (active || driving) {
      if (publish("/cmd/drive", { forward: f, turn: t })) live.driveSent++;
      $("drive").textContent = active ? "forward " + f.toFixed(2) + ", turn " + t.toFixed(2) : "released: hold";
    }
    driving = active;
  }, 50);

  makePlots();
  connect();
  requestAnimationFrame(frame);
})();
