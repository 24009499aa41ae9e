//! What stepping environments allocates once warm: the Python vector environment steps
//! thousands of cars per call, and allocations per car and step would show.
//!
//! The cars' own physics on the track (the library's step on the track's ground) and the
//! observation allocate nothing. Rapier's step (the chassis, barriers and props since the game
//! moved onto Rapier) allocates a few short-lived buffers every step (measured: about 4 per
//! env-step on the circuit, in its island solver and narrow phase, all freed within the step), which this
//! crate cannot avoid; so the whole env-step is held to a fixed small number of allocations and
//! to no growth of live memory, and the library part to none.

use race::env::{Action, EnvConfig, StepOut, VecEnv};
use race::track::Track;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
/// Bytes allocated minus bytes freed.
static LIVE: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        LIVE.fetch_add(new_size, Ordering::Relaxed);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Four environments (each with an opponent, so car–car contacts and the computer drivers
/// run), driven into the barriers and along them: after a warm-up, 2000 steps of the four
/// (8000 env-steps) allocate fewer than 8 times per env-step on the circuit (Rapier's step;
/// measured 6.2 on 2026-12-23 after the barrier and corner changes of that day, 3.95 before
/// them and again on 2026-12-24) and
/// fewer than 24 on the figure-8, where the cars plough through the cones
/// and Rapier handles their contacts too (measured 15.3 on 2026-12-24, with the cones asleep
/// after 0.1 s still; 21.5 before), and the live memory grows by less
/// than 512 KiB over the 8000 env-steps (measured 46 KB and 136 KB on 2026-12-24: contact pairs made as the
/// cars and cones meet new neighbours), so that nothing of 64 bytes or more is kept step
/// after step. Then the library part alone, each car's own step on the
/// track's ground and the observation, 2000 times: fewer than 10 allocations in all (a reused
/// buffer growing to a new peak), not one per step. Episodes never end here (a reset builds a
/// new race).
///
/// The same on the figure-8, where the wheels cast against its road mesh (parry's hierarchy)
/// and its heightfield, and cones stand in the road. One test for both: the allocation counter
/// is global, and tests run in parallel threads.
#[test]
fn warm_steps_allocate_little() {
    warm_steps_on(Arc::new(Track::circuit()), 8);
    warm_steps_on(Arc::new(Track::figure8().unwrap()), 24);
}

fn warm_steps_on(track: Arc<Track>, per_env_step: usize) {
    let config = EnvConfig {
        opponents: 1,
        max_steps: 1_000_000,
        terminate_off_track: false,
        random_start: false,
        ..EnvConfig::default()
    };
    let mut v = VecEnv::on_track(config, 4, track).unwrap();
    let n = v.len();
    let (mut obs, mut reward) = (vec![0.0; n * v.obs_len()], vec![0.0; n]);
    let (mut terminated, mut truncated) = (vec![false; n], vec![false; n]);
    v.reset(Some(5), &mut obs).unwrap();
    let actions: Vec<Action> = (0..n)
        .map(|i| Action {
            steer: 0.3 * i as f64 - 0.4,
            throttle: 0.8,
            brake: 0.0,
        })
        .collect();
    let mut step = |v: &mut VecEnv| {
        v.step(
            &actions,
            true,
            StepOut {
                obs: &mut obs,
                reward: &mut reward,
                terminated: &mut terminated,
                truncated: &mut truncated,
            },
        )
        .unwrap();
        assert!(!terminated.iter().any(|t| *t), "an episode ended");
    };
    for _ in 0..600 {
        step(&mut v);
    }
    let (before, live) = (
        ALLOCATIONS.load(Ordering::Relaxed),
        LIVE.load(Ordering::Relaxed),
    );
    for _ in 0..2000 {
        step(&mut v);
    }
    let hits: u32 = v.envs().iter().map(|e| e.episode().barrier_hits).sum();
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    let grown = LIVE.load(Ordering::Relaxed) as isize - live as isize;
    eprintln!(
        "{} cones: {allocations} allocations in 8000 env-steps, live memory {grown:+} bytes",
        v.track().props.len()
    );
    assert!(
        allocations < per_env_step * 8000,
        "{allocations} allocations in 8000 env-steps"
    );
    assert!(grown < 512 << 10, "live memory grew by {grown} bytes");
    assert!(
        hits > 0,
        "no barrier contact: the test would not cover collisions"
    );
    // The library part: each car's own step on the track's ground, and the observation.
    let track = v.track().clone();
    let mut races: Vec<race::Race> = v.envs().iter().map(|e| e.race().clone()).collect();
    let m = v.obs_len();
    for _ in 0..100 {
        library_part(&mut races, &track, &v, &mut obs[..m]);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..2000 {
        library_part(&mut races, &track, &v, &mut obs[..m]);
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(
        allocations < 10,
        "{allocations} allocations in 2000 steps of the library part"
    );
}

fn library_part(races: &mut [race::Race], track: &Track, v: &VecEnv, obs: &mut [f32]) {
    let controls = wallwheel::Controls {
        throttle: 0.8,
        steer: 0.2,
        ..Default::default()
    };
    for r in races.iter_mut() {
        for car in &mut r.cars {
            let _ = car.vehicle.step(&track.ground, &controls, race::DT);
        }
    }
    for e in v.envs() {
        e.observe(obs);
    }
}
