// balancebot design plots (the design page and the design section of the run
// report): the margins table, Bode magnitude and phase of the loops with their
// margin markers, the pole-zero map (z plane, unit circle), the root locus of the
// inner loop gain and the linear step responses of both controllers. Data: the
// object written by design_plots_json() (src/balancebot/report/design_page.cpp).
/* global uPlot */
(function () {
  "use strict";

  const LOOP_COLORS = { pid_inner: "#1f77b4", pid_outer: "#2ca02c", lqr: "#d62728" };
  const exp = () => window.bbPlotExport;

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
  const f4 = (v) => (v == null || !Number.isFinite(v) ? "none" : String(+v.toPrecision(4)));

  // y on a log-spaced grid x, linearly in log x.
  function interpLog(x, y, at) {
    let i = 1;
    while (i + 1 < x.length && x[i] < at) i++;
    const f = (Math.log(at) - Math.log(x[i - 1])) / (Math.log(x[i]) - Math.log(x[i - 1]));
    return y[i - 1] + f * (y[i] - y[i - 1]);
  }

  function marginsTable(D, id) {
    const t = el("table", { id, class: "margins" });
    const hr = el("tr");
    for (const h of ["loop", "gain margin [dB]", "gain margin [×]", "phase crossover [rad/s]", "phase margin [deg]", "gain crossover [rad/s]"]) hr.append(el("th", { text: h }));
    t.append(el("thead", {}, hr));
    const tb = el("tbody");
    for (const l of D.loops) {
      const m = l.margins, tr = el("tr", { "data-loop": l.key });
      tr.append(el("th", { text: l.label }));
      for (const [cls, v] of [["gm-db", m.gain_margin_db], ["gm-abs", m.gain_margin_abs], ["w-pc", m.phase_crossover_radps], ["pm", m.phase_margin_deg], ["w-gc", m.gain_crossover_radps]])
        tr.append(el("td", { class: cls, text: f4(v) }));
      tb.append(tr);
    }
    t.append(tb);
    return t;
  }

  // A vertical dashed marker with a label, in canvas pixels.
  function marker(u, xv, y0, y1, color, text, row) {
    const ctx = u.ctx, X = u.valToPos(xv, "x", true), Y0 = u.valToPos(y0, "y", true), Y1 = u.valToPos(y1, "y", true);
    const k = devicePixelRatio || 1;
    ctx.save();
    ctx.beginPath(); ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height); ctx.clip();
    ctx.strokeStyle = color; ctx.lineWidth = 2 * k;
    ctx.beginPath(); ctx.moveTo(X, Y0); ctx.lineTo(X, Y1); ctx.stroke();
    ctx.setLineDash([3 * k, 3 * k]); ctx.lineWidth = 1 * k;
    ctx.beginPath(); ctx.moveTo(X, u.bbox.top); ctx.lineTo(X, u.bbox.top + u.bbox.height); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = color; ctx.font = `${11 * k}px sans-serif`;
    ctx.fillText(text, X + 4 * k, u.bbox.top + (14 + 14 * row) * k);
    ctx.restore();
  }
  function hline(u, yv, color) {
    const ctx = u.ctx, Y = u.valToPos(yv, "y", true), k = devicePixelRatio || 1;
    if (!(Y >= u.bbox.top && Y <= u.bbox.top + u.bbox.height)) return;
    ctx.save(); ctx.strokeStyle = color; ctx.lineWidth = 1 * k; ctx.setLineDash([6 * k, 4 * k]);
    ctx.beginPath(); ctx.moveTo(u.bbox.left, Y); ctx.lineTo(u.bbox.left + u.bbox.width, Y); ctx.stroke(); ctx.restore();
  }

  function finiteRange(arrs) {
    let lo = Infinity, hi = -Infinity;
    for (const a of arrs) for (const v of a) if (v != null && Number.isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
    return [lo, hi];
  }

  // Scatter on uPlot's x-sorted data: every point is its own x, each group a series of dots.
  function scatterData(groups) {
    const pts = [];
    groups.forEach((g, gi) => g.pts.forEach((p) => pts.push([p[0], p[1], gi])));
    pts.sort((a, b) => a[0] - b[0]);
    const data = [pts.map((p) => p[0])];
    groups.forEach((g, gi) => data.push(pts.map((p) => (p[2] === gi ? p[1] : null))));
    return data;
  }
  function zPlane(u) {
    const ctx = u.ctx, k = devicePixelRatio || 1;
    const cx = u.valToPos(0, "x", true), cy = u.valToPos(0, "y", true);
    const rx = u.valToPos(1, "x", true) - cx, ry = cy - u.valToPos(1, "y", true);
    ctx.save();
    ctx.beginPath(); ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height); ctx.clip();
    ctx.strokeStyle = "#888"; ctx.lineWidth = 1 * k;
    ctx.beginPath(); ctx.ellipse(cx, cy, Math.abs(rx), Math.abs(ry), 0, 0, 2 * Math.PI); ctx.stroke();
    ctx.strokeStyle = "#bbb";
    ctx.beginPath(); ctx.moveTo(u.bbox.left, cy); ctx.lineTo(u.bbox.left + u.bbox.width, cy); ctx.moveTo(cx, u.bbox.top); ctx.lineTo(cx, u.bbox.top + u.bbox.height); ctx.stroke();
    ctx.restore();
  }
  // Equal scale on both axes: ranges around the points and the unit circle, widened to the plot's aspect.
  function equalRanges(groups, width, height) {
    let [x0, x1] = finiteRange([groups.flatMap((g) => g.pts.map((p) => p[0])), [-1.1, 1.1]]);
    let [y0, y1] = finiteRange([groups.flatMap((g) => g.pts.map((p) => p[1])), [-1.1, 1.1]]);
    const pw = Math.max(100, width - 90), ph = Math.max(100, height - 90);
    const sx = (x1 - x0) / pw, sy = (y1 - y0) / ph, s = Math.max(sx, sy) * 1.05;
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    return { x: [cx - s * pw / 2, cx + s * pw / 2], y: [cy - s * ph / 2, cy + s * ph / 2] };
  }

  function render(sec, D, opts) {
    opts = opts || {};
    const idp = opts.idPrefix || "design";
    const register = opts.register || (() => {});
    const widthOf = (c) => Math.max(300, c.clientWidth - 8);
    const made = [];
    const cellOf = (wide) => { const c = el("div", { class: wide ? "cell wide" : "cell" }); return c; };
    const plotIn = (cell, title, o, data, extra) => {
      const wrap = el("div", { class: "plot" });
      cell.append(wrap);
      const { svgExtra, ...uo } = o;
      const u = new uPlot({ title, width: widthOf(cell), height: o.height || 300, legend: { live: false }, ...uo }, data, wrap);
      if (exp()) exp().attach(u, wrap, title, { svgExtra: o.svgExtra });
      let pts = 0;
      for (const y of data.slice(1)) for (const v of y) if (v != null && Number.isFinite(v)) pts++;
      register({ title, u, wrap, points: pts, ...(extra || {}) });
      made.push({ u, cell });
      return u;
    };

    sec.append(el("h3", { text: "Gain and phase margins" }));
    sec.append(el("p", { class: "note", text: "Each loop broken at one point, in the negative-feedback form 1 + L(z) = 0, on the discrete (zero-order hold) model: the PID inner loop −D1·G1 and the LQR loop K·(zI − Ad)⁻¹·Bd at the duty, the PID outer loop D2·P (P: wheel angle per body-angle reference with the inner loop closed) at the body-angle reference. As MATLAB margin: the margins closest to instability; a negative gain margin means the loop tolerates only a gain decrease (an open-loop unstable plant)." }));
    sec.append(marginsTable(D, `${idp}-margins`));

    const grid = el("div", { class: "grid" });
    sec.append(grid);
    const w = D.omega;
    // The margin markers and the unit circle in the SVG export, as the draw hooks paint them.
    const svgMarker = (g, xv, y0, y1, color, text, row) =>
      `<line x1="${g.num(g.X(xv))}" y1="${g.num(g.T)}" x2="${g.num(g.X(xv))}" y2="${g.num(g.T + g.PH)}" stroke="${color}" stroke-dasharray="3 3"/>` +
      `<line x1="${g.num(g.X(xv))}" y1="${g.num(g.Y(y0))}" x2="${g.num(g.X(xv))}" y2="${g.num(g.Y(y1))}" stroke="${color}" stroke-width="2"/>` +
      `<text x="${g.num(g.X(xv) + 4)}" y="${g.num(g.T + 14 + 14 * row)}" fill="${color}" font-size="11">${g.esc(text)}</text>`;
    const svgH = (g, yv, color) => `<line x1="${g.num(g.L)}" y1="${g.num(g.Y(yv))}" x2="${g.num(g.L + g.PW)}" y2="${g.num(g.Y(yv))}" stroke="${color}" stroke-dasharray="6 4"/>`;
    const magMarks = (g) => svgH(g, 0, "#666") + D.loops.map((l, i) => {
      const m = l.margins;
      return m.phase_crossover_radps == null ? "" : svgMarker(g, m.phase_crossover_radps, interpLog(w, l.magnitude_db, m.phase_crossover_radps), 0, LOOP_COLORS[l.key], `GM ${f4(m.gain_margin_db)} dB`, i);
    }).join("");
    const phaseMarks = (g) => D.loops.map((l, i) => {
      const m = l.margins;
      if (m.gain_crossover_radps == null) return "";
      const at = interpLog(w, l.phase_deg, m.gain_crossover_radps), ref = at - m.phase_margin_deg;
      return svgH(g, ref, LOOP_COLORS[l.key]) + svgMarker(g, m.gain_crossover_radps, at, ref, LOOP_COLORS[l.key], `PM ${f4(m.phase_margin_deg)}°`, i);
    }).join("");
    const circle = (g) => `<ellipse class="unit-circle" cx="${g.num(g.X(0))}" cy="${g.num(g.Y(0))}" rx="${g.num(Math.abs(g.X(1) - g.X(0)))}" ry="${g.num(Math.abs(g.Y(0) - g.Y(1)))}" stroke="#888"/>` +
      `<line x1="${g.num(g.L)}" y1="${g.num(g.Y(0))}" x2="${g.num(g.L + g.PW)}" y2="${g.num(g.Y(0))}" stroke="#bbb"/><line x1="${g.num(g.X(0))}" y1="${g.num(g.T)}" x2="${g.num(g.X(0))}" y2="${g.num(g.T + g.PH)}" stroke="#bbb"/>`;
    const loopSeries = D.loops.map((l) => ({ label: l.label, stroke: LOOP_COLORS[l.key] || "#555", width: 1.5 }));
    const logX = { x: { time: false, distr: 3 } };
    const xAxis = { label: "ω [rad/s]" };

    // Bode magnitude with the gain margin: the distance from |L| to 0 dB at the phase crossover.
    const c1 = cellOf(false); grid.append(c1);
    plotIn(c1, "Bode magnitude of the loops", {
      scales: { ...logX, y: { auto: true } },
      axes: [xAxis, { label: "|L| [dB]", size: 60 }],
      svgExtra: magMarks,
      series: [{ label: "ω [rad/s]" }, ...loopSeries],
      hooks: { draw: [(u) => {
        hline(u, 0, "#666");
        D.loops.forEach((l, i) => {
          const m = l.margins;
          if (m.phase_crossover_radps == null) return;
          const at = interpLog(w, l.magnitude_db, m.phase_crossover_radps);
          marker(u, m.phase_crossover_radps, at, 0, LOOP_COLORS[l.key], `GM ${f4(m.gain_margin_db)} dB`, i);
        });
      }] },
    }, [w, ...D.loops.map((l) => l.magnitude_db)]);

    // Bode phase with the phase margin: the distance from the phase to -180 deg (+ 360 k) at the gain crossover.
    const c2 = cellOf(false); grid.append(c2);
    plotIn(c2, "Bode phase of the loops", {
      scales: { ...logX, y: { auto: true } },
      axes: [xAxis, { label: "arg L [deg]", size: 60 }],
      svgExtra: phaseMarks,
      series: [{ label: "ω [rad/s]" }, ...loopSeries],
      hooks: { draw: [(u) => {
        D.loops.forEach((l, i) => {
          const m = l.margins;
          if (m.gain_crossover_radps == null) return;
          const at = interpLog(w, l.phase_deg, m.gain_crossover_radps);
          const ref = at - m.phase_margin_deg;  // -180 deg + 360 k
          hline(u, ref, LOOP_COLORS[l.key]);
          marker(u, m.gain_crossover_radps, at, ref, LOOP_COLORS[l.key], `PM ${f4(m.phase_margin_deg)}°`, i);
        });
      }] },
    }, [w, ...D.loops.map((l) => l.phase_deg)]);

    // Pole-zero map in the z plane.
    const pz = D.pole_zero;
    const pzGroups = [
      { label: "plant poles (no controller)", pts: pz.plant_poles, color: "#7f7f7f", size: 9, fill: "#fff" },
      { label: "inner loop −D1·G1: open-loop poles", pts: pz.inner_open_poles, color: "#1f77b4", size: 7, fill: "#fff" },
      { label: "inner loop zeros (open and closed)", pts: pz.inner_open_zeros, color: "#9467bd", size: 11, fill: "#fff" },
      { label: "inner loop closed-loop poles", pts: pz.inner_closed_poles, color: "#1f77b4", size: 6, fill: "#1f77b4" },
      { label: "PID cascade closed-loop poles", pts: pz.pid_closed_poles, color: "#2ca02c", size: 7, fill: "#2ca02c" },
      { label: "LQR closed-loop poles", pts: pz.lqr_closed_poles, color: "#d62728", size: 7, fill: "#d62728" },
    ];
    const scatter = (cell, title, groups, extra) => {
      const r = equalRanges(groups, widthOf(cell), 380);
      return plotIn(cell, title, {
        height: 380,
        mode: 1,
        scales: { x: { time: false, range: () => r.x }, y: { range: () => r.y } },
        axes: [{ label: "real part" }, { label: "imaginary part", size: 60 }],
        cursor: { drag: { x: false, y: false } },
        series: [{ label: "real part" }, ...groups.map((g) => ({
          label: g.label, stroke: g.color, paths: () => null, _bbPoints: true,
          points: { show: true, size: g.size, space: 0, stroke: g.color, fill: g.fill, width: 2 },
        }))],
        hooks: { drawAxes: [zPlane] },
        svgExtra: circle,
      }, scatterData(groups), extra);
    };
    const c3 = cellOf(false); grid.append(c3);
    scatter(c3, "Pole-zero map (z plane)", pzGroups);

    // Root locus of 1 + k L(z) = 0 for the inner loop, k = 1 the design gain.
    const lc = D.locus, di = lc.design_index;
    const kmax = lc.gains[lc.gains.length - 1];
    const locusGroups = [
      { label: `closed-loop poles for k from 0 to ${kmax} × the design gain`, pts: lc.poles.flat(), color: "#9ecae1", size: 3, fill: "#9ecae1" },
      { label: "open-loop poles (k = 0)", pts: lc.poles[0], color: "#1f77b4", size: 9, fill: "#fff" },
      { label: "zeros (k → ∞)", pts: pz.inner_open_zeros, color: "#9467bd", size: 11, fill: "#fff" },
      { label: "design gain (k = 1)", pts: lc.poles[di], color: "#d62728", size: 8, fill: "#d62728" },
    ];
    const c4 = cellOf(false); grid.append(c4);
    scatter(c4, "Root locus of the inner loop gain", locusGroups, { designPoles: lc.poles[di] });

    // Linear step responses of both controllers to a wheel-angle reference step.
    const st = D.step;
    const ref = st.t.map(() => st.reference_rad);
    const c5 = cellOf(true); sec.append(c5);
    plotIn(c5, `Linear step responses to a wheel-angle reference step of ${f4(st.reference_rad)} rad`, {
      height: 300,
      scales: { x: { time: false }, y: { auto: true }, th: { auto: true } },
      axes: [{ label: "t [s]" }, { label: "φ [rad]", size: 60 }, { label: "θ [rad]", scale: "th", side: 1, size: 70, grid: { show: false } }],
      series: [{ label: "t [s]" },
        { label: "wheel-angle reference", stroke: "#555", dash: [6, 4], width: 1.5 },
        { label: "PID: wheel angle φ", stroke: LOOP_COLORS.pid_outer, width: 2 },
        { label: "LQR: wheel angle φ", stroke: LOOP_COLORS.lqr, width: 2 },
        { label: "PID: body pitch θ", stroke: LOOP_COLORS.pid_outer, width: 1, dash: [2, 2], scale: "th" },
        { label: "LQR: body pitch θ", stroke: LOOP_COLORS.lqr, width: 1, dash: [2, 2], scale: "th" }],
    }, [st.t, ref, st.pid.phi, st.lqr.phi, st.pid.theta, st.lqr.theta]);

    window.addEventListener("resize", () => { for (const m of made) m.u.setSize({ width: widthOf(m.cell), height: m.u.height }); });
    return made.map((m) => m.u);
  }

  window.bbDesign = { render, marginsTable };

  // The standalone page (balancebot design --html): the data is {title, generator, design}.
  const data = document.getElementById("bb-data");
  if (document.body.dataset.page !== "design" || !data) return;
  const bb = (window.__bb = { plots: [], uplots: [], ready: false, errors: [] });
  try {
    const doc = JSON.parse(data.textContent);
    bb.design = doc.design;
    document.title = doc.title;
    const h = document.getElementById("hdr");
    h.append(el("h1", { text: doc.title }), el("p", { class: "meta", text: `${doc.generator} · control period ${doc.design.dt} s` }));
    const sec = document.getElementById("design");
    sec.append(el("h2", { text: "Controller design" }));
    render(sec, doc.design, { register: (p) => { bb.plots.push({ title: p.title, kind: "uplot", points: p.points, el: p.wrap }); bb.uplots.push(p.u); } });
    bb.ready = true;
  } catch (e) {
    bb.errors.push(String((e && e.stack) || e));
    const p = document.createElement("pre");
    p.className = "warn";
    p.textContent = "The design page could not be drawn: " + e;
    document.body.prepend(p);
    throw e;
  }
})();
