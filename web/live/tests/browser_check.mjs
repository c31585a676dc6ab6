// The built-in ground-station page in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core from web/report/node_modules)
// against `balancebot sim --scenario square --realtime --live`:
//
//   node browser_check.mjs URL SCREENSHOT.png
//
// Checks, in order: a wrong token is refused for commands; the plots update;
// Start moves the robot along the square; Stop holds; keyboard driving moves
// it and releasing the key holds (deadman); a gain change takes effect (the
// `tune` column) and a bad one is refused; an unstable gain is refused with
// its reason and applied once the operator confirms; the y-axis labels keep
// their minus signs; Disarm and Arm; the controller switch; Save. Exits
// non-zero with the reason on the first failed check.
import fs from "node:fs";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, dirname } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const { chromium } = await import(pathToFileURL(join(here, "../../report/node_modules/playwright-core/index.mjs")).href);

const [url, shot] = process.argv.slice(2);
const executablePath = process.env.BB_CHROMIUM || "/usr/bin/chromium";
const userDataDir = mkdtempSync(join(tmpdir(), "bb-chromium-"));
// Removed however the check ends: passed, failed (process.exit), or thrown
// before its try block (a browser that does not start).
process.on("exit", () => rmSync(userDataDir, { recursive: true, force: true }));
let checks = 0;
let context;

async function fail(what) {
  console.error(`FAIL: ${what}`);
  try {
    if (context) await context.pages()[0].screenshot({ path: shot.replace(/\.png$/, "_fail.png") });
  } catch (e) { /* best effort */ }
  // Closed, not killed by the exit: Chromium then removes its own temporary
  // files (org.chromium.Chromium.*) too.
  try {
    if (context) await context.close();
  } catch (e) { /* best effort */ }
  process.exit(1);
}
async function check(cond, what) {
  if (!cond) await fail(what);
  checks++;
  console.log(`ok: ${what}`);
}

context = await chromium.launchPersistentContext(userDataDir, {
  executablePath, headless: true, args: ["--no-sandbox", "--disable-gpu"],
});
const errors = [];
const page = context.pages()[0] || (await context.newPage());
page.on("pageerror", (e) => errors.push(String(e)));
// Failed loads are judged by URL below (the browser asks for /favicon.ico by itself).
page.on("console", (m) => { if (m.type() === "error" && !/Failed to load resource/.test(m.text())) errors.push(m.text()); });
page.on("response", (r) => { if (r.status() >= 400 && !r.url().endsWith("/favicon.ico")) errors.push(`${r.status()} ${r.url()}`); });

const live = () => page.evaluate(() => {
  const l = window.bbLive;
  return { connected: l.connected, rows: l.rows, last: l.last, events: l.events.slice(), params: l.params, driveSent: l.driveSent };
});
async function until(pred, what, ms = 10000) {
  const t0 = Date.now();
  for (;;) {
    const s = await live();
    if (pred(s)) return s;
    if (Date.now() - t0 > ms) await fail(`timeout: ${what} (last: ${JSON.stringify(s.last && { t: s.last.t, mode: s.last.mode, reason: s.last.reason, ref_v: s.last.ref_v, tune: s.last.tune })})`);
    await page.waitForTimeout(100);
  }
}
const dist = (a, b) => Math.hypot(a.true_x - b.true_x, a.true_y - b.true_y);

try {
  // 1. A wrong token: the page reads (loopback), but a command is refused.
  const wrong = new URL(url);
  const token = wrong.searchParams.get("token");
  wrong.searchParams.set("token", token.slice(0, -1) + (token.endsWith("0") ? "1" : "0"));
  await page.goto(wrong.href);
  await until((s) => s.connected && s.rows > 5, "the page with a wrong token connects (read-only on loopback)");
  const before = (await live()).last;
  await page.click("#disarm");
  const refused = await until((s) => s.events.some((e) => e.kind === "error" && /token/.test(e.text)), "a refusal for the wrong token");
  await check(true, "a command with a wrong token is refused: " + refused.events.find((e) => e.kind === "error").text);
  await page.waitForTimeout(300);
  const still = (await live()).last;
  await check(still.mode === before.mode || still.mode === 2 || still.mode === 1, `nothing changed (mode ${before.mode} -> ${still.mode})`);

  // 2. The right token: the plots update.
  await page.goto(url);
  const s0 = await until((s) => s.connected && s.rows > 30, "telemetry rows arrive");
  await page.waitForTimeout(700);
  const s1 = await live();
  await check(s1.rows > s0.rows + 20 && s1.last.t > s0.last.t, `the plots update (${s0.rows} -> ${s1.rows} rows, t ${s0.last.t} -> ${s1.last.t})`);
  const pts = await page.evaluate(() => [...document.querySelectorAll("#plots .uplot")].length);
  await check(pts === 7, `seven plots drawn (${pts})`);
  const drawn = await page.evaluate(() => {
    const c = document.querySelector("#plots canvas");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i]) n++;
    return n;
  });
  await check(drawn > 500, `the first plot has ink (${drawn} pixels)`);

  // 3. Armed by the scenario's start-up; Start drives the square.
  await until((s) => s.last && s.last.mode === 2, "armed", 8000);
  // Disarm, and Arm again 30 ms later, while it stands still (before it tips
  // past the upright angle). Both clicks are made by the page itself, 30 ms
  // apart on its own clock: two clicks driven from here each wait for the
  // browser's round trips, which on a loaded machine stretched the gap past
  // the time the disarmed body takes to tip (arming then refused, rightly, as
  // not upright).
  await page.evaluate(() => new Promise((done) => {
    document.getElementById("disarm").click();
    setTimeout(() => {
      document.getElementById("arm").click();
      done();
    }, 30);
  }));
  const ss = await until((s) => s.events.some((e) => e.kind === "safety" && /\(disarm_command\)/.test(e.text)) &&
    s.events.some((e) => e.kind === "safety" && /\(arm_command\)/.test(e.text)) && s.last.mode === 2,
    "Disarm then Arm: disarm_command, arm_command, armed", 5000);
  await check(true, "Disarm and Arm: " + ss.events.filter((e) => e.kind === "safety").slice(-3).map((e) => e.text).join("; "));
  await page.waitForTimeout(1000);
  const p0 = (await live()).last;
  await check(p0.ref_x === undefined, "before Start the mission waits (no path reference)");
  await page.click("#start");
  const moving = await until((s) => s.last.ref_x !== undefined && dist(s.last, p0) > 0.15, "Start: the robot follows the square", 12000);
  await check(true, `after Start the robot moved ${dist(moving.last, p0).toFixed(3)} m along the path`);
  await page.click("#stop");
  await until((s) => s.last.ref_x === undefined, "Stop: back to hold");
  await page.waitForTimeout(1500);
  const h0 = (await live()).last;
  await page.waitForTimeout(1000);
  const h1 = (await live()).last;
  // Hold: the position loop brings it back to where the hold began, slowly.
  await check(dist(h0, h1) < 0.15 && h1.ref_v === 0 && h1.mode === 2, `stopped: holding (ref_v 0, moved ${dist(h0, h1).toFixed(3)} m in 1 s)`);

  // 4. Keyboard driving, then the deadman.
  await page.keyboard.down("ArrowUp");
  await until((s) => s.last.ref_v > 0.1, "ArrowUp: a forward velocity reference");
  await page.waitForTimeout(1500);
  const d1 = (await live()).last;
  await page.keyboard.up("ArrowUp");
  await check(dist(d1, h1) > 0.2, `driving with the keyboard moved the robot ${dist(d1, h1).toFixed(3)} m`);
  const released = await until((s) => s.last.ref_v === 0, "released: the deadman holds", 3000);
  await check(true, `released: ref_v = 0 at t = ${released.last.t.toFixed(2)} s`);
  await page.keyboard.down("KeyA");
  const turning = await until((s) => s.last.psi - d1.psi > 0.2, "A: turning left", 5000);
  await page.keyboard.up("KeyA");
  await check(true, `A turned the robot by ${(turning.last.psi - d1.psi).toFixed(2)} rad`);

  // The y-axis labels, as drawn: every label whole inside its axis (the
  // minus sign of "-0.002" was cut off), a negative tick's label negative,
  // no two ticks with the same label (-0.0005 read "-0.001"). First as the
  // data left them, then each plot on two small ranges (theta's when
  // balancing quietly: ticks every 0.001, and every 0.0005), read before the
  // next frame redraws it.
  const axesNow = (range) => page.evaluate(async (range) => {
    const plots = window.bbLive.plots;
    if (range) for (const u of plots) u.setScale("y", { min: range[0], max: range[1] });
    await null;  // uPlot redraws in a microtask, before any animation frame
    return plots.map((u) => {
      const a = u.axes[1];
      u.ctx.font = a.font[0];
      const widest = Math.max(0, ...a._values.map((v) => u.ctx.measureText(v).width)) / devicePixelRatio;
      return { title: u.root.querySelector(".u-title").textContent + (range ? " on [" + range + "]" : ""), splits: a._splits.slice(),
        values: a._values.slice(), need: widest + a.ticks.size + a.gap, size: a._size };
    });
  }, range);
  const axes = (await axesNow(null)).concat(await axesNow([-0.0023, 0.0011]), await axesNow([-0.0013, 0.0004]));
  const negative = axes.flatMap((a) => a.splits.map((v, i) => [v, a.values[i]]).filter(([v]) => v < 0));
  await check(negative.length > 0, `some plots have negative ticks (${negative.map(([, t]) => t).join(" ")})`);
  for (const a of axes) {
    await check(a.need <= a.size, `${a.title}: the labels ${a.values.join(" ")} fit the axis (${a.need.toFixed(1)} <= ${a.size} px)`);
    await check(a.splits.every((v, i) => (v < 0) === a.values[i].startsWith("-")), `${a.title}: negative ticks keep their minus sign`);
    await check(new Set(a.values).size === a.values.length, `${a.title}: no two ticks share a label`);
  }

  // 5. Tuning: a gain change reaches the loop; a bad value is refused.
  // kd = 0.06 makes the PID cascade's closed loop unstable (balancebot
  // design says UNSTABLE): refused with the reason; the page asks, and only
  // the operator's yes applies it.
  const tune0 = (await live()).last.tune;
  const row = page.locator('#params tr[data-name="control.pid.theta.kd"]');
  let asked = "";
  page.once("dialog", (d) => { asked = d.message(); d.dismiss(); });
  await row.locator("input").fill("0.06");
  await row.locator("button").click();
  await until((s) => s.events.some((e) => e.kind === "error" && /theta\.kd = 0\.06: .*unstable, pole z = /.test(e.text)),
    "kd = 0.06 refused as unstable");
  await check(/control\.pid\.theta\.kd = 0\.06: the PID cascade's closed loop would be unstable/.test(asked),
    "the page asks whether to apply it: " + asked.split("\n")[0]);
  await page.waitForTimeout(300);
  await check((await live()).last.tune === tune0, "declined: nothing changed");
  page.once("dialog", (d) => d.accept());
  await row.locator("input").fill("0.06");  // the panel shows the unchanged 0.37 again
  await row.locator("button").click();
  const tuned = await until((s) => s.last.tune === tune0 + 1, "confirmed: the gain change reaches the loop (tune column)");
  const shown = await until((s) => s.params["control.pid.theta.kd"] === 0.06, "the tuning panel shows kd = 0.06", 3000);
  await check(shown.params["control.pid.theta.kd"] === 0.06, "the tuning panel shows kd = 0.06");
  await check(tuned.events.some((e) => e.kind === "parameter" && /theta\.kd/.test(e.text)), "the change is in the event list");
  const bad = page.locator('#params tr[data-name="control.limits.duty_max"]');
  await bad.locator("input").fill("3");
  await bad.locator("button").click();
  await until((s) => s.events.some((e) => e.kind === "error" && /duty_max/.test(e.text)), "duty_max = 3 refused");
  await page.waitForTimeout(300);
  await check((await live()).last.tune === tune0 + 1, "the refused value changed nothing");

  // 7. Controller switch and Save.
  await page.selectOption("#controller", "lqr");
  await page.click("#switch");
  await until((s) => s.last.tune === tune0 + 2, "switched to LQR (tune column)");
  await page.waitForTimeout(1500);
  const lqr = (await live()).last;
  await check(lqr.mode === 2 && Math.abs(lqr.theta) < 0.1, `balancing on LQR (mode ${lqr.mode}, theta ${lqr.theta.toFixed(3)})`);
  await page.click("#save");
  const saved = await until((s) => s.events.some((e) => e.kind === "save"), "Save: written");
  await check(true, saved.events.find((e) => e.kind === "save").text);

  await check(errors.length === 0, `no console errors (${errors.join("; ")})`);
  await page.screenshot({ path: shot, fullPage: true });
} finally {
  await context.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
console.log(`live browser check: ${checks} checks passed`);
