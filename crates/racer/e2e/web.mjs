// Browser end-to-end test of the racer game: serve target/web on 127.0.0.1 (a port the OS
// picks), open it in headless Chromium, and check two runs through the game's console lines.
//
//  1. Autopilot, `frames` frames: the game must start, draw a real frame (many colours, not all
//     sky), drive the player's car forward without NaNs, and report the same state hash as the
//     native build when EXPECT_HASH is given (the physics is bit-identical on wasm).
//  2. Keyboard: hold ArrowUp (and a little ArrowLeft) through the page; the car must move.
//
// Usage: node web.mjs WEB_DIR OUT_DIR   (env: CHROMIUM, FRAMES, EXPECT_HASH)
import fs from "node:fs";
import path from "node:path";
import { execSync } from "node:child_process";
import { chromium } from "playwright-core";
import { serve } from "./serve.mjs";

const [webDir, outDir] = process.argv.slice(2);
if (!webDir || !outDir) {
  console.error("usage: node web.mjs WEB_DIR OUT_DIR");
  process.exit(2);
}
fs.mkdirSync(outDir, { recursive: true });
const frames = Number(process.env.FRAMES || 420);
const executablePath =
  process.env.CHROMIUM || execSync("command -v chromium || command -v chromium-browser").toString().trim();

const server = await serve(webDir, 0);
const port = server.address().port;

const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
};

// playwright-core gives the browser a fresh temporary profile of its own.
const browser = await chromium.launch({
  executablePath,
  headless: true,
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
});

// Open the game with `query`, optionally drive keys, and return the parsed RACER_DONE report.
async function run(name, query, keys) {
  const page = await browser.newPage({ viewport: { width: 640, height: 360 } });
  const errors = [];
  let start = null;
  let done = null;
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => {
    const t = m.text();
    if (t.startsWith("RACER_START ")) start = JSON.parse(t.slice(12));
    if (t.startsWith("RACER_DONE ")) done = JSON.parse(t.slice(11));
    if (m.type() === "error") errors.push(t);
  });
  await page.goto(`http://127.0.0.1:${port}/index.html?${query}`);
  const deadline = Date.now() + 240_000;
  // Keys go in once the game listens (it logs RACER_START before its first frame).
  while (!start && errors.length === 0 && Date.now() < deadline) await page.waitForTimeout(100);
  if (keys && start) await keys(page);
  while (!done && Date.now() < deadline) await page.waitForTimeout(250);
  const png = await page.screenshot({ path: path.join(outDir, `${name}.png`) });
  // Decode the page's screenshot in the page itself and count its colours: not blank.
  const shot = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = "data:image/png;base64," + b64;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4) seen.add((d[i] >> 4) << 8 | (d[i + 1] >> 4) << 4 | (d[i + 2] >> 4));
    return { colours: seen.size, width: c.width, height: c.height };
  }, png.toString("base64"));
  check(shot.colours > 40, `${name}: page screenshot ${shot.width}x${shot.height} has ${shot.colours} colours`);
  if (keys) for (const k of ["ArrowUp", "ArrowLeft"]) await page.keyboard.up(k);
  await page.close();
  check(errors.length === 0, `${name}: no page errors ${errors.length ? JSON.stringify(errors) : ""}`);
  check(start !== null, `${name}: game started`);
  check(done !== null, `${name}: finished its ${frames} frames`);
  return { start, done };
}

try {
  const auto = await run("autopilot", `autopilot=1&frames=${frames}`);
  if (auto.done) {
    const r = auto.done;
    console.log(JSON.stringify(r));
    check(r.finite, "autopilot: state finite");
    check(r.ticks === 2 * frames, `autopilot: ${r.ticks} physics steps = 2 per frame`);
    check(r.player_progress - auto.start.player_progress > 15, "autopilot: car drove more than 15 m along the track");
    check(r.screen_colors > 40, `autopilot: frame has ${r.screen_colors} colours`);
    check(r.screen_sky_fraction < 0.8, `autopilot: sky covers ${r.screen_sky_fraction}`);
    if (process.env.EXPECT_HASH)
      check(r.hash === process.env.EXPECT_HASH, `autopilot: hash ${r.hash} = native ${process.env.EXPECT_HASH}`);
  }
  const keyFrames = Math.max(frames, 330);
  const keyed = await run("keyboard", `frames=${keyFrames}&opponents=0`, async (page) => {
    await page.locator("#glcanvas").click();
    await page.keyboard.down("ArrowUp");
    await page.keyboard.down("ArrowLeft");
    await page.waitForTimeout(300);
    await page.keyboard.up("ArrowLeft");
  });
  if (keyed.done) {
    const r = keyed.done;
    console.log(JSON.stringify(r));
    check(r.finite, "keyboard: state finite");
    check(r.player_max_speed > 5, `keyboard: ArrowUp drove the car to ${r.player_max_speed} m/s`);
  }
} finally {
  await browser.close();
  server.close();
}
if (failures.length) {
  console.error(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log("web e2e passed");
