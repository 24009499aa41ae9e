// Runs the benchmark scene compiled to wasm32-unknown-unknown in node and prints
// "wasm SCENE N STEPS SECONDS VEHICLE_STEPS_PER_S HASH" (see benches/run.sh).
//   node benches/wasm/run.mjs path/to/wasm_scene.wasm heightfield 256 600
import { readFileSync } from "node:fs";
import { performance } from "node:perf_hooks";

const [path, scene = "heightfield", nArg = "256", stepsArg = "600"] = process.argv.slice(2);
const n = Number(nArg), steps = Number(stepsArg), warmup = 60;
const { instance } = await WebAssembly.instantiate(readFileSync(path), {});
const w = instance.exports;
w.setup(scene === "flat" ? 0 : 1, n);
w.steps(0, warmup);
const t0 = performance.now();
w.steps(warmup, steps);
const seconds = (performance.now() - t0) / 1000;
const hash = BigInt.asUintN(64, w.state_hash()).toString(16).padStart(16, "0");
console.log(`wasm ${scene} ${n} ${steps} ${seconds.toFixed(6)} ${Math.round((n * steps) / seconds)} ${hash}`);
