// Run scenario files in the wasm32 build of wallwheel under node and print their hashes,
// one "HASH  FILE" line each. Usage: node scripts/wasm-hash.mjs MODULE.wasm SCENARIO.toml...
import { readFileSync } from "node:fs";

const [wasmPath, ...scenes] = process.argv.slice(2);
const { instance } = await WebAssembly.instantiate(readFileSync(wasmPath), {});
const ex = instance.exports;
let failed = false;
for (const scene of scenes) {
  const text = readFileSync(scene);
  const ptr = ex.ww_alloc(text.length);
  new Uint8Array(ex.memory.buffer, ptr, text.length).set(text);
  const hash = ex.ww_scenario_hash(ptr, text.length);
  ex.ww_free(ptr, text.length);
  if (hash === 0n) {
    const msg = new TextDecoder().decode(new Uint8Array(ex.memory.buffer, ex.ww_error_ptr(), ex.ww_error_len()));
    console.error(`${scene}: ${msg}`);
    failed = true;
    continue;
  }
  console.log(`${BigInt.asUintN(64, hash).toString(16).padStart(16, "0")}  ${scene}`);
}
process.exit(failed ? 1 : 0);
