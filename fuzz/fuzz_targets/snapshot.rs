//! Snapshot bytes: arbitrary or corrupted input is an error, never a panic; what loads steps.
#![no_main]
use libfuzzer_sys::fuzz_target;
use wallwheel::{Controls, Model, Plane, Vehicle, VehicleSettings, VehicleState};

fuzz_target!(|data: &[u8]| {
    let Ok(state) = VehicleState::from_bytes(data) else { return };
    assert_eq!(VehicleState::from_bytes(&state.to_bytes()), Ok(state));
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.restore(&state);
    let _ = v.step(&Plane::flat(), &Controls::default(), 1.0 / 60.0);
});
