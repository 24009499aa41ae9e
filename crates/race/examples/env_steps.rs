//! Instructions per environment step (for callgrind: `--toggle-collect=*measured_steps*`):
//! `cargo run --release -p race --example env_steps [N] [STEPS] [TRACK]`.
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
}
