//! Narrated physics scenarios with analytic expectations and invariants.

use wallwheel::ground::Heightfield;
use wallwheel::math::{Quat, Vec3};
use wallwheel::Placement;
use wallwheel::{Contact, Controls, Ground, Model, Plane, Surface, Vehicle, VehicleSettings};

const DT: f64 = 1.0 / 120.0;

fn car(
    model: Model,
    settings: VehicleSettings,
    ground: &impl Ground,
    heading: f64,
    speed: f64,
) -> Vehicle {
    let mut v = Vehicle::new(settings, model).expect("valid settings");
    v.place(
        ground,
        Placement::at(0.0, 0.0).facing(heading).moving(speed),
    )
    .expect("ground under the car");
    v
}

fn drive(v: &mut Vehicle, ground: &impl Ground, c: Controls, dt: f64, seconds: f64) {
    let n = (seconds / dt).round() as usize;
    for _ in 0..n {
        v.step(ground, &c, dt).unwrap();
    }
}

fn throttle(t: f64, steer: f64) -> Controls {
    Controls {
        throttle: t,
        steer,
        ..Default::default()
    }
}

/// eq. 5 and 6 by hand. Body m = 1000 kg, I = diag(2000, 2500, 600) kg·m², identity
/// orientation, v = (1.5, 0.2, 20) m/s, ω = (0.1, 0.4, −0.05) rad/s; wheel at r = (0.8, −0.3, 1.2)
/// rolling along +Z. Point velocity v + ω×r = (1.965, 0.04, 19.65); v_t = 1.965 along +X, so
/// n̂ = −X. r×n̂ = (0, −1.2, −0.3); n̂·Kn̂ = 1/1000 + 1.44/2500 + 0.09/600 = 0.001726.
/// eq. 5: J = (1.965 / 0.001726) n̂ = −1138.4705 X; eq. 6 with μ = 0.4: −455.3882 X.
#[test]
fn paper_wall_reproduces_eq5_and_eq6_on_a_hand_computed_case() {
    use wallwheel::solver::Row;
    let mut b = wallwheel::RigidBody::new(1000.0, Vec3::new(2000.0, 2500.0, 600.0));
    b.velocity_ws = Vec3::new(1.5, 0.2, 20.0);
    b.angular_velocity_ws = Vec3::new(0.1, 0.4, -0.05);
    let p = Vec3::new(0.8, -0.3, 1.2);
    let inv_i = b.inv_inertia_ws();
    let row = Row::new(&b, &inv_i, p, Vec3::X);
    assert!((row.inv_mass - 0.001726).abs() < 1e-15);
    let v_t = row.velocity(&b);
    assert!((v_t - 1.965).abs() < 1e-12);
    for (mu, expected) in [(1.0, -1138.470451911935), (0.4, -455.388180764774)] {
        let j = wallwheel::wall::paper_impulse(mu, v_t, row.inv_mass);
        assert!((j - expected).abs() < 1e-9, "μ = {mu}: {j}");
        let mut after = b;
        row.apply(&mut after, j);
        // eq. 6 leaves (1 − μ) of the lateral velocity; eq. 5 (μ = 1) none.
        assert!((row.velocity(&after) - (1.0 - mu) * v_t).abs() < 1e-12);
        // The same impulse through the body's K matrix changes the point's velocity by K J.
        let k = b.k_matrix(p, &inv_i);
        let dv = after.velocity_at(p) - b.velocity_at(p);
        assert!((dv - k.mul_vec(Vec3::X * j)).length() < 1e-12);
    }
}

/// Off the ground the car falls as semi-implicit Euler predicts exactly,
/// y_n = y_0 − g dt² n(n+1)/2, within g·t·dt/2 of ½gt², at several step sizes; on Earth and on
/// a world with the Moon's gravity (gravity is the world's, not the car's).
#[test]
fn free_fall_matches_closed_form_at_several_dt() {
    let settings = {
        let mut s = VehicleSettings::bmw320i();
        s.body.drag = 0.0;
        s
    };
    for g in [wallwheel::STANDARD_GRAVITY, 1.62] {
        let ground = wallwheel::World {
            ground: Plane::flat(),
            gravity: g,
        };
        for dt in [1.0f64 / 30.0, 1.0 / 60.0, 1.0 / 240.0, 1.0 / 1000.0] {
            let mut v = car(Model::Default, settings.clone(), &ground, 0.0, 0.0);
            let mut s = v.snapshot();
            s.body.position_ws.y += 100.0;
            v.restore(&s).unwrap();
            let y0 = v.body().position_ws.y;
            let n = (1.0 / dt).round() as usize;
            drive(&mut v, &ground, Controls::default(), dt, 1.0);
            let t = n as f64 * dt;
            let discrete = y0 - g * dt * dt * (n * (n + 1)) as f64 / 2.0;
            let y = v.body().position_ws.y;
            assert!(
                (y - discrete).abs() < 1e-9,
                "g {g}, dt {dt}: {y} vs {discrete}"
            );
            assert!((y - (y0 - 0.5 * g * t * t)).abs() <= 0.5 * g * t * dt + 1e-9);
            assert!(v.telemetry().iter().all(|w| !w.in_contact));
        }
    }
}

/// Dropped onto its springs from their rest length, the car settles where each spring carries
/// its lever-rule share of the weight (front m g l_r / 2L, rear m g l_f / 2L) with compression
/// load / k, at every step size; at small steps the first overshoot peaks near the damped heave
/// period, t_p = π / ω_d with ω = √(4k/m), ζ = 4c / (2√(4k m)).
#[test]
fn suspension_settles_to_static_sag_at_several_dt() {
    let ground = Plane::flat();
    let s = VehicleSettings::bmw320i();
    let (m, g, k, c, l) = (
        s.body.mass,
        wallwheel::STANDARD_GRAVITY,
        s.suspension.suspension_stiffness,
        s.suspension.suspension_damping,
        s.wheelbase(),
    );
    let front = m * g * s.body.cg_to_rear / (2.0 * l);
    let rear = m * g * s.body.cg_to_front / (2.0 * l);
    let omega = (4.0 * k / m).sqrt();
    let zeta = 4.0 * c / (2.0 * (4.0 * k * m).sqrt());
    let t_peak = std::f64::consts::PI / (omega * (1.0 - zeta * zeta).sqrt());
    for dt in [1.0f64 / 60.0, 1.0 / 120.0, 1.0 / 240.0, 1.0 / 1000.0] {
        let mut v = car(Model::Default, s.clone(), &ground, 0.0, 0.0);
        // Lift by the mean static compression: the springs start near their rest length.
        let mut st = v.snapshot();
        st.body.position_ws.y += 0.5 * (front + rear) / k;
        v.restore(&st).unwrap();
        let mut lowest = (f64::INFINITY, 0.0);
        let n = (4.0 / dt).round() as usize;
        for i in 0..n {
            v.step(&ground, &Controls::default(), dt).unwrap();
            let y = v.body().position_ws.y;
            if y < lowest.0 {
                lowest = (y, (i + 1) as f64 * dt);
            }
        }
        let tl = v.telemetry();
        let total: f64 = tl.iter().map(|w| w.load).sum();
        assert!(
            (total / (m * g) - 1.0).abs() < 1e-4,
            "dt {dt}: total load {total}"
        );
        for (i, w) in tl.iter().enumerate() {
            let expect = if i < 2 { front } else { rear };
            assert!(
                (w.load / expect - 1.0).abs() < 0.01,
                "dt {dt} wheel {i}: {} vs {expect}",
                w.load
            );
            let compression = s.suspension.suspension_rest_length - w.suspension_length;
            assert!(
                (compression - w.load / k).abs() < 1e-3,
                "dt {dt} wheel {i}: compression {compression}"
            );
        }
        if dt <= 1.0 / 240.0 {
            assert!(
                (lowest.1 / t_peak - 1.0).abs() < 0.1,
                "dt {dt}: peak at {} s, closed form {t_peak} s",
                lowest.1
            );
        }
    }
}

/// Coasting, braking and steering on flat ground without throttle, energy never rises (each
/// wall impulse changes the kinetic energy by −μ(1 − μ/2)(v·n̂)²/(n̂·K n̂) ≤ 0). Counted as
/// mechanical energy ½mv² + ½ωᵀIω + m g y (+ Σ ½ k x² with springs), since a rolling body and
/// its springs trade potential for kinetic energy, its wheels' spin for the body's. In every
/// model that makes impulses.
#[test]
fn energy_never_rises_on_flat_ground_without_throttle() {
    let ground = Plane::flat();
    for model in [Model::Default, Model::Paper, Model::Pacejka] {
        for contact in [Contact::Suspension, Contact::Rigid] {
            let s = {
                let mut s = VehicleSettings::bmw320i();
                s.suspension.contact = contact;
                s
            };
            let energy = |v: &Vehicle| {
                let b = v.body();
                let springs: f64 = match contact {
                    Contact::Rigid => 0.0,
                    Contact::Suspension => v
                        .telemetry()
                        .iter()
                        .filter(|w| w.in_contact)
                        .map(|w| {
                            let x = s.suspension.suspension_rest_length - w.suspension_length;
                            0.5 * s.suspension.suspension_stiffness * x * x
                        })
                        .sum(),
                };
                // With wheel spin, the wheels' and the engine's spin carry energy too (without
                // it they only follow the car).
                let spin: f64 = if !model.has_wheel_spin() {
                    0.0
                } else {
                    v.state()
                        .wheels
                        .iter()
                        .map(|w| 0.5 * s.body.wheel_inertia * w.angular_velocity.powi(2))
                        .sum::<f64>()
                        + 0.5
                            * s.drivetrain.engine_inertia
                            * v.state().drivetrain.engine_speed.powi(2)
                };
                b.kinetic_energy()
                    + b.mass * wallwheel::STANDARD_GRAVITY * b.position_ws.y
                    + springs
                    + spin
            };
            // 20 m/s and 0.04 rad: about 0.6 g, below the friction limit and well below the
            // 1.2 g at which paper mode (no friction limit) rolls the car over.
            let mut v = car(model, s.clone(), &ground, 0.3, 20.0);
            drive(&mut v, &ground, Controls::default(), DT, 1.0);
            let mut prev = energy(&v);
            let scale = v.body().kinetic_energy();
            for i in 0..1200 {
                let t = i as f64 * DT;
                // The clutch pressed: the engine idles on its governor, which keeps it turning
                // with energy of its own.
                let c = Controls {
                    steer: 0.04 * (0.7 * t).sin(),
                    brake: if (t as i64) % 3 == 2 { 0.4 } else { 0.0 },
                    clutch: 1.0,
                    ..Default::default()
                };
                v.step(&ground, &c, DT).unwrap();
                assert!(
                    v.body().axes_ws().1.y > 0.9,
                    "{model:?} {contact:?}: the car must stay upright"
                );
                let e = energy(&v);
                // Rigid contacts push a penetrating wheel out (soft contact bias), which may add
                // up to a few joules; nothing else may.
                assert!(
                    e <= prev + 1e-5 * scale,
                    "{model:?} {contact:?} step {i}: {prev} -> {e}"
                );
                prev = e;
            }
        }
    }
}

/// Steering δ(t) and −δ(t) give mirror-image runs: x, yaw and roll change sign, the rest stays.
#[test]
fn mirrored_steering_mirrors_the_run() {
    let ground = Plane::flat();
    for model in [
        Model::Default,
        Model::Paper,
        Model::AngularVelocity,
        Model::FrontWheel,
        Model::Pacejka,
    ] {
        let mut a = car(model, VehicleSettings::bmw320i(), &ground, 0.0, 15.0);
        let mut b = a.clone();
        for i in 0..900 {
            let d = 0.15 * (i as f64 * DT * 1.3).sin();
            a.step(&ground, &throttle(0.4, d), DT).unwrap();
            b.step(&ground, &throttle(0.4, -d), DT).unwrap();
        }
        let (pa, pb) = (a.body().position_ws, b.body().position_ws);
        assert!(pa.x.abs() > 1.0, "{model:?}: the run must actually turn");
        // The sequential solve visits the left wheel before the right (on every other
        // iteration), so the mirror image is exact only to the solver's convergence: within a
        // millimetre on this ~100 m run, which takes the car past its grip (0.15 rad at 15 m/s
        // asks for 13 m/s²). The Magic Formula's force falls again past its peak slip angle,
        // and there the sequential solve settles differently for the two orders: 4.4 mm and
        // 1.2e-4 rad apart on this run (2.6e-4 m before the drivetrain), so pacejka gets 1 cm.
        let (tol_p, tol_a) = match model {
            Model::Pacejka => (1e-2, 3e-4),
            _ => (1e-3, 1e-5),
        };
        assert!(
            (pa.x + pb.x).abs() < tol_p,
            "{model:?}: x {} vs {}",
            pa.x,
            pb.x
        );
        assert!(
            (pa.z - pb.z).abs() < tol_p,
            "{model:?}: z {} vs {}",
            pa.z,
            pb.z
        );
        let (ya, _, ra) = wallwheel::euler_angles(a.body().orientation);
        let (yb, _, rb) = wallwheel::euler_angles(b.body().orientation);
        let tol = tol_a;
        assert!((ya + yb).abs() < tol, "{model:?}: yaw {ya} vs {yb}");
        assert!((ra + rb).abs() < tol, "{model:?}: roll {ra} vs {rb}");
    }
}

/// δ = 0 keeps the heading: exactly in the kinematic baselines, where eq. 1's radius would be
/// infinite (no angular velocity at all); to 1e-5 rad over 10 s in the impulse models, whose
/// symmetric car has nothing to turn it but rounding in the sequential solve.
#[test]
fn zero_steering_keeps_the_heading() {
    let ground = Plane::flat();
    for model in Model::ALL {
        let heading = 0.7;
        let mut v = car(model, VehicleSettings::bmw320i(), &ground, heading, 5.0);
        drive(&mut v, &ground, throttle(0.8, 0.0), DT, 10.0);
        let (yaw, _, _) = wallwheel::euler_angles(v.body().orientation);
        let p = v.body().position_ws;
        let lateral = p.x * heading.cos() - p.z * heading.sin();
        if model.is_kinematic() {
            assert_eq!(v.body().angular_velocity_ws, Vec3::ZERO, "{model:?}");
            assert!((yaw - heading).abs() < 1e-12, "{model:?}: yaw {yaw}");
        } else {
            assert!((yaw - heading).abs() < 1e-5, "{model:?}: yaw {yaw}");
        }
        assert!(lateral.abs() < 1e-3, "{model:?}: lateral error {lateral} m");
        assert!(p.length() > 100.0);
    }
}

/// At 2 m/s the imaginary wall is rigid and the car turns like the kinematic bicycle: yaw rate
/// = v_rear tan δ / L (rear-axle speed), for δ from 0.05 to 0.4 rad, with Ackermann steering
/// (both front wheels roll about one centre, as the bicycle's single front wheel does).
/// Parallel steering instead makes the front wheels fight (one reaches its friction limit at
/// 2 m/s) and turns about 4% wider.
#[test]
fn low_speed_circle_yaw_rate_matches_kinematic_bicycle() {
    let ground = Plane::flat();
    let s = VehicleSettings::bmw320i();
    assert!(s.steering.ackermann);
    let l = s.wheelbase();
    for delta in [0.05, 0.1, 0.2, 0.3, 0.4] {
        let mut v = car(Model::Default, s.clone(), &ground, 0.0, 2.0);
        // Hold about 2 m/s with a little throttle against rolling resistance.
        for _ in 0..1200 {
            let speed = v.body().velocity_ws.length();
            let t = if speed < 2.0 { 0.06 } else { 0.0 };
            v.step(&ground, &throttle(t, delta), DT).unwrap();
        }
        let b = v.body();
        let (_, up, fwd) = b.axes_ws();
        let rear = b.point_ws(Vec3::new(0.0, 0.0, -s.body.cg_to_rear));
        let v_rear = b.velocity_at(rear).dot(fwd);
        let expected = v_rear * delta.tan() / l;
        let yaw_rate = b.angular_velocity_ws.dot(up);
        assert!(
            (yaw_rate / expected - 1.0).abs() < 0.02,
            "δ {delta}: {yaw_rate} vs {expected}"
        );
    }
}

fn park(
    model: Model,
    settings: VehicleSettings,
    slope_deg: f64,
    heading: f64,
    seconds: f64,
) -> (Vehicle, f64) {
    let ground = Plane::new(slope_deg.to_radians(), Surface::ASPHALT);
    let mut v = car(model, settings, &ground, heading, 0.0);
    let parked = Controls {
        brake: 1.0,
        handbrake: true,
        ..Default::default()
    };
    drive(&mut v, &ground, parked, DT, 5.0);
    let start = v.body().position_ws;
    drive(&mut v, &ground, parked, DT, seconds);
    let creep = (v.body().position_ws - start).length() / seconds;
    (v, creep)
}

/// Parked and braked on a 15° slope, facing uphill, downhill and across: the default model
/// holds the car (creep under 1 mm/s over 30 s).
#[test]
fn parked_on_a_slope_default_mode_does_not_creep() {
    for heading_deg in [0.0, 90.0, -90.0, 45.0] {
        let (_, creep) = park(
            Model::Default,
            VehicleSettings::bmw320i(),
            15.0,
            f64::to_radians(heading_deg),
            30.0,
        );
        assert!(creep < 1e-3, "heading {heading_deg}°: creep {creep} m/s");
    }
}

/// The paper's soft wall (μ < 1) on a slope settles at a sideways creep. For one wall the
/// closed form is v* = (1−μ) g sin θ Δt / μ; the car's four walls, applied one after another,
/// each from the velocity the previous one left, remove more than μ per step, so the car creeps
/// slower: measured between 0.2 and 1.0 of v*. Default mode holds the same car still.
#[test]
fn parked_on_a_slope_paper_mode_creeps_like_the_formula() {
    let mu = 0.5;
    let s = {
        let mut s = VehicleSettings::bmw320i();
        s.wall.mu_max = mu;
        s.wall.v_theta = 1000.0;
        s
    };
    for slope_deg in [5.0, 10.0] {
        let theta = f64::to_radians(slope_deg);
        let formula = (1.0 - mu) * 9.81 * theta.sin() * DT / mu;
        let (_, creep) = park(Model::Paper, s.clone(), slope_deg, 0.0, 10.0);
        let ratio = creep / formula;
        assert!(
            (0.2..=1.0).contains(&ratio),
            "{slope_deg}°: creep {creep} m/s, formula {formula} m/s, ratio {ratio}"
        );
        let (_, held) = park(Model::Default, s.clone(), slope_deg, 0.0, 10.0);
        assert!(held < 1e-3, "{slope_deg}°: default creep {held}");
    }
}

/// A single bump under the left wheel track: the left front wheel leaves the ground after the
/// crest while the other three keep carrying load, and the car keeps going straight.
#[test]
fn a_wheel_that_runs_over_a_bump_leaves_the_ground_while_the_others_keep_working() {
    let hf = Heightfield::from_fn(
        81,
        1201,
        0.1,
        (-4.0, -10.0),
        |x, z| {
            let (dz, dx) = (z - 20.0, x - 0.69);
            if dz.abs() < 0.4 && dx.abs() < 0.5 {
                0.1 * (1.0 + (std::f64::consts::PI * dz / 0.4).cos()) * 0.5
            } else {
                0.0
            }
        },
        |_, _| Surface::ASPHALT,
    )
    .unwrap();
    let mut v = car(Model::Default, VehicleSettings::bmw320i(), &hf, 0.0, 15.0);
    let mut lifted_alone = 0;
    for _ in 0..300 {
        v.step(&hf, &throttle(0.2, 0.0), DT).unwrap();
        let t = v.telemetry();
        if !t[0].in_contact && t[1].in_contact && t[2].in_contact && t[3].in_contact {
            lifted_alone += 1;
            assert!(t[1].load > 0.0 && t[2].load > 0.0 && t[3].load > 0.0);
        }
    }
    assert!(
        lifted_alone >= 2,
        "front-left lifted alone for {lifted_alone} steps"
    );
    let (yaw, _, _) = wallwheel::euler_angles(v.body().orientation);
    assert!(yaw.abs() < 0.05, "yaw after the bump {yaw}");
    assert!(v.body().position_ws.z > 35.0);
}

/// A car dropped upside down lands on its roof and rests there: no chassis corner below the
/// ground by more than 2 cm, and it comes to rest.
#[test]
fn upside_down_car_rests_on_its_roof() {
    let ground = Plane::flat();
    let mut v = car(
        Model::Default,
        VehicleSettings::bmw320i(),
        &ground,
        0.0,
        0.0,
    );
    let mut s = v.snapshot();
    s.body.orientation =
        Quat::from_axis_angle(Vec3::Z, std::f64::consts::PI).mul_quat(s.body.orientation);
    s.body.position_ws.y += 1.5;
    v.restore(&s).unwrap();
    drive(&mut v, &ground, Controls::default(), DT, 4.0);
    let lowest = v
        .chassis_corners_ws()
        .iter()
        .map(|c| c.y)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest > -0.02, "lowest corner {lowest} m");
    assert!(v.body().velocity_ws.length() < 0.01);
    assert!(v.telemetry().iter().all(|w| !w.in_contact));
    let (_, up, _) = v.body().axes_ws();
    assert!(up.y < -0.99, "still upside down");
}

/// Hard acceleration then a fast turn: the drift parameter softens the wall, the rear slides,
/// and the sliding flag (skid marks) is raised; a gentle cruise raises none.
#[test]
fn drifting_raises_the_sliding_flag() {
    let ground = Plane::flat();
    let s = {
        let mut s = VehicleSettings::sport();
        s.wall.v_theta = 45.0;
        s
    };
    let mut v = car(Model::Default, s, &ground, 0.0, 35.0);
    drive(&mut v, &ground, throttle(0.1, 0.0), DT, 1.0);
    assert!(v.telemetry().iter().all(|w| !w.sliding));
    let mut slid = 0;
    for _ in 0..240 {
        v.step(&ground, &throttle(1.0, -0.3), DT).unwrap();
        slid += v.telemetry().iter().filter(|w| w.sliding).count();
    }
    assert!(slid > 100, "sliding wheel-steps {slid}");
}

/// The same inputs give bit-identical states; restoring a snapshot mid-run continues exactly.
#[test]
fn determinism_and_snapshot_restore_are_bit_exact() {
    let hf = Heightfield::bumpy_road(100.0, 12.0, 0.08, 1.5, 6.0, 0.2).unwrap();
    let run = |v: &mut Vehicle, from: usize, to: usize| {
        for i in from..to {
            let c = throttle(0.6, 0.2 * (i as f64 * 0.01).sin());
            v.step(&hf, &c, DT).unwrap();
        }
    };
    let mut a = car(Model::Default, VehicleSettings::bmw320i(), &hf, 0.0, 5.0);
    let mut b = a.clone();
    run(&mut a, 0, 600);
    run(&mut b, 0, 300);
    let bytes = b.snapshot().to_bytes();
    let mut c = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    c.restore(&wallwheel::VehicleState::from_bytes(&bytes).unwrap())
        .unwrap();
    run(&mut b, 300, 600);
    run(&mut c, 300, 600);
    assert_eq!(a.snapshot(), b.snapshot());
    assert_eq!(a.snapshot(), c.snapshot());
    let mut corrupt = bytes.clone();
    corrupt[40] ^= 1;
    assert!(wallwheel::VehicleState::from_bytes(&corrupt).is_err());
    assert!(wallwheel::VehicleState::from_bytes(&bytes[..bytes.len() - 1]).is_err());
}

/// The drivetrain block's bounds are state: hard braking with the anti-lock brakes holds rows
/// at their bounds, a snapshot carries them, and the restored car steps bit for bit as the
/// original. Restored with them all free (what a version-2 snapshot gives),
/// the car solves the same exact problems from another start: the same run to rounding (1e-9 m
/// after 0.5 s).
#[test]
fn block_bounds_travel_with_the_snapshot() {
    let ground = Plane::flat();
    let brake = Controls {
        brake: 1.0,
        ..Default::default()
    };
    let mut a = car(Model::Default, VehicleSettings::sport(), &ground, 0.0, 30.0);
    drive(&mut a, &ground, throttle(1.0, 0.0), DT, 1.0);
    for _ in 0..10 {
        a.step(&ground, &brake, DT).unwrap();
    }
    let held = a.state().block_bounds.iter().filter(|b| **b != 0.0).count();
    assert!(
        held > 0,
        "no row held at a bound: {:?}",
        a.state().block_bounds
    );
    let bytes = a.snapshot().to_bytes();
    let mut b = Vehicle::new(VehicleSettings::sport(), Model::Default).unwrap();
    b.restore(&wallwheel::VehicleState::from_bytes(&bytes).unwrap())
        .unwrap();
    // The bounds came through the bytes themselves (stepping would overwrite them).
    assert_eq!(b.state().block_bounds, a.state().block_bounds);
    let mut free = a.snapshot();
    free.block_bounds = [0.0; 13];
    let mut c = Vehicle::new(VehicleSettings::sport(), Model::Default).unwrap();
    c.restore(&free).unwrap();
    for v in [&mut a, &mut b, &mut c] {
        for _ in 0..60 {
            v.step(&ground, &brake, DT).unwrap();
        }
    }
    assert_eq!(a.snapshot(), b.snapshot());
    let gap = (a.body().position_ws - c.body().position_ws).length();
    assert!(gap < 1e-9, "{gap} m");
}

/// The default wall does not depend on the step size: the same steady turn (0.7 g, no friction
/// limit, μ ≈ 0.45) at 60, 120 and 240 Hz ends on the same radius with the same rear-wheel
/// sliding (telemetry slip angle, measured before the step's rotation), while paper mode's
/// per-step μ changes the sliding by more than 1.5× between 60 and 240 Hz, as
/// v_t* = (1−μ) a_y Δt / μ predicts.
#[test]
fn default_mode_turn_is_step_size_invariant() {
    let ground = Plane::flat();
    let s = {
        let mut s = VehicleSettings::bmw320i();
        s.wall.v_theta = 50.0;
        s.tyre.friction_limit = false;
        s
    };
    let run = |model: Model, dt: f64| {
        let mut v = car(model, s.clone(), &ground, 0.0, 25.0);
        drive(&mut v, &ground, throttle(0.35, 0.03), dt, 6.0);
        let b = v.body();
        let (_, up, _) = b.axes_ws();
        let slip = 0.5 * (v.telemetry()[2].slip_angle + v.telemetry()[3].slip_angle);
        (b.velocity_ws.length() / b.angular_velocity_ws.dot(up), slip)
    };
    let (r60, s60) = run(Model::Default, 1.0 / 60.0);
    assert!(s60.abs() > 1e-3, "the rear must slide: slip {s60}");
    for dt in [1.0 / 120.0, 1.0 / 240.0] {
        let (r, sl) = run(Model::Default, dt);
        assert!((r / r60 - 1.0).abs() < 0.01, "dt {dt}: radius {r} vs {r60}");
        assert!((sl / s60 - 1.0).abs() < 0.05, "dt {dt}: slip {sl} vs {s60}");
    }
    let (_, p60) = run(Model::Paper, 1.0 / 60.0);
    let (_, p240) = run(Model::Paper, 1.0 / 240.0);
    assert!(p60 / p240 > 1.5, "paper slip 60 Hz {p60} vs 240 Hz {p240}");
}

/// `Vehicle::drift_parameter` reports eq. 8 as the step uses it: 1 at rest (the rest hold),
/// μ_max (1 − v/v_θ) while moving, the `mu_min` floor in default mode above v_θ and 0 in paper
/// mode, which has no floor.
#[test]
fn drift_parameter_reports_eq8_as_the_step_uses_it() {
    let ground = Plane::flat();
    let s = {
        let mut s = VehicleSettings::bmw320i();
        s.wall.mu_max = 0.9;
        s.wall.v_theta = 60.0;
        s.wall.mu_min = 0.1;
        s
    };
    for (model, speed, expected) in [
        (Model::Default, 0.0, 1.0),
        (Model::Default, 30.0, 0.45),
        (Model::Default, 70.0, 0.1),
        (Model::Paper, 30.0, 0.45),
        (Model::Paper, 70.0, 0.0),
    ] {
        let v = car(model, s.clone(), &ground, 0.0, speed);
        assert!(
            (v.drift_parameter() - expected).abs() < 1e-12,
            "{model:?} at {speed} m/s: {}",
            v.drift_parameter()
        );
    }
}
