// Opens a balancebot report in headless Chromium (Debian's /usr/bin/chromium,
// never a downloaded browser) and checks it the way a person would look at it:
// no console errors, no network requests, every plot drawn with data, the
// replay moves after Play. Saves a screenshot.
// usage: node browser_check.mjs REPORT.html SCREENSHOT.png [--expect-step] [--expect-path]
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [report, shot, ...flags] = process.argv.slice(2);
if (!report || !shot) {
  console.error("usage: node browser_check.mjs REPORT.html SCREENSHOT.png [--expect-step] [--expect-path] [--runs N]");
  process.exit(2);
}
const executablePath = process.env.BB_CHROMIUM || "/usr/bin/chromium";
const userDataDir = mkdtempSync(join(tmpdir(), "bb-chromium-"));
const failures = [];
const fail = (m) => { failures.push(m); console.error("FAIL: " + m); };

const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath,
  headless: true,
  viewport: { width: 1400, height: 900 },
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = context.pages()[0] || (await context.newPage());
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

  // Zoom one time plot: drag across it; it must still show data.
  const u = await page.$(".plot .u-over");
  if (u) {
    const box = await u.boundingBox();
    await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height / 2, { steps: 5 });
    await page.mouse.up();
    await page.waitForTimeout(200);
  }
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
  await page.screenshot({ path: shot, fullPage: true });
  for (const e of consoleErrors) fail("console error: " + e);
  for (const r of requests) fail("network request: " + r);
  console.log(JSON.stringify({ report, loadMs, zoomMs, plots: plots.length, replay: during.label, consoleErrors: consoleErrors.length, requests: requests.length }));
} finally {
  await context.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) {
  console.error(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log("browser checks passed");
