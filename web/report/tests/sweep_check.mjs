// Opens a balancebot sweep page (DIR/sweep.html) in headless Chromium (Debian's
// /usr/bin/chromium) and checks: no console errors, no network requests, at
// least N heat maps with coloured cells, every histogram drawn with ink, the
// worst-runs table with a reproduction command. Saves a screenshot.
// usage: node sweep_check.mjs SWEEP.html SCREENSHOT.png [--maps N]
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [page_path, shot, ...flags] = process.argv.slice(2);
const mi = flags.indexOf("--maps");
const wantMaps = mi >= 0 ? Number(flags[mi + 1]) : 1;
const userDataDir = mkdtempSync(join(tmpdir(), "bb-chromium-"));
// Removed however the check ends: passed, failed (process.exit), or thrown
// before its try block (a browser that does not start).
process.on("exit", () => rmSync(userDataDir, { recursive: true, force: true }));
const failures = [];
const fail = (m) => { failures.push(m); console.error("FAIL: " + m); };
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.BB_CHROMIUM || "/usr/bin/chromium",
  headless: true,
  viewport: { width: 1400, height: 900 },
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = context.pages()[0] || (await context.newPage());
  const url = pathToFileURL(resolve(page_path)).href;
  const errors = [], requests = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { if (r.url() !== url) requests.push(r.url()); });
  await page.goto(url, { waitUntil: "load" });
  await page.waitForFunction(() => window.__bb && window.__bb.ready, null, { timeout: 60000 });
  const r = await page.evaluate(() => {
    const ink = window.__bb.plots.map((p) => {
      const c = p.root.querySelector("canvas");
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 16) if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) n++;
      return n;
    });
    const cells = [...document.querySelectorAll("table.map td")].filter((td) => td.style.background).length;
    const commands = [...document.querySelectorAll("#worst td.mono")].map((td) => td.textContent);
    return { errors: window.__bb.errors, maps: window.__bb.maps, ink, cells, commands };
  });
  for (const e of errors.concat(r.errors)) fail("page error: " + e);
  for (const q of requests) fail("network request: " + q);
  if (r.maps < wantMaps) fail(`${r.maps} maps, expected at least ${wantMaps}`);
  if (r.cells === 0) fail("no coloured map cells");
  if (r.ink.length === 0) fail("no histograms");
  r.ink.forEach((n, i) => { if (n < 50) fail(`histogram ${i} looks empty (${n} dark samples)`); });
  if (!r.commands.length || !r.commands.every((c) => c.startsWith("balancebot sim "))) fail("worst runs without reproduction commands");
  await page.screenshot({ path: shot, fullPage: true });
  console.log(`sweep page ok: ${r.maps} maps, ${r.cells} cells, ${r.ink.length} histograms, ${r.commands.length} worst runs`);
} finally {
  await context.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
process.exit(failures.length ? 1 : 0);
