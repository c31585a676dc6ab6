// balancebot's built-in live page: a client of the Foxglove WebSocket
// protocol (foxglove.websocket.v1) that lists the server's channels and plots
// one numeric field of one channel with uPlot. The token, if the page was
// opened with ?token=..., is passed on to the WebSocket.
"use strict";
(function () {
  const SUBPROTOCOL = "foxglove.websocket.v1";
  const MAX_POINTS = 20000;
  const $ = (id) => document.getElementById(id);
  const channels = new Map(); // id -> {topic, schemaName, fields, count, row}
  const decoder = new TextDecoder();
  let ws = null;
  let subscriptionId = null;
  let subscribedChannel = null;
  let nextSubscriptionId = 1;
  let xs = [];
  let ys = [];
  let plot = null;
  let dirty = false;

  function log(level, text) {
    const li = document.createElement("li");
    li.className = "level" + level;
    li.textContent = new Date().toLocaleTimeString() + "  " + text;
    $("log").prepend(li);
    while ($("log").children.length > 200) $("log").lastChild.remove();
  }

  // Numeric fields of a JSON schema (top-level number/integer properties).
  function numericFields(schemaText) {
    try {
      const s = JSON.parse(schemaText);
      const props = s && s.properties ? s.properties : {};
      return Object.keys(props).filter((k) => ["number", "integer"].includes(props[k].type));
    } catch (e) {
      return [];
    }
  }

  function makePlot() {
    const el = $("plot");
    el.textContent = "";
    const field = $("field").value || "value";
    plot = new uPlot({
      width: Math.max(300, el.clientWidth || 800),
      height: 300,
      scales: { x: { time: false } },
      axes: [{ label: "receive time (s)" }, { label: field }],
      series: [{ label: "t (s)" }, { label: field, stroke: "#1565c0", width: 1.5 }],
    }, [xs, ys], el);
  }

  function resetData() {
    xs = [];
    ys = [];
    makePlot();
  }

  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }

  function subscribe(channelId) {
    if (subscriptionId !== null) send({ op: "unsubscribe", subscriptionIds: [subscriptionId] });
    subscriptionId = null;
    subscribedChannel = null;
    if (!channels.has(channelId)) return;
    subscriptionId = nextSubscriptionId++;
    subscribedChannel = channelId;
    send({ op: "subscribe", subscriptions: [{ id: subscriptionId, channelId }] });
    resetData();
  }

  function fillFields() {
    const ch = channels.get(Number($("channel").value));
    const sel = $("field");
    sel.textContent = "";
    for (const f of ch ? ch.fields : []) sel.append(new Option(f, f));
    // Plot something other than the time column by default.
    const first = ch ? ch.fields.find((f) => f !== "t") : undefined;
    if (first) sel.value = first;
  }

  function onAdvertise(list) {
    for (const c of list) {
      const row = document.createElement("tr");
      row.innerHTML = "<td class=num></td><td></td><td></td><td class=num>0</td>";
      row.children[0].textContent = c.id;
      row.children[1].textContent = c.topic;
      row.children[2].textContent = c.schemaName;
      $("channels").tBodies[0].append(row);
      channels.set(c.id, { topic: c.topic, schemaName: c.schemaName, fields: numericFields(c.schema), count: 0, row });
      $("channel").append(new Option(c.topic, String(c.id)));
    }
    if (subscribedChannel === null) {
      // Start with the first channel that has a numeric field.
      for (const [id, ch] of channels) {
        if (ch.fields.length) {
          $("channel").value = String(id);
          break;
        }
      }
      fillFields();
      subscribe(Number($("channel").value));
    }
  }

  function onBinary(buf) {
    const view = new DataView(buf);
    if (view.byteLength < 13 || view.getUint8(0) !== 1) return;
    const sub = view.getUint32(1, true);
    const tNs = view.getBigUint64(5, true);
    if (sub !== subscriptionId) return;
    const ch = channels.get(subscribedChannel);
    ch.count++;
    ch.row.children[3].textContent = ch.count;
    let msg;
    try {
      msg = JSON.parse(decoder.decode(new Uint8Array(buf, 13)));
    } catch (e) {
      return;
    }
    const v = msg[$("field").value];
    if (typeof v !== "number") return;
    const t = Number(tNs) / 1e9;
    xs.push(t);
    ys.push(v);
    const windowS = Number($("window").value);
    let drop = 0;
    while (drop < xs.length && (t - xs[drop] > windowS || xs.length - drop > MAX_POINTS)) drop++;
    if (drop) {
      xs.splice(0, drop);
      ys.splice(0, drop);
    }
    $("latest").textContent = $("field").value + " = " + v.toPrecision(6);
    dirty = true;
  }

  function frame() {
    if (dirty && plot) {
      plot.setData([xs, ys]);
      dirty = false;
    }
    requestAnimationFrame(frame);
  }

  function connect() {
    const token = new URLSearchParams(location.search).get("token");
    const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/" +
      (token ? "?token=" + encodeURIComponent(token) : "");
    ws = new WebSocket(url, [SUBPROTOCOL]);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => {
      $("state").textContent = "connected";
      $("state").className = "state open";
    };
    ws.onclose = (e) => {
      $("state").textContent = "closed (" + e.code + ")";
      $("state").className = "state closed";
    };
    ws.onmessage = (e) => {
      if (typeof e.data !== "string") return onBinary(e.data);
      const m = JSON.parse(e.data);
      if (m.op === "serverInfo") $("server").textContent = m.name;
      else if (m.op === "advertise") onAdvertise(m.channels);
      else if (m.op === "status") log(m.level, m.message);
    };
  }

  $("channel").addEventListener("change", () => {
    fillFields();
    subscribe(Number($("channel").value));
  });
  $("field").addEventListener("change", resetData);
  $("window").addEventListener("change", () => dirty = true);
  makePlot();
  connect();
  requestAnimationFrame(frame);
})();
