//! The benchmark scene as a plain wasm module (no wasm-bindgen): build with
//! `cargo build --release -p wallwheel-bench --example wasm_scene --target wasm32-unknown-unknown`
//! and drive it from `benches/wasm/run.mjs` (node). Exports:
//! - `setup(heightfield: u32, n: u32)`: build the ground and N default-model cars;
//! - `steps(first: u32, count: u32)`: step the fleet serially (the wasm build has no threads);
//! - `state_hash() -> u64`: FNV-1a of every car's state, to compare bits with the native run.

use std::sync::Mutex;
use wallwheel::{Fleet, Model, Terrain};
use wallwheel_bench::{fleet, ground, measured_steps_serial, SceneKind};

static SCENE: Mutex<Option<(Terrain, Fleet)>> = Mutex::new(None);

#[no_mangle]
pub extern "C" fn setup(heightfield: u32, n: u32) {
    let kind = if heightfield != 0 {
        SceneKind::Heightfield
    } else {
        SceneKind::Flat
    };
    let g = ground(kind, n as usize);
    let f = fleet(Model::Default, &g, n as usize);
    *SCENE.lock().unwrap() = Some((g, f));
}

#[no_mangle]
pub extern "C" fn steps(first: u32, count: u32) {
    let mut s = SCENE.lock().unwrap();
    let (g, f) = s.as_mut().expect("setup first");
    measured_steps_serial(f, g, first as usize, count as usize);
}

#[no_mangle]
pub extern "C" fn state_hash() -> u64 {
    let s = SCENE.lock().unwrap();
    s.as_ref().map_or(0, |(_, f)| f.hash())
}
