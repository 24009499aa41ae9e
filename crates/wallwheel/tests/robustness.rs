//! Extreme driving, narrated: the failures users report in every engine must not happen here.

use wallwheel::ground::Heightfield;
use wallwheel::math::{Quat, Vec3};
use wallwheel::Placement;
use wallwheel::{Controls, Ground, Model, Plane, Surface, Vehicle, VehicleSettings};

const DT: f64 = 1.0 / 120.0;

fn car(model: Model, ground: &impl Ground, heading: f64, speed: f64) -> Vehicle {
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), model).unwrap();
    v.place(
        ground,
        Placement::at(0.0, 0.0).facing(heading).moving(speed),
    )
    .unwrap();
    v
}

fn finite(v: &Vehicle) -> bool {
    let b = v.body();
    b.position_ws.is_finite()
        && b.velocity_ws.is_finite()
        && b.angular_velocity_ws.is_finite()
        && b.orientation.is_finite()
}

/// How far the lowest chassis corner is below the terrain (m, 0 when none is).
fn chassis_penetration(v: &Vehicle, ground: &impl Ground) -> f64 {
    v.chassis_corners_ws()
        .iter()
        .filter_map(|c| ground.sample(c.x, c.z).map(|g| g.height - c.y))
        .fold(0.0, f64::max)
}

/// At 100 m/s a wheel moves 0.83 m per 120 Hz step, nearly three times the depth of a 0.3 m curb
/// strip 0.1 m high. Every wheel must still feel it: its load rises by at least 20% for a step
/// (measured: front 9.1 kN, 3.1× static; rear 3.7 kN, 1.6×). The step is split into two
/// substeps of 0.42 m, and the wheel's sphere (radius 0.344 m) touches the curb over 0.68 m of
/// travel, so one of them always meets it. The car rides on upright: the damper's blow-off cap
/// keeps a massless wheel from launching the body.
#[test]
fn curb_at_100_m_s_is_felt_by_every_wheel() {
    let hf = Heightfield::curb(20.0, 200.0, 100.0, 0.3, 0.1, 0.1).unwrap();
    let mut v = car(Model::Default, &hf, 0.0, 100.0);
    let rest: Vec<f64> = {
        let mut w = v.clone();
        w.step(&hf, &Controls::default(), DT).unwrap();
        w.telemetry().iter().map(|t| t.load).collect()
    };
    let mut peak = [0.0f64; 4];
    let mut worst: f64 = 0.0;
    for _ in 0..150 {
        v.step(&hf, &Controls::default(), DT).unwrap();
        assert!(finite(&v));
        for (i, t) in v.telemetry().iter().enumerate() {
            peak[i] = peak[i].max(t.load);
        }
        worst = worst.max(chassis_penetration(&v, &hf));
    }
    for i in 0..4 {
        assert!(
            peak[i] > 1.2 * rest[i],
            "wheel {i}: rest load {} N, peak {} N",
            rest[i],
            peak[i]
        );
    }
    assert!(worst < 0.05, "chassis {worst} m into the ground");
    assert!(v.body().position_ws.z > 110.0, "the car rode on");
    assert!(v.body().axes_ws().1.y > 0.9, "upright");
}

/// Dropped from 5 m (it lands at 9.9 m/s), the car bottoms out on its chassis without passing
/// through the ground and comes to rest on its wheels.
#[test]
fn landing_a_jump_from_5_m() {
    let ground = Plane::flat();
    let mut v = car(Model::Default, &ground, 0.0, 10.0);
    let mut s = v.snapshot();
    s.body.position_ws.y += 5.0;
    v.restore(&s).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..600 {
        v.step(
            &ground,
            &Controls {
                brake: 1.0,
                ..Default::default()
            },
            DT,
        )
        .unwrap();
        assert!(finite(&v));
        worst = worst.max(chassis_penetration(&v, &ground));
    }
    assert!(worst < 0.05, "chassis {worst} m into the ground");
    assert!(v.body().velocity_ws.length() < 0.05, "at rest");
    assert!(
        v.telemetry().iter().all(|w| w.in_contact),
        "on its four wheels"
    );
}

/// Driving off the edge of a heightfield: outside it there is no ground (documented), so the
/// car falls freely; nothing panics, nothing becomes NaN.
#[test]
fn driving_off_the_edge_of_the_heightfield_falls_freely() {
    let hf = Heightfield::slope(40.0, 1.0, 0.0, Surface::ASPHALT).unwrap();
    let mut v = car(Model::Default, &hf, 0.0, 20.0);
    let mut fell = false;
    for _ in 0..600 {
        v.step(
            &hf,
            &Controls {
                throttle: 0.5,
                ..Default::default()
            },
            DT,
        )
        .unwrap();
        assert!(finite(&v));
        if v.body().position_ws.z > 25.0 {
            fell |= v.telemetry().iter().all(|w| !w.in_contact) && v.body().velocity_ws.y < -1.0;
        }
    }
    assert!(fell);
    assert!(v.body().position_ws.y < -50.0);
}

/// A full-lock handbrake turn at 60 m/s: the car spins, slides and slows; it never gains
/// energy and nothing becomes NaN.
#[test]
fn full_lock_handbrake_spin_at_60_m_s() {
    let ground = Plane::flat();
    for model in [Model::Default, Model::Pacejka, Model::Paper] {
        let mut v = car(model, &ground, 0.0, 60.0);
        let c = Controls {
            steer: 1.0,
            handbrake: true,
            ..Default::default()
        };
        let energy =
            |v: &Vehicle| v.body().kinetic_energy() + v.body().mass * 9.81 * v.body().position_ws.y;
        let mut prev = energy(&v);
        let mut yaw_travel = 0.0;
        for _ in 0..600 {
            v.step(&ground, &c, DT).unwrap();
            assert!(finite(&v), "{model:?}");
            let e = energy(&v);
            assert!(
                e <= prev + 1e-5 * 2e6,
                "{model:?}: energy rose {prev} -> {e}"
            );
            prev = e;
            yaw_travel += v.body().angular_velocity_ws.y.abs() * DT;
        }
        assert!(v.body().velocity_ws.length() < 50.0, "{model:?}: it slowed");
        assert!(yaw_travel > 1.0, "{model:?}: it turned {yaw_travel} rad");
        assert!(chassis_penetration(&v, &ground) < 0.05, "{model:?}");
    }
}

/// Dropped upside down at speed, sliding on its roof: the roof holds it up and friction stops it.
#[test]
fn upside_down_slide_stops_on_the_roof() {
    let ground = Plane::flat();
    let mut v = car(Model::Default, &ground, 0.0, 15.0);
    let mut s = v.snapshot();
    s.body.orientation =
        Quat::from_axis_angle(Vec3::Z, std::f64::consts::PI).mul_quat(s.body.orientation);
    s.body.position_ws.y += 1.2;
    v.restore(&s).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..1200 {
        v.step(
            &ground,
            &Controls {
                throttle: 1.0,
                ..Default::default()
            },
            DT,
        )
        .unwrap();
        worst = worst.max(chassis_penetration(&v, &ground));
    }
    assert!(worst < 0.03, "roof {worst} m into the ground");
    assert!(
        v.body().velocity_ws.length() < 0.01,
        "stopped: {:?}",
        v.body().velocity_ws
    );
}

/// Found by the `step` fuzz target: an impulse of 2.26 MN·s far off the centre of mass leaves a
/// parked car climbing at about 2,000 m/s and spinning at about 20,000 rad/s, and in the next
/// steps its chassis corners strike the ground and turn spin into speed: it leaves faster than
/// it came, far faster than its forces could make it. The contacts must not add energy: in no
/// step does the body's kinetic energy rise by more than gravity's work over the step (10 kJ
/// aside for the springs), and after the strikes it is below what the impulse gave.
#[test]
fn fuzz_a_spun_car_striking_the_ground_gains_speed_but_no_energy() {
    let ground = Plane::flat();
    let mut v = car(Model::Default, &ground, 0.0, 0.0);
    let c = v.body().position_ws;
    v.apply_impulse(
        Vec3::new(0.0, 2.26e6, 3812.5),
        c + Vec3::new(3.68, 3.81, 3.88),
    )
    .unwrap();
    let b = v.body();
    let (e0, v0, m) = (b.kinetic_energy(), b.velocity_ws.length(), b.mass);
    let spin = b.angular_velocity_ws.length();
    assert!(spin > 1e4, "spun at {spin} rad/s");
    let (mut e, mut fastest) = (e0, v0);
    for _ in 0..30 {
        let y = v.body().position_ws.y;
        v.step(&ground, &Controls::default(), 1.0 / 60.0).unwrap();
        assert!(finite(&v));
        let b = v.body();
        let gravity = m * 9.81 * (y - b.position_ws.y).max(0.0);
        let now = b.kinetic_energy();
        assert!(now <= e + gravity + 1e4, "{e} J -> {now} J");
        e = now;
        fastest = fastest.max(b.velocity_ws.length());
    }
    assert!(fastest > 1.5 * v0, "{v0} m/s -> at most {fastest} m/s");
    assert!(e < e0, "{e0} J -> {e} J");
}

/// Found by the `step` fuzz target: a longitudinal stiffness of 1.4e-307 (then in range) with a
/// step of 5e-322 s made each tyre row's softness `|v_x| / (c_κ N)` 0/0, since `c_κ N`
/// underflowed to 0, and the state NaN in one step. The stiffness now starts at 0.1 (road tyres
/// have 10 to 30), and the softness divides by `c_κ N` plus 1e-290, a number for any load
/// (`solve::tests::a_tyre_row_whose_c_k_n_underflows_has_a_softness`). Down to the smallest step
/// there is, on the softest tyre allowed, at rest and rolling, the state stays finite.
#[test]
fn fuzz_a_subnormal_step_on_the_softest_tyre_stays_finite() {
    let mut s = VehicleSettings::bmw320i();
    s.tyre.longitudinal_stiffness = 1.4e-307;
    let e = Vehicle::new(s.clone(), Model::Default).unwrap_err();
    assert_eq!(e.field, "longitudinal_stiffness");
    s.tyre.longitudinal_stiffness = 0.1;
    let ground = Plane::flat();
    for dt in [1e-30, 1e-300, 5e-322, f64::from_bits(1)] {
        for speed in [0.0, 20.0] {
            let mut v = Vehicle::new(s.clone(), Model::Default).unwrap();
            v.place(&ground, Placement::at(0.0, 0.0).moving(speed))
                .unwrap();
            for _ in 0..4 {
                let c = Controls {
                    throttle: 1.0,
                    ..Default::default()
                };
                v.step(&ground, &c, dt).unwrap();
                assert!(finite(&v), "dt {dt:e}, {speed} m/s: {:?}", v.body());
            }
        }
    }
}

/// Parked on 15° facing uphill, downhill and across, for every step size from 30 to 1000 Hz:
/// under 1 mm/s of creep in default mode.
#[test]
fn parked_on_15_degrees_holds_at_every_step_size() {
    let ground = Plane::new(15f64.to_radians(), Surface::ASPHALT);
    for dt in [1.0 / 30.0, 1.0 / 60.0, 1.0 / 240.0, 1.0 / 1000.0] {
        for heading in [
            0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
        ] {
            let mut v = car(Model::Default, &ground, heading, 0.0);
            let c = Controls {
                brake: 1.0,
                ..Default::default()
            };
            let n = (3.0 / dt) as usize;
            for _ in 0..n {
                v.step(&ground, &c, dt).unwrap();
            }
            let start = v.body().position_ws;
            let n = (10.0 / dt) as usize;
            for _ in 0..n {
                v.step(&ground, &c, dt).unwrap();
            }
            let creep = (v.body().position_ws - start).length() / 10.0;
            assert!(creep < 1e-3, "dt {dt} heading {heading}: {creep} m/s");
        }
    }
}

/// Regression (found by the `step` fuzzer): a step of 2.8e-176 s with zero suspension damping
/// made the spring's softness 1/(dt (dt k + c)) overflow to infinity and the state NaN. Any dt
/// in (0, 0.1] must give a finite state.
#[test]
fn fuzz_tiny_dt_with_zero_damping_stays_finite() {
    let ground = Plane::flat();
    let s = {
        let mut s = VehicleSettings::bmw320i();
        s.suspension.suspension_damping = 0.0;
        s
    };
    for dt in [2.8e-176, 1e-300, f64::MIN_POSITIVE, 1e-9, 0.1] {
        let mut v = Vehicle::new(s.clone(), Model::Default).unwrap();
        v.place(&ground, Placement::at(0.0, 0.0).facing(0.3).moving(20.0))
            .unwrap();
        for _ in 0..10 {
            v.step(
                &ground,
                &Controls {
                    throttle: 0.5,
                    brake: 0.5,
                    steer: 0.2,
                    ..Default::default()
                },
                dt,
            )
            .unwrap();
            assert!(finite(&v), "dt {dt}: {:?}", v.body());
        }
    }
}

/// Regression (found by the `step` fuzzer): a suspension of 7e-312 N/m was valid but could not
/// carry the car; placing it computed a static compression of +∞ and a NaN pose. A spring that
/// cannot carry the car at standard gravity is now refused (1 N/m names `suspension_stiffness`),
/// and a valid spring too soft for a stronger gravity (the bmw320i's under 100 m/s²) starts
/// bottomed out on finite numbers, stays finite and rests on its chassis.
#[test]
fn fuzz_spring_too_soft_to_carry_the_car_places_finite() {
    let mut soft = VehicleSettings::bmw320i();
    soft.suspension.suspension_stiffness = 1.0;
    let e = Vehicle::new(soft, Model::Default).unwrap_err();
    assert_eq!(e.field, "suspension_stiffness");
    let ground = wallwheel::World {
        ground: Plane::flat(),
        gravity: 100.0,
    };
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(&ground, Placement::at(0.0, 0.0).moving(5.0))
        .unwrap();
    assert!(finite(&v));
    for _ in 0..240 {
        v.step(&ground, &Controls::default(), DT).unwrap();
        assert!(finite(&v));
    }
    assert!(
        chassis_penetration(&v, &ground) < 0.05,
        "rests on its chassis"
    );
}

/// Regression (found by the `step` fuzzer): a mass of 7e-304 kg was "in (0, 1e6]", and the
/// engine's impulse divided by it overflowed to infinity. The ranges now start at physical
/// values (mass ≥ 1 kg, lengths ≥ 1 cm, inertia ≥ 0.01 kg·m², stiffness ≥ 1 N/m), and such
/// settings are named errors.
#[test]
fn fuzz_near_zero_mass_and_sizes_are_rejected() {
    let d = VehicleSettings::bmw320i();
    for (field, s) in [
        ("mass", {
            let mut s = d.clone();
            s.body.mass = 7.38e-304;
            s
        }),
        ("inertia[0]", {
            let mut s = d.clone();
            s.body.inertia = [1e-300, 1.0, 1.0];
            s
        }),
        ("chassis_size[1]", {
            let mut s = d.clone();
            s.body.chassis_size = [1.0, 1e-300, 1.0];
            s
        }),
        ("wheel_radius", {
            let mut s = d.clone();
            s.body.wheel_radius = 1e-300;
            s
        }),
        ("suspension_stiffness", {
            let mut s = d.clone();
            s.suspension.suspension_stiffness = 7e-312;
            s
        }),
    ] {
        assert_eq!(Vehicle::new(s, Model::Default).unwrap_err().field, field);
    }
}

/// Regression (found by the paper-reproduction experiments): with `mu_max` = 0.8 a parked car
/// crept 1.0 mm/s on 15° at 60 Hz, because the rest hold read the car's speed after gravity had
/// been added (g·dt = 0.16 m/s for a car at rest). It must hold at any `mu_max`.
#[test]
fn parked_with_a_soft_wall_does_not_creep() {
    let ground = Plane::new(15f64.to_radians(), Surface::ASPHALT);
    for mu_max in [0.3, 0.8, 1.0] {
        for dt in [1.0 / 60.0, 1.0 / 120.0] {
            let s = {
                let mut s = VehicleSettings::bmw320i();
                s.wall.mu_max = mu_max;
                s
            };
            let mut v = Vehicle::new(s, Model::Default).unwrap();
            v.place(&ground, Placement::at(0.0, 0.0)).unwrap();
            let c = Controls {
                brake: 1.0,
                ..Default::default()
            };
            for _ in 0..(3.0 / dt) as usize {
                v.step(&ground, &c, dt).unwrap();
            }
            let p0 = v.body().position_ws;
            for _ in 0..(20.0 / dt) as usize {
                v.step(&ground, &c, dt).unwrap();
            }
            let creep = (v.body().position_ws - p0).length() / 20.0;
            assert!(creep < 1e-4, "mu_max {mu_max} dt {dt}: {creep} m/s");
        }
    }
}
