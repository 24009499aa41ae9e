// Build the wallwheel npm package into js/pkg/ (`npm --prefix js run build`). Two wasm modules
// from the one crate, each with its own entry: `wallwheel` (feature `game`: cars, fleets,
// grounds, presets, settings; what a game loads) and `wallwheel/files` (feature `files`:
// runScenario and meshFile, the TOML, glTF and OBJ readers). For each:
//
//  1. wasm-bindgen-cli at the version of the crate's wasm-bindgen (from Cargo.lock): the one on
//     PATH or in $WASM_BINDGEN if it is that version, else the one this script installed before
//     under ${CARGO_HOME:-~/.cargo}/tools/wasm-bindgen-cli-VERSION, else it installs it there
//     (`cargo install`, about 4 minutes, once per machine);
//  2. `cargo build --profile wasm-release -p wallwheel-js --target wasm32-unknown-unknown
//     --no-default-features --features FEATURE` (release with fat LTO and one codegen unit, no
//     debug info: Cargo.toml), with LLVM's inlining threshold lowered to 100 for the wasm target;
//  3. `wasm-bindgen --target web`, with the glue's fallback of fetching a .wasm file next to it
//     removed (the module is embedded, so bundlers find no asset to resolve);
//  4. `wasm-opt -O3` (binaryen, from npm): smaller and faster; the tests check that every scene
//     still gives the native bits;
//  5. the module gzipped and embedded as base64 (pkg/wasm.js, pkg/files-wasm.js; init()
//     inflates it with the platform's DecompressionStream, src/inflate.js), the entries
//     (src/wallwheel.js, src/files.js, .d.ts), the types of the settings and controls generated
//     from the library's own keys, and pkg/package.json.
// Prints each wasm's size and gzipped size.
import { spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";
import zlib from "node:zlib";

const js = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(js, "..");
const pkg = path.join(js, "pkg");
const target = process.env.CARGO_TARGET_DIR
  ? path.resolve(root, process.env.CARGO_TARGET_DIR)
  : path.join(root, "target");

function run(cmd, args, opts = {}) {
  console.log(`+ ${cmd} ${args.join(" ")}`);
  const r = spawnSync(cmd, args, { stdio: "inherit", cwd: root, ...opts });
  if (r.error) throw new Error(`${cmd}: ${r.error.message}`);
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(" ")} exited with ${r.status}`);
}

/** The version of `name` in Cargo.lock (exactly one must be locked). */
function locked(name) {
  const lock = fs.readFileSync(path.join(root, "Cargo.lock"), "utf8");
  const found = [...lock.matchAll(/\[\[package\]\]\nname = "([^"]+)"\nversion = "([^"]+)"/g)]
    .filter((m) => m[1] === name)
    .map((m) => m[2]);
  if (found.length !== 1) throw new Error(`Cargo.lock has ${found.length} versions of ${name}: ${found}`);
  return found[0];
}

/** A wasm-bindgen binary of exactly `version`, installed if there is none. */
function wasmBindgen(version) {
  const want = `wasm-bindgen ${version}`;
  const cargoHome = process.env.CARGO_HOME || path.join(os.homedir(), ".cargo");
  const toolRoot = path.join(cargoHome, "tools", `wasm-bindgen-cli-${version}`);
  const tool = path.join(toolRoot, "bin", "wasm-bindgen");
  const is = (bin) => {
    const r = spawnSync(bin, ["--version"], { encoding: "utf8" });
    return r.status === 0 && r.stdout.trim() === want;
  };
  for (const bin of [process.env.WASM_BINDGEN, "wasm-bindgen", tool]) {
    if (bin && is(bin)) return bin;
  }
  console.log(`== installing wasm-bindgen-cli ${version} into ${toolRoot} (once per machine, about 4 minutes)`);
  run("cargo", ["install", "wasm-bindgen-cli", "--version", version, "--root", toolRoot]);
  if (!is(tool)) throw new Error(`${tool} --version is not "${want}"`);
  return tool;
}

/** The workspace's version (Cargo.toml, [workspace.package]). */
function workspaceVersion() {
  const toml = fs.readFileSync(path.join(root, "Cargo.toml"), "utf8");
  const m = toml.match(/\[workspace\.package\][^[]*?\nversion = "([^"]+)"/);
  if (!m) throw new Error("no version in Cargo.toml's [workspace.package]");
  return m[1];
}

/** A TypeScript interface from a default object: each key typed by its value. */
function tsInterface(name, doc, obj) {
  const ts = (v) =>
    typeof v === "number" ? "number"
    : typeof v === "boolean" ? "boolean"
    : typeof v === "string" ? "string"
    : Array.isArray(v) && v.every((x) => typeof x === "number") ? "number[]"
    : Array.isArray(v) ? "number[][]"
    : (() => { throw new Error(`${name}: no TypeScript type for ${JSON.stringify(v)}`); })();
  const lines = Object.entries(obj).map(([k, v]) => `  ${k}: ${ts(v)};`);
  return `/** ${doc} */\nexport interface ${name} {\n${lines.join("\n")}\n}\n`;
}

const bindgenVersion = locked("wasm-bindgen");
const bindgen = wasmBindgen(bindgenVersion);
spawnSync("rustup", ["target", "add", "wasm32-unknown-unknown"], { stdio: "ignore" });
// LLVM's inlining threshold at 100 instead of opt-level 3's 225: 2.7 % smaller gzipped, the step
// as fast (README, "Size and speed").
const rustflags = 'target.wasm32-unknown-unknown.rustflags=["-Cllvm-args=-inline-threshold=100"]';
// Each module: the crate's feature, the glue's name, the embedded module's file, the entry.
const modules = [
  { feature: "game", glue: "bindings", embed: "wasm.js", entry: "wallwheel", label: "wallwheel (the core a game loads)" },
  { feature: "files", glue: "files-bindings", embed: "files-wasm.js", entry: "files", label: "wallwheel/files (runScenario, meshFile)" },
];
const sizes = [];

const out = fs.mkdtempSync(path.join(os.tmpdir(), "wallwheel-js-"));
try {
  fs.rmSync(pkg, { recursive: true, force: true });
  fs.mkdirSync(pkg);
  let coreWasm = null;
  for (const m of modules) {
    run("cargo", ["--config", rustflags, "build", "--profile", "wasm-release", "-p", "wallwheel-js", "--target", "wasm32-unknown-unknown", "--no-default-features", "--features", m.feature]);
    const wasmIn = path.join(target, "wasm32-unknown-unknown", "wasm-release", "wallwheel_js.wasm");
    const dir = path.join(out, m.feature);
    run(bindgen, ["--target", "web", "--out-dir", dir, "--out-name", m.glue, wasmIn]);

    // The glue, without its fallback to a .wasm file beside it: init() always passes the bytes.
    let glue = fs.readFileSync(path.join(dir, `${m.glue}.js`), "utf8");
    const fallback = new RegExp(`\\n[ \\t]*if \\(module_or_path === undefined\\) \\{\\n[ \\t]*module_or_path = new URL\\('${m.glue}_bg\\.wasm', import\\.meta\\.url\\);\\n[ \\t]*\\}`, "g");
    const hits = glue.match(fallback)?.length ?? 0;
    if (hits !== 1) throw new Error(`${m.glue}.js: expected the .wasm URL fallback once, found it ${hits} times`);
    glue = glue.replace(fallback, "");
    if (glue.includes("import.meta.url")) throw new Error(`${m.glue}.js still refers to import.meta.url`);
    // wasm-bindgen checks a class argument (a Ground, a Vehicle) with an Error that names no
    // field: name it after the class, as every such parameter is (`ground`, `vehicle`).
    const assertClass = /function _assertClass\(instance, klass\) \{\n {4}if \(!\(instance instanceof klass\)\) \{\n {8}throw new Error\(`expected instance of \$\{klass\.name\}`\);\n {4}\}\n\}/g;
    const classChecks = glue.match(assertClass)?.length ?? 0;
    if (classChecks > 1 || (classChecks === 0 && glue.includes("_assertClass("))) {
      throw new Error(`${m.glue}.js: expected wasm-bindgen's _assertClass at most once, in its known form`);
    }
    glue = glue.replace(assertClass, [
      "function _assertClass(instance, klass) {",
      "    if (!(instance instanceof klass)) {",
      "        const field = klass.name[0].toLowerCase() + klass.name.slice(1);",
      "        const got = instance === null ? \"null\" : typeof instance === \"object\" ? \"an object\" : String(instance);",
      "        const e = new Error(\"`\" + field + \"`: must be a \" + klass.name + \", got \" + got);",
      "        e.field = field;",
      "        throw e;",
      "    }",
      "}",
    ].join("\n"));
    fs.writeFileSync(path.join(pkg, `${m.glue}.js`), glue);
    fs.copyFileSync(path.join(dir, `${m.glue}.d.ts`), path.join(pkg, `${m.glue}.d.ts`));

    // The features rustc's wasm32 target enables (Rust >= 1.82), which wasm-opt must accept.
    const features = ["bulk-memory", "nontrapping-float-to-int", "sign-ext", "mutable-globals", "reference-types", "multivalue"];
    const opt = path.join(dir, "opt.wasm");
    run(process.execPath, [path.join(js, "node_modules", "binaryen", "bin", "wasm-opt"), "-O3", ...features.map((f) => `--enable-${f}`), path.join(dir, `${m.glue}_bg.wasm`), "-o", opt]);
    const wasm = fs.readFileSync(opt);
    const gzipped = zlib.gzipSync(wasm, { level: 9 });
    const embedded = `// The ${m.label} wasm module (${wasm.length} bytes), gzipped (${gzipped.length} bytes), base64.\nexport default "${gzipped.toString("base64")}";\n`;
    fs.writeFileSync(path.join(pkg, m.embed), embedded);
    fs.writeFileSync(path.join(pkg, m.embed.replace(/\.js$/, ".d.ts")), "declare const wasm: string;\nexport default wasm;\n");
    for (const f of [`${m.entry}.js`, `${m.entry}.d.ts`]) fs.copyFileSync(path.join(js, "src", f), path.join(pkg, f));
    // The inline JS of the bindings (the controls reader), imported by the glue.
    if (fs.existsSync(path.join(dir, "snippets"))) fs.cpSync(path.join(dir, "snippets"), path.join(pkg, "snippets"), { recursive: true });
    sizes.push({ ...m, raw: wasm.length, gzip: gzipped.length, embedded: embedded.length, embeddedGzip: zlib.gzipSync(Buffer.from(embedded), { level: 9 }).length });
    if (m.feature === "game") coreWasm = wasm;
  }
  fs.copyFileSync(path.join(js, "src", "inflate.js"), path.join(pkg, "inflate.js"));

  // Settings and controls types from the library's keys: load the glue and ask it.
  const b = await import(pathToFileURL(path.join(pkg, "bindings.js")).href);
  b.initSync({ module: coreWasm });
  let dts = fs.readFileSync(path.join(out, "game", "bindings.d.ts"), "utf8");
  dts += "\n" + tsInterface(
    "VehicleSettings",
    "A car's settings: the library's flat keys (the keys of a scenario file's [vehicle] table; units, ranges and meaning in docs/scenario.md and docs/model.md). Every value is checked when a car is made.",
    b.preset("bmw320i"),
  );
  const controls = b.defaultControls();
  dts += "\n" + tsInterface(
    "ControlsAll",
    "Every control: throttle, brake, clutch in [0, 1] (clamped); steer (rad, + left); the rest switches held this step (shift_up/shift_down shift once per press).",
    controls,
  );
  dts += "/** The driver's inputs for one step: any of the keys of ControlsAll; a missing key is 0 or false. */\nexport type Controls = Partial<ControlsAll>;\n";
  fs.writeFileSync(path.join(pkg, "bindings.d.ts"), dts);

  const version = workspaceVersion();
  const manifest = {
    name: "wallwheel",
    version,
    description: "Vehicle physics for racing games: Kang's imaginary-wall impulse model, compiled to WebAssembly (embedded; loads in node, bundlers and browsers with no configuration)",
    license: "MIT OR Apache-2.0",
    type: "module",
    main: "./wallwheel.js",
    types: "./wallwheel.d.ts",
    exports: {
      ".": { types: "./wallwheel.d.ts", default: "./wallwheel.js" },
      "./files": { types: "./files.d.ts", default: "./files.js" },
      "./package.json": "./package.json",
    },
    files: [
      "wallwheel.js", "wallwheel.d.ts", "bindings.js", "bindings.d.ts", "wasm.js", "wasm.d.ts", "snippets/",
      "files.js", "files.d.ts", "files-bindings.js", "files-bindings.d.ts", "files-wasm.js", "files-wasm.d.ts", "inflate.js",
    ],
    sideEffects: false,
    keywords: ["physics", "vehicle", "car", "racing", "wasm", "three"],
  };
  fs.writeFileSync(path.join(pkg, "package.json"), JSON.stringify(manifest, null, 2) + "\n");

  const kb = (n) => `${(n / 1024).toFixed(1)} KiB`;
  for (const z of sizes) {
    console.log(
      `${z.label}: wasm ${z.raw} bytes (${kb(z.raw)}), gzip -9 ${z.gzip} bytes (${kb(z.gzip)}); ` +
        `embedded pkg/${z.embed}: ${z.embedded} bytes, gzip -9 ${z.embeddedGzip} bytes`,
    );
  }
  console.log(`built ${path.relative(root, pkg)}/ (wallwheel ${version}, wasm-bindgen ${bindgenVersion})`);
} finally {
  fs.rmSync(out, { recursive: true, force: true });
}
