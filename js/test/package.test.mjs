// The built package: an ESM package with two entries (`wallwheel`, `wallwheel/files`), exports
// and types, that loads by name from node_modules in node, bundles for the browser with esbuild
// and no configuration (a bundle of the core alone carries no files module), and whose types
// compile under `tsc --strict` and catch misspellings.
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { after, before, test } from "node:test";
import { js, pkg } from "./helpers.mjs";

let tmp;
before(() => {
  // A project that depends on the package: node_modules/wallwheel is pkg/.
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), "wallwheel-pkg-"));
  fs.mkdirSync(path.join(tmp, "node_modules"));
  fs.symlinkSync(pkg, path.join(tmp, "node_modules", "wallwheel"), "dir");
  fs.writeFileSync(path.join(tmp, "package.json"), JSON.stringify({ type: "module", private: true }));
  // The same small program for node and for the bundle: init twice, drive, print.
  fs.writeFileSync(
    path.join(tmp, "main.js"),
    `import { init, Ground, Vehicle } from "wallwheel";
await Promise.all([init(), init()]);
const ground = Ground.plane();
const car = new Vehicle({ preset: "sport" });
car.place(ground);
for (let i = 0; i < 120; i++) car.step(ground, { throttle: 1 }, 1 / 60);
console.log(JSON.stringify({ hash: car.hash(), z: car.position[2] }));
`,
  );
  // The files entry beside it: its own init (twice), a scenario, and a mesh file's arrays
  // driven on by the core's car.
  fs.writeFileSync(
    path.join(tmp, "files.js"),
    `import { init, Ground, Vehicle } from "wallwheel";
import * as files from "wallwheel/files";
await Promise.all([init(), files.init(), files.init()]);
const { hash } = files.runScenario("dt = 0.01\\nduration = 1\\n[[controls]]\\nt = 0\\nthrottle = 1\\n");
const obj = "v -50 0 -50\\nv 50 0 -50\\nv 50 0 50\\nv -50 0 50\\nf 1 2 3 4\\n";
const drive = (ground) => {
  const car = new Vehicle({ preset: "sport" });
  car.place(ground);
  for (let i = 0; i < 120; i++) car.step(ground, { throttle: 1 }, 1 / 60);
  return car;
};
const car = drive(Ground.mesh(files.meshFile(new TextEncoder().encode(obj), { format: "obj" })));
const byHand = drive(Ground.mesh({ vertices: [-50, 0, -50, 50, 0, -50, 50, 0, 50, -50, 0, 50], indices: [0, 1, 2, 0, 2, 3] }));
console.log(JSON.stringify({ scenario: hash, hash: car.hash(), byHand: byHand.hash(), z: car.position[2] }));
`,
  );
});
after(() => fs.rmSync(tmp, { recursive: true, force: true }));

const node = (file) => JSON.parse(execFileSync(process.execPath, [file], { cwd: tmp, encoding: "utf8" }));

test("pkg/package.json: ESM, named wallwheel, exports with types, every listed file present", () => {
  const m = JSON.parse(fs.readFileSync(path.join(pkg, "package.json"), "utf8"));
  assert.equal(m.name, "wallwheel");
  assert.equal(m.type, "module");
  assert.equal(m.exports["."].default, "./wallwheel.js");
  assert.equal(m.exports["."].types, "./wallwheel.d.ts");
  assert.equal(m.exports["./files"].default, "./files.js");
  assert.equal(m.exports["./files"].types, "./files.d.ts");
  for (const f of m.files) assert.ok(fs.existsSync(path.join(pkg, f)), f);
  // Nothing to fetch beside it: no .wasm file and no URL to one.
  assert.deepEqual(fs.readdirSync(pkg).filter((f) => f.endsWith(".wasm")), []);
  for (const f of m.files.filter((f) => f.endsWith(".js"))) {
    const text = fs.readFileSync(path.join(pkg, f), "utf8");
    assert.ok(!text.includes("import.meta.url"), `${f} refers to import.meta.url`);
    assert.ok(!/\brequire\(|from "node:|from "fs"/.test(text), `${f} uses node modules`);
  }
});

test("loads by name from node_modules in node and drives a car", () => {
  const r = node("main.js");
  assert.match(r.hash, /^[0-9a-f]{16}$/);
  assert.ok(r.z > 5, `drove ${r.z} m`);
});

test("the files entry loads by name beside the core: a scenario's hash, and a mesh file's arrays driven on by the core's car as its own mesh", () => {
  const r = node("files.js");
  assert.match(r.scenario, /^[0-9a-f]{16}$/);
  assert.equal(r.hash, r.byHand, "the file's square is the same square given as arrays, to the bit");
  assert.ok(r.z > 5, `drove ${r.z} m`);
});

const bundle = async (entry) => {
  const esbuild = await import("esbuild");
  const out = path.join(tmp, `bundle-${entry}`);
  await esbuild.build({
    absWorkingDir: tmp,
    entryPoints: [entry],
    bundle: true,
    platform: "browser",
    format: "esm",
    outfile: out,
    logLevel: "silent",
  });
  return out;
};
/** Some of an embedded module's base64: present in a bundle that carries the module. */
const embedded = (file) => fs.readFileSync(path.join(pkg, file), "utf8").split('"')[1].slice(1000, 1100);

// Issue 13's size target holds for the module a game loads: the core's wasm, gzipped (as it is
// embedded, base64 of the gzip stream), is at most 250 KB.
test("the core's wasm is at most 250,000 bytes gzipped", () => {
  const gzipped = Buffer.from(fs.readFileSync(path.join(pkg, "wasm.js"), "utf8").split('"')[1], "base64");
  assert.equal(gzipped[0], 0x1f, "a gzip stream");
  assert.equal(gzipped[1], 0x8b, "a gzip stream");
  assert.ok(gzipped.length <= 250_000, `${gzipped.length} bytes`);
});

test("esbuild bundles it for the browser with no configuration, and the bundle gives the same bits", async () => {
  const out = await bundle("main.js");
  assert.deepEqual(node(out), node("main.js"));
  // A game that imports only the core does not carry the files module.
  const text = fs.readFileSync(out, "utf8");
  assert.ok(text.includes(embedded("wasm.js")), "the core module is in the bundle");
  assert.ok(!text.includes(embedded("files-wasm.js")), "the files module is not");
});

test("esbuild bundles the files entry too, and that bundle gives the same bits", async () => {
  const out = await bundle("files.js");
  assert.deepEqual(node(out), node("files.js"));
  assert.ok(fs.readFileSync(out, "utf8").includes(embedded("files-wasm.js")));
});

// wasm-bindgen's classes declare [Symbol.dispose] (TypeScript >= 5.2, lib esnext.disposable).
test("the types compile with tsc --strict and catch misspelt settings, controls and presets", () => {
  const tsc = path.join(js, "node_modules", "typescript", "bin", "tsc");
  fs.copyFileSync(path.join(js, "test", "types.ts"), path.join(tmp, "types.ts"));
  const args = ["--noEmit", "--strict", "--target", "es2022", "--module", "nodenext", "--moduleResolution", "nodenext", "--lib", "es2022,dom,esnext.disposable", "types.ts"];
  try {
    execFileSync(process.execPath, [tsc, ...args], { cwd: tmp, encoding: "utf8" });
  } catch (e) {
    assert.fail(`tsc:\n${e.stdout}${e.stderr}`);
  }
});
