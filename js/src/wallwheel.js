// wallwheel: vehicle physics for racing games, compiled to WebAssembly.
//
// The package's main entry: what a game needs (cars, fleets, grounds, presets, settings). The
// scenario runner and the mesh-file readers are in the "wallwheel/files" entry, a module of its
// own, so that a game does not load them. The wasm module is embedded (gzipped, base64, in
// ./wasm.js), so the package loads the same way in node, in a bundler and from a plain
// <script type="module">, with no file to serve and no configuration. Call `await init()` once
// before anything else; calling it again returns the same promise.
import initBindings from "./bindings.js";
import wasmBase64 from "./wasm.js";
import { once } from "./inflate.js";

export { Vehicle, Fleet, Ground, preset, presets, models, defaultControls, version } from "./bindings.js";

/**
 * Compile and instantiate the embedded wasm module. Resolves when the package is ready; safe to
 * call any number of times (every call returns the same promise).
 */
export const init = once(initBindings, wasmBase64);
