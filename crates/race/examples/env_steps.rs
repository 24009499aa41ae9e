//! Instructions per environment step (for callgrind: `--toggle-collect=*measured_steps*`):
//! `cargo run --release -p race --example env_steps [N] [STEPS] [TRACK] [hash]`.
//! With `hash`, it then runs the same environments again from their reset, one step at a time
//! outside the measured function, and prints a hash of every step's observations, rewards,
//! terminations and truncations (to check that a change leaves the env's numbers bit-identical).
use race::env::{Action, EnvConfig, StepOut, VecEnv};
use race::track::Track;
use std::sync::Arc;

#[inline(never)]
fn measured_steps(
    v: &mut VecEnv,
    actions: &[Action],
    steps: usize,
    out: &mut (Vec<f32>, Vec<f64>, Vec<bool>, Vec<bool>),
) {
    for _ in 0..steps {
        v.step(
            actions,
            true,
            StepOut {
                obs: &mut out.0,
                reward: &mut out.1,
                terminated: &mut out.2,
                truncated: &mut out.3,
            },
        )
        .unwrap();
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(16);
    let steps: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(500);
    let track = Arc::new(Track::by_name(a.get(3).map_or("circuit", |s| s.as_str())).unwrap());
    let mut v = VecEnv::on_track(EnvConfig::default(), n, track).unwrap();
    let m = v.obs_len();
    let mut out = (
        vec![0.0; n * m],
        vec![0.0; n],
        vec![false; n],
        vec![false; n],
    );
    v.reset(Some(1), &mut out.0).unwrap();
    let fresh = v.clone();
    let actions: Vec<Action> = (0..n)
        .map(|i| Action {
            steer: 0.1 * (i % 5) as f64 - 0.2,
            throttle: 0.7,
            brake: 0.0,
        })
        .collect();
    measured_steps(&mut v, &actions, 100, &mut out); // warm-up (not collected when toggled... it is: same fn)
    let t = std::time::Instant::now();
    measured_steps(&mut v, &actions, steps, &mut out);
    let s = t.elapsed().as_secs_f64();
    println!(
        "{n} envs x {steps} steps: {:.2} us/env-step, {:.0} env-steps/s",
        1e6 * s / (n * steps) as f64,
        (n * steps) as f64 / s
    );
    if a.get(4).map(|s| s.as_str()) == Some("hash") {
        let mut v = fresh;
        v.reset(Some(1), &mut out.0).unwrap();
        // FNV-1a over the bits of every output of every step.
        let mut h = wallwheel::HASH_SEED;
        let mut eat = |x: u64| wallwheel::hash_bytes(&mut h, &x.to_le_bytes());
        for o in &out.0 {
            eat(o.to_bits() as u64);
        }
        for _ in 0..100 + steps {
            measured_steps(&mut v, &actions, 1, &mut out);
            out.0.iter().for_each(|o| eat(o.to_bits() as u64));
            out.1.iter().for_each(|r| eat(r.to_bits()));
            out.2
                .iter()
                .zip(&out.3)
                .for_each(|(te, tr)| eat(*te as u64 | (*tr as u64) << 1));
        }
        println!("hash of {} steps' outputs: {h:016x}", 100 + steps);
    }
}
