//! The car's edge with the outside: what a ground answers, the impulses and bodies an engine or
//! a game gives the car, and the states it is restored to are checked here. A number the step
//! cannot use (NaN, infinite, a normal that is not a unit vector, a mass the settings' rules
//! refuse) is a named error, and the car is left as it was; it never becomes a NaN state.

use core::cell::Cell;

use super::contact::SPECULATIVE;
use super::state::VehicleState;
use crate::body::RigidBody;
use crate::ground::{Cast, Ground, GroundSample, Hit};
use crate::math::Vec3;
use crate::settings::VehicleSettings;

/// Largest gravity a ground may pull with (m/s²), as [`crate::World`] documents.
pub const MAX_GRAVITY: f64 = 100.0;
/// Largest speed (m/s) and angular speed (rad/s: body, wheels, engine) a state may hold: far
/// beyond anything a car does, and small enough that no product of the step overflows.
pub const MAX_STATE_SPEED: f64 = 1e8;
/// Largest coordinate of a state's position (m), for the same reason.
pub const MAX_STATE_POSITION: f64 = 1e15;
/// How far from 1 the length of a state's orientation quaternion may be.
const UNIT_TOLERANCE: f64 = 1e-6;

/// A ground that answered with numbers a car cannot stand on.
#[derive(Clone, Debug, PartialEq)]
pub enum GroundError {
    /// [`Ground::gravity`] NaN, infinite or outside [0, [`MAX_GRAVITY`]] (m/s²).
    Gravity(f64),
    /// A [`Hit`] of [`Ground::cast`] (or a [`GroundSample`] of [`Ground::sample`]) with a
    /// number that is NaN or infinite, a normal that is not a unit vector, a distance below 0 or
    /// a friction below 0: the field and its value.
    Answer { field: &'static str, value: String },
}

impl core::fmt::Display for GroundError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GroundError::Gravity(g) => write!(
                f,
                "the ground's gravity = {g}: must be finite and in [0, {MAX_GRAVITY}] (m/s²)"
            ),
            GroundError::Answer { field, value } => write!(
                f,
                "the ground answered `{field}` = {value}: must be finite (normals unit \
                 vectors, distances and friction ≥ 0)"
            ),
        }
    }
}
impl std::error::Error for GroundError {}

fn vec(v: Vec3) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

#[cold]
fn answer(field: &'static str, value: String) -> GroundError {
    GroundError::Answer { field, value }
}

fn unit(n: Vec3) -> bool {
    n.is_finite() && libm::fabs(n.length_squared() - 1.0) <= UNIT_TOLERANCE
}

/// The ground's gravity, checked.
pub(crate) fn gravity<G: Ground + ?Sized>(ground: &G) -> Result<f64, GroundError> {
    let g = ground.gravity();
    if (0.0..=MAX_GRAVITY).contains(&g) {
        Ok(g)
    } else {
        Err(GroundError::Gravity(g))
    }
}

/// Whether a hit is one the car can use. Inlined into the cast: a good hit costs its
/// comparisons (the errors are built out of line).
#[inline(always)]
fn check_hit(h: &Hit) -> Result<(), GroundError> {
    if !(h.distance.is_finite() && h.distance >= 0.0) {
        return Err(answer("hit.distance", format!("{}", h.distance)));
    }
    if !h.point_ws.is_finite() {
        return Err(answer("hit.point_ws", vec(h.point_ws)));
    }
    if !unit(h.normal_ws) {
        return Err(answer("hit.normal_ws", vec(h.normal_ws)));
    }
    if !(h.surface.friction.is_finite() && h.surface.friction >= 0.0) {
        return Err(answer(
            "hit.surface.friction",
            format!("{}", h.surface.friction),
        ));
    }
    if !h.velocity_ws.is_finite() {
        return Err(answer("hit.velocity_ws", vec(h.velocity_ws)));
    }
    Ok(())
}

fn check_sample(g: &GroundSample) -> Result<(), GroundError> {
    if !g.height.is_finite() {
        return Err(answer("sample.height", format!("{}", g.height)));
    }
    if !unit(g.normal_ws) {
        return Err(answer("sample.normal_ws", vec(g.normal_ws)));
    }
    if !(g.surface.friction.is_finite() && g.surface.friction >= 0.0) {
        return Err(answer(
            "sample.surface.friction",
            format!("{}", g.surface.friction),
        ));
    }
    Ok(())
}

/// A ground whose every answer is checked: a bad one is dropped (no ground there) and the
/// first is kept, so that the step that asked can be refused whole.
pub(crate) struct Checked<'a, G: ?Sized> {
    ground: &'a G,
    error: Cell<Option<GroundError>>,
}

impl<'a, G: Ground + ?Sized> Checked<'a, G> {
    pub fn new(ground: &'a G) -> Self {
        Checked {
            ground,
            error: Cell::new(None),
        }
    }

    /// The first bad answer, if any.
    pub fn error(self) -> Option<GroundError> {
        self.error.into_inner()
    }

    fn keep<T>(
        &self,
        answer: Option<T>,
        check: impl Fn(&T) -> Result<(), GroundError>,
    ) -> Option<T> {
        let a = answer?;
        match check(&a) {
            Ok(()) => Some(a),
            Err(e) => {
                let first = self.error.take().unwrap_or(e);
                self.error.set(Some(first));
                None
            }
        }
    }
}

impl<G: Ground + ?Sized> Ground for Checked<'_, G> {
    fn cast(&self, cast: &Cast) -> Option<Hit> {
        self.keep(self.ground.cast(cast), check_hit)
    }
    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        self.keep(self.ground.sample(x, z), check_sample)
    }
    fn gravity(&self) -> f64 {
        self.ground.gravity()
    }
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        self.ground.may_touch(lo, hi)
    }
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        self.ground.may_touch_above(lo, hi, up, level)
    }
}

/// A state, a body or an impulse the car was given that it cannot hold: names the field, its
/// value and what it must be.
#[derive(Clone, Debug, PartialEq)]
pub struct StateError {
    pub field: &'static str,
    pub value: String,
    pub expected: String,
}

impl core::fmt::Display for StateError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "`{}` = {}: must be {}",
            self.field, self.value, self.expected
        )
    }
}
impl std::error::Error for StateError {}

fn state_error(field: &'static str, value: String, expected: impl Into<String>) -> StateError {
    StateError {
        field,
        value,
        expected: expected.into(),
    }
}

fn bounded(field: &'static str, v: Vec3, most: f64, unit: &str) -> Result<(), StateError> {
    if v.is_finite() && v.length() <= most {
        Ok(())
    } else {
        Err(state_error(
            field,
            vec(v),
            format!("finite, of length at most {most:e} ({unit})"),
        ))
    }
}

fn number(
    field: &'static str,
    v: f64,
    ok: bool,
    expected: impl Into<String>,
) -> Result<(), StateError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(state_error(field, format!("{v}"), expected))
    }
}

/// A body the car can take (from a snapshot, or an engine's): finite, within the state bounds,
/// a unit orientation, and a mass and inertia that the settings' rules accept with the car's
/// chassis box.
pub(crate) fn check_body(s: &VehicleSettings, b: &RigidBody) -> Result<(), StateError> {
    number(
        "body.mass",
        b.mass,
        (1.0..=1e6).contains(&b.mass),
        "in [1, 1e6] (kg)",
    )?;
    let size = Vec3::from_array(s.body.chassis_size);
    if !b.inertia_vs.is_finite() {
        return Err(state_error(
            "body.inertia_vs",
            vec(b.inertia_vs),
            "finite (kg·m²)",
        ));
    }
    crate::settings::check_inertia(b.mass, b.inertia_vs, size).map_err(|e| {
        state_error(
            "body.inertia_vs",
            vec(b.inertia_vs),
            format!("what the settings' rules allow: {e}"),
        )
    })?;
    bounded("body.position_ws", b.position_ws, MAX_STATE_POSITION, "m")?;
    bounded("body.velocity_ws", b.velocity_ws, MAX_STATE_SPEED, "m/s")?;
    bounded(
        "body.angular_velocity_ws",
        b.angular_velocity_ws,
        MAX_STATE_SPEED,
        "rad/s",
    )?;
    let q = b.orientation;
    let n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    if !(q.is_finite() && libm::fabs(n - 1.0) <= UNIT_TOLERANCE) {
        return Err(state_error(
            "body.orientation",
            format!("[{}, {}, {}, {}]", q.x, q.y, q.z, q.w),
            format!("a unit quaternion (length² within {UNIT_TOLERANCE:e} of 1)"),
        ));
    }
    Ok(())
}

/// A whole state the car can continue from.
pub(crate) fn check_state(s: &VehicleSettings, st: &VehicleState) -> Result<(), StateError> {
    check_body(s, &st.body)?;
    let max_steer = s.steering.max_steer;
    number(
        "steer",
        st.steer,
        libm::fabs(st.steer) <= max_steer,
        format!("in [-{max_steer}, {max_steer}] (rad, max_steer)"),
    )?;
    number("time", st.time, true, "finite (s)")?;
    let longest = s.suspension.suspension_rest_length + SPECULATIVE;
    let most_impulse = st.body.mass * MAX_STATE_SPEED;
    for w in &st.wheels {
        number(
            "wheels.suspension_length",
            w.suspension_length,
            (0.0..=longest).contains(&w.suspension_length),
            format!("in [0, {longest}] (m)"),
        )?;
        number("wheels.spin", w.spin, true, "finite (rad)")?;
        number(
            "wheels.angular_velocity",
            w.angular_velocity,
            libm::fabs(w.angular_velocity) <= MAX_STATE_SPEED,
            format!("finite, at most {MAX_STATE_SPEED:e} in size (rad/s)"),
        )?;
        let j = w.impulse;
        for (field, v) in [
            ("wheels.impulse.normal", j.normal),
            ("wheels.impulse.longitudinal", j.longitudinal),
            ("wheels.impulse.lateral", j.lateral),
        ] {
            number(
                field,
                v,
                libm::fabs(v) <= most_impulse,
                format!("finite, at most {most_impulse:e} in size (N·s)"),
            )?;
        }
    }
    let d = &st.drivetrain;
    number(
        "drivetrain.engine_speed",
        d.engine_speed,
        (0.0..=MAX_STATE_SPEED).contains(&d.engine_speed),
        format!("in [0, {MAX_STATE_SPEED:e}] (rad/s)"),
    )?;
    let gears = s.drivetrain.gear_ratios.len() as f64;
    number(
        "drivetrain.gear",
        d.gear,
        d.gear == libm::trunc(d.gear) && (-1.0..=gears).contains(&d.gear),
        format!("a whole number in [-1, {gears}]"),
    )?;
    number(
        "drivetrain.shift_timer",
        d.shift_timer,
        d.shift_timer >= 0.0,
        "finite, ≥ 0 (s)",
    )?;
    number(
        "drivetrain.buttons",
        d.buttons,
        [0.0, 1.0, 2.0, 3.0].contains(&d.buttons),
        "0, 1, 2 or 3",
    )?;
    number(
        "drivetrain.tcs_factor",
        d.tcs_factor,
        (0.0..=1.0).contains(&d.tcs_factor),
        "in [0, 1]",
    )?;
    for &b in &st.block_bounds {
        number(
            "block_bounds",
            b,
            super::rows::is_bound_number(b),
            "-1 (lower), 0 (free) or 1 (upper)",
        )?;
    }
    Ok(())
}

/// An impulse `j_ws` (N·s) at `p_ws` (m) that the car can take: finite, and leaving the body
/// within the state bounds.
pub(crate) fn check_impulse(
    b: &RigidBody,
    j_ws: Vec3,
    p_ws: Vec3,
) -> Result<RigidBody, StateError> {
    if !j_ws.is_finite() {
        return Err(state_error("j_ws", vec(j_ws), "finite (N·s)"));
    }
    bounded("p_ws", p_ws, MAX_STATE_POSITION, "m")?;
    let mut after = *b;
    after.apply_impulse(j_ws, p_ws, &b.inv_inertia_ws());
    let fast = !(after.velocity_ws.is_finite()
        && after.velocity_ws.length() <= MAX_STATE_SPEED
        && after.angular_velocity_ws.is_finite()
        && after.angular_velocity_ws.length() <= MAX_STATE_SPEED);
    if fast {
        return Err(state_error(
            "j_ws",
            vec(j_ws),
            format!(
                "small enough that the car moves at most {MAX_STATE_SPEED:e} m/s and turns at \
                 most {MAX_STATE_SPEED:e} rad/s after it (it would move at {} m/s and turn at {} rad/s)",
                after.velocity_ws.length(),
                after.angular_velocity_ws.length()
            ),
        ));
    }
    Ok(after)
}
