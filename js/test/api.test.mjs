// The API as JS game code uses it: narrated scenes with analytic expectations or invariants.
import assert from "node:assert/strict";
import { before, test } from "node:test";
import fs from "node:fs";
import path from "node:path";
import * as ww from "wallwheel";
import { Fleet, Ground, Vehicle, defaultControls, init, models, preset, presets } from "wallwheel";
import * as files from "wallwheel/files";
import { meshFile, runScenario } from "wallwheel/files";
import { root } from "./helpers.mjs";

before(() => Promise.all([init(), files.init()]));

const DT = 1 / 120;
const run = (car, ground, controls, steps) => {
  for (let i = 0; i < steps; i++) car.step(ground, controls, DT);
};

test("init() is safe to call twice: both calls give the same promise, and the package works after", async () => {
  const a = ww.init();
  const b = ww.init();
  assert.equal(a, b);
  await a;
  await b;
  assert.equal(await ww.init(), undefined);
  assert.deepEqual(presets(), ["bmw320i", "sport", "hatchback", "rally", "bench-box"]);
  assert.deepEqual(models(), ["default", "paper", "angular-velocity", "front-wheel", "pacejka"]);
  assert.match(ww.version(), /^\d+\.\d+\.\d+/);
});

test("the files entry has an init() of its own, also safe to call twice, and only runScenario and meshFile besides", async () => {
  const a = files.init();
  assert.equal(files.init(), a);
  assert.notEqual(a, ww.init(), "a module of its own");
  assert.equal(await a, undefined);
  assert.deepEqual(Object.keys(files).sort(), ["init", "meshFile", "runScenario"]);
  assert.ok(!("runScenario" in ww) && !("meshFile" in ww.Ground), "the core entry has no file readers");
  assert.equal(runScenario("dt = 0.01\nduration = 0.1\n").steps, 10);
});

test("a car left on flat ground settles: every wheel touches, its centre one radius up, the suspension at the lever-rule static length", () => {
  const ground = Ground.plane();
  const car = new Vehicle({ preset: "bmw320i" });
  car.place(ground, { x: 3, z: -2 });
  run(car, ground, {}, 240);
  const s = car.settings();
  const w = car.wheels();
  const l = s.cg_to_front + s.cg_to_rear;
  const g = ground.gravity;
  // Per wheel: half the axle's static load, F_front = m g l_r / l; compression = F / k.
  const load = [0.5 * s.mass * g * s.cg_to_rear / l, 0.5 * s.mass * g * s.cg_to_front / l];
  for (let i = 0; i < 4; i++) {
    assert.equal(w.inContact[i], 1, `wheel ${i} touches`);
    assert.ok(Math.abs(w.position[3 * i + 1] - s.wheel_radius) < 1e-6, `wheel ${i} centre y ${w.position[3 * i + 1]}`);
    const expected = s.suspension_rest_length - load[i < 2 ? 0 : 1] / s.suspension_stiffness;
    assert.ok(Math.abs(w.suspensionLength[i] - expected) < 2e-3, `wheel ${i} length ${w.suspensionLength[i]} vs ${expected}`);
    assert.ok(Math.abs(w.load[i] - load[i < 2 ? 0 : 1]) < 0.02 * load[i < 2 ? 0 : 1], `wheel ${i} load ${w.load[i]}`);
    assert.ok(Math.abs(w.angularVelocity[i]) < 1e-3, `wheel ${i} not spinning`);
  }
  assert.ok(car.speed < 1e-3, `at rest: ${car.speed} m/s`);
  // It stayed where it was put, the right way up: body +Y is world +Y.
  assert.ok(Math.abs(car.position[0] - 3) < 1e-3 && Math.abs(car.position[2] + 2) < 1e-3);
  const [qx, qy, qz, qw] = car.orientation;
  const upY = 1 - 2 * (qx * qx + qz * qz);
  assert.ok(upY > 0.9999, `upright: ${upY}`);
  const t = car.telemetry();
  assert.equal(t.gear >= 0, true);
  assert.equal(typeof t.abs, "boolean");
});

test("throttle drives a rear-drive car forward along +Z; the free front wheels roll at v / r and their spin angle advances", () => {
  const ground = Ground.plane();
  const car = new Vehicle({ preset: "sport" });
  car.place(ground);
  run(car, ground, { throttle: 1 }, 240);
  const spin0 = car.wheels().spin;
  car.step(ground, { throttle: 1 }, DT);
  const w = car.wheels();
  const r = car.settings().wheel_radius;
  const v = car.velocity;
  assert.ok(v[2] > 8, `two seconds of throttle: ${v[2]} m/s along +Z`);
  assert.ok(Math.abs(v[0]) < 0.05 * v[2], `straight: vx ${v[0]}`);
  for (const i of [0, 1]) {
    const rolling = w.angularVelocity[i] * r;
    assert.ok(Math.abs(rolling - v[2]) < 0.02 * v[2], `front wheel ${i}: ω r = ${rolling}, v = ${v[2]}`);
    // spin advances by ω dt (mod 2π).
    const d = (w.spin[i] - spin0[i] + 2 * Math.PI) % (2 * Math.PI);
    assert.ok(Math.abs(d - w.angularVelocity[i] * DT) < 1e-9, `front wheel ${i} spin advanced ${d}`);
    assert.ok(w.spin[i] >= 0 && w.spin[i] < 2 * Math.PI);
  }
  for (const i of [2, 3]) assert.ok(w.driveTorque[i] > 0, `rear wheel ${i} driven: ${w.driveTorque[i]} N·m`);
  for (const i of [0, 1]) assert.equal(w.driveTorque[i], 0, `front wheel ${i} not driven`);
  const t = car.telemetry();
  assert.ok(t.rpm > 1000 && t.gear >= 1, `engine ${t.rpm} rpm in gear ${t.gear}`);
  assert.ok(car.time > 2 && Math.abs(car.time - 241 * DT) < 1e-9);
});

test("steering left turns the front wheels (+), not the rear, and the car heads toward +X (heading + turns left from +Z)", () => {
  const ground = Ground.plane();
  const car = new Vehicle({ preset: "bmw320i" });
  car.place(ground, { speed: 10 });
  run(car, ground, { throttle: 0.3, steer: 0.1 }, 120);
  const w = car.wheels();
  assert.ok(w.steer[0] > 0 && w.steer[1] > 0, `front wheels steer ${w.steer[0]}, ${w.steer[1]}`);
  assert.ok(Math.abs(car.steer - 0.1) < 1e-12, `the steering reached its target: ${car.steer}`);
  assert.equal(w.steer[2], 0);
  assert.equal(w.steer[3], 0);
  // Ackermann: the inner (left) wheel steers more.
  assert.ok(w.steer[0] > w.steer[1]);
  assert.ok(car.velocity[0] > 1, `turned toward +X: vx ${car.velocity[0]}`);
  assert.ok(car.angularVelocity[1] > 0, "yaw rate + (left)");
});

test("a heightfield from a Float32Array and from a Float64Array of the same heights gives the same bits", () => {
  const nx = 33, nz = 33;
  const h64 = new Float64Array(nx * nz);
  // Heights exact in f32: multiples of 1/64 m.
  for (let j = 0; j < nz; j++) for (let i = 0; i < nx; i++) h64[j * nx + i] = Math.round(8 * Math.sin(i / 5) * Math.cos(j / 7)) / 64;
  const h32 = Float32Array.from(h64);
  const hArr = Array.from(h64);
  const hashes = [h64, h32, hArr].map((heights) => {
    const ground = Ground.heightfield({ nx, nz, cell: 2, origin: [-32, -32], heights, surface: "grass" });
    const car = new Vehicle({ preset: "rally" });
    car.place(ground, { x: 0, z: 0, heading: 0.3 });
    run(car, ground, { throttle: 0.6, steer: 0.1 }, 180);
    assert.equal(car.wheels().surface.filter((s) => s === "grass").length >= 3, true);
    return car.hash();
  });
  assert.equal(hashes[1], hashes[0]);
  assert.equal(hashes[2], hashes[0]);
  // The ground answers with what it was given: height at a vertex, and nothing outside.
  const g = Ground.heightfield({ nx, nz, cell: 2, origin: [-32, -32], heights: h32 });
  assert.equal(g.sample(-32 + 2 * 5, -32 + 2 * 7).height, h64[7 * nx + 5]);
  assert.equal(g.sample(100, 0), undefined);
});

test("a plane's height is height − x·tan(slope), and a car parked across it holds still", () => {
  const ground = Ground.plane({ slope: 0.1, height: 1, surface: "concrete" });
  const s = ground.sample(4, 9);
  assert.ok(Math.abs(s.height - (1 - 4 * Math.tan(0.1))) < 1e-12);
  assert.ok(Math.abs(s.normal[0] - Math.sin(0.1)) < 1e-12);
  assert.equal(s.surface, "concrete");
  assert.equal(s.friction, 0.9);
  const car = new Vehicle({ preset: "hatchback" });
  car.place(ground, { heading: 0 }); // facing +Z: across the slope (downhill is +X)
  run(car, ground, { brake: 1 }, 240);
  assert.ok(car.speed < 0.01, `parked: ${car.speed} m/s`);
});

test("Vehicle.step is the library's step: a car driven through the API ends exactly where runScenario's does", () => {
  const toml = `dt = 0.01\nduration = 3\nmodel = "default"\n[vehicle]\npreset = "sport"\nmass = 1400\n[initial]\nposition = [1, 0, 2]\nheading_deg = 90\nspeed = 5\n[[controls]]\nt = 0\nthrottle = 0.8\nsteer = 0.05\n`;
  const r = runScenario(toml);
  const last = r.csv.trimEnd().split("\n").at(-1).split(",").map(Number);
  const ground = Ground.plane();
  const car = new Vehicle({ preset: "sport", model: "default", settings: { mass: 1400 } });
  car.place(ground, { x: 1, z: 2, heading: 90 * (Math.PI / 180), speed: 5 });
  for (let i = 0; i < 300; i++) car.step(ground, { throttle: 0.8, steer: 0.05 }, 0.01);
  assert.equal(r.steps, 300);
  assert.deepEqual([...car.position], last.slice(1, 4), "x, y, z");
  assert.deepEqual([...car.velocity], last.slice(7, 10), "vx, vy, vz");
  assert.equal(car.telemetry().rpm, last[25], "rpm");
});

test("a Fleet steps each car exactly as Vehicle.step does", () => {
  const ground = Ground.plane();
  const fleet = new Fleet({ count: 3, preset: "sport" });
  const alone = [0, 1, 2].map(() => new Vehicle({ preset: "sport" }));
  const controls = [{ throttle: 1 }, { throttle: 0.5, steer: 0.2 }, { brake: 1, handbrake: true }];
  for (let i = 0; i < 3; i++) {
    fleet.place(i, ground, { x: 10 * i, speed: 8 });
    alone[i].place(ground, { x: 10 * i, speed: 8 });
  }
  for (let k = 0; k < 120; k++) {
    fleet.step(ground, controls, DT);
    alone.forEach((car, i) => car.step(ground, controls[i], DT));
  }
  assert.equal(fleet.length, 3);
  const p = fleet.positions();
  const q = fleet.orientations();
  for (let i = 0; i < 3; i++) {
    assert.equal(fleet.vehicle(i).hash(), alone[i].hash(), `car ${i}`);
    assert.deepEqual([...p.subarray(3 * i, 3 * i + 3)], [...alone[i].position]);
    assert.deepEqual([...q.subarray(4 * i, 4 * i + 4)], [...alone[i].orientation]);
    assert.deepEqual(fleet.wheels(i).spin, alone[i].wheels().spin);
    assert.deepEqual(fleet.telemetry(i), alone[i].telemetry());
  }
  fleet.push(alone[0]);
  assert.equal(fleet.length, 4);
  assert.equal(fleet.vehicle(3).hash(), alone[0].hash());
  assert.notEqual(fleet.hash(), new Fleet({ count: 4, preset: "sport" }).hash());
});

test("snapshot and restore continue a run bit-identically; clone is independent", () => {
  const ground = Ground.plane();
  const a = new Vehicle({ preset: "rally" });
  a.place(ground);
  run(a, ground, { throttle: 1, steer: 0.2 }, 60);
  const snap = a.snapshot();
  const b = a.clone();
  run(a, ground, { throttle: 1, steer: 0.2 }, 60);
  const c = new Vehicle({ preset: "rally" });
  c.restore(snap);
  run(c, ground, { throttle: 1, steer: 0.2 }, 60);
  assert.equal(c.hash(), a.hash());
  assert.notEqual(b.hash(), a.hash());
  run(b, ground, { throttle: 1, steer: 0.2 }, 60);
  assert.equal(b.hash(), a.hash());
});

test("settings are the library's flat keys: a preset as an object, overridden key by key, read back", () => {
  const sport = preset("sport");
  assert.equal(typeof sport.mass, "number");
  assert.ok(Array.isArray(sport.gear_ratios));
  const car = new Vehicle({ preset: "sport", settings: { mass: 1500, abs: false, solver_iterations: 12 } });
  const s = car.settings();
  assert.deepEqual(Object.keys(s), Object.keys(sport));
  assert.equal(s.mass, 1500);
  assert.equal(s.abs, false);
  assert.equal(s.solver_iterations, 12);
  assert.deepEqual(s.gear_ratios, sport.gear_ratios);
  car.setSettings({ mu_max: 0.5 });
  assert.equal(car.settings().mu_max, 0.5);
  assert.equal(car.settings().mass, 1500);
  car.setModel("paper");
  assert.equal(car.model, "paper");
  assert.deepEqual(Object.keys(defaultControls()).sort(), ["abs_off", "brake", "clutch", "esc_off", "handbrake", "reverse", "shift_down", "shift_up", "steer", "tcs_off", "throttle"]);
});

test("the drivetrain's controls pass through: shift_up in a manual gearbox changes gear once per press", () => {
  const ground = Ground.plane();
  const car = new Vehicle({ preset: "sport", settings: { transmission: "manual" } });
  car.place(ground);
  run(car, ground, { throttle: 0.2 }, 10);
  const g0 = car.telemetry().gear;
  run(car, ground, { throttle: 0.2, shift_up: true }, 30); // held: one press
  run(car, ground, { throttle: 0.2 }, 60);
  assert.equal(car.telemetry().gear, g0 + 1, `gear ${g0} → ${car.telemetry().gear}`);
});

test("applyImpulse moves the car by J / m", () => {
  const ground = Ground.plane({ gravity: 0 });
  const car = new Vehicle({ preset: "bench-box" });
  car.place(ground);
  const m = car.settings().mass;
  car.applyImpulse([m * 2, 0, 0], [...car.position]);
  assert.ok(Math.abs(car.velocity[0] - 2) < 1e-12, `vx ${car.velocity[0]}`);
});

// A flat square 100 m a side at y = 0.5 m, as vertex and index arrays (two triangles).
const quad = {
  vertices: new Float64Array([-50, 0.5, -50, 50, 0.5, -50, 50, 0.5, 50, -50, 0.5, 50]),
  indices: new Uint32Array([0, 1, 2, 0, 2, 3]),
};

test("a car on a flat triangle mesh rests exactly as on a plane at the mesh's height", () => {
  const settle = (ground) => {
    const car = new Vehicle({ preset: "sport" });
    car.place(ground, { x: 1, z: 2 });
    run(car, ground, {}, 240);
    return { position: [...car.position], wheels: [...car.wheels().position], touching: [...car.wheels().inContact] };
  };
  const mesh = settle(Ground.mesh(quad));
  const plane = settle(Ground.plane({ height: 0.5 }));
  assert.deepEqual(mesh.touching, [1, 1, 1, 1]);
  for (let i = 0; i < 3; i++) assert.ok(Math.abs(mesh.position[i] - plane.position[i]) < 1e-6, `position[${i}]: mesh ${mesh.position[i]}, plane ${plane.position[i]}`);
  for (let i = 0; i < 12; i++) assert.ok(Math.abs(mesh.wheels[i] - plane.wheels[i]) < 1e-6, `wheel coordinate ${i}`);
});

test("a three.js geometry's arrays (Float32Array positions, Uint16Array index) are a mesh ground; so are an OBJ file's bytes, bit for bit as the same arrays", async () => {
  const THREE = await import("three");
  const g = new THREE.PlaneGeometry(100, 100, 4, 4).rotateX(-Math.PI / 2).translate(0, 0.5, 0);
  assert.ok(g.attributes.position.array instanceof Float32Array && g.index.array instanceof Uint16Array);
  const ground = Ground.mesh({ vertices: g.attributes.position.array, indices: g.index.array });
  const car = new Vehicle({ preset: "sport" });
  car.place(ground, { x: 3, z: -7 });
  run(car, ground, {}, 240);
  const w = car.wheels();
  for (let i = 0; i < 4; i++) {
    assert.equal(w.inContact[i], 1, `wheel ${i} touches`);
    assert.ok(Math.abs(w.position[3 * i + 1] - 0.5 - car.settings().wheel_radius) < 1e-5, `wheel ${i} centre y ${w.position[3 * i + 1]}`);
  }
  // The quad as an OBJ file (1-based indices): the same triangles as the arrays.
  const obj = "v -50 0.5 -50\nv 50 0.5 -50\nv 50 0.5 50\nv -50 0.5 50\nf 1 2 3\nf 1 3 4\n";
  const data = meshFile(new TextEncoder().encode(obj), { format: "obj" });
  assert.deepEqual([...data.indices], [0, 1, 2, 0, 2, 3]);
  assert.deepEqual([...data.vertices], [...quad.vertices]);
  assert.deepEqual(data.surfaces, [{ surface: "asphalt", friction: 1 }]);
  assert.deepEqual([...data.triangleSurfaces], [0, 0]);
  const fromFile = Ground.mesh(data);
  const drive = (ground) => {
    const car = new Vehicle({ preset: "rally" });
    car.place(ground);
    run(car, ground, { throttle: 0.6, steer: 0.2 }, 360);
    return car.hash();
  };
  assert.equal(drive(fromFile), drive(Ground.mesh(quad)));
});

test("an OBJ file's materials become the mesh's surfaces: meshFile's arrays carry them to Ground.mesh, triangle by triangle", () => {
  // Two squares side by side: x in [0, 10] is "road", x in [10, 20] "verge_02" (a name that
  // starts with a surface's name is that surface); the surface map names the road concrete.
  const obj = [
    "v 0 0 0", "v 10 0 0", "v 10 0 10", "v 0 0 10", "v 20 0 0", "v 20 0 10",
    "usemtl road", "f 1 4 3 2",
    "usemtl grass_02", "f 2 3 6 5",
  ].join("\n");
  const data = meshFile(new TextEncoder().encode(obj), { format: "obj", surfaces: { road: "concrete" }, surface: "ice" });
  assert.equal(data.indices.length, 12, "two quads, four triangles");
  assert.deepEqual(data.surfaces.map((s) => s.surface).sort(), ["concrete", "grass"]);
  const ground = Ground.mesh({ ...data, gravity: 9.81 });
  assert.equal(ground.sample(5, 5).surface, "concrete");
  assert.equal(ground.sample(5, 5).friction, 0.9);
  assert.equal(ground.sample(15, 5).surface, "grass");
  assert.equal(ground.sample(15, 5).friction, 0.55);
  assert.equal(ground.sample(25, 5), undefined, "no ground beside the mesh");
  // The same surfaces given by hand: triangle k of surfaces[triangleSurfaces[k]].
  const byHand = Ground.mesh({
    vertices: data.vertices,
    indices: data.indices,
    surfaces: [{ surface: "sand", friction: 0.3 }, { surface: "ice" }],
    triangleSurfaces: [1, 1, 0, 0],
  });
  assert.equal(byHand.sample(5, 5).surface, "ice");
  assert.equal(byHand.sample(5, 5).friction, 0.1);
  assert.deepEqual([byHand.sample(15, 5).surface, byHand.sample(15, 5).friction], ["sand", 0.3]);
});

test("a glTF file through meshFile and Ground.mesh is the scenario's mesh, bit for bit: a car driven over scenes/overpass-over.toml's bridge ends where runScenario's does", () => {
  const text = fs.readFileSync(path.join(root, "scenes", "overpass-over.toml"), "utf8");
  const bytes = new Uint8Array(fs.readFileSync(path.join(root, "scenes", "meshes", "overpass.glb")));
  const r = runScenario(text, { files: { "meshes/overpass.glb": bytes } });
  const rows = r.csv.trimEnd().split("\n").slice(1).map((line) => line.split(",").map(Number));
  const last = rows.at(-1);
  // The scene's [terrain] and [initial] through the API: the mesh, the surface map, the
  // placement (on a mesh, the highest surface at or below y + 2 m).
  const ground = Ground.mesh(meshFile(bytes, { format: "glb", surfaces: { concrete: "concrete" } }));
  const car = new Vehicle();
  car.place(ground, { x: 0, z: -100, heading: 0, speed: 15, y: 0 });
  for (let i = 0; i < r.steps; i++) car.step(ground, { throttle: 0.25 }, 0.008333333);
  // Over z = 0 the car is on the deck, 5 m up (the centre of mass higher still), not under it.
  const over = rows.find((row) => row[3] > 0);
  assert.ok(over[2] > 5, `on the deck over z = 0: y ${over[2]}`);
  assert.deepEqual([...car.position], last.slice(1, 4), "x, y, z");
  assert.deepEqual([...car.velocity], last.slice(7, 10), "vx, vy, vz");
});
