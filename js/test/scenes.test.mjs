// Every scene file, run through the package's runScenario (the wallwheel/files entry) in node
// (wasm), gives exactly what the native runner gives: the hash `wallwheel hash` prints and the
// CSV `wallwheel run --out` writes, byte for byte.
import assert from "node:assert/strict";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { before, after, test } from "node:test";
import { init, runScenario } from "wallwheel/files";
import { native, root, sceneFiles } from "./helpers.mjs";

let tmp;
before(async () => {
  await init();
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), "wallwheel-scenes-"));
});
after(() => fs.rmSync(tmp, { recursive: true, force: true }));

const scenes = sceneFiles();

test("the scene list is the repository's (at least the 20 scenes of scenes/ and scenes/repro/)", () => {
  assert.ok(scenes.length >= 20, `${scenes.length} scenes`);
  assert.ok(scenes.includes("scenes/golden.toml"));
});

for (const scene of scenes) {
  test(`${scene}: runScenario gives the CLI's hash and CSV`, () => {
    const file = path.join(root, scene);
    const out = path.join(tmp, "out.csv");
    native("run", file, "--out", out);
    const csv = fs.readFileSync(out, "utf8");
    const hash = native("hash", file).trim();
    // A module has no file system: a mesh terrain's file goes in by the path the scene writes.
    const text = fs.readFileSync(file, "utf8");
    const files = {};
    for (const [, p] of text.matchAll(/^\s*path\s*=\s*"([^"]+)"/gm)) {
      files[p] = new Uint8Array(fs.readFileSync(path.join(path.dirname(file), p)));
    }
    const r = runScenario(text, { files });
    assert.equal(r.hash, hash);
    assert.equal(r.steps, csv.split("\n").length - 2);
    // Compare line by line first, so a difference shows where it is.
    const got = r.csv.split("\n");
    const want = csv.split("\n");
    assert.equal(got.length, want.length, "number of lines");
    const k = got.findIndex((line, i) => line !== want[i]);
    assert.equal(k, -1, k < 0 ? "" : `line ${k + 1} differs:\n  wasm:   ${got[k]}\n  native: ${want[k]}`);
    assert.ok(r.csv === csv, "the CSV text is the same, byte for byte");
  });
}
