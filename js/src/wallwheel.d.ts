// Types of the wallwheel package's main entry (wallwheel/files has its own, files.d.ts). The
// classes, functions and option types are generated from the Rust bindings
// (crates/wallwheel-js/src/game.rs) into bindings.d.ts; VehicleSettings and Controls from
// the library's own keys at build time (js/build.mjs).
export {
  Vehicle,
  Fleet,
  Ground,
  preset,
  presets,
  models,
  defaultControls,
  version,
} from "./bindings.js";
export type {
  VehicleSettings,
  Controls,
  Placement,
  PlaneOptions,
  HeightfieldOptions,
  SurfaceOptions,
  GroundSample,
  VehicleOptions,
  FleetOptions,
  WheelTelemetry,
  CarTelemetry,
  MeshOptions,
  SurfaceName,
  ModelName,
  PresetName,
} from "./bindings.js";

/**
 * Compile and instantiate the embedded wasm module. Resolves when the package is ready; safe to
 * call any number of times (every call returns the same promise).
 */
export function init(): Promise<void>;
