// balancebot run report: reads the data embedded in the page (script#bb-data),
// draws the tables, time-series plots (uPlot), step response, top view and an
// animated replay. Runs offline: no network access of any kind.
/* global uPlot */
(function () {
  "use strict";

  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"];
  const DASHES = [[], [6, 4], [2, 3], [10, 3, 2, 3]];
  const bb = (window.__bb = { plots: [], ready: false, errors: [] });

  // ---------- data ----------
  function b64bytes(s) {
    const bin = atob(s);
    const u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return u;
  }
  function decodeRun(r) {
    const cols = {};
    cols.t = new Float64Array(b64bytes(r.t).buffer);
    for (const [name, enc] of Object.entries(r.data)) cols[name] = new Float32Array(b64bytes(enc).buffer);
    r.cols = cols;
    r.n = cols.t.length;
    for (const p of r.predictions || []) {
      p.t = Float64Array.from(p.t);
      p.y = Float64Array.from(p.y);
    }
    return r;
  }
  const DATA = JSON.parse(document.getElementById("bb-data").textContent);
  const runs = DATA.runs.map(decodeRun);
  const multi = runs.length > 1;
  const has = (r, c) => Object.prototype.hasOwnProperty.call(r.cols, c);
  const unitOf = (c) => (DATA.units && DATA.units[c]) || "";
  const docOf = (c) => (DATA.docs && DATA.docs[c]) || "";
  // Legend names in words (the CSV export's header too); the column is in docs/telemetry.md.
  const NAMES = {
    theta: "pitch estimate", true_theta: "pitch truth", ref_theta: "pitch reference", theta_accel: "pitch from the accelerometer alone",
    theta_dot: "pitch-rate estimate", true_theta_dot: "pitch-rate truth",
    phi: "wheel-angle estimate", true_phi: "wheel-angle truth", ref_phi: "wheel-angle reference",
    phi_dot: "wheel-rate estimate", true_phi_dot: "wheel-rate truth",
    psi: "heading, odometry estimate", true_psi: "heading truth", ref_psi: "heading reference", psi_est: "heading, attitude estimate",
    x: "x, odometry estimate", y: "y, odometry estimate", ref_x: "x reference", ref_y: "y reference", true_x: "x truth", true_y: "y truth",
    odo_d: "distance travelled, odometry", ref_d: "distance reference",
    u_left: "left motor duty", u_right: "right motor duty", u_balance: "balance command", u_turn: "heading command",
    ref_v: "forward velocity reference", mode: "safety mode", armed: "motors armed", reason: "safety reason", warn: "warning bits", fault: "injected faults",
    enc_left: "left encoder", enc_right: "right encoder", battery_v: "battery voltage",
    gyro_x: "gyro x", gyro_y: "gyro y", gyro_z: "gyro z", accel_x: "accelerometer x", accel_y: "accelerometer y", accel_z: "accelerometer z",
    imu_valid: "IMU sample fresh", rc_valid: "radio link up",
  };
  const ODO_MODELS = { arc: "motion (arc) model", icr: "velocity (ICR) model", gyro: "gyro-fused model" };
  function seriesName(c) {
    if (NAMES[c]) return NAMES[c];
    const m = /^odo_(.+)_(x|y|psi)$/.exec(c);
    if (m) return `${m[2] === "psi" ? "heading" : m[2]}, odometry ${ODO_MODELS[m[1]] || m[1]}`;
    const d = docOf(c);
    return d ? d.split(/[,(]/)[0].trim() : c;
  }
  bb.seriesName = seriesName;
  bb.column = (ri, c) => runs[ri].cols[c];

  function lowerBound(a, x) {
    let lo = 0, hi = a.length;
    while (lo < hi) {
      const m = (lo + hi) >> 1;
      if (a[m] < x) lo = m + 1; else hi = m;
    }
    return lo;
  }
  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") e.className = v;
      else if (k === "text") e.textContent = v;
      else e.setAttribute(k, v);
    }
    for (const k of kids) if (k != null) e.append(k);
    return e;
  }
  function fmt(v) {
    if (typeof v === "number") {
      if (!isFinite(v)) return String(v);
      if (Number.isInteger(v)) return String(v);
      const a = Math.abs(v);
      return a !== 0 && (a < 1e-3 || a >= 1e6) ? v.toExponential(4) : String(+v.toPrecision(5));
    }
    if (typeof v === "boolean") return v ? "true" : "false";
    if (v === null || v === undefined) return "–";
    if (Array.isArray(v)) return "[" + v.map(fmt).join(", ") + "]";
    return String(v);
  }
  function flatten(obj, prefix, out) {
    for (const [k, v] of Object.entries(obj || {})) {
      const key = prefix ? prefix + "." + k : k;
      if (v && typeof v === "object" && !Array.isArray(v)) flatten(v, key, out);
      else out.set(key, v);
    }
    return out;
  }

  // ---------- header and tables ----------
  function buildHeader() {
    document.title = DATA.title;
    const h = document.getElementById("hdr");
    h.append(el("h1", { text: DATA.title }));
    const meta = el("p", { class: "meta" });
    meta.textContent = `${DATA.generator} · ${runs.length} run${multi ? "s" : ""} · ` +
      runs.map((r) => `${r.label}: ${r.n} rows, ${r.n ? fmt(r.cols.t[r.n - 1] - r.cols.t[0]) : 0} s`).join(" · ");
    h.append(meta);
    for (const r of runs) {
      if (r.problem) h.append(el("p", { class: "warn", text: `${r.label}: ${r.problem}` }));
      if (r.note) h.append(el("p", { class: "meta", text: `${r.label}: ${r.note}` }));
    }
  }

  function table(headers, rows) {
    const t = el("table");
    const thead = el("tr");
    for (const hd of headers) thead.append(el("th", { text: hd }));
    t.append(el("thead", {}, thead));
    const tb = el("tbody");
    for (const row of rows) {
      const tr = el("tr");
      row.forEach((c, i) => tr.append(el(i === 0 ? "th" : "td", { text: c })));
      tb.append(tr);
    }
    t.append(tb);
    return t;
  }

  // ---------- headline: the answer first ----------
  function headlineOf(r) {
    const s = r.summary || {};
    const m = flatten(s, "", new Map());
    const sc = s.scenario || s.mission || r.label;
    const ctl = s.controller && s.controller !== "none" ? ` (${s.controller})` : "";
    const dur = Number.isFinite(s.duration_s) ? s.duration_s : r.n ? r.cols.t[r.n - 1] - r.cols.t[0] : 0;
    const lines = [];
    lines.push({ text: `${multi ? r.label + ": " : ""}${sc}${ctl}, ${fmt(dur)} s${s.seed !== undefined ? ", seed " + s.seed : ""}` });
    const done = m.has("square.completed") ? m.get("square.completed") : m.has("waypoints.completed") ? m.get("waypoints.completed") : null;
    let outcome;
    if (s.fell === true) outcome = `fell: the body touched the ground at t = ${fmt(s.fall_time_s)} s`;
    else if (done === false) outcome = "did not complete the path";
    else if (r.problem) outcome = "telemetry stopped early";
    else outcome = "completed";
    lines.push({ text: outcome, cls: outcome === "completed" ? "pass" : "fail" });
    // The run's verdict (src/balancebot/analysis/run_targets.hpp, in the data): each
    // target the summary has a value for, PASS or FAIL, as a sweep judges the run.
    for (const c of (r.verdict && r.verdict.checks) || []) {
      if (lines.length >= 10) break;
      const v = c.value;
      lines.push({ text: `${c.label}: ${fmt(v)}${c.unit && typeof v === "number" ? " " + c.unit : ""} (target ${c.target})`, cls: c.pass ? "pass" : "fail", verdict: c.pass ? "pass" : "fail" });
    }
    return lines.slice(0, 10);
  }
  function buildHeadline() {
    const sec = document.getElementById("headline");
    for (const r of runs) {
      const box = el("div", { class: "headline" });
      for (const l of headlineOf(r)) {
        const line = el("div", { class: "hl " + (l.cls || "") });
        if (l.verdict) line.append(el("span", { class: "verdict", text: l.verdict.toUpperCase() }));
        line.append(document.createTextNode(l.text));
        box.append(line);
      }
      sec.append(box);
    }
    bb.headline = runs.map(headlineOf);
  }

  // Groups of the full metrics, by the first part of each key.
  function metricGroup(key) {
    const head = key.split(".")[0];
    if (["scenario", "controller", "seed", "duration_s", "ticks", "control_dt_s", "physics_rate_hz", "fell", "fall_time_s", "plant_differs", "mission", "backend", "board"].includes(head)) return "Run";
    if (head === "final_truth") return "Final pose (truth)";
    if (["safety", "safety_log", "faults", "faults_seen_mask"].includes(head)) return "Safety and faults";
    if (["deadline", "telemetry_dropped_rows"].includes(head)) return "Timing";
    if (head === "outputs") return "Files";
    if (head === "odometry" || head === "odometry_model") return "Odometry";
    return "Scenario metrics";
  }

  function buildTables() {
    const sec = document.getElementById("summary");
    const sums = runs.map((r) => flatten(r.summary, "", new Map()));
    const keys = [];
    for (const m of sums) for (const k of m.keys()) if (!keys.includes(k)) keys.push(k);
    sec.append(el("h2", { text: "Scenario and metrics" }));
    if (keys.length === 0) sec.append(el("p", { class: "note", text: "No summary.json was found for this run." }));
    else {
      // One table of every key (the browser test and compare read it), collapsed, then the groups.
      const all = el("details", { id: "metrics-all" });
      all.append(el("summary", { text: `All metrics (${keys.length} keys)` }));
      all.append(table(["", ...runs.map((r) => r.label)], keys.map((k) => [k, ...sums.map((m) => fmt(m.get(k)))])));
      const groups = new Map();
      for (const k of keys) {
        const g = metricGroup(k);
        if (!groups.has(g)) groups.set(g, []);
        groups.get(g).push(k);
      }
      for (const [g, ks] of groups) {
        const det = el("details", { class: "metrics-group" });
        det.append(el("summary", { text: `${g} (${ks.length})` }));
        det.append(table(["", ...runs.map((r) => r.label)], ks.map((k) => [k, ...sums.map((m) => fmt(m.get(k)))])));
        sec.append(det);
      }
      sec.append(all);
    }

    const cfgs = runs.map((r) => new Map(r.config_flat || []));
    const ckeys = [];
    for (const m of cfgs) for (const k of m.keys()) if (!ckeys.includes(k)) ckeys.push(k);
    const det = el("details", { id: "config" });
    det.append(el("summary", { text: `Configuration (${ckeys.length} keys; ${runs.map((r) => r.config_source).join(", ")})` }));
    const differ = (k) => new Set(cfgs.map((m) => m.get(k))).size > 1;
    const t = table(["key", ...runs.map((r) => r.label)], ckeys.map((k) => [k, ...cfgs.map((m) => m.get(k) ?? "–")]));
    if (multi) ckeys.forEach((k, i) => { if (differ(k)) t.tBodies[0].rows[i].classList.add("differs"); });
    det.append(t);
    sec.append(el("h2", { text: "Configuration" }), det);
  }

  // ---------- safety transitions ----------
  // Every change of (mode, reason) in the telemetry, decoded with the control
  // layer's names (DATA.safety_modes / safety_reasons, from control/safety.hpp).
  const modeName = (c) => (DATA.safety_modes && DATA.safety_modes[c]) || `mode ${c}`;
  const reasonName = (c) => (DATA.safety_reasons && DATA.safety_reasons[c]) || `reason ${c}`;
  function safetyEvents(r) {
    const out = [];
    if (!has(r, "mode") || !has(r, "reason")) return out;
    const t = r.cols.t, mo = r.cols.mode, re = r.cols.reason;
    let pm = NaN, pr = NaN;
    for (let i = 0; i < r.n; i++) {
      const m = mo[i], q = re[i];
      if (!Number.isFinite(m)) continue;
      if (m !== pm || q !== pr) out.push({ i, t: t[i], mode: m, reason: q });
      pm = m; pr = q;
    }
    return out;
  }
  // Intervals of each mode other than armed: [t0, t1, mode].
  function safetyBands(r) {
    const ev = safetyEvents(r), bands = [];
    const end = r.n ? r.cols.t[r.n - 1] : 0;
    for (let k = 0; k < ev.length; k++) {
      const e = ev[k];
      if (modeName(e.mode) === "armed") continue;
      let j = k + 1;
      while (j < ev.length && ev[j].mode === e.mode) j++;
      const t1 = j < ev.length ? ev[j].t : end;
      if (bands.length && bands[bands.length - 1][2] === e.mode && bands[bands.length - 1][1] >= e.t) bands[bands.length - 1][1] = t1;
      else bands.push([e.t, t1, e.mode]);
    }
    return bands;
  }
  const BAND_COLORS = { disarmed: "rgba(120,120,120,0.13)", soft_start: "rgba(31,119,180,0.10)", rc_hold: "rgba(255,127,14,0.16)", fault_hold: "rgba(214,39,40,0.16)" };
  const bandsRun = runs.find((r) => has(r, "mode"));
  const BANDS = bandsRun ? safetyBands(bandsRun) : [];
  bb.bands = BANDS;
  function drawBands(u) {
    if (!BANDS.length) return;
    const ctx = u.ctx, top = u.bbox.top, h = u.bbox.height;
    ctx.save();
    for (const [t0, t1, m] of BANDS) {
      const x0 = u.valToPos(Math.max(t0, u.scales.x.min), "x", true), x1 = u.valToPos(Math.min(t1, u.scales.x.max), "x", true);
      if (!(x1 > x0)) continue;
      ctx.fillStyle = BAND_COLORS[modeName(m)] || "rgba(148,103,189,0.14)";
      ctx.fillRect(x0, top, x1 - x0, h);
    }
    ctx.restore();
  }
  function buildEvents() {
    const sec = document.getElementById("events");
    const rows = [];
    for (const r of runs) for (const e of safetyEvents(r)) rows.push([multi ? r.label : fmt(e.t), ...(multi ? [fmt(e.t)] : []), modeName(e.mode), reasonName(e.reason)]);
    if (!rows.length) { sec.remove(); return; }
    sec.append(el("h2", { text: "Safety events" }));
    const legend = Object.entries(BAND_COLORS).map(([m, c]) => `${m}`).join(", ");
    sec.append(el("p", { class: "note", text: `Every change of the safety mode or its reason (telemetry mode and reason, decoded). On the time plots, shaded bands mark the time spent in each mode other than armed (${legend}${multi && bandsRun ? "; of run " + bandsRun.label : ""}).` }));
    const t = table(multi ? ["run", "t [s]", "mode", "reason"] : ["t [s]", "mode", "reason"], rows);
    t.id = "event-list";
    sec.append(t);
    bb.events = rows;
  }

  // ---------- time series with decimation ----------
  const MAX_BUCKETS = () => Math.max(200, Math.round(window.innerWidth));

  // Min/max decimation of series sharing x over [i0, i1): every bucket keeps
  // its first and last x with, per series, the min and the max in order.
  function decimate(x, ys, i0, i1, buckets) {
    const n = i1 - i0;
    const outX = [];
    const outY = ys.map(() => []);
    if (n <= 2 * buckets) {
      for (let i = i0; i < i1; i++) {
        outX.push(x[i]);
        ys.forEach((y, s) => { const v = y[i]; outY[s].push(Number.isFinite(v) ? v : null); });
      }
      return [outX, ...outY];
    }
    const step = n / buckets;
    for (let b = 0; b < buckets; b++) {
      const a = i0 + Math.floor(b * step), e = Math.min(i1, i0 + Math.floor((b + 1) * step));
      if (e <= a) continue;
      outX.push(x[a], x[e - 1]);
      ys.forEach((y, s) => {
        let mn = Infinity, mx = -Infinity, imn = -1, imx = -1;
        for (let i = a; i < e; i++) {
          const v = y[i];
          if (!Number.isFinite(v)) continue;
          if (v < mn) { mn = v; imn = i; }
          if (v > mx) { mx = v; imx = i; }
        }
        if (imn < 0) { outY[s].push(null, null); return; }
        if (imn <= imx) outY[s].push(mn, mx); else outY[s].push(mx, mn);
      });
    }
    return [outX, ...outY];
  }

  // Joins series of several runs (each with its own t) onto one sorted x.
  function joinRuns(parts) {
    if (parts.length === 1) return parts[0];
    const xs = new Set();
    for (const p of parts) for (const v of p.x) xs.add(v);
    const x = Float64Array.from(xs).sort();
    const ys = [];
    for (const p of parts) {
      for (const y of p.ys) {
        const out = new Float32Array(x.length).fill(NaN);
        let j = 0;
        for (let i = 0; i < p.x.length; i++) {
          while (x[j] < p.x[i]) j++;
          out[j] = y[i];
        }
        ys.push(out);
      }
    }
    return { x, ys };
  }

  // y range: the data with 5 % margins; a constant series gets a small band
  // around its value (not uPlot's default 0..100).
  function yRange(u, min, max) {
    if (min == null || max == null || !Number.isFinite(min) || !Number.isFinite(max)) return [0, 1];
    if (max - min <= 1e-12 * Math.max(1, Math.abs(max))) {
      const d = min !== 0 ? Math.abs(min) * 0.05 : 1;
      return [min - d, max + d];
    }
    const pad = 0.05 * (max - min);
    return [min - pad, max + pad];
  }

  function plotWidth(container) {
    return Math.max(300, container.clientWidth - 8);
  }

  // series: [{label, y (typed array over x), color, dash, width, points}]
  function timePlot(container, title, x, series, opts) {
    opts = opts || {};
    const wrap = el("div", { class: "plot" });
    container.append(wrap);
    const full = { x, ys: series.map((s) => s.y) };
    let shown = [NaN, NaN];
    const dataFor = (min, max) => {
      const i0 = Math.max(0, lowerBound(x, min) - 1), i1 = Math.min(x.length, lowerBound(x, max) + 1);
      return decimate(full.x, full.ys, i0, i1, MAX_BUCKETS());
    };
    const x0 = x[0], x1 = x[x.length - 1];
    const u = new uPlot({
      title,
      width: plotWidth(container),
      height: opts.height || 260,
      scales: { x: { time: false }, y: { range: yRange } },
      axes: [{ label: "t [s]" }, { label: opts.ylabel || "", size: 60 }],
      legend: { live: true },
      cursor: {
        drag: { x: true, y: false },
        bind: {
          dblclick: (self) => () => { resetZoom(self); return null; },
        },
      },
      series: [{ label: "t" }, ...series.map((s, i) => ({
        label: s.label,
        stroke: s.color || COLORS[i % COLORS.length],
        dash: s.dash || [],
        width: s.width || 1.5,
        spanGaps: !!s.spanGaps,
        points: s.points || { show: false },
        value: (self, v) => (v == null ? "–" : fmt(v)),
      }))],
      hooks: {
        // A new x range (a drag, a double click, setScale): the data decimated
        // for it. uPlot calls this hook from inside its commit, which drops a
        // scale set here and then draws the new data with the old range's
        // indices (a blank plot); so the data and the scale are set after the
        // commit, in a batch of their own, which draws them.
        setScale: [(self, key) => {
          if (key !== "x") return;
          const { min, max } = self.scales.x;
          if (min === shown[0] && max === shown[1]) return;
          shown = [min, max];
          queueMicrotask(() => {
            if (shown[0] !== min || shown[1] !== max) return;  // a later range came first
            self.batch(() => {
              self.setData(dataFor(min, max), false);
              self.setScale("x", { min, max });
            });
          });
        }],
        drawAxes: [drawBands],
        draw: (opts.draw ? [opts.draw] : []),
      },
    }, dataFor(x0, x1), wrap);
    shown = [x0, x1];
    function resetZoom(self) {
      shown = [x0, x1];
      self.setData(dataFor(x0, x1), false);
      self.setScale("x", { min: x0, max: x1 });
    }
    let finite = 0;
    for (const y of full.ys) for (let i = 0; i < y.length; i++) if (Number.isFinite(y[i])) finite++;
    // CSV export: every sample (full rate) of the plotted series inside the zoom range.
    const rows = () => {
      const { min, max } = u.scales.x, out = [];
      for (let i = lowerBound(x, min); i < x.length && x[i] <= max; i++)
        out.push([x[i], ...full.ys.map((y) => (Number.isFinite(y[i]) ? +y[i].toPrecision(7) : null))]);
      return out;
    };
    // the safety bands in the SVG export, as drawBands paints them
    const svgExtra = (g) => BANDS.map(([t0, t1, m]) => {
      const a = g.X(Math.max(t0, u.scales.x.min)), b = g.X(Math.min(t1, u.scales.x.max));
      return b > a ? `<rect class="band" x="${g.num(a)}" y="${g.num(g.T)}" width="${g.num(b - a)}" height="${g.num(g.PH)}" fill="${BAND_COLORS[modeName(m)] || "rgba(148,103,189,0.14)"}"/>` : "";
    }).join("");
    if (window.bbPlotExport) window.bbPlotExport.attach(u, wrap, title, { rows, svgExtra });
    bb.plots.push({ title, kind: "uplot", points: finite, el: wrap, u, rows });
    plots.push(u);
    u._bbContainer = container;
    return u;
  }
  const plots = [];
  bb.uplots = plots;
  window.addEventListener("resize", () => {
    for (const u of plots) u.setSize({ width: plotWidth(u._bbContainer), height: u.height });
  });

  // Plots of the states, references and commands; any column with data that no
  // group names gets a plot of its own in "Other columns".
  const GROUPS = [
    { title: "Body pitch θ", unit: "rad", cols: ["theta", "ref_theta", "true_theta", "theta_accel"] },
    { title: "Pitch rate θ̇", unit: "rad/s", cols: ["theta_dot", "true_theta_dot"] },
    { title: "Wheel angle φ", unit: "rad", cols: ["phi", "ref_phi", "true_phi"] },
    { title: "Wheel rate φ̇", unit: "rad/s", cols: ["phi_dot", "true_phi_dot"] },
    { title: "Heading ψ", unit: "rad", cols: ["psi", "ref_psi", "true_psi"], extra: /^odo_.*_psi$/ },
    { title: "Position", unit: "m", cols: ["x", "y", "ref_x", "ref_y", "true_x", "true_y"], extra: /^odo_.*_[xy]$/ },
    { title: "Motor commands", unit: "duty", cols: ["u_left", "u_right", "u_balance", "u_turn"] },
    { title: "Forward velocity reference", unit: "m/s", cols: ["ref_v"] },
    { title: "Safety state", unit: "", cols: ["mode", "armed", "reason", "warn", "fault"] },
    { title: "Encoders", unit: "counts", cols: ["enc_left", "enc_right"] },
    { title: "Gyro", unit: "rad/s", cols: ["gyro_x", "gyro_y", "gyro_z"] },
    { title: "Accelerometer", unit: "m/s²", cols: ["accel_x", "accel_y", "accel_z"] },
    { title: "Battery", unit: "V", cols: ["battery_v"] },
  ];

  function colsOfGroup(g) {
    const cols = g.cols.slice();
    if (g.extra) for (const r of runs) for (const c of Object.keys(r.cols)) if (g.extra.test(c) && !cols.includes(c)) cols.push(c);
    return cols;
  }

  function styleFor(col, i) {
    if (col.startsWith("ref_")) return { dash: [6, 4], width: 1.5 };
    if (col.startsWith("true_")) return { dash: [2, 2], width: 2 };
    return { dash: DASHES[Math.floor(i / COLORS.length) % DASHES.length], width: 1.5 };
  }

  function groupPlot(container, title, unit, cols) {
    const parts = [];
    const series = [];
    let k = 0;
    runs.forEach((r, ri) => {
      const present = cols.filter((c) => has(r, c));
      if (!present.length || !r.n) return;
      parts.push({ x: r.cols.t, ys: present.map((c) => r.cols[c]) });
      for (const c of present) {
        const st = styleFor(c, k);
        const name = seriesName(c);
        series.push({
          label: multi ? `${r.label}: ${name}` : name,
          color: COLORS[(multi ? ri * 3 + cols.indexOf(c) : k) % COLORS.length],
          dash: multi ? DASHES[ri % DASHES.length] : st.dash,
          width: st.width,
          spanGaps: multi,
        });
        k++;
      }
    });
    if (!parts.length) return null;
    const joined = joinRuns(parts);
    joined.ys.forEach((y, i) => (series[i].y = y));
    return timePlot(container, title, joined.x, series, { ylabel: unit });
  }

  function buildTimeSeries() {
    const sec = document.getElementById("timeseries");
    sec.append(el("h2", { text: "Time series" }));
    sec.append(el("p", { class: "note", text: "Drag across a plot to zoom in time, double-click to zoom out. Dashed: reference; dotted: ground truth. Plots draw a min/max envelope of at most ~2 points per pixel from the full-rate data." }));
    const grid = el("div", { class: "grid" });
    sec.append(grid);
    const named = new Set(["t"]);
    for (const g of GROUPS) {
      const cols = colsOfGroup(g);
      cols.forEach((c) => named.add(c));
      const cell = el("div", { class: "cell" });
      grid.append(cell);
      if (!groupPlot(cell, g.title, g.unit, cols)) cell.remove();
    }
    const others = [];
    for (const r of runs) for (const c of Object.keys(r.cols)) if (!named.has(c) && !others.includes(c)) others.push(c);
    if (others.length) {
      sec.append(el("h3", { text: "Other columns" }));
      const g2 = el("div", { class: "grid" });
      sec.append(g2);
      for (const c of others) {
        const cell = el("div", { class: "cell" });
        g2.append(cell);
        groupPlot(cell, docOf(c) ? `${seriesName(c)} (${docOf(c)})` : c, unitOf(c), [c]);
      }
    }
  }

  // ---------- step response ----------
  // MATLAB stepinfo definitions: 10-90 % rise time, 2 % settling time, percent
  // overshoot, measured from the step instant.
  // yfinal: the final value to measure against (MATLAB's yfinal); default the last sample.
  function stepInfo(t, y, i0, yfinal) {
    let y0 = y[Math.max(0, i0 - 1)];
    if (!Number.isFinite(y0)) y0 = 0;
    let last = y.length - 1;
    while (last > i0 && !Number.isFinite(y[last])) last--;
    const yf = Number.isFinite(yfinal) ? yfinal : y[last];
    const d = yf - y0;
    const res = { t0: t[i0], y0, yf, delta: d };
    if (!(Math.abs(d) > 1e-12)) return res;
    const s = Math.sign(d);
    let t10 = NaN, t90 = NaN, peak = -Infinity, tpeak = NaN, tset = t[i0];
    for (let i = i0; i <= last; i++) {
      const f = (y[i] - y0) / d;
      if (!Number.isFinite(f)) continue;
      if (isNaN(t10) && f >= 0.1) t10 = t[i];
      if (isNaN(t90) && f >= 0.9) t90 = t[i];
      if (s * (y[i] - y0) > peak) { peak = s * (y[i] - y0); tpeak = t[i]; }
      if (Math.abs(y[i] - yf) > 0.02 * Math.abs(d)) tset = i < last ? t[i + 1] : t[i];
    }
    if (Math.abs(y[last] - yf) > 0.02 * Math.abs(d)) tset = NaN;  // still outside the band at the end: never settled
    Object.assign(res, {
      t10, t90, rise: t90 - t10, tset, settling: tset - t[i0],
      tpeak, ypeak: y0 + s * peak, overshoot: Math.max(0, 100 * (peak - Math.abs(d)) / Math.abs(d)),
    });
    return res;
  }

  const STEP_PAIRS = [["ref_phi", "phi", "true_phi"], ["ref_theta", "theta", "true_theta"], ["ref_psi", "psi", "true_psi"], ["ref_v", null, null]];
  // The step of a run: summary.json's "signal" (the column its stepinfo is
  // computed on) and "event_time_s" when the scenario says them, else the first
  // change of a reference column and the state it commands.
  function findStep(r) {
    const s = r.summary || {};
    const t = r.cols.t;
    let refCol = null, i0 = -1;
    for (const [ref] of STEP_PAIRS) {
      if (!has(r, ref)) continue;
      const a = r.cols[ref];
      let first = 0;
      while (first < r.n && !Number.isFinite(a[first])) first++;
      for (let i = first + 1; i < r.n; i++)
        if (Number.isFinite(a[i]) && Math.abs(a[i] - a[first]) > 1e-9) { if (i0 < 0 || i < i0) { i0 = i; refCol = ref; } break; }
    }
    if (Number.isFinite(s.event_time_s)) i0 = lowerBound(t, s.event_time_s - 1e-9);
    let col = null, y = null, label = null;
    if (typeof s.signal === "string") {
      if (has(r, s.signal)) { col = s.signal; y = r.cols[col]; }
      else if (s.signal === "true_v" && has(r, "true_phi_dot") && r.geometry) {
        // forward speed of the wheel axle: r * phi_dot
        col = "true_v";
        y = r.cols.true_phi_dot.map((w) => w * r.geometry.wheel_radius_m);
        label = "forward speed truth (wheel radius × wheel-rate truth)";
      }
    }
    if (!col && refCol) {
      const pair = STEP_PAIRS.find((p) => p[0] === refCol);
      col = pair[2] && has(r, pair[2]) ? pair[2] : pair[1] && has(r, pair[1]) ? pair[1] : null;
      if (col) y = r.cols[col];
    }
    if (!col || i0 <= 0 || i0 >= r.n) return null;
    const pair = STEP_PAIRS.find((p) => p[1] === col || p[2] === col);
    const sameUnitRef = pair && has(r, pair[0]) ? pair[0] : null;
    return { col, y, label: label || seriesName(col), i0, ref: sameUnitRef, est: pair && pair[1] !== col && pair[1] && has(r, pair[1]) ? pair[1] : null,
      step: Number.isFinite(s.step) ? s.step : null };
  }
  function isStepRun(r) {
    const sc = String((r.summary && r.summary.scenario) || "");
    return /step/i.test(sc) || (r.predictions && r.predictions.length > 0);
  }

  function buildStep() {
    const sec = document.getElementById("step");
    const stepRuns = runs.filter((r) => isStepRun(r) && findStep(r));
    if (!stepRuns.length) { sec.remove(); return; }
    sec.append(el("h2", { text: "Step response" }));
    sec.append(el("p", { class: "note", text: "Simulated response against the linear model's prediction (the report's Figures 3–11 pair simulated and measured steps). Markers: 10 % and 90 % crossings (rise), peak (overshoot), 2 % band and settling instant, as MATLAB stepinfo defines them, measured from the step instant." }));
    const rows = [];
    for (const r of stepRuns) {
      const st = findStep(r);
      const t = r.cols.t;
      const y = st.y;
      const si = (r.summary && r.summary.stepinfo) || {};
      const info = stepInfo(t, y, st.i0, st.col === (r.summary && r.summary.signal) ? si.final_value : undefined);
      const pred = (r.predictions || []).filter((p) => p.t.length);
      const series = [{ label: `${multi ? r.label + ": " : ""}${st.label}`, y, color: COLORS[0], width: 2 }];
      if (st.ref) series.push({ label: seriesName(st.ref), y: r.cols[st.ref], color: COLORS[8], dash: [6, 4] });
      if (st.step !== null) {
        // the commanded step in the signal's own units: initial value, then + step
        const target = new Float32Array(r.n);
        for (let i = 0; i < r.n; i++) target[i] = i < st.i0 ? info.y0 : info.y0 + st.step;
        series.push({ label: `step target (+${fmt(st.step)})`, y: target, color: COLORS[8], dash: [2, 4] });
      }
      if (st.est) series.push({ label: seriesName(st.est), y: r.cols[st.est], color: COLORS[2], width: 1 });
      pred.forEach((p, k) => {
        const yy = new Float32Array(r.n).fill(NaN);
        // the prediction is sampled at its own times: place it on the nearest rows
        for (let i = 0; i < p.t.length; i++) {
          const j = lowerBound(t, p.t[i] - 1e-9);
          if (j < r.n) yy[j] = p.y[i];
        }
        series.push({ label: p.label, y: yy, color: COLORS[(3 + k) % COLORS.length], dash: [3, 2], width: 2, spanGaps: true });
      });
      const marks = (u) => drawStepMarks(u, info);
      const cell = el("div", { class: "cell wide" });
      sec.append(cell);
      timePlot(cell, `Step response: ${st.label} (${r.label})`, t, series, { ylabel: unitOf(st.col) || (st.col === "true_v" ? "m/s" : ""), height: 320, draw: marks });
      const summ = flatten(r.summary, "", new Map());
      const pick = (re) => { for (const [k, v] of summ) if (re.test(k)) return v; return undefined; };
      rows.push([r.label + " (from the plot data)", fmt(info.rise), fmt(info.settling), fmt(info.overshoot), fmt(info.yf)]);
      if (pick(/rise/i) !== undefined)
        rows.push([r.label + " (summary.json)", fmt(pick(/rise/i)), fmt(pick(/settl/i)), fmt(pick(/overshoot/i)), fmt(pick(/final_value/i))]);
      for (const p of pred) {
        const pi = stepInfo(p.t, p.y, Math.max(1, lowerBound(p.t, info.t0)));
        rows.push([p.label, fmt(pi.rise), fmt(pi.settling), fmt(pi.overshoot), fmt(pi.yf)]);
      }
    }
    sec.append(table(["", "rise time 10–90 % [s]", "settling time 2 % [s]", "overshoot [%]", "final value"], rows));
  }

  function drawStepMarks(u, info) {
    if (!Number.isFinite(info.rise)) return;
    const ctx = u.ctx;
    const X = (v) => u.valToPos(v, "x", true), Y = (v) => u.valToPos(v, "y", true);
    const { left, top, width, height } = u.bbox;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    ctx.lineWidth = 1 * devicePixelRatio;
    // 2 % band
    ctx.fillStyle = "rgba(44,160,44,0.12)";
    const b = 0.02 * Math.abs(info.delta);
    const ya = Y(info.yf + b), yb = Y(info.yf - b);
    ctx.fillRect(left, Math.min(ya, yb), width, Math.abs(yb - ya));
    let row = 0;
    const vline = (tx, color, label) => {
      if (!Number.isFinite(tx)) return;
      ctx.strokeStyle = color;
      ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
      ctx.beginPath();
      ctx.moveTo(X(tx), top);
      ctx.lineTo(X(tx), top + height);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = color;
      ctx.font = `${11 * devicePixelRatio}px sans-serif`;
      ctx.fillText(label, X(tx) + 3 * devicePixelRatio, top + height - (6 + 14 * row++) * devicePixelRatio);  // staggered, at the bottom
    };
    vline(info.t10, "#555", "10 %");
    vline(info.t90, "#555", `90 % (rise ${fmt(info.rise)} s)`);
    if (Number.isFinite(info.tset)) vline(info.tset, "#2ca02c", `settled ${fmt(info.settling)} s`);
    else { ctx.fillStyle = "#2ca02c"; ctx.fillText("not settled within 2 % by the end of the run", left + width - 300 * devicePixelRatio, top + height - 6 * devicePixelRatio); }
    if (Number.isFinite(info.tpeak)) {
      ctx.fillStyle = "#d62728";
      ctx.beginPath();
      ctx.arc(X(info.tpeak), Y(info.ypeak), 4 * devicePixelRatio, 0, 2 * Math.PI);
      ctx.fill();
      ctx.fillText(`overshoot ${fmt(info.overshoot)} %`, X(info.tpeak) + 6 * devicePixelRatio, Y(info.ypeak) - 6 * devicePixelRatio);
    }
    ctx.restore();
  }

  // ---------- top view (Figures 12-15) ----------
  function pathsOf(r) {
    const out = [];
    const add = (label, px, kind) => {
      if (has(r, px + "x") && has(r, px + "y")) out.push({ label, x: r.cols[px + "x"], y: r.cols[px + "y"], kind });
    };
    add("reference", "ref_", "ref");
    add("truth", "true_", "true");
    add("odometry estimate (in use)", "", "odo");
    for (const c of Object.keys(r.cols)) {
      const m = /^odo_(.+)_x$/.exec(c);
      if (m) add(`odometry, ${ODO_MODELS[m[1]] || m[1]}`, `odo_${m[1]}_`, "odo");
    }
    return out;
  }
  function extentOf(paths) {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const p of paths)
      for (let i = 0; i < p.x.length; i++) {
        const a = p.x[i], b = p.y[i];
        if (!Number.isFinite(a) || !Number.isFinite(b)) continue;
        if (a < x0) x0 = a; if (a > x1) x1 = a; if (b < y0) y0 = b; if (b > y1) y1 = b;
      }
    return { x0, x1, y0, y1 };
  }
  function isDrivingRun(r) {
    const sc = String((r.summary && r.summary.scenario) || "");
    if (/square|drive|path|waypoint|rtr/i.test(sc)) return true;
    const e = extentOf(pathsOf(r).filter((p) => p.kind !== "ref"));
    return Math.max(e.x1 - e.x0, e.y1 - e.y0) > 0.25;
  }

  // Equal-aspect x-y view in world coordinates (x forward/up the page is
  // drawn to the right, y left is drawn up: the REP-103 top view).
  function makeView(canvas, ext, pad) {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const spanX = Math.max(ext.x1 - ext.x0, 0.2), spanY = Math.max(ext.y1 - ext.y0, 0.2);
    const cx = (ext.x0 + ext.x1) / 2, cy = (ext.y0 + ext.y1) / 2;
    const s = Math.min((w - 2 * pad) / spanX, (h - 2 * pad) / spanY);
    return { ctx, w, h, s, X: (x) => w / 2 + (x - cx) * s, Y: (y) => h / 2 - (y - cy) * s, inv: (px, py) => [cx + (px - w / 2) / s, cy + (h / 2 - py) / s] };
  }
  function niceStep(span) {
    const raw = span / 6, p = Math.pow(10, Math.floor(Math.log10(raw)));
    return [1, 2, 5, 10].map((m) => m * p).find((v) => v >= raw);
  }
  function textBox(ctx, text, x, y) {
    ctx.font = "12px monospace";
    const w = ctx.measureText(text).width;
    ctx.fillStyle = "rgba(255,255,255,0.85)";
    ctx.fillRect(x - 3, y - 12, w + 6, 16);
    ctx.fillStyle = "#222";
    ctx.fillText(text, x, y);
  }
  function drawGrid(v) {
    const { ctx, w, h } = v;
    const [wx0, wy0] = v.inv(0, h), [wx1, wy1] = v.inv(w, 0);
    const st = niceStep(Math.max(wx1 - wx0, wy1 - wy0));
    ctx.strokeStyle = "#e4e4e4";
    ctx.fillStyle = "#777";
    ctx.lineWidth = 1;
    ctx.font = "11px sans-serif";
    for (let gx = Math.ceil(wx0 / st) * st; gx <= wx1; gx += st) {
      ctx.beginPath(); ctx.moveTo(v.X(gx), 0); ctx.lineTo(v.X(gx), h); ctx.stroke();
      ctx.fillText(`${+gx.toFixed(3)}`, v.X(gx) + 2, h - 4);
    }
    for (let gy = Math.ceil(wy0 / st) * st; gy <= wy1; gy += st) {
      ctx.beginPath(); ctx.moveTo(0, v.Y(gy)); ctx.lineTo(w, v.Y(gy)); ctx.stroke();
      ctx.fillText(`${+gy.toFixed(3)}`, 2, v.Y(gy) - 2);
    }
    ctx.fillText("x [m] →", w - 50, h - 16);
    ctx.fillText("↑ y [m]", 4, 12);
  }
  function drawPath(v, p, color, dash, width, maxPts) {
    const { ctx } = v;
    const n = p.x.length, step = Math.max(1, Math.floor(n / maxPts));
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.setLineDash(dash);
    ctx.beginPath();
    let pen = false, drawn = 0;
    for (let i = 0; i < n; i += step) {
      const a = p.x[i], b = p.y[i];
      if (!Number.isFinite(a) || !Number.isFinite(b)) { pen = false; continue; }
      if (pen) ctx.lineTo(v.X(a), v.Y(b)); else ctx.moveTo(v.X(a), v.Y(b));
      pen = true;
      drawn++;
    }
    ctx.stroke();
    ctx.setLineDash([]);
    return drawn;
  }
  function pathStyle(p, i) {
    if (p.kind === "ref") return ["#444", [6, 4], 1.5];
    if (p.kind === "true") return [COLORS[0], [], 2.5];
    return [COLORS[(i + 1) % COLORS.length], [], 1.5];
  }

  function buildTopView() {
    const sec = document.getElementById("path");
    const driving = runs.filter((r) => isDrivingRun(r));
    if (!driving.length) { sec.remove(); return; }
    sec.append(el("h2", { text: "Top view: true path, odometry estimates and reference" }));
    sec.append(el("p", { class: "note", text: "As the report's Figures 12–15. World frame, x forward, y left; equal scale on both axes. A circle marks the start, a square the end." }));
    for (const r of driving) {
      const paths = pathsOf(r);
      const cell = el("div", { class: "cell wide topview" });
      const canvas = el("canvas", { class: "xy", "data-title": `top view ${r.label}` });
      const legend = el("div", { class: "legend" });
      cell.append(el("h3", { text: `${r.label}` }), canvas, legend);
      sec.append(cell);
      paths.forEach((p, i) => {
        const [c, d] = pathStyle(p, i);
        const sw = el("span", { class: "swatch" });
        sw.style.borderTop = `3px ${d.length ? "dashed" : "solid"} ${c}`;
        legend.append(el("span", { class: "item" }, sw, p.label));
      });
      const entry = { title: `top view ${r.label}`, kind: "canvas", points: 0, el: canvas };
      bb.plots.push(entry);
      if (window.bbPlotExport) window.bbPlotExport.attachCanvas(canvas, cell, `top view ${r.label}`);
      const draw = () => {
        const v = makeView(canvas, extentOf(paths), 30);
        v.ctx.clearRect(0, 0, v.w, v.h);
        drawGrid(v);
        let pts = 0;
        paths.forEach((p, i) => {
          const [c, d, w] = pathStyle(p, i);
          pts += drawPath(v, p, c, d, w, 20000);
          const first = p.x.findIndex((a, k) => Number.isFinite(a) && Number.isFinite(p.y[k]));
          let last = p.x.length - 1;
          while (last >= 0 && !(Number.isFinite(p.x[last]) && Number.isFinite(p.y[last]))) last--;
          if (first >= 0) {
            v.ctx.fillStyle = c;
            v.ctx.beginPath(); v.ctx.arc(v.X(p.x[first]), v.Y(p.y[first]), 4, 0, 2 * Math.PI); v.ctx.fill();
            v.ctx.fillRect(v.X(p.x[last]) - 4, v.Y(p.y[last]) - 4, 8, 8);
          }
        });
        entry.points = pts;
      };
      draw();
      window.addEventListener("resize", draw);
      buildInsets(r, paths, cell);
    }
  }

  // Zoomed views of each corner (square) or waypoint: millimetre errors that the
  // top view's metre scale cannot show. Equal scale, +-5 cm about the corner
  // (wider when the truth passes farther from it), offsets in mm.
  function buildInsets(r, paths, cell) {
    const poly = polylineOf(r);
    if (!poly) return;
    const corners = [];
    for (const p of poly.slice(1)) if (!corners.some((c) => Math.hypot(c[0] - p[0], c[1] - p[1]) < 1e-9)) corners.push(p);
    if (!corners.length) return;
    const truth = paths.find((p) => p.kind === "true") || paths.find((p) => p.kind === "odo");
    const box = el("div", { class: "insets" });
    cell.append(el("h3", { text: "Corners, zoomed (offsets from the planned corner in mm)" }), box);
    corners.forEach((c, k) => {
      // half-width: 5 cm, or 1.3 x the truth's closest approach when that is farther (at most 0.5 m)
      let near = Infinity;
      if (truth) for (let i = 0; i < truth.x.length; i++) { const d = Math.hypot(truth.x[i] - c[0], truth.y[i] - c[1]); if (d < near) near = d; }
      const half = Math.min(0.5, Math.max(0.05, 1.3 * near));
      const title = `corner ${k + 1} of ${r.label}: (${fmt(c[0])}, ${fmt(c[1])}) m, ±${fmt(100 * half)} cm`;
      const canvas = el("canvas", { class: "inset", "data-title": title });
      const wrap = el("div", { class: "inset-cell" }, el("div", { class: "inset-title", text: title }), canvas);
      box.append(wrap);
      const entry = { title: `corner inset ${k + 1} ${r.label}`, kind: "canvas", points: 0, el: canvas, half };
      bb.plots.push(entry);
      if (window.bbPlotExport) window.bbPlotExport.attachCanvas(canvas, wrap, `corner ${k + 1} ${r.label}`);
      const draw = () => {
        const v = makeView(canvas, { x0: c[0] - half, x1: c[0] + half, y0: c[1] - half, y1: c[1] + half }, 4);
        const ctx = v.ctx;
        ctx.clearRect(0, 0, v.w, v.h);
        // grid in mm from the corner
        const st = niceStep(2 * half * 1000) / 1000;
        ctx.strokeStyle = "#e4e4e4"; ctx.fillStyle = "#777"; ctx.lineWidth = 1; ctx.font = "10px sans-serif";
        for (let g = -Math.floor(half / st) * st; g <= half + 1e-12; g += st) {
          ctx.beginPath(); ctx.moveTo(v.X(c[0] + g), 0); ctx.lineTo(v.X(c[0] + g), v.h); ctx.stroke();
          ctx.beginPath(); ctx.moveTo(0, v.Y(c[1] + g)); ctx.lineTo(v.w, v.Y(c[1] + g)); ctx.stroke();
          ctx.fillText(`${Math.round(g * 1000)}`, v.X(c[0] + g) + 2, v.h - 3);
          if (Math.abs(g) > 1e-12) ctx.fillText(`${Math.round(g * 1000)}`, 2, v.Y(c[1] + g) - 2);
        }
        ctx.save();
        ctx.beginPath(); ctx.rect(0, 0, v.w, v.h); ctx.clip();
        let pts = 0;
        // reference, the odometry estimate in use and the truth (on top of each other at this scale: thin over thick)
        const shown = [paths.find((p) => p.kind === "true"), paths.find((p) => p.kind === "odo"), paths.find((p) => p.kind === "ref")];
        shown.forEach((p) => {
          if (!p) return;
          const [col, d, w] = pathStyle(p, paths.indexOf(p));
          // only the samples near the corner (the path may pass it more than once)
          const xs = [], ys = [];
          for (let j = 0; j < p.x.length; j++) {
            const inside = Math.abs(p.x[j] - c[0]) <= 1.5 * half && Math.abs(p.y[j] - c[1]) <= 1.5 * half;
            xs.push(inside ? p.x[j] : NaN); ys.push(inside ? p.y[j] : NaN);
            if (inside && Math.abs(p.x[j] - c[0]) <= half && Math.abs(p.y[j] - c[1]) <= half) pts++;
          }
          drawPath(v, { x: xs, y: ys }, col, d, w, 1e9);
        });
        ctx.restore();
        ctx.strokeStyle = "#444"; ctx.lineWidth = 1;
        ctx.beginPath(); ctx.arc(v.X(c[0]), v.Y(c[1]), 3, 0, 2 * Math.PI); ctx.stroke();
        entry.points = pts;
      };
      draw();
      window.addEventListener("resize", draw);
    });
  }

  // ---------- replay ----------
  // ---------- cross-track error against time (driving a path) ----------
  // The planned polyline: the square's corners (summary square.side_m, direction)
  // or the waypoints (summary waypoints.points), from the origin.
  function polylineOf(r) {
    const s = r.summary || {};
    if (s.square && Number.isFinite(s.square.side_m)) {
      const L = s.square.side_m, k = s.square.direction === "cw" ? -1 : 1;
      return [[0, 0], [L, 0], [L, k * L], [0, k * L], [0, 0]];
    }
    if (s.waypoints && Array.isArray(s.waypoints.points)) return [[0, 0], ...s.waypoints.points.map((p) => [p[0], p[1]])];
    return null;
  }
  // Signed distance to the nearest segment (left of the direction of travel +).
  function crossTrack(poly, x, y) {
    let best = Infinity, sign = 1;
    for (let k = 0; k + 1 < poly.length; k++) {
      const [ax, ay] = poly[k], [bx, by] = poly[k + 1];
      const dx = bx - ax, dy = by - ay, L2 = dx * dx + dy * dy;
      const u = L2 > 0 ? Math.max(0, Math.min(1, ((x - ax) * dx + (y - ay) * dy) / L2)) : 0;
      const px = ax + u * dx - x, py = ay + u * dy - y, d = Math.hypot(px, py);
      if (d < best) { best = d; sign = dx * (y - ay) - dy * (x - ax) >= 0 ? 1 : -1; }
    }
    return sign * best;
  }
  function buildCrossTrack() {
    const sec = document.getElementById("crosstrack");
    const todo = runs.filter((r) => polylineOf(r) && has(r, "true_x") && has(r, "true_y"));
    if (!todo.length) { sec.remove(); return; }
    sec.append(el("h2", { text: "Cross-track error" }));
    sec.append(el("p", { class: "note", text: "Signed distance of the true path from the planned polyline (left of the direction of travel +), in millimetres: errors that the 1 m scale of the top view cannot show. The summary's path.max_cross_track_m is the largest of these from the start of the path." }));
    const parts = [], series = [];
    todo.forEach((r, ri) => {
      const poly = polylineOf(r);
      const e = new Float32Array(r.n);
      for (let i = 0; i < r.n; i++) e[i] = 1000 * crossTrack(poly, r.cols.true_x[i], r.cols.true_y[i]);
      parts.push({ x: r.cols.t, ys: [e] });
      series.push({ label: `${multi ? r.label + ": " : ""}cross-track error of the truth [mm]`, color: COLORS[ri % COLORS.length], width: 1.5, spanGaps: multi });
    });
    const joined = joinRuns(parts);
    joined.ys.forEach((y, i) => (series[i].y = y));
    const cell = el("div", { class: "cell wide" });
    sec.append(cell);
    timePlot(cell, "Cross-track error against time", joined.x, series, { ylabel: "mm" });
  }

  function buildReplay() {
    const sec = document.getElementById("replay");
    const r = runs.find((q) => q.n > 1);
    if (!r) { sec.remove(); return; }
    const pick = (...cs) => { for (const c of cs) if (has(r, c)) return r.cols[c]; return null; };
    const T = r.cols.t, n = r.n;
    const theta = pick("true_theta", "theta"), phi = pick("true_phi", "phi");
    const px = pick("true_x", "x"), py = pick("true_y", "y"), ppsi = pick("true_psi", "psi");
    const uL = pick("u_left"), uR = pick("u_right");
    const g = r.geometry || { wheel_radius_m: 0.04, com_height_m: 0.14, baseline_m: 0.2 };
    sec.append(el("h2", { text: `Replay${multi ? " (" + r.label + ")" : ""}` }));
    const play = el("button", { id: "play", type: "button", text: "▶ Play" });
    const slider = el("input", { id: "slider", type: "range", min: "0", max: String(n - 1), step: "1", value: "0" });
    const speed = el("select", { id: "speed" });
    for (const s of [0.25, 0.5, 1, 2, 5, 10]) speed.append(el("option", { value: String(s), text: `${s}×` }));
    speed.value = "1";
    const label = el("span", { id: "replay-time", class: "mono" });
    sec.append(el("div", { class: "controls" }, play, slider, speed, label));
    const side = el("canvas", { class: "replay", id: "side", "data-title": "replay side view" });
    const top = el("canvas", { class: "replay", id: "top", "data-title": "replay top view" });
    sec.append(el("div", { class: "replay-views" }, el("div", {}, el("h3", { text: "Side view (pitch θ, wheel angle φ)" }), side), el("div", {}, el("h3", { text: "Top view (x, y, ψ)" }), top)));
    const pathAll = pathsOf(r);
    const ext = extentOf(pathAll);
    const hasPose = px && py;
    let idx = 0, playing = false, simT = T[0], lastWall = 0;
    const val = (a, i, d) => (a && Number.isFinite(a[i]) ? a[i] : d);

    function drawSide() {
      const dpr = window.devicePixelRatio || 1;
      const w = side.clientWidth, h = side.clientHeight;
      side.width = Math.round(w * dpr); side.height = Math.round(h * dpr);
      const ctx = side.getContext("2d");
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.clearRect(0, 0, w, h);
      const R = g.wheel_radius_m, L = g.com_height_m;
      const s = (h * 0.75) / (2 * L + 2 * R);  // px per m
      const dist = val(phi, idx, 0) * R;       // distance rolled, m
      const groundY = h - 20, axleX = w / 2, axleY = groundY - R * s;
      // ground with ticks every 0.1 m, moving under the robot
      ctx.strokeStyle = "#888"; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(0, groundY); ctx.lineTo(w, groundY); ctx.stroke();
      ctx.fillStyle = "#888"; ctx.font = "10px sans-serif";
      const first = Math.floor((dist - w / 2 / s) / 0.1), lastT = Math.ceil((dist + w / 2 / s) / 0.1);
      for (let k = first; k <= lastT; k++) {
        const gx = axleX + (k * 0.1 - dist) * s;
        ctx.beginPath(); ctx.moveTo(gx, groundY); ctx.lineTo(gx, groundY + (k % 10 === 0 ? 10 : 5)); ctx.stroke();
        if (k % 10 === 0) ctx.fillText(`${(k * 0.1).toFixed(0)} m`, gx + 2, groundY + 16);
      }
      // body: a bar from the axle, tilted by theta (+ leaning forward = to the right)
      const th = val(theta, idx, 0);
      const topX = axleX + 2 * L * s * Math.sin(th), topY = axleY - 2 * L * s * Math.cos(th);
      ctx.strokeStyle = "#1f77b4"; ctx.lineWidth = Math.max(6, 0.05 * s); ctx.lineCap = "round";
      ctx.beginPath(); ctx.moveTo(axleX, axleY); ctx.lineTo(topX, topY); ctx.stroke();
      ctx.fillStyle = "#d62728";
      ctx.beginPath(); ctx.arc(axleX + L * s * Math.sin(th), axleY - L * s * Math.cos(th), 5, 0, 2 * Math.PI); ctx.fill();
      // wheel with a spoke showing phi
      ctx.lineWidth = 3; ctx.strokeStyle = "#333"; ctx.fillStyle = "#ddd";
      ctx.beginPath(); ctx.arc(axleX, axleY, R * s, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      const ph = val(phi, idx, 0);
      ctx.beginPath(); ctx.moveTo(axleX, axleY); ctx.lineTo(axleX + R * s * Math.sin(ph), axleY - R * s * Math.cos(ph)); ctx.stroke();
      textBox(ctx, `θ = ${(th * 180 / Math.PI).toFixed(2)}°   φ = ${ph.toFixed(2)} rad   rolled ${dist.toFixed(3)} m`, 8, 16);
      if (uL || uR) textBox(ctx, `u_left = ${val(uL, idx, NaN).toFixed(3)}   u_right = ${val(uR, idx, NaN).toFixed(3)}`, 8, 34);
    }

    function drawTop() {
      const e = hasPose ? ext : { x0: -0.5, x1: 0.5, y0: -0.5, y1: 0.5 };
      // at least 0.8 m across so that the robot (about 0.2 m) keeps its scale
      const cx = (e.x0 + e.x1) / 2, cy = (e.y0 + e.y1) / 2;
      const hw = Math.max(0.4, (e.x1 - e.x0) / 2 + 0.15), hh = Math.max(0.4, (e.y1 - e.y0) / 2 + 0.15);
      const v = makeView(top, { x0: cx - hw, x1: cx + hw, y0: cy - hh, y1: cy + hh }, 16);
      v.ctx.clearRect(0, 0, v.w, v.h);
      drawGrid(v);
      v.ctx.globalAlpha = 0.35;
      pathAll.forEach((p, i) => { const [c, d] = pathStyle(p, i); drawPath(v, p, c, d, 1, 4000); });
      v.ctx.globalAlpha = 1;
      if (!hasPose) return;
      // trail of the replayed pose so far
      const trail = { x: px.subarray(0, idx + 1), y: py.subarray(0, idx + 1) };
      drawPath(v, trail, "#1f77b4", [], 2.5, 4000);
      const x = val(px, idx, 0), y = val(py, idx, 0), psi = val(ppsi, idx, 0);
      const b = g.baseline_m, c = Math.cos(psi), sn = Math.sin(psi);
      const pt = (fx, fy) => [v.X(x + fx * c - fy * sn), v.Y(y + fx * sn + fy * c)];
      const ctx = v.ctx;
      ctx.fillStyle = "rgba(31,119,180,0.85)";
      ctx.beginPath();
      for (const [fx, fy] of [[0.09, 0], [-0.05, b / 2], [-0.05, -b / 2]]) ctx.lineTo(...pt(fx, fy));
      ctx.closePath(); ctx.fill();
      ctx.strokeStyle = "#222"; ctx.lineWidth = 4;
      for (const sy of [1, -1]) {
        ctx.beginPath(); ctx.moveTo(...pt(-g.wheel_radius_m, sy * b / 2)); ctx.lineTo(...pt(g.wheel_radius_m, sy * b / 2)); ctx.stroke();
      }
      textBox(ctx, `x = ${x.toFixed(3)} m  y = ${y.toFixed(3)} m  ψ = ${(psi * 180 / Math.PI).toFixed(1)}°`, 8, 16);
    }

    function show(i) {
      idx = Math.max(0, Math.min(n - 1, i));
      slider.value = String(idx);
      label.textContent = `t = ${T[idx].toFixed(2)} s / ${T[n - 1].toFixed(2)} s`;
      drawSide();
      drawTop();
    }
    function frame(wall) {
      if (!playing) return;
      const dt = lastWall ? (wall - lastWall) / 1000 : 0;
      lastWall = wall;
      simT += dt * Number(speed.value);
      if (simT >= T[n - 1]) { simT = T[n - 1]; show(n - 1); setPlaying(false); return; }
      show(Math.max(0, lowerBound(T, simT) - (T[lowerBound(T, simT)] > simT ? 1 : 0)));
      requestAnimationFrame(frame);
    }
    function setPlaying(p) {
      playing = p;
      play.textContent = p ? "❚❚ Pause" : "▶ Play";
      if (p) {
        if (idx >= n - 1) { idx = 0; }
        simT = T[idx];
        lastWall = 0;
        requestAnimationFrame(frame);
      }
    }
    play.addEventListener("click", () => setPlaying(!playing));
    slider.addEventListener("input", () => { show(Number(slider.value)); simT = T[idx]; });
    window.addEventListener("resize", () => show(idx));
    bb.plots.push({ title: "replay side view", kind: "canvas", points: n, el: side });
    bb.plots.push({ title: "replay top view", kind: "canvas", points: hasPose ? n : 0, el: top });
    bb.replay = { time: () => T[idx], index: () => idx, playing: () => playing };
    show(0);
  }

  // ---------- controller design (the same plots as balancebot design --html) ----------
  function buildDesign() {
    const sec = document.getElementById("design");
    if (!sec || !window.bbDesign || !runs.some((r) => r.design || r.design_error)) { if (sec) sec.remove(); return; }
    sec.append(el("h2", { text: "Controller design" }));
    sec.append(el("p", { class: "note", text: "The linear design of the configuration the run used (balancebot design --html writes the same plots as a page of their own). Runs with the same design share one set of plots." }));
    const seen = new Map();
    runs.forEach((r, ri) => {
      if (r.design_error) { sec.append(el("p", { class: "warn", text: `${r.label}: no design: ${r.design_error}` })); return; }
      if (!r.design) return;
      const key = JSON.stringify([r.design.pole_zero, r.design.loops.map((l) => l.margins)]);
      if (seen.has(key)) { seen.get(key).push(r.label); seen.get(key).h.textContent = `Design of ${seen.get(key).join(", ")}`; return; }
      const box = el("div", { class: "design-run" });
      const h = el("h3", { text: `Design of ${r.label}` });
      const labels = [r.label];
      labels.h = h;
      seen.set(key, labels);
      if (multi) box.append(h);
      sec.append(box);
      window.bbDesign.render(box, r.design, {
        idPrefix: `design-${ri}`,
        register: (p) => bb.plots.push({ title: `design: ${p.title}${multi ? " (" + r.label + ")" : ""}`, kind: "uplot", points: p.points, el: p.wrap, u: p.u }),
      });
    });
  }

  // Printing: plots as wide as the page (one column; the stylesheet hides the buttons).
  const printQuery = window.matchMedia ? window.matchMedia("print") : null;
  const refit = () => window.dispatchEvent(new Event("resize"));
  if (printQuery && printQuery.addEventListener) printQuery.addEventListener("change", refit);
  window.addEventListener("beforeprint", refit);
  window.addEventListener("afterprint", refit);

  function main() {
    buildHeader();
    buildHeadline();
    buildTables();
    buildEvents();
    buildStep();
    buildTopView();
    buildCrossTrack();
    buildTimeSeries();
    buildReplay();
    buildDesign();
    bb.ready = true;
  }
  try {
    main();
  } catch (e) {
    bb.errors.push(String(e && e.stack || e));
    const p = document.createElement("pre");
    p.className = "warn";
    p.textContent = "The report could not be drawn: " + e;
    document.body.prepend(p);
    throw e;
  }
})();
