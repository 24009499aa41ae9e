//! The paper's two kinematic baselines (section II), behind the same vehicle API.
//!
//! Both keep the car glued to the ground: the centre of mass rides at the static ride height
//! above the terrain under it (the first surface a ray straight down from the ride height above
//! the foot meets, so a car under a bridge stays on the road), the body is aligned with the terrain normal there, and every
//! wheel counts as touching the ground wherever ground exists. No wheel can leave the ground,
//! so neither can jolt over bumps or lift a wheel in a banked turn: the paper's first
//! criticism. Where there is no ground under the car at all it falls freely.
//!
//! - **Angular velocity** (eq. 1–2): front and rear axles `l` apart both turn about one centre
//!   at `r = l / sin δ`; the body turns at `ω = v / r = v sin δ / l` (signed with the direction
//!   of travel) and moves along its heading. `δ = 0` is handled exactly as straight driving
//!   (eq. 1's radius is infinite there: the paper's second criticism).
//! - **Front wheel**: the car is accelerated only along the direction the front wheels face:
//!   the front axle moves along the front wheels' heading, the rear axle along the body's, and
//!   the new heading joins them.
//!
//! Longitudinally both share the impulse models' drivetrain with the wheels rolling with the car
//! (`drivetrain::rolling_drive`); brake, rolling resistance and drag act toward zero speed
//! without reversing it; gravity acts along the slope.

use crate::ground::{surface_below, Ground, GroundSample};
use crate::math::{Quat, Vec3};
use crate::settings::Model;
use crate::vehicle::drivetrain::{rolling_drive, Command};
use crate::vehicle::{Vehicle, WheelTelemetry};

pub(crate) fn step<G: Ground + ?Sized>(
    vehicle: &mut Vehicle,
    ground: &G,
    cmd: &Command,
    steer: &[f64; 4],
    dt: f64,
) {
    let model = vehicle.model();
    let mounts = vehicle.mounts_vs();
    let gravity = ground.gravity();
    let (s, state, telemetry) = vehicle.parts_mut();
    let (ride_height, ride_pitch) = crate::vehicle::static_ride(s, gravity);
    let b = &mut state.body;
    let (_, up, fwd_body) = b.axes_ws();
    // The foot: the ground point under the centre of mass along the body's up axis.
    let foot = b.position_ws - up * ride_height;
    // The ground under the foot: a ray straight down from the ride height above it.
    let lift = Vec3::Y * ride_height;
    let Some(g) = below(ground, foot + lift) else {
        b.velocity_ws.y -= gravity * dt;
        b.integrate_position(dt);
        for (t, &d) in telemetry.iter_mut().zip(steer) {
            *t = WheelTelemetry {
                steer: d,
                suspension_length: s.suspension.suspension_rest_length,
                ..Default::default()
            };
        }
        return;
    };
    let n = g.normal_ws;
    let fwd = fwd_body.reject(n).try_normalize().unwrap_or(fwd_body);
    let m = s.body.mass;
    let mut speed = b.velocity_ws.dot(fwd);
    let drive = rolling_drive(s, state, cmd, speed);
    let b = &mut state.body;
    speed += (drive / m + fwd.dot(Vec3::new(0.0, -gravity, 0.0))) * dt;
    let brake =
        (cmd.brake.iter().sum::<f64>() + cmd.handbrake.iter().sum::<f64>()) / s.body.wheel_radius;
    let resist =
        (brake + s.tyre.rolling_resistance * m * gravity * n.y + s.body.drag * speed * speed) / m
            * dt;
    speed = if speed.abs() <= resist {
        0.0
    } else {
        speed - resist * speed.signum()
    };

    let delta = state.steer;
    let l = s.wheelbase();
    let step = speed * dt;
    let (new_fwd, foot_move) = match model {
        Model::FrontWheel if delta != 0.0 => {
            let front_dir = Quat::from_axis_angle(n, delta).rotate(fwd);
            let front = fwd * s.body.cg_to_front + front_dir * step;
            let rear = -fwd * s.body.cg_to_rear + fwd * step;
            let new_fwd = (front - rear).reject(n).try_normalize().unwrap_or(fwd);
            (new_fwd, rear + new_fwd * s.body.cg_to_rear)
        }
        _ => {
            // eq. 1–2; δ = 0 exactly is straight driving.
            let omega = if delta == 0.0 {
                0.0
            } else {
                speed * libm::sin(delta) / l
            };
            let new_fwd = Quat::from_axis_angle(n, omega * dt).rotate(fwd);
            (new_fwd, fwd * step)
        }
    };
    let yaw_rate = libm::atan2(fwd.cross(new_fwd).dot(n), fwd.dot(new_fwd)) / dt;
    let target = foot + foot_move;
    let g2 = below(ground, target + lift).unwrap_or(g);
    let n2 = g2.normal_ws;
    let f2 = new_fwd.reject(n2).try_normalize().unwrap_or(new_fwd);
    let left = n2.cross(f2);
    b.orientation =
        Quat::from_basis(left, n2, f2).mul_quat(Quat::from_axis_angle(Vec3::X, ride_pitch));
    let (_, up2, _) = b.axes_ws();
    b.position_ws = Vec3::new(target.x, g2.height, target.z) + up2 * ride_height;
    b.velocity_ws = f2 * speed;
    b.angular_velocity_ws = n2 * yaw_rate;

    // Telemetry: every wheel with ground under it touches it, carrying its static share.
    let (_, up3, _) = b.axes_ws();
    let weight = m * gravity * n2.y;
    let driven = crate::vehicle::drivetrain::driven(s.drivetrain.drive);
    let n_driven = driven.iter().filter(|d| **d).count() as f64;
    for i in 0..4 {
        let share = if i < 2 {
            s.body.cg_to_rear
        } else {
            s.body.cg_to_front
        } / (2.0 * l);
        let mount = b.point_ws(mounts[i]);
        let length = s.suspension.suspension_rest_length
            - if s.suspension.contact == crate::settings::Contact::Suspension {
                weight * share / s.suspension.suspension_stiffness
            } else {
                0.0
            };
        let center = mount - up3 * length;
        let here = below(ground, mount);
        let w = &mut state.wheels[i];
        w.suspension_length = length;
        w.angular_velocity = speed / s.body.wheel_radius;
        w.spin = crate::math::wrap_turn(w.spin + w.angular_velocity * dt);
        w.impulse = Default::default();
        telemetry[i] = WheelTelemetry {
            in_contact: here.is_some(),
            center_ws: center,
            contact_point_ws: center - up3 * s.body.wheel_radius,
            normal_ws: here.map_or(Vec3::ZERO, |h| h.normal_ws),
            normal_impulse: if here.is_some() {
                weight * share * dt
            } else {
                0.0
            },
            load: if here.is_some() { weight * share } else { 0.0 },
            lateral_impulse: 0.0,
            longitudinal_impulse: 0.0,
            slip_angle: 0.0,
            grip_use: 0.0,
            sliding: false,
            steer: steer[i],
            suspension_length: length,
            surface: here.map(|h| h.surface.kind),
            angular_velocity: w.angular_velocity,
            slip_ratio: 0.0,
            drive_torque: if driven[i] {
                drive * s.body.wheel_radius / n_driven
            } else {
                0.0
            },
            brake_torque: if speed != 0.0 {
                cmd.brake[i] + cmd.handbrake[i]
            } else {
                0.0
            },
        };
    }
}

/// The surface a ray straight down from `p` meets, seen from above (normal upward).
fn below<G: Ground + ?Sized>(ground: &G, p: Vec3) -> Option<GroundSample> {
    let h = surface_below(ground, p.x, p.y, p.z)?;
    Some(GroundSample {
        height: h.point_ws.y,
        normal_ws: if h.normal_ws.y < 0.0 {
            -h.normal_ws
        } else {
            h.normal_ws
        },
        surface: h.surface,
    })
}
