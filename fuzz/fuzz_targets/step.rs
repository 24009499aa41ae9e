//! Stepping with arbitrary settings, grounds and controls: settings near a preset (or raw bit
//! patterns) across the body, suspension, drivetrain, brakes, assists and tyres; a plane, a
//! heightfield or a triangle mesh; every control (clutch, shifts, assist switches); impulses and
//! restored snapshots between steps. Invalid settings, impulses and states are named errors;
//! valid ones never panic, never give a NaN, and their speed and spin stay bounded: no step
//! gains more speed than gravity, the car's own forces and its spin (all of its rotational
//! energy turned into speed) can give, and no step spins a wheel faster than it spun, its
//! engine can, or the ground under the car's fastest point can.
#![no_main]
use libfuzzer_sys::fuzz_target;
use wallwheel::ground::Heightfield;
use wallwheel::{
    Contact, Controls, Differential, Drive, Mesh, Model, Placement, Plane, Surface, Terrain,
    Transmission, Vec3, Vehicle, VehicleSettings, PRESETS, RPM, STANDARD_GRAVITY,
};

/// Read f64s and bytes from the input, 0 when it runs out.
struct Bytes<'a>(&'a [u8]);
impl Bytes<'_> {
    fn f64(&mut self) -> f64 {
        if self.0.len() < 8 {
            self.0 = &[];
            return 0.0;
        }
        let (a, b) = self.0.split_at(8);
        self.0 = b;
        f64::from_le_bytes(a.try_into().unwrap())
    }
    fn byte(&mut self) -> u8 {
        let Some((&a, b)) = self.0.split_first() else {
            return 0;
        };
        self.0 = b;
        a
    }
    /// A value near `base`: scaled by a factor in [0, 4) from the input, or raw bits when
    /// flagged.
    fn near(&mut self, base: f64) -> f64 {
        if self.byte() & 7 == 0 {
            self.f64()
        } else {
            base * (self.byte() as f64 / 64.0)
        }
    }
    fn unit(&mut self) -> f64 {
        self.byte() as f64 / 255.0
    }
}

type Field = fn(&mut VehicleSettings, &mut Bytes);

/// Every numeric setting the fuzzer moves, and the choices.
const FIELDS: &[Field] = &[
    |s, b| s.body.mass = b.near(s.body.mass),
    |s, b| s.body.inertia = [0.0; 3].map(|_| b.near(s.inertia_vs().y)),
    |s, b| s.body.inertia = [0.0; 3],
    |s, b| s.body.chassis_size[1] = b.near(s.body.chassis_size[1]),
    |s, b| s.body.chassis_offset[1] = b.near(s.body.chassis_offset[1]),
    |s, b| s.body.wheel_radius = b.near(s.body.wheel_radius),
    |s, b| s.body.wheel_inertia = b.near(s.body.wheel_inertia),
    |s, b| s.body.cg_to_front = b.near(s.body.cg_to_front),
    |s, b| s.body.drag = b.near(s.body.drag),
    |s, b| s.body.downforce = b.near(1.0),
    |s, b| s.suspension.suspension_stiffness = b.near(s.suspension.suspension_stiffness),
    |s, b| s.suspension.suspension_damping = b.near(s.suspension.suspension_damping),
    |s, b| s.suspension.suspension_rest_length = b.near(s.suspension.suspension_rest_length),
    |s, b| s.suspension.anti_roll_front = b.near(10_000.0),
    |s, b| s.suspension.anti_roll_rear = b.near(10_000.0),
    |s, b| {
        s.suspension.contact = if b.byte() & 1 == 0 {
            Contact::Suspension
        } else {
            Contact::Rigid
        }
    },
    |s, b| {
        let f = b.near(1.0);
        for p in &mut s.drivetrain.torque_curve {
            p[1] *= f;
        }
    },
    |s, b| s.drivetrain.idle_rpm = b.near(s.drivetrain.idle_rpm),
    |s, b| s.drivetrain.redline_rpm = b.near(s.drivetrain.redline_rpm),
    |s, b| s.drivetrain.engine_inertia = b.near(s.drivetrain.engine_inertia),
    |s, b| s.drivetrain.engine_braking = b.near(s.drivetrain.engine_braking),
    |s, b| s.drivetrain.engine_power = b.near(100_000.0),
    |s, b| s.drivetrain.clutch_torque = b.near(s.drivetrain.clutch_torque),
    |s, b| {
        let n = 1 + b.byte() as usize % 12;
        let first = b.near(4.0);
        s.drivetrain.gear_ratios = (0..n).map(|k| first / (1.0 + 0.4 * k as f64)).collect();
    },
    |s, b| s.drivetrain.final_drive = b.near(s.drivetrain.final_drive),
    |s, b| s.drivetrain.reverse_ratio = b.near(s.drivetrain.reverse_ratio),
    |s, b| s.drivetrain.shift_up_rpm = b.near(s.drivetrain.shift_up_rpm),
    |s, b| s.drivetrain.shift_down_rpm = b.near(s.drivetrain.shift_down_rpm),
    |s, b| s.drivetrain.shift_time = b.near(s.drivetrain.shift_time),
    |s, b| {
        s.drivetrain.transmission = if b.byte() & 1 == 0 {
            Transmission::Automatic
        } else {
            Transmission::Manual
        }
    },
    |s, b| s.drivetrain.drive = [Drive::Front, Drive::Rear, Drive::All][b.byte() as usize % 3],
    |s, b| {
        let kinds = [
            Differential::Open,
            Differential::Locked,
            Differential::LimitedSlip,
        ];
        s.drivetrain.front_diff = kinds[b.byte() as usize % 3];
        s.drivetrain.rear_diff = kinds[b.byte() as usize % 3];
        s.drivetrain.centre_diff = kinds[b.byte() as usize % 3];
    },
    |s, b| {
        s.drivetrain.front_diff_bias = b.near(3.0);
        s.drivetrain.rear_diff_bias = b.near(3.0);
        s.drivetrain.centre_diff_bias = b.near(3.0);
    },
    |s, b| s.drivetrain.centre_split = b.unit(),
    |s, b| s.drivetrain.top_speed = b.near(s.drivetrain.top_speed),
    |s, b| s.brakes.brake_force = b.near(s.brakes.brake_force),
    |s, b| s.brakes.brake_bias = b.unit(),
    |s, b| s.brakes.handbrake_force = b.near(s.brakes.handbrake_force),
    |s, b| {
        s.assists.abs = b.byte() & 1 == 1;
        s.assists.tcs = b.byte() & 1 == 1;
        s.assists.esc = b.byte() & 1 == 1;
    },
    |s, b| s.assists.abs_slip = b.unit(),
    |s, b| s.assists.tcs_slip = b.near(s.assists.tcs_slip),
    |s, b| s.assists.esc_gain = b.near(s.assists.esc_gain),
    |s, b| s.assists.esc_threshold = b.near(s.assists.esc_threshold),
    |s, b| s.wall.mu_max = b.unit(),
    |s, b| s.wall.v_theta = b.near(s.wall.v_theta),
    |s, b| s.tyre.tyre_grip = b.near(s.tyre.tyre_grip),
    |s, b| s.tyre.sliding_friction = b.unit(),
    |s, b| s.tyre.rolling_resistance = b.near(s.tyre.rolling_resistance),
    |s, b| s.tyre.longitudinal_stiffness = b.near(s.tyre.longitudinal_stiffness),
    |s, b| s.tyre.cornering_stiffness = b.near(s.tyre.cornering_stiffness),
    |s, b| s.tyre.friction_limit = b.byte() & 1 == 1,
    |s, b| s.solver.solver_iterations = (b.byte() % 70) as u32,
];

/// A small rolling heightfield, or a mesh made of one.
fn rolling(b: &mut Bytes) -> Heightfield {
    let (a, k) = (b.unit() * 1.5, 0.05 + b.unit() * 0.5);
    Heightfield::from_fn(
        61,
        61,
        2.0,
        (-60.0, -60.0),
        move |x, z| a * (k * x).sin() * (0.7 * k * z).cos(),
        |_, _| Surface::ASPHALT,
    )
    .unwrap()
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let model = Model::ALL[b.byte() as usize % Model::ALL.len()];
    let mut s = VehicleSettings::preset(PRESETS[b.byte() as usize % PRESETS.len()]).unwrap();
    for _ in 0..b.byte() % 8 {
        FIELDS[b.byte() as usize % FIELDS.len()](&mut s, &mut b);
    }
    let Ok(mut v) = Vehicle::new(s.clone(), model) else {
        return;
    };
    let ground = match b.byte() % 3 {
        0 => Terrain::Plane(Plane::new(b.unit() * 0.6, Surface::ASPHALT)),
        1 => Terrain::Heightfield(rolling(&mut b)),
        _ => Terrain::Mesh(Mesh::from_heightfield(&rolling(&mut b)).unwrap()),
    };
    let place = Placement::at(b.near(10.0), b.near(10.0))
        .facing(b.near(3.0))
        .moving(b.near(30.0));
    if v.place(&ground, place).is_err() {
        return;
    }
    let dt = b.near(1.0 / 60.0);
    // Bounds for the checks: the most gravity and the car's own forces (the engine at its peak
    // torque through its largest ratio, the brakes, downforce) can add to its speed in a step,
    // with 6 m/s for contacts pushing a penetrating corner out; and the fastest the engine (at
    // its redline, in its tallest gear) or the ground can spin a wheel.
    let d = &s.drivetrain;
    let r = s.body.wheel_radius;
    let peak = d.torque_curve.iter().map(|p| p[1]).fold(0.0, f64::max);
    let largest = d
        .gear_ratios
        .iter()
        .copied()
        .fold(d.reverse_ratio, f64::max)
        * d.final_drive;
    let tallest = d
        .gear_ratios
        .iter()
        .copied()
        .fold(d.reverse_ratio, f64::min)
        * d.final_drive;
    let forces =
        (peak.max(d.clutch_torque) * largest / r + s.brakes.brake_force + s.brakes.handbrake_force)
            / s.body.mass;
    let redline = d.redline_rpm * RPM;
    // Farther (m) than any wheel's contact lies from the centre of mass.
    let reach = s.body.cg_to_front
        + s.body.cg_to_rear
        + s.body.track_front
        + s.body.track_rear
        + s.body.chassis_size.iter().sum::<f64>()
        + s.suspension.suspension_rest_length
        + s.suspension.mount_height.abs()
        + s.body.wheel_radius;
    // The speed (m/s) a body's spin gives where a contact turns all of its rotational energy
    // into translation: √(ωᵀ I ω / m). A car spun fast by an impulse and landing on a corner
    // leaves it faster than its forces could make it, with less energy.
    let spin_speed = |b: &wallwheel::RigidBody| f64::sqrt(2.0 * b.rotational_energy() / b.mass);
    let mut last = v.body().velocity_ws.length();
    let mut spin = spin_speed(v.body());
    for _ in 0..64 {
        let flags = b.byte();
        let c = Controls {
            throttle: b.near(1.0),
            brake: b.near(1.0),
            steer: b.near(0.6),
            clutch: b.near(1.0),
            handbrake: flags & 1 == 1,
            reverse: flags & 14 == 2,
            shift_up: flags & 16 != 0,
            shift_down: flags & 32 != 0,
            abs_off: flags & 64 != 0,
            tcs_off: flags & 128 != 0,
            esc_off: flags & 48 == 48,
        };
        // What the wheels spin at, and the fastest any point of the car moves, before the step:
        // a wheel in the air keeps its spin.
        let had = v
            .state()
            .wheels
            .iter()
            .map(|w| w.angular_velocity.abs())
            .fold(0.0, f64::max);
        let point_before = last + v.body().angular_velocity_ws.length() * reach;
        if v.step(&ground, &c, dt).is_err() {
            continue;
        }
        let body = v.body();
        assert!(
            body.position_ws.is_finite()
                && body.velocity_ws.is_finite()
                && body.angular_velocity_ws.is_finite()
                && body.orientation.is_finite(),
            "{body:?}"
        );
        let speed = body.velocity_ws.length();
        let accel = STANDARD_GRAVITY + forces + s.body.downforce * last * last / s.body.mass;
        let most_speed = f64::sqrt(last * last + spin * spin);
        assert!(
            speed <= most_speed + 2.0 * accel * dt + 6.0,
            "{last} -> {speed} m/s in one step of {dt} s (the forces give at most {accel} m/s², \
             the spin {spin} m/s)"
        );
        last = speed;
        spin = spin_speed(body);
        let st = v.state();
        assert!(st.drivetrain.engine_speed.is_finite());
        for w in &st.wheels {
            assert!(w.angular_velocity.is_finite() && w.suspension_length.is_finite());
            if model.has_wheel_spin() {
                let point = point_before.max(speed + body.angular_velocity_ws.length() * reach);
                let most = (2.0 * (redline / tallest + point / r) + 50.0).max(had);
                assert!(
                    w.angular_velocity.abs() <= most,
                    "a wheel at {} rad/s (bound {most})",
                    w.angular_velocity
                );
            }
        }
        // Now and then an impulse, and a restore of a spoiled snapshot: refused or finite.
        match b.byte() {
            0 => {
                let j = Vec3::new(b.near(1000.0), b.near(1000.0), b.near(1000.0));
                let p = body.position_ws + Vec3::new(b.near(1.0), b.near(1.0), b.near(1.0));
                let _ = v.apply_impulse(j, p);
            }
            1 => {
                let mut snap = v.snapshot();
                snap.body.velocity_ws.x = b.f64();
                snap.drivetrain.gear = b.f64();
                snap.wheels[0].angular_velocity = b.f64();
                let _ = v.restore(&snap);
            }
            _ => {}
        }
        let body = v.body();
        assert!(body.velocity_ws.is_finite() && body.angular_velocity_ws.is_finite());
        last = body.velocity_ws.length();
        spin = spin_speed(body);
    }
});
