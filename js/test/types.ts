// Compiled by package.test.mjs with `tsc --noEmit --strict`: the package's types describe the
// API as the tests use it, and they catch misspelt settings, controls and options.
import { Fleet, Ground, Vehicle, init, preset } from "wallwheel";
import type { CarTelemetry, Controls, VehicleSettings, WheelTelemetry } from "wallwheel";
import { init as initFiles, meshFile, runScenario } from "wallwheel/files";
import type { MeshData, ScenarioResult } from "wallwheel/files";

async function main(): Promise<void> {
  await init();
  const ground: Ground = Ground.heightfield({ nx: 2, nz: 2, cell: 1, heights: new Float32Array(4), surface: "grass" });
  const plane = Ground.plane({ slope: 0.1, gravity: 9.81 });
  const car = new Vehicle({ preset: "sport", model: "default", settings: { mass: 1400, abs: false, gear_ratios: [3, 2, 1] } });
  car.place(plane, { x: 0, z: 0, heading: Math.PI / 2 });
  const controls: Controls = { throttle: 1, steer: 0.1, shift_up: true };
  car.step(ground, controls, 1 / 60);
  const w: WheelTelemetry = car.wheels();
  const y: number = w.position[1] + w.suspensionLength[0] + w.spin[0] + w.steer[0] + w.angularVelocity[0];
  const t: CarTelemetry = car.telemetry();
  const rpm: number = t.rpm + t.gear + y;
  const q: Float64Array = car.orientation;
  const s: VehicleSettings = preset("bmw320i");
  const mass: number = s.mass + rpm + q[3];
  const fleet = new Fleet({ count: 2, preset: "rally" });
  fleet.step(ground, [{}, { brake: 1 }], 1 / 60);
  const p: Float64Array = fleet.positions();
  await initFiles();
  const { hash, csv }: ScenarioResult = runScenario("dt = 0.01\nduration = 1\n", { files: { "a.glb": new Uint8Array(4) } });
  // A mesh file's arrays are the core's mesh options.
  const data: MeshData = meshFile(new Uint8Array(4), { format: "glb", surfaces: { road: "concrete" }, surface: "grass" });
  const mesh: Ground = Ground.mesh({ ...data, gravity: 9.81 });
  const several = Ground.mesh({ vertices: data.vertices, indices: data.indices, surfaces: [{ surface: "ice", friction: 0.1 }], triangleSurfaces: new Uint8Array(1) });
  console.log(mesh.gravity + several.gravity + data.triangleSurfaces.length);
  console.log(hash.length + csv.length + p.length + mass);

  // @ts-expect-error: a misspelt setting
  new Vehicle({ settings: { mas: 1 } });
  // @ts-expect-error: a misspelt control
  car.step(ground, { throtle: 1 }, 1 / 60);
  // @ts-expect-error: an unknown preset
  new Vehicle({ preset: "lada" });
  // @ts-expect-error: a setting of the wrong type
  new Vehicle({ settings: { mass: "heavy" } });
  // @ts-expect-error: a mesh file format it does not read
  meshFile(new Uint8Array(4), { format: "stl" });
  // @ts-expect-error: a mesh surface that is not one
  Ground.mesh({ vertices: [], indices: [], surfaces: [{ surface: "lava" }] });
  // @ts-expect-error: the core entry has no scenario runner
  import("wallwheel").then((m) => m.runScenario);
  // @ts-expect-error: heights must be numbers
  Ground.heightfield({ nx: 2, nz: 2, cell: 1, heights: ["0"] });
}
main();
