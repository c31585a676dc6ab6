// balancebot plot export (the run report and the design page): per plot a PNG
// (the plot's canvas with its title and legend), an SVG (a vector copy written
// from the plotted data: axes, grid, one <path> per series) and a CSV of the
// data shown (the plotted columns over the current zoom range). Everything is
// made in the page; nothing is fetched.
/* global uPlot */
(function () {
  "use strict";

  const slug = (s) => String(s).toLowerCase().normalize("NFKD").replace(/[^a-z0-9]+/g, "-").replace(/^-|-$/g, "").slice(0, 60) || "plot";

  function download(name, blob) {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  }

  const csvCell = (v) => {
    const s = v == null || (typeof v === "number" && !Number.isFinite(v)) ? "" : String(v);
    return /[",\n]/.test(s) ? '"' + s.replace(/"/g, '""') + '"' : s;
  };
  const xName = (u) => (u.axes[0] && u.axes[0].label) || u.series[0].label || "x";
  const labels = (u) => u.series.slice(1).map((s) => s.label);

  // Rows of u.data inside the x scale: what the plot shows.
  function shownRows(u) {
    const x = u.data[0], { min, max } = u.scales.x, out = [];
    for (let i = 0; i < x.length; i++) {
      if (!(x[i] >= min && x[i] <= max)) continue;
      out.push([x[i], ...u.data.slice(1).map((y) => y[i])]);
    }
    return out;
  }

  function csvText(u, rows) {
    const lines = [[xName(u), ...labels(u)].map(csvCell).join(",")];
    for (const r of rows) lines.push(r.map(csvCell).join(","));
    return lines.join("\n") + "\n";
  }

  // The plot's canvas on white, with its title above and its legend below.
  function pngCanvas(u, title) {
    const src = u.ctx.canvas, k = src.width / u.width;
    const items = u.series.slice(1).map((s, i) => ({ label: s.label, color: strokeOf(u, i + 1) }));
    const ctx0 = document.createElement("canvas").getContext("2d");
    ctx0.font = `${12 * k}px sans-serif`;
    // lay the legend out in rows
    const rowsOfLegend = [];
    let row = [], w = 0;
    for (const it of items) {
      const iw = (34 * k) + ctx0.measureText(it.label).width + 16 * k;
      if (row.length && w + iw > src.width) { rowsOfLegend.push(row); row = []; w = 0; }
      row.push({ ...it, x: w }); w += iw;
    }
    if (row.length) rowsOfLegend.push(row);
    const head = 26 * k, line = 18 * k;
    const c = document.createElement("canvas");
    c.width = src.width;
    c.height = src.height + head + line * rowsOfLegend.length + 6 * k;
    const ctx = c.getContext("2d");
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, c.width, c.height);
    ctx.fillStyle = "#1d2329";
    ctx.font = `600 ${14 * k}px sans-serif`;
    ctx.fillText(title, 8 * k, 18 * k);
    ctx.drawImage(src, 0, head);
    ctx.font = `${12 * k}px sans-serif`;
    rowsOfLegend.forEach((r, ri) => {
      const y = head + src.height + line * (ri + 0.7);
      for (const it of r) {
        ctx.strokeStyle = it.color; ctx.lineWidth = 3 * k;
        ctx.beginPath(); ctx.moveTo(it.x + 8 * k, y - 4 * k); ctx.lineTo(it.x + 34 * k, y - 4 * k); ctx.stroke();
        ctx.fillStyle = "#1d2329";
        ctx.fillText(it.label, it.x + 40 * k, y);
      }
    });
    return c;
  }
  // uPlot keeps a series' colours as functions (self, seriesIdx) => colour.
  const colour = (u, v, i) => (typeof v === "function" ? v(u, i) : v);
  function strokeOf(u, i) {
    const s = u.series[i];
    const c = colour(u, s.stroke, i) || (s.points && colour(u, s.points.stroke, i));
    return typeof c === "string" && c ? c : "#333";
  }

  // ---------- SVG ----------
  const esc = (s) => String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;").replace(/"/g, "&quot;");
  const num = (v) => (Math.round(v * 100) / 100).toString();
  function ticks(min, max, log) {
    if (!(max > min)) return [min];
    if (log) {
      const out = [];
      for (let e = Math.ceil(Math.log10(min) - 1e-9); e <= Math.floor(Math.log10(max) + 1e-9); e++) out.push(Math.pow(10, e));
      return out;
    }
    const raw = (max - min) / 6, p = Math.pow(10, Math.floor(Math.log10(raw)));
    const st = [1, 2, 5, 10].map((m) => m * p).find((v) => v >= raw);
    const out = [];
    for (let v = Math.ceil(min / st) * st; v <= max + 1e-9 * st; v += st) out.push(Math.abs(v) < 1e-12 * st ? 0 : +v.toPrecision(12));
    return out;
  }
  const tickText = (v) => (Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(0) : String(+v.toPrecision(6)));

  // extra({X, Y, L, T, PW, PH}): more SVG inside the plot area (what the plot's draw hooks add:
  // unit circle, margin markers, bands), X(v) and Y(v, scale) mapping data to SVG coordinates.
  function svgText(u, title, extra) {
    const W = u.width, k = u.ctx.canvas.width / u.width;
    const L = u.bbox.left / k, T = u.bbox.top / k, PW = u.bbox.width / k, PH = u.bbox.height / k;
    const series = u.series.slice(1);
    const longest = Math.max(8, ...series.map((s) => String(s.label).length));
    const perRow = Math.max(1, Math.min(4, Math.floor(W / (longest * 6.2 + 44))));
    const legendRows = Math.ceil(series.length / perRow);
    const top = 24, legendTop = T + PH + 50, total = top + legendTop + 18 * legendRows;
    const clipId = "clip-" + slug(title) + "-" + Math.random().toString(36).slice(2, 8);
    const out = [];
    out.push(`<?xml version="1.0" encoding="UTF-8"?>`);
    out.push(`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${total}" viewBox="0 0 ${W} ${total}" font-family="sans-serif" font-size="11">`);
    out.push(`<title>${esc(title)}</title>`);
    out.push(`<rect width="${W}" height="${total}" fill="#fff"/>`);
    out.push(`<text x="8" y="16" font-size="14" font-weight="600">${esc(title)}</text>`);
    out.push(`<g transform="translate(0,${top})">`);
    // grid and tick labels of every scale that has an axis
    const xLog = u.scales.x.distr === 3;
    const X = (v) => u.valToPos(v, "x", true) / k;
    out.push(`<g class="grid" stroke="#e4e4e4" stroke-width="1">`);
    const xt = ticks(u.scales.x.min, u.scales.x.max, xLog);
    for (const v of xt) out.push(`<line x1="${num(X(v))}" y1="${num(T)}" x2="${num(X(v))}" y2="${num(T + PH)}"/>`);
    const yAxes = u.axes.slice(1).filter((a) => a.show !== false);
    const yKeys = [...new Set(yAxes.map((a) => a.scale || "y"))];
    const yt = {};
    for (const key of yKeys) {
      const sc = u.scales[key];
      if (!sc || sc.min == null) continue;
      yt[key] = ticks(sc.min, sc.max, sc.distr === 3);
      if (key === yKeys[0]) for (const v of yt[key]) { const y = u.valToPos(v, key, true) / k; out.push(`<line x1="${num(L)}" y1="${num(y)}" x2="${num(L + PW)}" y2="${num(y)}"/>`); }
    }
    out.push(`</g>`);
    out.push(`<rect class="plot-area" x="${num(L)}" y="${num(T)}" width="${num(PW)}" height="${num(PH)}" fill="none" stroke="#888"/>`);
    out.push(`<g class="axes" fill="#444">`);
    for (const v of xt) out.push(`<text x="${num(X(v))}" y="${num(T + PH + 14)}" text-anchor="middle">${esc(tickText(v))}</text>`);
    out.push(`<text x="${num(L + PW / 2)}" y="${num(T + PH + 30)}" text-anchor="middle">${esc(xName(u))}</text>`);
    yKeys.forEach((key, ai) => {
      if (!yt[key]) return;
      const right = ai > 0, ax = right ? L + PW + 4 : L - 4;
      for (const v of yt[key]) {
        const y = u.valToPos(v, key, true) / k;
        out.push(`<text x="${num(ax)}" y="${num(y + 4)}" text-anchor="${right ? "start" : "end"}">${esc(tickText(v))}</text>`);
      }
      const lab = (yAxes.find((a) => (a.scale || "y") === key) || {}).label;
      if (lab) {
        const lx = right ? L + PW + 50 : 12;
        out.push(`<text x="${lx}" y="${num(T + PH / 2)}" text-anchor="middle" transform="rotate(-90 ${lx} ${num(T + PH / 2)})">${esc(lab)}</text>`);
      }
    });
    out.push(`</g>`);
    // one path per series, clipped to the plot area
    out.push(`<clipPath id="${clipId}"><rect x="${num(L)}" y="${num(T)}" width="${num(PW)}" height="${num(PH)}"/></clipPath>`);
    out.push(`<g clip-path="url(#${clipId})" fill="none">`);
    if (extra) out.push(extra({ X, Y: (v, key) => u.valToPos(v, key || "y", true) / k, L, T, PW, PH, num, esc }));
    const x = u.data[0], { min, max } = u.scales.x;
    series.forEach((s, i) => {
      const y = u.data[i + 1], key = s.scale || "y", color = strokeOf(u, i + 1);
      const dots = s._bbPoints;
      let d = "";
      let pen = false;
      for (let j = 0; j < x.length; j++) {
        const v = y[j];
        if (v == null || !Number.isFinite(v) || !(x[j] >= min && x[j] <= max)) { pen = false; continue; }
        const px = num(X(x[j])), py = num(u.valToPos(v, key, true) / k);
        if (dots) d += `M${px} ${py}m-3 0a3 3 0 1 0 6 0a3 3 0 1 0 -6 0`;
        else { d += (pen ? "L" : "M") + px + " " + py; pen = true; }
      }
      const dash = Array.isArray(s.dash) && s.dash.length ? ` stroke-dasharray="${s.dash.join(" ")}"` : "";
      const pf = dots && s.points ? colour(u, s.points.fill, i + 1) : null;
      const fill = typeof pf === "string" && pf !== "#fff" ? ` fill="${esc(pf)}"` : "";
      out.push(`<path class="series" data-series="${esc(s.label)}" d="${d}" stroke="${esc(color)}" stroke-width="${s.width || 1.5}"${dash}${fill}/>`);
    });
    out.push(`</g>`);
    // legend
    out.push(`<g class="legend">`);
    series.forEach((s, i) => {
      const lx = 8 + (i % perRow) * (W / perRow), ly = legendTop + 18 * Math.floor(i / perRow);
      out.push(`<line x1="${num(lx)}" y1="${ly - 4}" x2="${num(lx + 24)}" y2="${ly - 4}" stroke="${esc(strokeOf(u, i + 1))}" stroke-width="3"/>`);
      out.push(`<text x="${num(lx + 30)}" y="${ly}">${esc(s.label)}</text>`);
    });
    out.push(`</g></g></svg>`);
    return out.join("\n") + "\n";
  }

  // Adds PNG / SVG / CSV buttons above the plot `u` (inside `wrap`).
  // opts.rows(): the rows of the CSV ([x, y1, y2, ...]); default: u.data inside the x scale.
  function attach(u, wrap, title, opts) {
    opts = opts || {};
    const bar = document.createElement("div");
    bar.className = "export";
    const name = slug(title);
    const mk = (kind, text, fn) => {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = text;
      b.title = `Save this plot as ${kind.toUpperCase()}`;
      b.dataset.export = kind;
      b.addEventListener("click", fn);
      bar.append(b);
    };
    mk("png", "PNG", () => pngCanvas(u, title).toBlob((b) => download(name + ".png", b), "image/png"));
    mk("svg", "SVG", () => download(name + ".svg", new Blob([svgText(u, title, opts.svgExtra)], { type: "image/svg+xml" })));
    mk("csv", "CSV", () => download(name + ".csv", new Blob([csvText(u, opts.rows ? opts.rows() : shownRows(u))], { type: "text/csv" })));
    wrap.prepend(bar);
    return bar;
  }

  // A PNG button for a plot drawn on a plain canvas (the top views).
  function attachCanvas(canvas, wrap, title) {
    const bar = document.createElement("div");
    bar.className = "export";
    const b = document.createElement("button");
    b.type = "button";
    b.textContent = "PNG";
    b.title = "Save this plot as PNG";
    b.dataset.export = "png";
    b.addEventListener("click", () => {
      const c = document.createElement("canvas");
      c.width = canvas.width; c.height = canvas.height;
      const ctx = c.getContext("2d");
      ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, c.width, c.height);
      ctx.drawImage(canvas, 0, 0);
      c.toBlob((bl) => download(slug(title) + ".png", bl), "image/png");
    });
    bar.append(b);
    wrap.prepend(bar);
    return bar;
  }

  window.bbPlotExport = { attach, attachCanvas, csvText, svgText, shownRows, slug };
})();
