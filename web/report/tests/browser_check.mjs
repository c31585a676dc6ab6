// Opens a balancebot report in headless Chromium (Debian's /usr/bin/chromium,
// never a downloaded browser) and checks it the way a person would look at it:
// no console errors, no network requests, every plot drawn with data, the
// replay moves after Play; on request the exports (PNG, SVG, CSV), the print
// stylesheet, the corner insets and the design section. Saves a screenshot.
import { chromium } from "playwright-core";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

// usage: node browser_check.mjs REPORT.html SCREENSHOT.png [flags] [--and REPORT.html SCREENSHOT.png [flags]]...
//        a group may instead be: --design-page DESIGN.html DESIGN.json SCREENSHOT.png
// All groups are checked in one browser session.
const groups = [[]];
for (const a of process.argv.slice(2)) { if (a === "--and") groups.push([]); else groups[groups.length - 1].push(a); }
if (groups.some((g) => g.length < 2)) {
  console.error("usage: node browser_check.mjs REPORT.html SCREENSHOT.png [--expect-step] [--expect-path] [--runs N] ... [--and REPORT.html SCREENSHOT.png ...]");
  process.exit(2);
}
const executablePath = process.env.BB_CHROMIUM || "/usr/bin/chromium";
const userDataDir = mkdtempSync(join(tmpdir(), "bb-chromium-"));
// Removed however the check ends: passed, failed (process.exit), or thrown
// before its try block (a browser that does not start).
process.on("exit", () => rmSync(userDataDir, { recursive: true, force: true }));
const failures = [];
const fail = (m) => { failures.push(m); console.error("FAIL: " + m); };

// Clicks an export button and returns the downloaded file's bytes and name.
async function exportOf(page, button) {
  const [download] = await Promise.all([page.waitForEvent("download", { timeout: 15000 }), button.click()]);
  const path = await download.path();
  return { name: download.suggestedFilename(), bytes: readFileSync(path) };
}

// PNG, SVG and CSV of one time plot zoomed to the middle fifth of the run, and the
// PNG of the top view: the files a person gets, checked for content.
async function checkExports(page) {
  const idx = await page.evaluate(() => {
    const i = window.__bb.plots.findIndex((p) => p.u && p.rows && p.el.closest("#timeseries"));
    const u = window.__bb.plots[i].u, x = u.data[0];
    const a = x[0] + 0.4 * (x[x.length - 1] - x[0]), b = x[0] + 0.6 * (x[x.length - 1] - x[0]);
    u.setScale("x", { min: a, max: b });
    return i;
  });
  const info = await page.evaluate((i) => {
    const p = window.__bb.plots[i], u = p.u, { min, max } = u.scales.x;
    // the samples of the run inside the zoom range, counted from the page's data (not the plot's)
    const t = window.__bb.column(0, "t");
    let n = 0;
    for (const v of t) if (v >= min && v <= max) n++;
    return { title: p.title, labels: u.series.slice(1).map((s) => s.label), xlabel: u.axes[0].label, n, min, max };
  }, idx);
  const bar = (kind) => page.locator(`#timeseries .plot`).nth(0).locator(`.export button[data-export=${kind}]`);
  const sameFirst = await page.evaluate((i) => window.__bb.plots[i].el === document.querySelector("#timeseries .plot"), idx);
  if (!sameFirst) fail("the first time plot is not the one checked");
  const png = await exportOf(page, bar("png"));
  const magic = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
  if (!magic.every((b, k) => png.bytes[k] === b)) fail(`PNG export of "${info.title}" is not a PNG (${png.bytes.subarray(0, 8).toString("hex")})`);
  if (png.bytes.length < 8000) fail(`PNG export of "${info.title}" is only ${png.bytes.length} bytes`);
  if (!/\.png$/.test(png.name)) fail(`PNG export named ${png.name}`);
  const svg = await exportOf(page, bar("svg"));
  const parsed = await page.evaluate((text) => {
    const doc = new DOMParser().parseFromString(text, "image/svg+xml");
    if (doc.querySelector("parsererror")) return { error: doc.querySelector("parsererror").textContent };
    const paths = [...doc.querySelectorAll("path.series")];
    return { root: doc.documentElement.nodeName, series: paths.map((p) => p.getAttribute("data-series")), drawn: paths.map((p) => (p.getAttribute("d").match(/[ML]/g) || []).length),
      strokes: paths.map((p) => p.getAttribute("stroke")) };
  }, svg.bytes.toString("utf8"));
  if (parsed.error) fail(`SVG export does not parse: ${parsed.error}`);
  else {
    if (parsed.root !== "svg") fail(`SVG export's root is ${parsed.root}`);
    if (JSON.stringify(parsed.series) !== JSON.stringify(info.labels)) fail(`SVG series ${JSON.stringify(parsed.series)} != plot series ${JSON.stringify(info.labels)}`);
    if (!parsed.drawn.some((n) => n > 10)) fail(`SVG paths are empty: ${parsed.drawn}`);
    // each series in its plot's colour (a colour, not uPlot's colour function)
    const plotColours = await page.evaluate((i) => { const u = window.__bb.plots[i].u; return u.series.slice(1).map((s, k) => (typeof s.stroke === "function" ? s.stroke(u, k + 1) : s.stroke)); }, idx);
    if (JSON.stringify(parsed.strokes) !== JSON.stringify(plotColours)) fail(`SVG strokes ${JSON.stringify(parsed.strokes)} != plot colours ${JSON.stringify(plotColours)}`);
  }
  const csv = (await exportOf(page, bar("csv"))).bytes.toString("utf8").trimEnd().split("\n");
  const header = csv[0].split(",");
  if (JSON.stringify(header) !== JSON.stringify([info.xlabel, ...info.labels])) fail(`CSV header ${csv[0]} != ${[info.xlabel, ...info.labels].join(",")}`);
  if (csv.length - 1 !== info.n) fail(`CSV has ${csv.length - 1} rows, the zoom range [${info.min}, ${info.max}] holds ${info.n} samples`);
  const t0 = Number(csv[1].split(",")[0]), t1 = Number(csv[csv.length - 1].split(",")[0]);
  if (!(t0 >= info.min && t1 <= info.max)) fail(`CSV rows span [${t0}, ${t1}], outside the zoom [${info.min}, ${info.max}]`);
  if (await page.locator("#path .export button").count()) {
    const top = await exportOf(page, page.locator("#path .export button[data-export=png]").first());
    if (!magic.every((b, k) => top.bytes[k] === b) || top.bytes.length < 8000) fail(`top view PNG: ${top.bytes.length} bytes`);
  }
  console.log(`exports of "${info.title}": PNG ${png.bytes.length} B, SVG ${svg.bytes.length} B with ${parsed.series ? parsed.series.length : 0} series, CSV ${csv.length - 1} rows (zoom holds ${info.n})`);
  await page.evaluate((i) => window.__bb.plots[i].u.over.dispatchEvent(new MouseEvent("dblclick", { bubbles: true })), idx);
}

// The print stylesheet: no buttons or controls, one column, plots as wide as the page.
async function checkPrint(page) {
  await page.emulateMedia({ media: "print" });
  await page.waitForTimeout(200);
  const p = await page.evaluate(() => {
    const shown = (e) => getComputedStyle(e).display !== "none" && e.getClientRects().length > 0;
    const visible = [...document.querySelectorAll(".export, .controls, button, input, select")].filter(shown).map((e) => e.className || e.tagName);
    const grid = document.querySelector(".grid");
    const cols = grid ? getComputedStyle(grid).gridTemplateColumns.split(" ").length : 1;
    const u = window.__bb.uplots[0];
    return { visible, cols, plot: u ? u.width : 0, main: document.querySelector("main").clientWidth };
  });
  if (p.visible.length) fail(`print shows controls: ${p.visible.slice(0, 5).join(", ")}`);
  if (p.cols !== 1) fail(`print lays the plots out in ${p.cols} columns`);
  if (!(p.plot >= 0.9 * p.main - 40)) fail(`print: a plot is ${p.plot} px wide on a ${p.main} px page`);
  await page.emulateMedia({ media: "screen" });
  await page.waitForTimeout(100);
  console.log(`print: controls hidden, ${p.cols} column, plot ${p.plot} px of ${p.main} px`);
}

const context = await chromium.launchPersistentContext(userDataDir, {
  acceptDownloads: true,
  executablePath,
  headless: true,
  viewport: { width: 1400, height: 900 },
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});

// The page of `balancebot design --html`: no console errors, no network requests,
// the five plots (Bode magnitude and phase, pole-zero map, root locus, step
// responses) drawn with their series, the margins table equal to
// `balancebot design --json`'s margins (DESIGN.json), and the root locus at the
// design gain equal to the inner loop's closed-loop poles.
async function checkDesignPage(page_, json, shot) {
  const want = JSON.parse(readFileSync(json, "utf8"));
  const page = await context.newPage();
  try {
    const url = pathToFileURL(resolve(page_)).href;
    const consoleErrors = [], requests = [];
    page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
    page.on("pageerror", (e) => consoleErrors.push(String(e)));
    page.on("request", (r) => { if (r.url() !== url) requests.push(r.url()); });
    await page.goto(url, { waitUntil: "load" });
    await page.waitForFunction(() => window.__bb && (window.__bb.ready || window.__bb.errors.length), null, { timeout: 30000 });
    const errs = await page.evaluate(() => window.__bb.errors);
    if (errs.length) { fail("the design page failed to draw: " + errs.join("; ")); return; }

    const plots = await page.evaluate(() => window.__bb.plots.map((p, i) => {
      const u = window.__bb.uplots[i];
      const c = p.el.querySelector("canvas"), d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let ink = 0;
      for (let k = 0; k < d.length; k += 16) if (d[k + 3] > 0 && (d[k] < 200 || d[k + 1] < 200 || d[k + 2] < 200)) ink++;
      return { title: p.title, points: p.points, ink, series: u.series.slice(1).map((s) => s.label) };
    }));
    const expect = [
      [/^Bode magnitude/, ["PID inner loop", "PID outer loop", "LQR loop"]],
      [/^Bode phase/, ["PID inner loop", "PID outer loop", "LQR loop"]],
      [/^Pole-zero map/, ["plant poles", "inner loop zeros", "PID cascade closed-loop poles", "LQR closed-loop poles"]],
      [/^Root locus/, ["closed-loop poles for k", "open-loop poles (k = 0)", "design gain (k = 1)"]],
      [/^Linear step responses/, ["PID: wheel angle", "LQR: wheel angle", "wheel-angle reference"]],
    ];
    if (plots.length !== expect.length) fail(`${plots.length} plots, expected ${expect.length}: ${plots.map((p) => p.title).join(" | ")}`);
    for (const [re, series] of expect) {
      const p = plots.find((q) => re.test(q.title));
      if (!p) { fail(`no plot ${re}`); continue; }
      if (!(p.points > 0) || p.ink < 50) fail(`plot "${p.title}" looks empty (${p.points} points, ${p.ink} dark samples)`);
      for (const s of series) if (!p.series.some((l) => l.startsWith(s))) fail(`plot "${p.title}" lacks series "${s}": ${p.series.join(" | ")}`);
    }

    // The margins table against design --json (the page shows 4 significant digits).
    const table = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll("#design-margins tbody tr")].map((tr) =>
      [tr.dataset.loop, Object.fromEntries([...tr.querySelectorAll("td")].map((td) => [td.className, td.textContent]))])));
    const loops = { pid_inner: want.pid.inner_loop_margins, pid_outer: want.pid.outer_loop_margins, lqr: want.lqr.loop_margins };
    const cols = { "gm-db": "gain_margin_db", "gm-abs": "gain_margin_abs", "w-pc": "phase_crossover_radps", pm: "phase_margin_deg", "w-gc": "gain_crossover_radps" };
    for (const [key, m] of Object.entries(loops)) {
      if (!table[key]) { fail(`margins table lacks ${key}`); continue; }
      for (const [cls, k] of Object.entries(cols)) {
        const shown = table[key][cls], v = m[k];
        if (v === null) { if (shown !== "none") fail(`${key} ${k}: page "${shown}", json null`); continue; }
        if (!(Math.abs(Number(shown) - v) <= 5e-4 * Math.abs(v))) fail(`${key} ${k}: page "${shown}", design --json ${v}`);
      }
    }
    // The root locus at k = 1 is the inner loop's closed loop (state space), and all points are on the page.
    const locus = await page.evaluate(() => {
      const D = window.__bb.design, lc = D.locus;
      const a = lc.poles[lc.design_index], b = D.pole_zero.inner_closed_poles;
      let worst = 0;
      for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.hypot(a[i][0] - b[i][0], a[i][1] - b[i][1]));
      return { k: lc.gains[lc.design_index], n: a.length, m: b.length, worst, points: lc.poles.flat().length };
    });
    if (locus.k !== 1 || locus.n !== locus.m || !(locus.worst < 1e-6)) fail(`root locus at the design gain: ${JSON.stringify(locus)}`);
    // Exports of the Bode magnitude plot: a path per loop in the SVG, the frequency grid in the CSV.
    const bode = page.locator(".plot").nth(0);
    const svg = (await exportOf(page, bode.locator("button[data-export=svg]"))).bytes.toString("utf8");
    const svgSeries = await page.evaluate((text) => {
      const doc = new DOMParser().parseFromString(text, "image/svg+xml");
      return doc.querySelector("parsererror") ? null : [...doc.querySelectorAll("path.series")].map((q) => q.getAttribute("data-series"));
    }, svg);
    const bodeSeries = plots.find((q) => /^Bode magnitude/.test(q.title)).series;
    if (JSON.stringify(svgSeries) !== JSON.stringify(bodeSeries)) fail(`design SVG series ${JSON.stringify(svgSeries)} != ${JSON.stringify(bodeSeries)}`);
    const csv = (await exportOf(page, bode.locator("button[data-export=csv]"))).bytes.toString("utf8").trimEnd().split("\n");
    const nOmega = await page.evaluate(() => window.__bb.design.omega.length);
    if (csv.length - 1 !== nOmega || !csv[0].startsWith("ω [rad/s],PID inner loop")) fail(`design CSV: ${csv.length - 1} rows (grid ${nOmega}), header ${csv[0]}`);
    await page.screenshot({ path: shot, fullPage: true });
    for (const e of consoleErrors) fail("console error: " + e);
    for (const r of requests) if (!/^blob:/.test(r)) fail("network request: " + r);
    console.log(JSON.stringify({ page: page_, plots: plots.map((p) => p.title), margins: table, locus }));
  } finally {
    await page.close();
  }
}

// The first time plot (#timeseries): how many pixels of its plotting area are
// coloured like a series (saturated, opaque), and how many of the whole
// canvas (the axes' tick labels are on it too) differ from those kept by the
// last call with `keep` (the canvas is kept in the page, not copied out).
function plotPixels(page, keep) {
  return page.evaluate((keep) => {
    const u = window.__bb.uplots.find((q) => q.root.closest("#timeseries"));
    const { left, top, width, height } = u.bbox;
    const d = u.ctx.getImageData(left, top, width, height).data;
    let ink = 0;
    for (let i = 0; i < d.length; i += 4)
      if (d[i + 3] > 128 && Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) > 60) ink++;
    const all = u.ctx.getImageData(0, 0, u.ctx.canvas.width, u.ctx.canvas.height).data;
    const kept = window.__bbKeptPixels;
    let changed = 0;
    if (kept && kept.length === all.length)
      for (let i = 0; i < all.length; i += 4)
        if (all[i] !== kept[i] || all[i + 1] !== kept[i + 1] || all[i + 2] !== kept[i + 2] || all[i + 3] !== kept[i + 3]) changed++;
    if (keep) window.__bbKeptPixels = all;
    return { ink, changed: changed / (all.length / 4), title: u.root.querySelector(".u-title").textContent, min: u.scales.x.min, max: u.scales.x.max };
  }, keep);
}

async function checkDragZoom(page) {
  const over = await page.$("#timeseries .plot .u-over");
  if (!over) { fail("no time plot to zoom"); return; }
  await over.scrollIntoViewIfNeeded();
  const before = await plotPixels(page, true);
  const box = await over.boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height / 2, { steps: 5 });
  await page.mouse.up();
  await page.waitForTimeout(200);
  const after = await plotPixels(page, false);
  const share = after.changed;
  console.log(`drag zoom of "${after.title}": x [${before.min}, ${before.max}] -> [${after.min.toFixed(3)}, ${after.max.toFixed(3)}], ` +
    `series pixels ${before.ink} -> ${after.ink}, ${(100 * share).toFixed(1)} % of the pixels changed`);
  if (!(after.max - after.min < 0.5 * (before.max - before.min))) fail(`dragging across "${after.title}" did not zoom it: x [${after.min}, ${after.max}]`);
  if (!(share > 0.01)) fail(`the zoom of "${after.title}" did not redraw it (${(100 * share).toFixed(2)} % of the pixels changed)`);
  if (!(after.ink >= Math.max(50, 0.25 * before.ink))) fail(`the zoom blanked "${after.title}": ${before.ink} series pixels before, ${after.ink} after`);
}

async function checkReport(report, shot, flags) {
  const page = await context.newPage();
  try {
    const url = pathToFileURL(resolve(report)).href;
    const consoleErrors = [];
    const requests = [];
    page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
    page.on("pageerror", (e) => consoleErrors.push(String(e)));
    page.on("request", (r) => { if (r.url() !== url) requests.push(r.url()); });
    const t0 = Date.now();
    await page.goto(url, { waitUntil: "load" });
    await page.waitForFunction(() => window.__bb && (window.__bb.ready || window.__bb.errors.length), null, { timeout: 60000 });
    const pageErrors = await page.evaluate(() => window.__bb.errors);
    if (pageErrors.length) throw new Error("the report failed to draw: " + pageErrors.join("; ") + " " + consoleErrors.join("; "));
    const loadMs = Date.now() - t0;

    const plots = await page.evaluate(() => window.__bb.plots.map((p) => ({ title: p.title, kind: p.kind, points: p.points })));
    if (plots.length === 0) fail("no plots on the page");
    for (const p of plots) if (!(p.points > 0)) fail(`plot "${p.title}" has no data`);
    // Every canvas actually has drawn pixels (not blank): count non-white pixels.
    const blank = await page.evaluate(() => {
      const out = [];
      for (const p of window.__bb.plots) {
        const c = p.el.tagName === "CANVAS" ? p.el : p.el.querySelector("canvas");
        if (!c) { out.push(p.title + " (no canvas)"); continue; }
        const ctx = c.getContext("2d");
        const d = ctx.getImageData(0, 0, c.width, c.height).data;
        let ink = 0;
        for (let i = 0; i < d.length; i += 16) if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) ink++;
        if (ink < 50) out.push(`${p.title} (${ink} dark samples)`);
      }
      return out;
    });
    for (const b of blank) fail(`plot looks empty: ${b}`);
    const titles = plots.map((p) => p.title);
    if (flags.includes("--expect-step") && !titles.some((t) => t.startsWith("Step response"))) fail("no step response plot");
    if (flags.includes("--expect-prediction")) {
      // the linear model's prediction is drawn on the step plot: it starts from
      // the signal's initial value at the step instant and stays finite
      const pred = await page.evaluate(() => {
        const u = window.__bb.uplots.find((q) => q.series.some((s) => /^linear model/.test(s.label)));
        if (!u) return null;
        const k = u.series.findIndex((s) => /^linear model/.test(s.label));
        const ys = u.data[k].filter((v) => v != null);
        // how far the prediction is from the run's signal (series 1), relative to the step's size
        let worst = 0, lo = Infinity, hi = -Infinity;
        for (let i = 0; i < u.data[1].length; i++) {
          const a = u.data[1][i], b = u.data[k][i];
          if (a == null || b == null || !Number.isFinite(a) || !Number.isFinite(b)) continue;
          worst = Math.max(worst, Math.abs(a - b));
          lo = Math.min(lo, a); hi = Math.max(hi, a);
        }
        return { n: ys.length, finite: ys.every(Number.isFinite), label: u.series[k].label, rel: worst / Math.max(hi - lo, 1e-9) };
      });
      if (!pred) fail("no linear model prediction on the step plot");
      else if (!(pred.n > 10 && pred.finite)) fail(`linear model prediction has ${pred.n} points (finite: ${pred.finite})`);
      else {
        console.log(`prediction "${pred.label}": largest deviation from the run ${(100 * pred.rel).toFixed(1)} % of the response's range`);
        if (!/the run's (wheel|body)-angle reference/.test(pred.label)) fail(`the prediction is not driven by the run's reference: "${pred.label}"`);
        if (!(pred.rel < 0.4)) fail(`the linear model's prediction is ${(100 * pred.rel).toFixed(1)} % of the range away from the run`);
      }
    }
    if (flags.includes("--expect-path") && !titles.some((t) => t.startsWith("top view"))) fail("no top view of the path");
    if (flags.includes("--expect-crosstrack") && !titles.some((t) => t.startsWith("Cross-track error"))) fail("no cross-track error plot");
    const ii = flags.indexOf("--expect-insets");
    if (ii >= 0) {
      // one zoomed inset per corner, each with truth samples inside its +-5 cm window
      const insets = await page.evaluate(() => window.__bb.plots.filter((p) => p.title.startsWith("corner inset")).map((p) => ({ title: p.title, points: p.points, half: p.half })));
      if (insets.length !== Number(flags[ii + 1])) fail(`${insets.length} corner insets, expected ${flags[ii + 1]}`);
      for (const q of insets) if (q.half !== 0.05) fail(`${q.title}: window ±${q.half} m, expected ±0.05 m (the truth passes the corner farther than 4 cm)`);
    }
    // Legends name the series in words: no label is a bare telemetry column name.
    const columnLabels = await page.evaluate(() => {
      const cols = new Set(Object.keys(JSON.parse(document.getElementById("bb-data").textContent).units || {}));
      const out = [];
      for (const p of window.__bb.plots) if (p.u) for (const s of p.u.series.slice(1)) if (cols.has(s.label) || /\b(true|ref|odo)_[a-z]/.test(s.label)) out.push(`${p.title}: ${s.label}`);
      return out;
    });
    for (const l of columnLabels) fail(`legend shows a column name: ${l}`);
    const di = flags.indexOf("--expect-design");
    if (di >= 0) {
      // the design section's margins table equals balancebot design --json of the same configuration
      const want = JSON.parse(readFileSync(flags[di + 1], "utf8"));
      const table = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll("#design-0-margins tbody tr")].map((tr) =>
        [tr.dataset.loop, Object.fromEntries([...tr.querySelectorAll("td")].map((td) => [td.className, td.textContent]))])));
      const loops = { pid_inner: want.pid.inner_loop_margins, pid_outer: want.pid.outer_loop_margins, lqr: want.lqr.loop_margins };
      for (const [key, m] of Object.entries(loops)) {
        const row = table[key];
        if (!row) { fail(`design section lacks the ${key} margins`); continue; }
        for (const [cls, k] of [["gm-db", "gain_margin_db"], ["pm", "phase_margin_deg"], ["w-gc", "gain_crossover_radps"]])
          if (!(Math.abs(Number(row[cls]) - m[k]) <= 5e-4 * Math.abs(m[k]))) fail(`design section ${key} ${k}: "${row[cls]}" vs design --json ${m[k]}`);
      }
      for (const t of ["design: Bode magnitude", "design: Bode phase", "design: Pole-zero map", "design: Root locus", "design: Linear step responses"])
        if (!titles.some((x) => x.startsWith(t))) fail(`design section lacks "${t}"`);
    }

    // The headline leads the page: at most 10 lines per run, the first naming the
    // scenario, pass/fail verdicts matching the summary, above the metrics.
    const head = await page.evaluate(() => {
      const boxes = [...document.querySelectorAll("#headline .headline")];
      const first = document.querySelector("main > section");
      return { n: boxes.length, first: first && first.id, lines: boxes.map((b) => [...b.querySelectorAll(".hl")].map((l) => ({ text: l.textContent, cls: l.className }))),
        metricsOpen: [...document.querySelectorAll("#summary details")].some((d) => d.open), };
    });
    if (head.first !== "headline") fail(`the first section is ${head.first}, not the headline`);
    if (head.n < 1) fail("no headline");
    for (const lines of head.lines) {
      if (lines.length < 2 || lines.length > 10) fail(`headline has ${lines.length} lines (2..10)`);
      for (const l of lines.slice(2)) if (!/^(PASS|FAIL)/.test(l.text)) fail(`headline line without a verdict: ${l.text}`);
    }
    if (head.metricsOpen) fail("the full metrics are not collapsed");
    // The verdict lines are the program's verdict on each run (run_verdict, carried in
    // the data), in its order: the one a sweep counts a success by.
    const verdicts = await page.evaluate(() => JSON.parse(document.getElementById("bb-data").textContent).runs.map((r) => r.verdict));
    head.lines.forEach((lines, i) => {
      const checks = ((verdicts[i] && verdicts[i].checks) || []).slice(0, Math.max(0, lines.length - 2));
      const shown = lines.slice(2).map((l) => l.text.startsWith("PASS"));
      if (shown.length !== Math.min(8, ((verdicts[i] && verdicts[i].checks) || []).length) || checks.some((c, k) => c.pass !== shown[k] || !lines[k + 2].text.includes(c.label)))
        fail(`headline ${i} does not show the run's verdict: ${JSON.stringify(lines)} vs ${JSON.stringify(verdicts[i])}`);
    });
    const hi = flags.indexOf("--expect-headline");
    if (hi >= 0) {
      // e.g. --expect-headline "completed|PASSstayed up" : each |-separated text must be a headline line
      for (const want of flags[hi + 1].split("|"))
        if (!head.lines.some((ls) => ls.some((l) => l.text.startsWith(want)))) fail(`headline lacks "${want}": ${JSON.stringify(head.lines)}`);
    }
    const ei = flags.indexOf("--expect-events");
    if (ei >= 0) {
      // the decoded event list: at least N rows, names not codes, the same as the telemetry's changes
      const ev = await page.evaluate(() => [...document.querySelectorAll("#event-list tbody tr")].map((tr) => [...tr.cells].map((c) => c.textContent)));
      if (ev.length < Number(flags[ei + 1])) fail(`event list has ${ev.length} rows, expected >= ${flags[ei + 1]}`);
      for (const row of ev) if (row.some((c) => /^(mode|reason) \d+$/.test(c))) fail(`undecoded event: ${row.join(" ")}`);
      const want = flags[ei + 2];
      if (want && !ev.some((row) => row.join(" ").includes(want))) fail(`no event "${want}" in ${JSON.stringify(ev)}`);
      // the shaded bands of the modes other than armed (the run starts disarmed)
      const bands = await page.evaluate(() => window.__bb.bands || []);
      if (!bands.length || bands[0][0] !== 0 && bands[0][0] > 0.05) fail(`no safety band from the start: ${JSON.stringify(bands)}`);
    }
    const ri = flags.indexOf("--runs");
    if (ri >= 0) {
      const n = await page.evaluate(() => document.querySelector("#summary table").tHead.rows[0].cells.length - 1);
      if (n !== Number(flags[ri + 1])) fail(`summary table shows ${n} runs, expected ${flags[ri + 1]}`);
    }

    // Replay: Play, wait, the time and the slider have moved; Pause stops it.
    const before = await page.evaluate(() => ({ t: window.__bb.replay.time(), s: document.getElementById("slider").value }));
    await page.selectOption("#speed", "5");
    await page.click("#play");
    await page.waitForTimeout(1200);
    const during = await page.evaluate(() => ({ t: window.__bb.replay.time(), s: document.getElementById("slider").value, label: document.getElementById("replay-time").textContent }));
    if (!(during.t > before.t)) fail(`replay did not move: t ${before.t} -> ${during.t}`);
    if (during.s === before.s) fail("replay slider did not move");
    await page.click("#play");  // pause
    const paused = await page.evaluate(() => window.__bb.replay.time());
    await page.waitForTimeout(400);
    if ((await page.evaluate(() => window.__bb.replay.time())) !== paused) fail("pause did not stop the replay");
    // The slider drives the replay too.
    await page.evaluate(() => { const s = document.getElementById("slider"); s.value = String(Math.floor(Number(s.max) / 2)); s.dispatchEvent(new Event("input")); });
    const mid = await page.evaluate(() => window.__bb.replay.index());
    const max = await page.evaluate(() => Number(document.getElementById("slider").max));
    if (mid !== Math.floor(max / 2)) fail(`slider set index ${Math.floor(max / 2)}, replay shows ${mid}`);

    // Zoom the first time plot by dragging across it: it is drawn again for
    // the new range with its lines. Compared by the pixels before and after:
    // the picture changed (the time axis at least), and the plotting area
    // still has the series' coloured pixels (grid, axes and bands are grey or
    // pale), as many as a quarter of those before.
    await checkDragZoom(page);
    // Responsiveness: zoom every time plot in to a tenth of the run and out
    // again; each redraw decimates the full-rate data anew.
    const zoomMs = await page.evaluate(async () => {
      const us = window.__bb.uplots;
      const frame = () => new Promise((r) => requestAnimationFrame(() => r()));
      const t0 = performance.now();
      for (const u of us) { const x = u.data[0]; u.setScale("x", { min: x[0], max: x[0] + (x[x.length - 1] - x[0]) / 10 }); }
      await frame();
      const t1 = performance.now();
      for (const u of us) u.over.dispatchEvent(new MouseEvent("dblclick", { bubbles: true }));
      await frame();
      return { zoomIn: Math.round(t1 - t0), zoomOut: Math.round(performance.now() - t1), plots: us.length };
    });
    const stillDrawn = await page.evaluate(() => window.__bb.uplots.every((u) => u.data[0].length > 1));
    if (!stillDrawn) fail("a plot lost its data after zooming");
    if (flags.includes("--check-exports")) await checkExports(page);
    if (flags.includes("--check-print")) await checkPrint(page);
    await page.screenshot({ path: shot, fullPage: true });
    for (const e of consoleErrors) fail("console error: " + e);
    for (const r of requests) if (!/^blob:/.test(r)) fail("network request: " + r);
    console.log(JSON.stringify({ report, loadMs, zoomMs, plots: plots.length, replay: during.label, consoleErrors: consoleErrors.length, requests: requests.length }));
  } finally {
    await page.close();
  }
}

try {
  for (const g of groups) {
    const before = failures.length;
    if (g[0] === "--design-page") await checkDesignPage(g[1], g[2], g[3]);
    else await checkReport(g[0], g[1], g.slice(2));
    if (failures.length > before) console.error(`${failures.length - before} check(s) failed in ${g[0] === "--design-page" ? g[1] : g[0]}`);
  }
} finally {
  await context.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) {
  console.error(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log("browser checks passed");
