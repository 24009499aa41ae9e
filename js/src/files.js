// wallwheel/files: the scenario runner and the mesh-file readers, a wasm module of their own
// (the TOML, glTF and OBJ readers are most of the code, and a game needs none of them).
//
// runScenario(text, { files }) gives the CLI's hash and CSV; meshFile(bytes, { format }) gives a
// mesh file's triangles as plain arrays for Ground.mesh of the "wallwheel" entry (objects of one
// wasm module cannot go to another; arrays can). Call `await init()` of this entry before using
// it (the "wallwheel" entry's init() loads only its own module); calling it again returns the
// same promise. Embedded like the main entry's module (./files-wasm.js).
import initBindings from "./files-bindings.js";
import wasmBase64 from "./files-wasm.js";
import { once } from "./inflate.js";

export { runScenario, meshFile } from "./files-bindings.js";

/**
 * Compile and instantiate this entry's embedded wasm module. Resolves when runScenario and
 * meshFile are ready; safe to call any number of times (every call returns the same promise).
 */
export const init = once(initBindings, wasmBase64);
