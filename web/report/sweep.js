// balancebot sweep report: reads the sweep embedded in the page (script#bb-data):
// the summary (success rate, metric statistics, worst runs, maps) and the
// runs' columns; draws the success maps as heat maps, the worst runs with the
// command that reproduces each, and a histogram of every metric (uPlot).
// Runs offline: no network access of any kind.
/* global uPlot */
(function () {
  "use strict";
  const bb = (window.__bb = { plots: [], maps: 0, ready: false, errors: [] });
  const DATA = JSON.parse(document.getElementById("bb-data").textContent);
  const S = DATA.summary, M = DATA.meta;

  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") e.className = v;
      else if (k === "text") e.textContent = v;
      else if (k === "style") e.style.cssText = v;
      else e.setAttribute(k, v);
    }
    for (const c of kids) e.append(c);
    return e;
  }
  const fmt = (x) => (x === null || x === undefined || x === "" ? "–" : (typeof x === "number" ? Number(x.toPrecision(4)).toString() : String(x)));
  const pct = (a, b) => (b ? ((100 * a) / b).toFixed(1) + " %" : "–");

  function header() {
    const h = document.getElementById("hdr");
    h.append(el("h1", { text: "balancebot sweep: " + M.scenario }));
    h.append(el("p", { class: "meta", text: DATA.generator + " · " + S.runs + " runs · base seed " + M.base_seed + " · " + M.runs_per_point + " per grid point" }));
    h.append(el("p", { class: "mono", text: M.base_command }));
  }

  function summary() {
    const s = document.getElementById("summary");
    s.append(el("h2", { text: "Success" }));
    s.append(el("p", { text: S.succeeded + " of " + S.runs + " runs succeeded (" + pct(S.succeeded, S.runs) + "); " + S.failed + " failed" + (S.errors ? ", " + S.errors + " with an error" : "") + "." }));
    const t = el("table");
    t.append(el("thead", {}, el("tr", {}, ...["parameter", "distribution", "scope"].map((x) => el("th", { text: x })))));
    const tb = el("tbody");
    for (const p of M.params) tb.append(el("tr", {}, el("th", { text: p.key }), el("td", { text: p.text.slice(p.key.length + 1) }), el("td", { text: p.key.indexOf(".") < 0 ? "scenario option" : p.config ? "controller and robot (--vary-config)" : "simulated robot (--vary)" })));
    t.append(tb);
    s.append(t);
    s.append(el("h3", { text: "Metrics" }));
    const m = el("table");
    m.append(el("thead", {}, el("tr", {}, ...["metric", "n", "min", "mean", "p50", "p95", "max"].map((x) => el("th", { text: x })))));
    const mb = el("tbody");
    for (const [k, v] of Object.entries(S.metrics)) mb.append(el("tr", {}, el("th", { text: k }), ...["n", "min", "mean", "p50", "p95", "max"].map((f) => el("td", { text: fmt(v[f]) }))));
    m.append(mb);
    s.append(m);
  }

  // Heat colour of a success fraction: red (0) to green (1).
  function heat(f) {
    const r = Math.round(220 - 170 * f), g = Math.round(80 + 120 * f), b = 80;
    return "rgb(" + r + "," + g + "," + b + ")";
  }

  function maps() {
    const s = document.getElementById("maps");
    if (!S.maps.length) return;
    s.append(el("h2", { text: "Robustness maps" }));
    s.append(el("p", { class: "note", text: "Success rate in each cell (succeeded/runs; the mean of " + S.primary_metric + " over the cell in the tooltip). Grid parameters have one column per grid point; drawn ones are binned into ten equal bins (cell centres shown)." }));
    for (const m of S.maps) {
      const two = m.y !== undefined;
      const title = two ? m.y + " (rows) × " + m.x + " (columns)" : m.x;
      s.append(el("h3", { text: (m.region_of_attraction ? "Region of attraction: " : "") + title }));
      const t = el("table", { class: "map" });
      const hr = el("tr", {}, el("th", { text: two ? m.y + " \\ " + m.x : m.x }));
      for (const x of m.x_values) hr.append(el("th", { text: fmt(x) }));
      t.append(el("thead", {}, hr));
      const tb = el("tbody");
      const ys = two ? m.y_values : [null];
      for (let yi = ys.length - 1; yi >= 0; yi--) {
        const tr = el("tr", {}, el("th", { text: two ? fmt(ys[yi]) : "success" }));
        for (let xi = 0; xi < m.x_values.length; xi++) {
          const c = yi * m.x_values.length + xi, n = m.runs[c], k = m.succeeded[c];
          const td = el("td", { text: n ? k + "/" + n : "", class: n ? "" : "empty", title: n ? pct(k, n) + "; mean " + m.metric + " " + fmt(m.metric_mean[c]) : "no runs" });
          if (n) td.style.background = heat(k / n);
          tr.append(td);
        }
        tb.append(tr);
      }
      t.append(tb);
      s.append(t);
      bb.maps++;
    }
  }

  function worst() {
    const s = document.getElementById("worst");
    s.append(el("h2", { text: "Worst runs" }));
    s.append(el("p", { class: "note", text: "The failed runs first (by index), then by " + S.primary_metric + ", highest first. Each command reproduces its run with balancebot sim." }));
    const keys = M.params.map((p) => p.key);
    const t = el("table");
    t.append(el("thead", {}, el("tr", {}, ...["run", "seed", ...keys, S.primary_metric, "success", "command"].map((x) => el("th", { text: x })))));
    const tb = el("tbody");
    for (const w of S.worst) {
      tb.append(el("tr", {}, el("th", { text: String(w.index) }), el("td", { text: w.seed }), ...keys.map((k) => el("td", { text: w.values[k] })),
        el("td", { text: w[S.primary_metric] || "–" }), el("td", { text: w.success ? "yes" : "no" + ((w.failed_targets || []).length ? ": " + w.failed_targets.join(", ") : "") + (w.error ? ": " + w.error : "") }), el("td", { class: "mono", text: w.command })));
    }
    t.append(tb);
    s.append(t);
  }

  function hists() {
    const s = document.getElementById("hists");
    s.append(el("h2", { text: "Distributions" }));
    const grid = el("div", { class: "grid" });
    s.append(grid);
    const names = M.params.map((p) => p.key).concat(M.metrics);
    for (const name of names) {
      const v = (DATA.columns[name] || []).filter((x) => x !== null && isFinite(x));
      if (!v.length) continue;
      let lo = Math.min(...v), hi = Math.max(...v);
      if (!(hi > lo)) { lo -= 0.5; hi += 0.5; }
      const bins = Math.min(40, Math.max(5, Math.ceil(Math.sqrt(v.length))));
      const w = (hi - lo) / bins, xs = [], ys = new Array(bins).fill(0);
      for (let i = 0; i < bins; i++) xs.push(lo + (i + 0.5) * w);
      for (const x of v) ys[Math.min(bins - 1, Math.floor((x - lo) / w))]++;
      const cell = el("div", { class: "cell" });
      grid.append(cell);
      cell.append(el("h3", { text: name + " (" + v.length + " runs)" }));
      const div = el("div", { class: "plot" });
      cell.append(div);
      const opts = {
        width: 540, height: 200, legend: { show: false },
        scales: { x: { time: false, range: [lo, hi] }, y: { range: (u, a, b) => [0, Math.max(1, b) * 1.1] } },
        series: [{}, { label: "runs", stroke: "#1f77b4", fill: "rgba(31,119,180,0.35)", paths: uPlot.paths.bars({ size: [0.95, 100] }), points: { show: false } }],
        axes: [{}, { label: "runs" }],
      };
      bb.plots.push(new uPlot(opts, [xs, ys], div));
    }
  }

  try {
    header();
    summary();
    maps();
    worst();
    hists();
  } catch (e) {
    bb.errors.push(String(e && e.stack ? e.stack : e));
    document.body.append(el("p", { class: "warn", text: "report error: " + e }));
  }
  bb.ready = true;
})();
