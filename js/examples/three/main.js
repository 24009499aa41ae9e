// A car on a heightfield, simulated by wallwheel and drawn by three.js from its telemetry:
// the body from the car's pose, each wheel from its centre, steering angle and spin angle (so it
// steers, rolls and rides its suspension), skid marks where a tyre slides. Keyboard and gamepad.
//
// Serve it with `npm --prefix js run example` (http://127.0.0.1:8090/examples/three/).
import * as THREE from "three";
import { Ground, Vehicle, init } from "wallwheel";

await init();

// ------------------------------------------------------------------------------------------
// The terrain: one height function gives the physics' heightfield and the drawn mesh, vertex for
// vertex, with the same two triangles per cell.
const NX = 161, NZ = 161, CELL = 2, ORIGIN = [-160, -160];
function terrainHeight(x, z) {
  const r = Math.hypot(x, z);
  const hills = 2.2 * Math.sin(x / 23) * Math.cos(z / 31) + 1.2 * Math.sin((x + 2 * z) / 17) + 0.4 * Math.sin(x / 5.3) * Math.sin(z / 6.1);
  const t = Math.min(Math.max((r - 30) / 40, 0), 1); // flat pad around the start, hills beyond
  return hills * t * t * (3 - 2 * t);
}
const heights = new Float32Array(NX * NZ);
for (let j = 0; j < NZ; j++) for (let i = 0; i < NX; i++) heights[j * NX + i] = terrainHeight(ORIGIN[0] + i * CELL, ORIGIN[1] + j * CELL);
const ground = Ground.heightfield({ nx: NX, nz: NZ, cell: CELL, origin: ORIGIN, heights, surface: "grass" });

const START = { x: 0, z: 0, heading: 0 };
const car = new Vehicle({ preset: "sport" });
car.place(ground, START);
const settings = car.settings();

// ------------------------------------------------------------------------------------------
// The scene.
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.shadowMap.enabled = true;
document.body.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x9cc3e6);
scene.fog = new THREE.Fog(0x9cc3e6, 80, 260);
const camera = new THREE.PerspectiveCamera(60, window.innerWidth / window.innerHeight, 0.1, 600);
scene.add(new THREE.HemisphereLight(0xdfefff, 0x4a5a30, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
sun.position.set(30, 60, -20);
sun.castShadow = true;
sun.shadow.mapSize.set(1024, 1024);
Object.assign(sun.shadow.camera, { left: -20, right: 20, top: 20, bottom: -20, near: 1, far: 150 });
scene.add(sun, sun.target);

function terrainMesh() {
  const pos = new Float32Array(NX * NZ * 3);
  const col = new Float32Array(NX * NZ * 3);
  const c = new THREE.Color();
  for (let j = 0; j < NZ; j++) {
    for (let i = 0; i < NX; i++) {
      const k = j * NX + i;
      const x = ORIGIN[0] + i * CELL, z = ORIGIN[1] + j * CELL;
      pos.set([x, heights[k], z], 3 * k);
      // Grass, lighter on the heights, with a chequer of 8 m squares so motion shows.
      const chequer = ((Math.floor(x / 8) + Math.floor(z / 8)) & 1) * 0.035;
      c.setHSL(0.27, 0.45, 0.3 + 0.025 * heights[k] + chequer);
      col.set([c.r, c.g, c.b], 3 * k);
    }
  }
  // Cell (i, j): two triangles split along the diagonal (i, j)–(i+1, j+1), as the physics has it.
  const index = [];
  for (let j = 0; j < NZ - 1; j++) {
    for (let i = 0; i < NX - 1; i++) {
      const v00 = j * NX + i, v10 = v00 + 1, v01 = v00 + NX, v11 = v01 + 1;
      index.push(v00, v11, v10, v00, v01, v11);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(pos, 3));
  g.setAttribute("color", new THREE.BufferAttribute(col, 3));
  g.setIndex(index);
  g.computeVertexNormals();
  const m = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ vertexColors: true }));
  m.receiveShadow = true;
  return m;
}
scene.add(terrainMesh());

// The start pad: a light square on the flat ground.
const pad = new THREE.Mesh(new THREE.PlaneGeometry(24, 24).rotateX(-Math.PI / 2), new THREE.MeshLambertMaterial({ color: 0x8a8f96 }));
pad.position.y = 0.01;
pad.receiveShadow = true;
scene.add(pad);

// The car's body, in the vehicle frame (+Z forward, +Y up, +X left), from its settings.
const body = new THREE.Group();
{
  const [w, h, l] = settings.chassis_size;
  const [ox, oy, oz] = settings.chassis_offset;
  const paint = new THREE.MeshLambertMaterial({ color: 0xd63a2f });
  const glass = new THREE.MeshLambertMaterial({ color: 0x1d2a36 });
  const lower = new THREE.Mesh(new THREE.BoxGeometry(w, h * 0.55, l), paint);
  lower.position.set(ox, oy - h * 0.2, oz);
  const cabin = new THREE.Mesh(new THREE.BoxGeometry(w * 0.86, h * 0.45, l * 0.5), glass);
  cabin.position.set(ox, oy + h * 0.28, oz - l * 0.08);
  const lights = new THREE.Mesh(new THREE.BoxGeometry(w * 0.8, h * 0.1, 0.05), new THREE.MeshBasicMaterial({ color: 0xfff3c0 }));
  lights.position.set(ox, oy - h * 0.12, oz + l / 2 + 0.01);
  for (const m of [lower, cabin]) m.castShadow = true;
  body.add(lower, cabin, lights);
}
scene.add(body);

// Wheels: a group placed at the wheel centre, turned by the body and the wheel's steering; in it
// the tyre, rolled about the axle (+X) by the spin angle. Spokes make the roll visible.
const wheels = [0, 1, 2, 3].map(() => {
  const r = settings.wheel_radius, width = 0.24;
  const group = new THREE.Group();
  const roll = new THREE.Group();
  const tyre = new THREE.Mesh(new THREE.CylinderGeometry(r, r, width, 28).rotateZ(Math.PI / 2), new THREE.MeshLambertMaterial({ color: 0x1b1b1b }));
  tyre.castShadow = true;
  const rimMat = new THREE.MeshLambertMaterial({ color: 0xd9dde2 });
  for (const a of [0, Math.PI / 3, (2 * Math.PI) / 3]) {
    const spoke = new THREE.Mesh(new THREE.BoxGeometry(width + 0.02, r * 1.5, 0.07), rimMat);
    spoke.rotation.x = a;
    roll.add(spoke);
  }
  roll.add(tyre);
  group.add(roll);
  scene.add(group);
  return { group, roll };
});

// ------------------------------------------------------------------------------------------
// Skid marks: a ring of quads laid on the ground behind each sliding tyre.
const SKIDS = 4000;
const skidPos = new Float32Array(SKIDS * 6 * 3);
const skidGeo = new THREE.BufferGeometry();
skidGeo.setAttribute("position", new THREE.BufferAttribute(skidPos, 3));
skidGeo.setDrawRange(0, 0);
const skidMesh = new THREE.Mesh(skidGeo, new THREE.MeshBasicMaterial({ color: 0x141414, transparent: true, opacity: 0.55, depthWrite: false, polygonOffset: true, polygonOffsetFactor: -2, side: THREE.DoubleSide }));
skidMesh.frustumCulled = false;
scene.add(skidMesh);
let skidNext = 0, skidCount = 0;
const lastMark = [null, null, null, null];

function layMarks(w) {
  for (let i = 0; i < 4; i++) {
    if (!(w.inContact[i] && w.sliding[i])) {
      lastMark[i] = null;
      continue;
    }
    const n = w.normal.subarray(3 * i, 3 * i + 3);
    const p = [0, 1, 2].map((k) => w.contactPoint[3 * i + k] + 0.03 * n[k]);
    const q = lastMark[i];
    lastMark[i] = p;
    if (!q) continue;
    const dx = p[0] - q[0], dz = p[2] - q[2];
    const len = Math.hypot(dx, dz);
    if (len < 1e-3) continue;
    const sx = (-dz / len) * 0.11, sz = (dx / len) * 0.11; // half the mark's width, across the path
    const a = [q[0] + sx, q[1], q[2] + sz], b = [q[0] - sx, q[1], q[2] - sz];
    const c = [p[0] + sx, p[1], p[2] + sz], d = [p[0] - sx, p[1], p[2] - sz];
    skidPos.set([...a, ...b, ...c, ...b, ...d, ...c], skidNext * 18);
    skidNext = (skidNext + 1) % SKIDS;
    skidCount = Math.min(skidCount + 1, SKIDS);
  }
  skidGeo.attributes.position.needsUpdate = true;
  skidGeo.setDrawRange(0, skidCount * 6);
}

// ------------------------------------------------------------------------------------------
// Input: keyboard and the first gamepad (standard mapping).
const keys = new Set();
addEventListener("keydown", (e) => {
  keys.add(e.code);
  if (e.code === "KeyR") reset();
  if (e.code.startsWith("Arrow") || e.code === "Space") e.preventDefault();
});
addEventListener("keyup", (e) => keys.delete(e.code));
addEventListener("blur", () => keys.clear());

function readInput() {
  const held = (...codes) => codes.some((c) => keys.has(c));
  let throttle = held("ArrowUp", "KeyW") ? 1 : 0;
  let brake = held("ArrowDown", "KeyS") ? 1 : 0;
  let steer = (held("ArrowLeft", "KeyA") ? 1 : 0) - (held("ArrowRight", "KeyD") ? 1 : 0);
  let handbrake = held("Space");
  let shiftUp = held("KeyE"), shiftDown = held("KeyQ");
  const pad = navigator.getGamepads?.().find((g) => g && g.connected);
  if (pad) {
    const axis = pad.axes[0] ?? 0;
    if (Math.abs(axis) > 0.12) steer = -axis;
    throttle = Math.max(throttle, pad.buttons[7]?.value ?? 0);
    brake = Math.max(brake, pad.buttons[6]?.value ?? 0);
    handbrake ||= !!pad.buttons[0]?.pressed;
    shiftUp ||= !!pad.buttons[5]?.pressed;
    shiftDown ||= !!pad.buttons[4]?.pressed;
    if (pad.buttons[3]?.pressed) reset();
  }
  // Brake held at a standstill (or already backing up) reverses.
  const forward = forwardSpeed();
  const reverse = brake > 0 && throttle === 0 && forward < 0.5;
  if (reverse) [throttle, brake] = [brake, 0];
  // Less steering at speed, as a driver would.
  const limit = settings.max_steer / (1 + Math.abs(forward) / 18);
  return { throttle, brake, steer: steer * limit, handbrake, reverse, shift_up: shiftUp, shift_down: shiftDown };
}

const q = new THREE.Quaternion();
const fwd = new THREE.Vector3();
function forwardSpeed() {
  q.fromArray(car.orientation);
  fwd.set(0, 0, 1).applyQuaternion(q);
  const v = car.velocity;
  return v[0] * fwd.x + v[1] * fwd.y + v[2] * fwd.z;
}

function reset() {
  car.place(ground, START);
  lastMark.fill(null);
}

// ------------------------------------------------------------------------------------------
// The loop: fixed physics steps of 1/120 s from an accumulator, drawn from the latest state.
const DT = 1 / 120;
const hud = document.getElementById("hud");
const steerQ = new THREE.Quaternion();
const up = new THREE.Vector3(0, 1, 0);
const camPos = new THREE.Vector3(0, 4, -9);
const camLook = new THREE.Vector3();
const stats = { frames: 0, steps: 0 };
let acc = 0, last = performance.now();

function draw() {
  body.position.fromArray(car.position);
  body.quaternion.fromArray(car.orientation);
  const w = car.wheels();
  for (let i = 0; i < 4; i++) {
    const { group, roll } = wheels[i];
    group.position.fromArray(w.position, 3 * i);
    group.quaternion.copy(body.quaternion).multiply(steerQ.setFromAxisAngle(up, w.steer[i]));
    roll.rotation.x = w.spin[i];
  }
  // Chase camera: behind and above, eased.
  fwd.set(0, 0, 1).applyQuaternion(body.quaternion).setY(0).normalize();
  const target = body.position.clone().addScaledVector(fwd, -8.5).add(new THREE.Vector3(0, 3.2, 0));
  camPos.lerp(target, 0.08);
  camera.position.copy(camPos);
  camLook.copy(body.position).addScaledVector(fwd, 2).add(new THREE.Vector3(0, 0.8, 0));
  camera.lookAt(camLook);
  sun.position.copy(body.position).add(new THREE.Vector3(30, 60, -20));
  sun.target.position.copy(body.position);
  const t = car.telemetry();
  const gear = t.gear < 0 ? "R" : t.gear === 0 ? "N" : String(t.gear);
  const flags = ["abs", "tcs", "esc"].filter((k) => t[k]).join(" ").toUpperCase();
  hud.textContent = `${(forwardSpeed() * 3.6).toFixed(0).padStart(4)} km/h   gear ${gear}   ${t.rpm.toFixed(0).padStart(5)} rpm   ${flags}`;
  renderer.render(scene, camera);
}

function frame(now) {
  acc += Math.min((now - last) / 1000, 0.1);
  last = now;
  const controls = readInput();
  while (acc >= DT) {
    car.step(ground, controls, DT);
    layMarks(car.wheels());
    acc -= DT;
    stats.steps++;
  }
  draw();
  stats.frames++;
  requestAnimationFrame(frame);
}

addEventListener("resize", () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

// For the page's end-to-end test (js/test/page.test.mjs).
window.example = {
  car,
  ground,
  stats,
  skids: () => skidCount,
  // What was drawn: the body's and each wheel's pose, and each tyre's roll about its axle.
  drawn: () => ({
    body: body.quaternion.toArray(),
    wheels: wheels.map(({ group, roll }) => ({ position: group.position.toArray(), quaternion: group.quaternion.toArray(), roll: roll.rotation.x })),
  }),
};
requestAnimationFrame(frame);
