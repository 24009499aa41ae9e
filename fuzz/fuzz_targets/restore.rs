//! Snapshot numbers: arbitrary bit patterns laid over the numbers of a real snapshot, with the
//! checksum made to match, so that every input reaches the checks of the numbers themselves
//! (the `snapshot` target's mutated bytes nearly all stop at the checksum). What loads either
//! restores as given (and steps on finite numbers or refuses the step with a named error), or
//! is refused by `Vehicle::restore` with a named error, leaving the car as it was.
#![no_main]
use libfuzzer_sys::fuzz_target;
use wallwheel::{
    hash_bytes, Controls, Model, Plane, Vehicle, VehicleSettings, VehicleState, HASH_SEED,
};

fuzz_target!(|data: &[u8]| {
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    let own = v.snapshot();
    // The car's own snapshot: magic and version (4 bytes), the numbers, the checksum (8 bytes).
    let mut bytes = own.to_bytes();
    let end = bytes.len() - 8;
    for (b, d) in bytes[4..end].iter_mut().zip(data) {
        *b = *d;
    }
    let mut sum = HASH_SEED;
    hash_bytes(&mut sum, &bytes[..end]);
    bytes[end..].copy_from_slice(&sum.to_le_bytes());
    let Ok(state) = VehicleState::from_bytes(&bytes) else {
        return;
    };
    assert_eq!(state.to_bytes(), bytes);
    if v.restore(&state).is_err() {
        assert_eq!(v.snapshot(), own);
        return;
    }
    assert_eq!(v.snapshot().to_bytes(), bytes, "restored as given");
    let controls = Controls {
        throttle: 0.5,
        steer: 0.2,
        ..Controls::default()
    };
    for _ in 0..4 {
        let before = v.snapshot();
        match v.step(&Plane::flat(), &controls, 1.0 / 60.0) {
            Ok(()) => {
                let b = v.body();
                assert!(
                    b.position_ws.is_finite() && b.velocity_ws.is_finite(),
                    "{b:?}"
                );
            }
            // A refused step leaves the car as it was.
            Err(_) => assert_eq!(v.snapshot(), before),
        }
    }
});
