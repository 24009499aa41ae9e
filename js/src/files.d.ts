// Types of the wallwheel/files entry: runScenario and meshFile (generated from the Rust bindings,
// crates/wallwheel-js/src/files.rs, into files-bindings.d.ts).
export { runScenario, meshFile } from "./files-bindings.js";
export type { ScenarioOptions, ScenarioResult, MeshFileOptions, MeshData } from "./files-bindings.js";

/**
 * Compile and instantiate this entry's embedded wasm module. Resolves when runScenario and
 * meshFile are ready; safe to call any number of times (every call returns the same promise).
 */
export function init(): Promise<void>;
