//! Instructions of a race tick for one car on the circuit, free of every contact or sliding
//! along a barrier (for callgrind: `--toggle-collect=*ticks*`; read Rapier's
//! `PhysicsPipeline::step` off the profile and divide by the 200 ticks):
//! `cargo run --release -p race --example rapier_cost [free|wall]`.
use race::race::{Race, RaceSetup, COUNTDOWN, MAX_LAPS};
use race::track::Track;
use std::sync::Arc;
use wallwheel::{Controls, Model, VehicleSettings};

#[inline(never)]
fn ticks(r: &mut Race, c: Controls, n: usize) {
    for _ in 0..n {
        r.tick(c);
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let wall = a.get(1).map(|s| s.as_str()) == Some("wall");
    let mut r = Race::setup(RaceSetup {
        track: Arc::new(Track::circuit()),
        opponents: 0,
        car: VehicleSettings::sport(),
        model: Model::Default,
        difficulty: Default::default(),
        laps: MAX_LAPS,
    })
    .unwrap();
    r.time = COUNTDOWN;
    r.record_ghost = false;
    // Free: on the centre line, along it, rolling at 5 m/s. Wall: 10.5 m left of the centre
    // (the barrier is 13 m out), heading 0.6 rad into it and steering on.
    let (lateral, heading, controls) = if wall {
        let c = Controls {
            throttle: 0.5,
            steer: 0.3,
            ..Default::default()
        };
        (10.5, 0.6, c)
    } else {
        let c = Controls {
            throttle: 0.1,
            ..Default::default()
        };
        (0.0, 0.0, c)
    };
    r.place_car(0, 100.0, lateral, heading, 5.0).unwrap();
    ticks(&mut r, controls, 200);
    println!(
        "{}: 200 ticks, {} with a barrier contact",
        if wall { "wall" } else { "free" },
        r.cars[0].hits
    );
}
