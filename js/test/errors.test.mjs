// Bad input throws an Error that names the field (in its message, in backquotes, and as its
// `field` property), and what the error is about; nothing is changed by a refused call.
import assert from "node:assert/strict";
import { before, test } from "node:test";
import { Fleet, Ground, Vehicle, init, preset } from "wallwheel";
import { init as initFiles, meshFile, runScenario } from "wallwheel/files";
import { throwsNamed } from "./helpers.mjs";

before(() => Promise.all([init(), initFiles()]));

const flat = () => Ground.plane();
// One triangle, for the mesh grounds' errors.
const tri = { vertices: [0, 0, 0, 1, 0, 0, 0, 0, 1], indices: [0, 1, 2] };
const placed = () => {
  const car = new Vehicle();
  car.place(flat());
  return car;
};

const cases = [
  // Vehicle options and settings.
  ["an unknown preset", () => new Vehicle({ preset: "lada" }), "preset", /unknown preset "lada": expected one of bmw320i, sport/],
  ["an unknown model", () => new Vehicle({ model: "magic" }), "model", /unknown model "magic"/],
  ["a misspelt option", () => new Vehicle({ presett: "sport" }), "options.presett", /unknown key: expected one of preset, model, settings/],
  ["options that are not an object", () => new Vehicle("sport"), "options", /must be an object, got "sport"/],
  ["an unknown setting", () => new Vehicle({ settings: { mas: 1200 } }), "settings.mas", /unknown vehicle setting/],
  ["a setting of the wrong type", () => new Vehicle({ settings: { mass: "heavy" } }), "settings.mass", /invalid type/],
  ["a setting out of range", () => new Vehicle({ settings: { mass: -1 } }), "settings.mass", /= -1: must be in \[1(\.0)?, 1e6\] \(kg\)/],
  ["a setting that is NaN", () => new Vehicle({ settings: { mu_max: NaN } }), "settings.mu_max", /= NaN: must be in/],
  ["an enum setting with an unknown value", () => new Vehicle({ settings: { drive: "both" } }), "settings.drive", /unknown variant `both`/],
  ["a whole-number setting given a fraction", () => new Vehicle({ settings: { solver_iterations: 2.5 } }), "settings.solver_iterations", /invalid type: floating point `2.5`, expected u32/],
  ["settings that break a rule between fields", () => new Vehicle({ settings: { shift_up_rpm: 1000, shift_down_rpm: 3000 } }), "settings.shift_down_rpm", /= 3000: must be in \(0, shift_up_rpm = 1000\)/],
  ["settings that are an array", () => new Vehicle({ settings: [1, 2] }), "settings", /must be an object, got an array/],
  ["setSettings with an unknown key", () => placed().setSettings({ wings: 2 }), "settings.wings", /unknown vehicle setting/],
  ["setModel with an unknown model", () => placed().setModel("x"), "model"],
  ["preset() with an unknown name", () => preset("x"), "name", /unknown preset/],
  // Arguments of the wrong type (wasm-bindgen's own conversions do not check them).
  ["setModel given a number", () => placed().setModel(5), "model", /must be a string, got 5/],
  ["preset() given a number", () => preset(5), "name", /must be a string, got 5/],
  ["a step on no ground", () => placed().step(undefined, {}, 0.01), "ground", /must be a Ground, got undefined/],
  ["a place on null", () => new Vehicle().place(null), "ground", /must be a Ground, got null/],
  ["a step on a plain object", () => placed().step({}, {}, 0.01), "ground", /must be a Ground, got an object/],
  ["a fleet given something that is not a car", () => new Fleet({ count: 0 }).push({}), "vehicle", /must be a Vehicle, got an object/],
  ["an impulse that is a string", () => placed().applyImpulse("up", [0, 0, 0]), "impulse"],
  ["an impulse point of two numbers", () => placed().applyImpulse([0, 1, 0], [0, 0]), "point", /three finite numbers/],
  ["a snapshot that is a number", () => placed().restore(5), "snapshot", /must be a Uint8Array, got 5/],
  ["a mesh file that is a string", () => meshFile("track.glb", { format: "glb" }), "bytes", /must be a Uint8Array, got "track.glb"/],
  ["runScenario without text", () => runScenario(undefined), "text", /must be a string, got undefined/],
  // Placing.
  ["a placement that is NaN", () => new Vehicle().place(flat(), { x: NaN }), "placement.x", /must be a finite number, got NaN/],
  ["a placement with a misspelt key", () => new Vehicle().place(flat(), { headin: 1 }), "placement.headin", /unknown key/],
  ["a placement off the ground", () => {
    const g = Ground.heightfield({ nx: 2, nz: 2, cell: 1, heights: [0, 0, 0, 0] });
    new Vehicle().place(g, { x: 50, z: 50 });
  }, "placement", /no ground under x = 50, z = 50/],
  // Stepping.
  ["a misspelt control", () => placed().step(flat(), { throtle: 1 }, 0.01), "controls.throtle", /unknown key: expected one of .*throttle/],
  ["a control of the wrong type", () => placed().step(flat(), { throttle: "full" }, 0.01), "controls.throttle", /must be a number, got "full"/],
  ["a switch given a number", () => placed().step(flat(), { handbrake: 1 }, 0.01), "controls.handbrake", /must be true or false, got 1/],
  ["a control that is NaN", () => placed().step(flat(), { steer: NaN }, 0.01), "controls.steer", /= NaN: must be finite/],
  ["no controls", () => placed().step(flat(), undefined, 0.01), "controls", /must be an object/],
  ["a step of 0 s", () => placed().step(flat(), {}, 0), "dt", /= 0: must be finite and in \(0, 0.1\] \(s\)/],
  ["a step too long", () => placed().step(flat(), {}, 0.5), "dt"],
  // Grounds.
  ["a plane too steep", () => Ground.plane({ slope: 2 }), "options.slope", /in \[0, 1.5\]/],
  ["an unknown surface", () => Ground.plane({ surface: "lava" }), "options.surface", /unknown surface "lava": expected one of asphalt/],
  ["negative friction", () => Ground.plane({ friction: -1 }), "options.friction"],
  ["gravity out of range", () => Ground.plane({ gravity: 1000 }), "options.gravity", /\[0, 100\]/],
  ["a heightfield with too few heights", () => Ground.heightfield({ nx: 3, nz: 3, cell: 1, heights: new Float32Array(8) }), "options.heights", /8 heights for a 3 x 3 grid: needs nx \* nz = 9/],
  ["a heightfield with a NaN height", () => Ground.heightfield({ nx: 2, nz: 2, cell: 1, heights: new Float64Array([0, 0, NaN, 0]) }), "options.heights", /vertex \(0, 1\) is NaN/],
  ["a heightfield height that is not a number", () => Ground.heightfield({ nx: 2, nz: 2, cell: 1, heights: [0, "a", 0, 0] }), "options.heights[1]"],
  ["heights of the wrong kind", () => Ground.heightfield({ nx: 2, nz: 2, cell: 1, heights: "0 0 0 0" }), "options.heights", /Float32Array, a Float64Array/],
  ["a heightfield of one vertex a side", () => Ground.heightfield({ nx: 1, nz: 2, cell: 1, heights: [0, 0] }), "options.nx", /whole number in \[2, 4096\]/],
  ["a heightfield cell of 0", () => Ground.heightfield({ nx: 2, nz: 2, cell: 0, heights: [0, 0, 0, 0] }), "options.cell"],
  ["a heightfield origin of one number", () => Ground.heightfield({ nx: 2, nz: 2, cell: 1, origin: [1], heights: [0, 0, 0, 0] }), "options.origin"],
  ["mesh vertices that are not x, y, z triples", () => Ground.mesh({ vertices: [0, 0, 0, 1], indices: [0, 0, 0] }), "options.vertices", /multiple of 3/],
  ["a mesh vertex that is NaN", () => Ground.mesh({ vertices: [0, 0, 0, 1, 0, 0, NaN, 0, 1], indices: [0, 1, 2] }), "options.vertices"],
  ["a mesh index that is a fraction", () => Ground.mesh({ vertices: [0, 0, 0, 1, 0, 0, 0, 0, 1], indices: [0, 1.5, 2] }), "options.indices[1]", /whole number/],
  ["a mesh index past the last vertex", () => Ground.mesh({ vertices: [0, 0, 0, 1, 0, 0, 0, 0, 1], indices: [0, 1, 9] }), "options.indices", /triangle 0 uses vertex 9, but there are 3 vertices/],
  ["mesh indices that are not triples", () => Ground.mesh({ vertices: [0, 0, 0, 1, 0, 0, 0, 0, 1], indices: [0, 1] }), "options.indices", /multiple of 3/],
  ["mesh surfaces that are not an array", () => Ground.mesh({ ...tri, surfaces: { surface: "ice" } }), "options.surfaces", /must be an array of \{ surface, friction \} objects/],
  ["no mesh surfaces", () => Ground.mesh({ ...tri, surfaces: [] }), "options.surfaces", /= 0 surfaces: must be 1 to 256 surfaces/],
  ["a mesh surface with an unknown name", () => Ground.mesh({ ...tri, surfaces: [{ surface: "lava" }] }), "options.surfaces[0].surface", /unknown surface "lava"/],
  ["a mesh surface with a misspelt key", () => Ground.mesh({ ...tri, surfaces: [{ surfce: "ice" }] }), "options.surfaces[0].surfce", /unknown key/],
  ["a triangle's surface index past the surfaces", () => Ground.mesh({ ...tri, surfaces: [{}], triangleSurfaces: [1] }), "options.triangleSurfaces[0]", /= 1: must be an index into options.surfaces, in \[0, 1\)/],
  ["more surface indices than triangles", () => Ground.mesh({ ...tri, surfaces: [{}], triangleSurfaces: [0, 0] }), "options.triangleSurfaces", /2 indices for 1 triangles/],
  ["surface indices without surfaces", () => Ground.mesh({ ...tri, triangleSurfaces: [0] }), "options.triangleSurfaces", /needs options.surfaces/],
  ["a mesh of surfaces and a surface both", () => Ground.mesh({ ...tri, surfaces: [{}], surface: "ice" }), "options.surface", /not both/],
  // Mesh files (wallwheel/files).
  ["a mesh file of an unknown format", () => meshFile(new Uint8Array(4), { format: "stl" }), "options.format", /expected "glb", "gltf" or "obj"/],
  ["a mesh file without options", () => meshFile(new Uint8Array(4)), "options", /must be an object with format/],
  ["a mesh file that is not one", () => meshFile(new Uint8Array([1, 2, 3, 4]), { format: "glb" }), "bytes"],
  ["a mesh file's surface map naming no surface", () => meshFile(new Uint8Array(4), { format: "obj", surfaces: { road: "lava" } }), "options.surfaces.road", /must be a surface name/],
  ["a mesh file with a misspelt option", () => meshFile(new Uint8Array(4), { format: "obj", gravity: 9.81 }), "options.gravity", /unknown key/],
  ["a mesh file at scale 0", () => meshFile(new Uint8Array(4), { format: "obj", scale: 0 }), "options.scale", /= 0: must be finite and > 0/],
  ["a mesh scenario without its file", () => runScenario('dt = 0.01\nduration = 1\n[terrain]\nkind = "mesh"\npath = "meshes/a.glb"\n'), "terrain.path", /not among the files given to runScenario/],
  ["a scenario's file that is not bytes", () => runScenario("dt = 0.01\nduration = 1\n", { files: { "a.glb": "x" } }), "options.files.a.glb", /must be a Uint8Array/],
  ["runScenario with a misspelt option", () => runScenario("dt = 0.01\nduration = 1\n", { file: {} }), "options.file", /unknown key: expected one of files/],
  // Fleets.
  ["a fleet of a fractional count", () => new Fleet({ count: 1.5 }), "options.count", /whole number in \[0, 100000\]/],
  ["a fleet stepped with too few controls", () => {
    const f = new Fleet({ count: 2 });
    f.step(flat(), [{}], 0.01);
  }, "controls", /has 1 entries: must have one per car \(2\)/],
  ["a fleet car's bad control", () => {
    const f = new Fleet({ count: 2 });
    f.step(flat(), [{}, { brake: NaN }], 0.01);
  }, "controls[1].brake"],
  ["a fleet index out of range", () => new Fleet({ count: 2 }).wheels(2), "index", /in \[0, 2\)/],
  // Snapshots.
  ["a snapshot that is not one", () => placed().restore(new Uint8Array([1, 2, 3, 4])), "snapshot"],
  // Scenarios.
  ["a scenario with an unknown vehicle key", () => runScenario("dt = 0.01\nduration = 1\n[vehicle]\nmas = 1\n"), "vehicle.mas", /line 4, column 1/],
  ["a scenario with dt out of range", () => runScenario("dt = 7\nduration = 1\n"), "dt", /out of range/],
];

for (const [what, fn, field, pattern] of cases) {
  test(`${what} throws an Error naming \`${field}\``, () => {
    throwsNamed(assert, fn, field, pattern);
  });
}

test("scenario errors carry the line and column", () => {
  const e = throwsNamed(assert, () => runScenario("dt = 0.01\nduration = 1\n[vehicle]\nmass = -5\n"), "vehicle.mass");
  assert.equal(e.line, 4);
  assert.equal(e.column, 8);
});

test("TOML that does not parse is an Error with its place", () => {
  assert.throws(() => runScenario("dt = = 1"), (e) => e instanceof Error && /line 1, column/.test(e.message));
});

test("a refused step changes nothing", () => {
  const ground = flat();
  const car = placed();
  car.step(ground, { throttle: 1 }, 0.01);
  const before = car.hash();
  assert.throws(() => car.step(ground, { throttle: NaN }, 0.01));
  assert.throws(() => car.step(ground, { throttle: 1 }, -1));
  assert.throws(() => car.step(ground, { throtle: 1 }, 0.01));
  assert.equal(car.hash(), before);
});
