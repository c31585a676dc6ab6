// Opens the page of `balancebot design --html` in headless Chromium (Debian's
// /usr/bin/chromium) and checks: no console errors, no network requests, the
// five plots (Bode magnitude and phase, pole-zero map, root locus, step
// responses) drawn with their series, the margins table equal to
// `balancebot design --json`'s margins, and the root locus at the design gain
// equal to the inner loop's closed-loop poles.
// usage: node design_check.mjs DESIGN.html DESIGN.json SCREENSHOT.png
import { chromium } from "playwright-core";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [page_, json, shot] = process.argv.slice(2);
if (!page_ || !json || !shot) {
  console.error("usage: node design_check.mjs DESIGN.html DESIGN.json SCREENSHOT.png");
  process.exit(2);
}
const want = JSON.parse(readFileSync(json, "utf8"));
const executablePath = process.env.BB_CHROMIUM || "/usr/bin/chromium";
const userDataDir = mkdtempSync(join(tmpdir(), "bb-chromium-"));
const failures = [];
const fail = (m) => { failures.push(m); console.error("FAIL: " + m); };
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath, headless: true, viewport: { width: 1400, height: 900 },
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = context.pages()[0] || (await context.newPage());
  const url = pathToFileURL(resolve(page_)).href;
  const consoleErrors = [], requests = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  page.on("request", (r) => { if (r.url() !== url) requests.push(r.url()); });
  await page.goto(url, { waitUntil: "load" });
  await page.waitForFunction(() => window.__bb && (window.__bb.ready || window.__bb.errors.length), null, { timeout: 30000 });
  const errs = await page.evaluate(() => window.__bb.errors);
  if (errs.length) throw new Error("the design page failed to draw: " + errs.join("; "));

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
  await page.screenshot({ path: shot, fullPage: true });
  for (const e of consoleErrors) fail("console error: " + e);
  for (const r of requests) fail("network request: " + r);
  console.log(JSON.stringify({ page: page_, plots: plots.map((p) => p.title), margins: table, locus }));
} finally {
  await context.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) { console.error(`${failures.length} check(s) failed`); process.exit(1); }
console.log("design page checks passed");
