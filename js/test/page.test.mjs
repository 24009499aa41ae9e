// The three.js example page in headless Chromium (Debian's, through playwright-core): served on
// 127.0.0.1 by examples/serve.mjs (started and stopped here), it loads without console errors
// and with the core module only (no wallwheel/files), draws a canvas that is not blank, and the
// keys drive the car: ArrowUp moves it forward, ArrowLeft steers the front wheels left, a
// handbrake turn lays skid marks; then the page imports the files entry and runs a scenario to
// node's bits.
// Env: CHROMIUM (the browser; default `command -v chromium`), SCREENSHOT (where to save the
// page after the drive; default target/js-e2e/three.png).
import assert from "node:assert/strict";
import { execSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { after, before, test } from "node:test";
import { chromium } from "playwright-core";
import { init as initFiles, runScenario } from "wallwheel/files";
import { serve } from "../examples/serve.mjs";
import { root } from "./helpers.mjs";

let server, browser, page;
const errors = [];
const requests = [];
const screenshot = process.env.SCREENSHOT || path.join(root, "target", "js-e2e", "three.png");

before(async () => {
  server = await serve(0);
  const executablePath = process.env.CHROMIUM || execSync("command -v chromium || command -v chromium-browser", { encoding: "utf8" }).trim();
  // playwright-core gives the browser a fresh temporary profile of its own.
  browser = await chromium.launch({
    executablePath,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--enable-unsafe-swiftshader"],
  });
  page = await browser.newPage({ viewport: { width: 960, height: 540 } });
  page.on("pageerror", (e) => errors.push(`pageerror: ${e}`));
  page.on("console", (m) => {
    // Software WebGL warns when the test's own screenshots read the canvas back: not the page's.
    if (m.type() === "warning" && /GL Driver Message .*GPU stall due to ReadPixels/.test(m.text())) return;
    if (m.type() === "error" || m.type() === "warning") errors.push(`console.${m.type()}: ${m.text()} (${m.location().url})`);
  });
  page.on("requestfailed", (r) => errors.push(`request failed: ${r.url()}`));
  page.on("request", (r) => requests.push(r.url()));
  page.on("response", (r) => {
    if (r.status() >= 400) errors.push(`HTTP ${r.status()}: ${r.url()}`);
  });
  await page.goto(`http://127.0.0.1:${server.address().port}/examples/three/`);
  await page.waitForFunction(() => window.example?.stats.frames > 10, null, { timeout: 120_000 });
});

after(async () => {
  await browser?.close();
  await new Promise((ok) => (server ? server.close(ok) : ok()));
});

const state = () =>
  page.evaluate(() => {
    const { car, stats, skids } = window.example;
    const w = car.wheels();
    return { position: [...car.position], speed: car.speed, steer: [...w.steer], spin: [...w.spin], steps: stats.steps, skids: skids() };
  });
const hold = async (keysDown, ms) => {
  for (const k of keysDown) await page.keyboard.down(k);
  await page.waitForTimeout(ms);
  for (const k of keysDown) await page.keyboard.up(k);
};
/** Hold `keys` until `done(state)` or `ms` passed (slow software rendering runs fewer steps). */
const holdUntil = async (keysDown, done, ms) => {
  for (const k of keysDown) await page.keyboard.down(k);
  const end = Date.now() + ms;
  let s = await state();
  while (!done(s) && Date.now() < end) {
    await page.waitForTimeout(100);
    s = await state();
  }
  for (const k of keysDown) await page.keyboard.up(k);
  return s;
};

test("the page loads without console errors and the simulation runs", async () => {
  assert.deepEqual(errors, []);
  const s = await state();
  assert.ok(s.steps > 0, `${s.steps} physics steps`);
  assert.equal(await page.locator("#error").textContent(), "");
});

test("the page loads the core module only, not wallwheel/files", () => {
  const pkgFiles = requests.filter((u) => u.includes("/pkg/")).map((u) => u.split("/pkg/")[1]);
  assert.ok(pkgFiles.includes("wallwheel.js") && pkgFiles.includes("wasm.js"), pkgFiles.join(", "));
  assert.deepEqual(pkgFiles.filter((f) => f.startsWith("files")), []);
});

test("the canvas is not blank: many colours, sky and ground both", async () => {
  const png = await page.locator("canvas").screenshot();
  const shot = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = "data:image/png;base64," + b64;
    await img.decode();
    const c = document.createElement("canvas");
    [c.width, c.height] = [img.width, img.height];
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    let sky = 0;
    for (let i = 0; i < d.length; i += 4) {
      seen.add(((d[i] >> 4) << 8) | ((d[i + 1] >> 4) << 4) | (d[i + 2] >> 4));
      if (Math.abs(d[i] - 0x9c) < 8 && Math.abs(d[i + 1] - 0xc3) < 8 && Math.abs(d[i + 2] - 0xe6) < 8) sky++;
    }
    return { colours: seen.size, sky: sky / (d.length / 4), width: c.width, height: c.height };
  }, png.toString("base64"));
  assert.ok(shot.colours > 40, `${shot.colours} colours in ${shot.width}x${shot.height}`);
  assert.ok(shot.sky > 0.05 && shot.sky < 0.8, `sky covers ${shot.sky}`);
});

test("ArrowUp drives the car forward and its wheels spin", async () => {
  await page.locator("canvas").click();
  const a = await state();
  const b = await holdUntil(["ArrowUp"], (s) => s.speed > 6 && Math.hypot(s.position[0] - a.position[0], s.position[2] - a.position[2]) > 5, 30_000);
  const moved = Math.hypot(b.position[0] - a.position[0], b.position[2] - a.position[2]);
  assert.ok(moved > 5, `moved ${moved} m in ${b.steps - a.steps} steps`);
  assert.ok(b.speed > 6, `speed ${b.speed} m/s`);
  assert.ok(b.position[2] - a.position[2] > 4, "forward is +Z from the start");
  assert.notDeepEqual(b.spin, a.spin);
});

test("ArrowLeft steers the front wheels left, the rear ones not", async () => {
  await page.keyboard.down("ArrowLeft");
  const s = await holdUntil(["ArrowUp"], (s) => s.steer[0] > 0.05, 10_000);
  await page.keyboard.up("ArrowLeft");
  assert.ok(s.steer[0] > 0.05 && s.steer[1] > 0.05, `front steer ${s.steer[0]}, ${s.steer[1]}`);
  assert.equal(s.steer[2], 0);
  assert.equal(s.steer[3], 0);
});

test("the wheels are drawn from the telemetry: at each wheel's centre, turned by its steering, rolled by its spin", async () => {
  await page.keyboard.down("ArrowLeft");
  await holdUntil(["ArrowUp"], (s) => s.steer[0] > 0.05, 10_000);
  // Read between two frames: the telemetry the last frame drew.
  const { w, drawn } = await page.evaluate(() => {
    const w = window.example.car.wheels();
    return { w: { position: [...w.position], steer: [...w.steer], spin: [...w.spin] }, drawn: window.example.drawn() };
  });
  await page.keyboard.up("ArrowLeft");
  // q = conj(body) * wheel: the wheel's turn relative to the body, [x, y, z, w].
  const [bx, by, bz, bw] = drawn.body;
  const rel = ([x, y, z, qw]) => [
    bw * x - bx * qw - by * z + bz * y,
    bw * y - by * qw - bz * x + bx * z,
    bw * z - bz * qw - bx * y + by * x,
    bw * qw + bx * x + by * y + bz * z,
  ];
  for (let i = 0; i < 4; i++) {
    const d = drawn.wheels[i];
    assert.deepEqual(d.position, w.position.slice(3 * i, 3 * i + 3), `wheel ${i} at its centre`);
    assert.equal(d.roll, w.spin[i], `wheel ${i} rolled by its spin`);
    const [x, y, z, qw] = rel(d.quaternion);
    const half = w.steer[i] / 2;
    assert.ok(Math.abs(x) < 1e-6 && Math.abs(z) < 1e-6, `wheel ${i} turned about the body's up axis only: ${[x, y, z, qw]}`);
    assert.ok(Math.abs(Math.abs(y) - Math.abs(Math.sin(half))) < 1e-6 && Math.abs(Math.abs(qw) - Math.cos(half)) < 1e-6 && y * qw * half >= 0, `wheel ${i} turned by its steering ${w.steer[i]}: ${[x, y, z, qw]}`);
  }
  assert.ok(w.steer[0] > 0.05 && w.steer[2] === 0, "a front wheel steered, a rear one not");
});

test("a handbrake turn at speed lays skid marks", async () => {
  await holdUntil(["ArrowUp"], (s) => s.speed > 10, 30_000);
  await page.keyboard.down("ArrowLeft");
  const s = await holdUntil(["Space"], (s) => s.skids > 20, 20_000);
  await page.keyboard.up("ArrowLeft");
  assert.ok(s.skids > 20, `${s.skids} skid-mark segments`);
  await hold([], 300);
  fs.mkdirSync(path.dirname(screenshot), { recursive: true });
  await page.screenshot({ path: screenshot });
  assert.deepEqual(errors, [], "no console errors during the drive");
});

test("the files entry loads in the page too, from a plain module import: its init() twice, and a scenario's bits as in node", async () => {
  const text = "dt = 0.01\nduration = 2\n[vehicle]\npreset = \"rally\"\n[[controls]]\nt = 0\nthrottle = 1\nsteer = 0.2\n";
  const inPage = await page.evaluate(async (text) => {
    const files = await import(new URL("../../pkg/files.js", location.href).href);
    const [a, b] = [files.init(), files.init()];
    await a;
    return { same: a === b, hash: files.runScenario(text).hash };
  }, text);
  await initFiles();
  assert.equal(inPage.same, true);
  assert.equal(inPage.hash, runScenario(text).hash);
  assert.deepEqual(errors, []);
});

test("a gamepad drives: the right trigger is the throttle and the left stick steers", async () => {
  // A pad as the Gamepad API reports it: the right trigger (button 7) fully pressed, the stick
  // (axis 0) at `axis`.
  const pad = (axis) =>
    page.evaluate((axis) => {
      const buttons = Array.from({ length: 17 }, (_, i) => ({ value: i === 7 ? 1 : 0, pressed: i === 7 }));
      const pads = [{ connected: true, axes: [axis, 0, 0, 0], buttons }];
      Object.defineProperty(navigator, "getGamepads", { value: () => pads, configurable: true });
    }, axis);
  const read = () =>
    page.evaluate(() => {
      const { car } = window.example;
      return { steer: car.wheels().steer[0], throttle: car.telemetry().throttle };
    });
  /** The most of `key` over the samples until it passes `over` or 20 s passed. */
  const most = async (key, over) => {
    let m = (await read())[key];
    const end = Date.now() + 20_000;
    while (!(m > over) && Date.now() < end) {
      await page.waitForTimeout(100);
      m = Math.max(m, (await read())[key]);
    }
    return m;
  };
  await pad(0);
  const throttle = await most("throttle", 0.9);
  await pad(-1);
  const steer = await most("steer", 0.05);
  await page.evaluate(() => Object.defineProperty(navigator, "getGamepads", { value: () => [], configurable: true }));
  assert.ok(throttle > 0.9, `throttle at most ${throttle} with the trigger pressed`);
  assert.ok(steer > 0.05, `front wheel steered ${steer} rad with the stick left (left is +)`);
  assert.deepEqual(errors, []);
});
