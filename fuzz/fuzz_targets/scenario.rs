//! The scenario parser on arbitrary bytes: an error or a scenario, never a panic; a scenario that
//! parses also builds and places its car (or says why not) and runs a few steps.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(s) = wallwheel::scenario::Scenario::parse(text) else { return };
    let Ok(mut v) = s.vehicle() else { return };
    for k in 0..s.steps().min(50) {
        let c = s.controls_at(k as f64 * s.dt);
        v.step(&s.terrain, &c, s.dt).expect("a parsed scenario has valid controls and dt");
        assert!(v.body().position_ws.is_finite());
    }
});
