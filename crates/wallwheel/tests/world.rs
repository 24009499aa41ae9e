//! The world a car drives in, narrated: casts against moving ground, the wheel part of a step
//! on an engine's body, and what the wheels push back on.

use wallwheel::{
    BodyId, Cast, Controls, Ground, Hit, Model, Placement, Plane, Vec3, Vehicle, VehicleSettings,
};

const DT: f64 = 1.0 / 60.0;

/// Flat ground that moves: a conveyor belt, or a platform in an engine's world, reported as
/// body 7 with a surface velocity.
struct Belt {
    velocity: Vec3,
}

impl Ground for Belt {
    fn cast(&self, c: &Cast) -> Option<Hit> {
        Plane::flat().cast(c).map(|h| Hit {
            body: Some(BodyId(7)),
            velocity_ws: self.velocity,
            ..h
        })
    }
}

fn parked(ground: &impl Ground) -> Vehicle {
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(ground, Placement::at(0.0, 0.0)).unwrap();
    v
}

fn brake() -> Controls {
    Controls {
        brake: 1.0,
        ..Default::default()
    }
}

/// A car parked with its brakes on, on a belt that moves sideways at 2 m/s and forward at
/// 1 m/s: the walls hold it across, the brakes along, so it is carried with the belt. After 3 s
/// it moves with the belt to 1 mm/s and has not turned.
#[test]
fn a_parked_car_rides_a_moving_platform() {
    let belt = Belt {
        velocity: Vec3::new(2.0, 0.0, 1.0),
    };
    let mut v = parked(&belt);
    for _ in 0..180 {
        v.step(&belt, &brake(), DT).unwrap();
    }
    let b = v.body();
    let slip = b.velocity_ws - belt.velocity;
    assert!(
        Vec3::new(slip.x, 0.0, slip.z).length() < 1e-3,
        "{:?}",
        b.velocity_ws
    );
    assert!(b.angular_velocity_ws.length() < 1e-3);
    assert!(b.position_ws.x > 5.0, "carried {} m", b.position_ws.x);
    // Every wheel reports the belt as the body it stands on.
    assert!(v
        .ground_impulses()
        .iter()
        .all(|g| g.is_some_and(|g| g.body == Some(BodyId(7)))));
}

/// The wheel part of a step on a body an engine owns: a car at rest at static equilibrium on
/// flat ground. The wheels' impulses add up to the weight over the step (m g Δt upward), so the
/// body comes back moving up at g Δt: exactly what the engine's gravity takes away in its own
/// step, which leaves the car at rest. The body is not moved.
#[test]
fn step_wheels_balances_the_weight_and_leaves_the_body_in_place() {
    let ground = Plane::flat();
    let mut v = parked(&ground);
    // Settle the suspension on the library's own step first.
    for _ in 0..300 {
        v.step(&ground, &brake(), DT).unwrap();
    }
    let before = *v.body();
    v.step_wheels(&ground, &brake(), DT).unwrap();
    let b = v.body();
    assert_eq!(b.position_ws, before.position_ws);
    let after_gravity = b.velocity_ws - Vec3::new(0.0, 9.81 * DT, 0.0);
    assert!(after_gravity.length() < 1e-4, "{:?}", b.velocity_ws);
    let total: Vec3 = v
        .ground_impulses()
        .iter()
        .flatten()
        .fold(Vec3::ZERO, |a, g| a + g.impulse_ws);
    let weight = b.mass * 9.81 * DT;
    assert!(
        (total.y - weight).abs() < 1e-3 * weight,
        "{} vs {weight}",
        total.y
    );
    assert!(Vec3::new(total.x, 0.0, total.z).length() < 1e-6 * weight);
    // A kinematic model moves the body itself: an engine's body is refused, by name.
    let mut k = Vehicle::new(VehicleSettings::bmw320i(), Model::AngularVelocity).unwrap();
    let e = k.step_wheels(&ground, &brake(), DT).unwrap_err();
    assert!(e.to_string().contains("angular-velocity"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Triangle meshes

use wallwheel::{Heightfield, Mesh, Surface, SurfaceKind, Terrain};

/// Triangles of a mesh being built.
#[derive(Default)]
struct Builder {
    v: Vec<Vec3>,
    t: Vec<[u32; 3]>,
    s: Vec<u8>,
}

impl Builder {
    /// A quad a-b-c-d (two triangles) of surface `s`.
    fn quad(&mut self, q: [Vec3; 4], s: u8) {
        let k = self.v.len() as u32;
        self.v.extend(q);
        self.t.push([k, k + 1, k + 2]);
        self.t.push([k, k + 2, k + 3]);
        self.s.extend([s, s]);
    }
    /// A closed box between two corners.
    fn cuboid(&mut self, lo: Vec3, hi: Vec3, s: u8) {
        let p = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
        let (a, b) = (lo, hi);
        self.quad(
            [
                p(a.x, b.y, a.z),
                p(b.x, b.y, a.z),
                p(b.x, b.y, b.z),
                p(a.x, b.y, b.z),
            ],
            s,
        );
        self.quad(
            [
                p(a.x, a.y, a.z),
                p(a.x, a.y, b.z),
                p(b.x, a.y, b.z),
                p(b.x, a.y, a.z),
            ],
            s,
        );
        self.quad(
            [
                p(a.x, a.y, a.z),
                p(b.x, a.y, a.z),
                p(b.x, b.y, a.z),
                p(a.x, b.y, a.z),
            ],
            s,
        );
        self.quad(
            [
                p(a.x, a.y, b.z),
                p(a.x, b.y, b.z),
                p(b.x, b.y, b.z),
                p(b.x, a.y, b.z),
            ],
            s,
        );
        self.quad(
            [
                p(a.x, a.y, a.z),
                p(a.x, b.y, a.z),
                p(a.x, b.y, b.z),
                p(a.x, a.y, b.z),
            ],
            s,
        );
        self.quad(
            [
                p(b.x, a.y, a.z),
                p(b.x, a.y, b.z),
                p(b.x, b.y, b.z),
                p(b.x, b.y, a.z),
            ],
            s,
        );
    }
    fn mesh(self) -> Mesh {
        Mesh::new(
            self.v,
            self.t,
            self.s,
            vec![Surface::ASPHALT, SurfaceKind::Concrete.surface()],
        )
        .unwrap()
    }
}

/// A bridge along Z: a concrete deck 8 m wide, 0.5 m thick, its top 5 m up over z in
/// [−30, 30], reached by ramps of 10 % from z = ∓80; under it, at z = 0, nothing but the
/// ground the caller adds (a road along X passes under with 4.5 m of clearance).
fn bridge() -> Mesh {
    let mut b = Builder::default();
    let p = Vec3::new;
    b.cuboid(p(-4.0, 4.5, -30.0), p(4.0, 5.0, 30.0), 1);
    b.quad(
        [
            p(-4.0, 0.0, -80.0),
            p(-4.0, 5.0, -30.0),
            p(4.0, 5.0, -30.0),
            p(4.0, 0.0, -80.0),
        ],
        1,
    );
    b.quad(
        [
            p(-4.0, 5.0, 30.0),
            p(-4.0, 0.0, 80.0),
            p(4.0, 0.0, 80.0),
            p(4.0, 5.0, 30.0),
        ],
        1,
    );
    b.mesh()
}

/// The ground: flat asphalt 300 m square at y = 0, as a heightfield (so the world is a
/// compound: a mesh over a heightfield).
fn ground_and_bridge() -> Terrain {
    let flat = Heightfield::from_fn(
        61,
        61,
        5.0,
        (-150.0, -150.0),
        |_, _| 0.0,
        |_, _| Surface::ASPHALT,
    )
    .unwrap();
    Terrain::Compound(vec![Terrain::Heightfield(flat), Terrain::Mesh(bridge())])
}

fn drive_for(
    v: &mut Vehicle,
    g: &impl Ground,
    c: Controls,
    seconds: f64,
    mut each: impl FnMut(&Vehicle),
) {
    for _ in 0..(seconds / DT).round() as usize {
        v.step(g, &c, DT).unwrap();
        each(v);
    }
}

fn cruise(throttle: f64) -> Controls {
    Controls {
        throttle,
        ..Default::default()
    }
}

/// Driving under the bridge: placed on the road 30 m before it (y = 0 picks the road, not the
/// deck 5 m above), the car drives along X under the deck and out the other side at its ride
/// height all the way (within 5 cm): the wheels never snap up onto the deck above them.
#[test]
fn driving_under_a_bridge_does_not_snap_onto_the_deck() {
    let world = ground_and_bridge();
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(
        &world,
        Placement::at(-30.0, 0.0)
            .facing(core::f64::consts::FRAC_PI_2)
            .moving(15.0)
            .below(0.0),
    )
    .unwrap();
    let ride = v.body().position_ws.y;
    assert!(ride < 1.0, "placed on the road: {ride}");
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    // Half throttle: the bmw320i's 1980 engine (docs/presets.md) needs it to hold its speed.
    drive_for(&mut v, &world, cruise(0.5), 4.0, |v| {
        let y = v.body().position_ws.y;
        lo = lo.min(y);
        hi = hi.max(y);
    });
    assert!(
        v.body().position_ws.x > 30.0,
        "passed under: {:?}",
        v.body().position_ws
    );
    assert!(
        hi - ride < 0.05 && ride - lo < 0.05,
        "y {lo}..{hi}, ride {ride}"
    );
}

/// Driving over the bridge: up the ramp, along the deck and down the other side. Over the road
/// at z = 0 the car is on the deck (its ride height above 5 m), and its wheels stand on
/// concrete: it does not fall through to the road beneath.
#[test]
fn driving_over_a_bridge_stays_on_the_deck() {
    let world = ground_and_bridge();
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(&world, Placement::at(0.0, -100.0).moving(15.0).below(0.0))
        .unwrap();
    let mut over_road = None;
    // Half throttle: the bmw320i's 1980 engine (docs/presets.md) needs it up the ramp.
    drive_for(&mut v, &world, cruise(0.5), 14.0, |v| {
        let p = v.body().position_ws;
        if over_road.is_none() && p.z > 0.0 {
            over_road = Some((p, v.telemetry().map(|t| t.surface)));
        }
    });
    let (p, surfaces) = over_road.expect("reached the middle of the bridge");
    assert!(p.y > 5.2 && p.y < 5.8, "on the deck: {p:?}");
    assert!(
        surfaces.iter().all(|s| *s == Some(SurfaceKind::Concrete)),
        "{surfaces:?}"
    );
    assert!(
        v.body().position_ws.z > 80.0,
        "came down the far ramp: {:?}",
        v.body().position_ws
    );
    // Placed from above the deck, a car starts on it.
    let mut w = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    w.place(&world, Placement::at(0.0, 0.0).below(5.0)).unwrap();
    assert!(w.body().position_ws.y > 5.2);
}

/// The edge of a mesh: a 40 m square platform with nothing beyond. Rolled off its edge from
/// 10 m/s the car drops: its front wheels lose the ground first, then the rear, and from the
/// moment the last wheel leaves, the body falls freely: after a second in the air it falls at
/// g·1 s (within 5 %) and is below the platform. Nothing is NaN on the way.
#[test]
fn driving_off_the_edge_of_a_mesh() {
    let mut b = Builder::default();
    let p = Vec3::new;
    b.quad(
        [
            p(-20.0, 0.0, -20.0),
            p(-20.0, 0.0, 20.0),
            p(20.0, 0.0, 20.0),
            p(20.0, 0.0, -20.0),
        ],
        0,
    );
    let m = b.mesh();
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(&m, Placement::at(0.0, 0.0).moving(10.0)).unwrap();
    let mut front_off_first = None;
    let mut steps_in_air = 0usize;
    let mut air_fall_start = 0.0;
    let air_steps = (1.0 / DT).round() as usize;
    let mut steps = 0;
    while steps_in_air < air_steps && steps < (6.0 / DT) as usize {
        v.step(&m, &cruise(0.0), DT).unwrap();
        steps += 1;
        assert!(v.body().position_ws.is_finite());
        let t = v.telemetry();
        if front_off_first.is_none() && !(t[0].in_contact && t[2].in_contact) {
            front_off_first = Some(!t[0].in_contact && t[2].in_contact);
        }
        if t.iter().any(|t| t.in_contact) {
            steps_in_air = 0;
            air_fall_start = v.body().velocity_ws.y;
        } else {
            steps_in_air += 1;
        }
    }
    assert_eq!(front_off_first, Some(true));
    assert_eq!(steps_in_air, air_steps, "the car never left the platform");
    let g = wallwheel::STANDARD_GRAVITY;
    let fall = air_fall_start - v.body().velocity_ws.y;
    assert!(
        (fall - g).abs() < 0.05 * g,
        "Δv_y {fall} in 1 s of free fall"
    );
    assert!(v.body().position_ws.y < -1.0, "{:?}", v.body().position_ws);
}

/// 100 m/s into a mesh wall: a concrete block 3 m high and 0.5 m thick across the road at
/// z = 60 m. At 120 Hz the car moves 0.83 m a step, more than the wall is thick, yet no part
/// of its chassis box ever gets past the wall's near face (within 5 cm): the corners' rays
/// reach to where they will be at the end of the step and meet the wall first.
#[test]
fn hitting_a_mesh_wall_at_100_m_s_does_not_tunnel() {
    let mut b = Builder::default();
    let p = Vec3::new;
    b.quad(
        [
            p(-50.0, 0.0, -50.0),
            p(-50.0, 0.0, 150.0),
            p(50.0, 0.0, 150.0),
            p(50.0, 0.0, -50.0),
        ],
        0,
    );
    b.cuboid(p(-10.0, 0.0, 60.0), p(10.0, 3.0, 60.5), 1);
    let m = b.mesh();
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(&m, Placement::at(0.0, 0.0).moving(100.0)).unwrap();
    let mut deepest: f64 = f64::NEG_INFINITY;
    for _ in 0..240 {
        v.step(&m, &Controls::default(), 1.0 / 120.0).unwrap();
        for c in v.chassis_corners_ws() {
            deepest = deepest.max(c.z - 60.0);
        }
        assert!(v.body().position_ws.is_finite());
    }
    assert!(deepest < 0.05, "a corner reached {deepest} m into the wall");
    assert!(
        v.body().velocity_ws.z < 30.0,
        "stopped by the wall: {:?}",
        v.body().velocity_ws
    );
}

/// One ground, three descriptions: a plane, a flat heightfield and a flat mesh give the same
/// drive (a circle at 15 m/s for 8 s) to 1e-9 m; a bumpy heightfield and the mesh of its
/// triangles give the same drive over the bumps to 1e-6 m.
#[test]
fn mesh_plane_and_heightfield_drive_alike() {
    fn go<G: Ground>(g: &G, c: Controls, seconds: f64) -> wallwheel::RigidBody {
        let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
        v.place(g, Placement::at(0.0, 0.0).moving(15.0)).unwrap();
        for _ in 0..(seconds / DT).round() as usize {
            v.step(g, &c, DT).unwrap();
        }
        *v.body()
    }
    let circle = Controls {
        throttle: 0.3,
        steer: 0.08,
        ..Default::default()
    };
    let hf = Heightfield::from_fn(
        101,
        101,
        2.0,
        (-100.0, -100.0),
        |_, _| 0.0,
        |_, _| Surface::ASPHALT,
    )
    .unwrap();
    let a = go(&Plane::flat(), circle, 8.0);
    let b = go(&hf, circle, 8.0);
    let m = go(&Mesh::from_heightfield(&hf).unwrap(), circle, 8.0);
    assert!(
        (a.position_ws - b.position_ws).length() < 1e-9,
        "{:?} {:?}",
        a.position_ws,
        b.position_ws
    );
    assert!(
        (a.position_ws - m.position_ws).length() < 1e-9,
        "{:?} {:?}",
        a.position_ws,
        m.position_ws
    );
    assert!(a.position_ws.length() > 20.0, "it drove");
    let bumps = Heightfield::bumpy_road(120.0, 12.0, 0.08, 1.5, 6.0, 0.25).unwrap();
    let straight = cruise(0.3);
    let h = go(&bumps, straight, 6.0);
    let k = go(&Mesh::from_heightfield(&bumps).unwrap(), straight, 6.0);
    assert!(
        (h.position_ws - k.position_ws).length() < 1e-6,
        "{:?} {:?}",
        h.position_ws,
        k.position_ws
    );
    assert!((h.orientation.x - k.orientation.x).abs() < 1e-6);
    assert!(h.position_ws.z > 80.0);
}

/// A ground that counts the casts made on it and passes everything else through.
struct Counting<'a> {
    ground: &'a Terrain,
    casts: std::cell::Cell<usize>,
}

impl Ground for Counting<'_> {
    fn cast(&self, c: &Cast) -> Option<Hit> {
        self.casts.set(self.casts.get() + 1);
        self.ground.cast(c)
    }
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        self.ground.may_touch(lo, hi)
    }
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        self.ground.may_touch_above(lo, hi, up, level)
    }
}

/// A car parked on a 10° slope of a heightfield (and on flat ground) rides on its wheels with
/// its floor well clear of the ground: each step casts its four wheels and none of its eight
/// chassis corners. (The box around the corner rays on a slope reaches uphill ground higher
/// than the downhill corners, so the box test alone would cast them all; the step also once
/// lost the corner test in its checking wrapper and cast all twelve.) Sunk 0.5 m, its floor
/// in the ground, the corners cast again.
#[test]
fn a_car_riding_on_its_wheels_casts_no_chassis_corners() {
    let slope = libm::tan(10f64.to_radians());
    let hill = Heightfield::from_fn(
        41,
        41,
        1.0,
        (-20.0, -20.0),
        |x, _| slope * x,
        |_, _| Surface::ASPHALT,
    )
    .unwrap();
    for (name, ground) in [
        ("10° heightfield", Terrain::Heightfield(hill)),
        ("flat plane", Terrain::Plane(Plane::flat())),
    ] {
        let counting = Counting {
            ground: &ground,
            casts: std::cell::Cell::new(0),
        };
        let mut v = parked(&counting);
        for _ in 0..120 {
            v.step(&counting, &brake(), DT).unwrap();
        }
        counting.casts.set(0);
        for _ in 0..60 {
            v.step(&counting, &brake(), DT).unwrap();
        }
        assert_eq!(counting.casts.get(), 60 * 4, "{name}");
        // Sunk: the corners see the ground.
        let mut b = *v.body();
        let (_, up, _) = b.axes_ws();
        b.position_ws -= up * 0.5;
        v.set_body(b).unwrap();
        counting.casts.set(0);
        v.step(&counting, &brake(), DT).unwrap();
        assert!(counting.casts.get() > 4, "{name}: {}", counting.casts.get());
    }
}

/// The engine path keeps the same state as the library's own step: a sport car braking hard
/// from 25 m/s through `step_wheels` (the engine's part played here: its gravity and the move)
/// ends with rows of the drivetrain block held at their bounds in its state, and a car
/// restored from its snapshot steps on exactly as it does.
#[test]
fn step_wheels_carries_the_block_bounds_in_the_state() {
    let ground = Plane::flat();
    let engine_step = |v: &mut Vehicle| {
        v.step_wheels(&ground, &brake(), DT).unwrap();
        let mut b = *v.body();
        b.velocity_ws.y -= 9.81 * DT;
        b.integrate_position(DT);
        v.set_body(b).unwrap();
    };
    let mut a = Vehicle::new(VehicleSettings::sport(), Model::Default).unwrap();
    a.place(
        &ground,
        Placement {
            speed: 25.0,
            ..Placement::at(0.0, 0.0)
        },
    )
    .unwrap();
    assert_eq!(a.state().block_bounds, [0.0; 13]);
    for _ in 0..10 {
        engine_step(&mut a);
    }
    let held = a.state().block_bounds.iter().filter(|b| **b != 0.0).count();
    assert!(held > 0, "no row held: {:?}", a.state().block_bounds);
    let mut b = Vehicle::new(VehicleSettings::sport(), Model::Default).unwrap();
    b.restore(&wallwheel::VehicleState::from_bytes(&a.snapshot().to_bytes()).unwrap())
        .unwrap();
    assert_eq!(b.state().block_bounds, a.state().block_bounds);
    for _ in 0..30 {
        engine_step(&mut a);
        engine_step(&mut b);
    }
    assert_eq!(a.snapshot(), b.snapshot());
    assert!(a.body().velocity_ws.length() < 25.0 - 5.0, "braked");
}
