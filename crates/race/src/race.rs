//! The race: cars on the circuit, advanced at a fixed step; collisions, laps, standings, resets.
//!
//! [`Race::tick`] is the whole simulation step, in order: remember the poses (for interpolated
//! drawing) → choose each car's controls (player, computer, or held on the grid) → the physics
//! step ([`World::step`]: each car's wheels on the track's ground, then Rapier's step with
//! every chassis, barrier and prop, which finds and resolves the contacts and moves the bodies)
//! → lap progress, timing, finishing → resets of cars that are upside down, stuck out of
//! bounds or fell off the world. Nothing here reads a clock or the window, so a race is a pure
//! function of its inputs: the same inputs give the same bits, natively and on wasm.

use crate::driver::{forward_speed, Ai, PROFILE_A_BRAKE, PROFILE_A_LAT};
use crate::ghost::{Ghost, GhostStep, Motion, Recording};
use crate::track::{Projection, Track, P2};
use crate::world::{CarContacts, World};
use std::sync::Arc;
use wallwheel::{hash_bytes, Controls, Model, Quat, Vec3, Vehicle, VehicleSettings, HASH_SEED};

/// The fixed physics step (s): 120 Hz.
pub const DT: f64 = 1.0 / 120.0;
/// Laps in a race.
pub const LAPS: u32 = 3;
/// Time on the grid before the start (s).
pub const COUNTDOWN: f64 = 3.0;
/// Top speed the computer drivers plan for (m/s).
const PROFILE_V_MAX: f64 = 55.0;

/// A body pose, for drawing between two physics steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub position_ws: Vec3,
    pub orientation: Quat,
}

impl Pose {
    pub fn of(car: &Vehicle) -> Pose {
        Pose {
            position_ws: car.body().position_ws,
            orientation: car.body().orientation,
        }
    }

    /// Blend toward `to` by `t` in [0, 1]: linear position, normalised-linear rotation.
    pub fn lerp(&self, to: &Pose, t: f64) -> Pose {
        let (a, mut b) = (self.orientation, to.orientation);
        if a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w < 0.0 {
            b = Quat {
                x: -b.x,
                y: -b.y,
                z: -b.z,
                w: -b.w,
            };
        }
        let q = Quat {
            x: a.x + (b.x - a.x) * t,
            y: a.y + (b.y - a.y) * t,
            z: a.z + (b.z - a.z) * t,
            w: a.w + (b.w - a.w) * t,
        };
        Pose {
            position_ws: self.position_ws.lerp(to.position_ws, t),
            orientation: q.normalize(),
        }
    }
}

/// Who drives a car.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pilot {
    Player,
    Computer,
}

/// One car in the race.
#[derive(Clone, Debug)]
pub struct Car {
    pub name: &'static str,
    /// Body colour (sRGB).
    pub color: [u8; 3],
    pub pilot: Pilot,
    pub vehicle: Vehicle,
    /// The computer driver (also drives the player's car on autopilot and after the finish).
    pub ai: Ai,
    /// Distance driven along the track since the start line (m), negative on the grid.
    pub progress: f64,
    pub projection: Projection,
    /// Race time at which the current lap began (s).
    pub lap_start: f64,
    pub last_lap: Option<f64>,
    pub best_lap: Option<f64>,
    /// Race time at the finish (s).
    pub finished: Option<f64>,
    /// Pose before the last step.
    pub prev_pose: Pose,
    /// The controls of the last step.
    pub controls: Controls,
    /// Steps that ended touching a barrier, so far.
    pub hits: u32,
    /// Times put back on the track.
    pub resets: u32,
    upside_down: f64,
    /// Laps already counted (timed), so a lap is never counted twice.
    laps_counted: u32,
    /// Progress (m) and race time (s) at the last watchdog check of a computer-driven car.
    watchdog: (f64, f64),
}

/// A computer-driven car that gains less than this (m) in [`WATCHDOG_TIME`] is reset.
const WATCHDOG_DISTANCE: f64 = 10.0;
/// See [`WATCHDOG_DISTANCE`] (s).
const WATCHDOG_TIME: f64 = 8.0;

impl Car {
    /// Laps completed (0 until the first full lap).
    pub fn laps_done(&self, track: &Track) -> u32 {
        if self.progress <= 0.0 {
            0
        } else {
            libm::floor(self.progress / track.length) as u32
        }
    }
}

/// Counters for tests and the end-to-end report.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Car-steps that ended touching a barrier.
    pub barrier_contacts: u64,
    /// Car pairs touching, summed over the steps.
    pub car_contacts: u64,
    /// Car–prop pairs touching, summed over the steps.
    pub prop_contacts: u64,
    /// Largest penetration of any car into a barrier seen after a step (m).
    pub max_barrier_depth: f64,
}

/// A race.
#[derive(Clone, Debug)]
pub struct Race {
    /// The circuit, shared: cloning a race, or starting many on one track (the Python
    /// package's vector environment), does not copy its terrain.
    pub track: Arc<Track>,
    /// Car 0 is the player's.
    pub cars: Vec<Car>,
    /// Time since the countdown began (s).
    pub time: f64,
    pub ticks: u64,
    pub laps: u32,
    /// The computer drives the player's car too (demo and tests).
    pub autopilot: bool,
    pub stats: Stats,
    /// The player's current lap, being recorded for the ghost.
    pub recording: Option<Recording>,
    /// The player's best flying lap, replayed while the player drives.
    pub ghost: Option<Ghost>,
    /// Record the player's laps for the ghost (on by default; off where no one watches it, as
    /// in training, so a long run holds no recording).
    pub record_ghost: bool,
    /// The Rapier world: every car's chassis, the barriers, the props.
    pub world: World,
    profile: Vec<f64>,
    /// Reused every step: car positions, the other cars' positions, each car's contacts and
    /// whether it refused Rapier's pose.
    scratch_positions: Vec<P2>,
    scratch_others: Vec<P2>,
    scratch_contacts: Vec<CarContacts>,
    scratch_refused: Vec<bool>,
}

const NAMES: [&str; 6] = ["You", "Kang", "Monster", "Pacejka", "Catto", "Bragiel"];
const COLORS: [[u8; 3]; 6] = [
    [230, 40, 40],
    [40, 110, 230],
    [250, 200, 30],
    [40, 180, 80],
    [200, 80, 220],
    [240, 130, 30],
];

/// Why a race could not be set up.
#[derive(Clone, Debug, PartialEq)]
pub struct RaceError(pub String);

impl core::fmt::Display for RaceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for RaceError {}

/// How fast the computer drivers go: a scale on their planned speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Difficulty {
    /// Beatable by a newcomer on the keyboard.
    Easy,
    #[default]
    Medium,
    /// The computer drivers at their full pace.
    Hard,
}

impl Difficulty {
    pub const ALL: [Difficulty; 3] = [Difficulty::Easy, Difficulty::Medium, Difficulty::Hard];

    pub fn name(self) -> &'static str {
        match self {
            Difficulty::Easy => "easy",
            Difficulty::Medium => "medium",
            Difficulty::Hard => "hard",
        }
    }

    pub fn from_name(s: &str) -> Option<Difficulty> {
        Difficulty::ALL.into_iter().find(|d| d.name() == s)
    }

    /// Scale on every computer driver's pace (dimensionless).
    pub fn pace(self) -> f64 {
        match self {
            Difficulty::Easy => 0.62,
            Difficulty::Medium => 0.8,
            Difficulty::Hard => 1.0,
        }
    }
}

/// Everything that makes one race: where, with which car, against how many and how fast.
#[derive(Clone, Debug)]
pub struct RaceSetup {
    /// The circuit, shared with the race (and any other race on it).
    pub track: Arc<Track>,
    /// Computer opponents, 0–5.
    pub opponents: usize,
    /// The player's car; the opponents drive the same (one class).
    pub car: VehicleSettings,
    /// The player's wheel model (the opponents use the default).
    pub model: Model,
    pub difficulty: Difficulty,
    /// Laps to race, 1–[`MAX_LAPS`].
    pub laps: u32,
}

/// Most laps a race may have.
pub const MAX_LAPS: u32 = 50;

impl RaceSetup {
    /// The circuit, the `sport` car, medium difficulty, [`LAPS`] laps.
    pub fn new(opponents: usize, model: Model) -> RaceSetup {
        RaceSetup {
            track: Arc::new(Track::circuit()),
            opponents,
            car: VehicleSettings::sport(),
            model,
            difficulty: Difficulty::default(),
            laps: LAPS,
        }
    }
}

impl Race {
    /// The player plus `opponents` computer cars (0–5) on the circuit, all with the `sport`
    /// preset; the player's car uses `model`.
    pub fn new(opponents: usize, model: Model) -> Result<Race, RaceError> {
        Race::setup(RaceSetup::new(opponents, model))
    }

    /// The same on another (or a shared) track.
    pub fn on_track(
        track: impl Into<Arc<Track>>,
        opponents: usize,
        model: Model,
    ) -> Result<Race, RaceError> {
        Race::setup(RaceSetup {
            track: track.into(),
            ..RaceSetup::new(opponents, model)
        })
    }

    /// A race from its setup; a bad setup (too many opponents, no laps, invalid car settings)
    /// is a named error.
    pub fn setup(setup: RaceSetup) -> Result<Race, RaceError> {
        let RaceSetup {
            track,
            opponents,
            car,
            model,
            difficulty,
            laps,
        } = setup;
        if opponents > 5 {
            return Err(RaceError(format!(
                "{opponents} opponents: at most 5 fit on the grid"
            )));
        }
        if !(1..=MAX_LAPS).contains(&laps) {
            return Err(RaceError(format!("{laps} laps: must be 1 to {MAX_LAPS}")));
        }
        let profile = track.speed_profile(PROFILE_A_LAT, PROFILE_A_BRAKE, PROFILE_V_MAX);
        let mut cars = Vec::new();
        for k in 0..=opponents {
            let mut v = Vehicle::new(car.clone(), if k == 0 { model } else { Model::Default })
                .map_err(|e| RaceError(e.to_string()))?;
            // The player starts at the back of the grid.
            let slot = if k == 0 { opponents } else { k - 1 };
            let (x, z, h) = track.grid_slot(slot);
            let projection = track.project(P2::new(x, z), None);
            v.place(
                &track.ground,
                track.placement(P2::new(x, z), projection.s).facing(h),
            )
            .map_err(|e| RaceError(e.to_string()))?;
            let offsets = [0.0, -1.5, 1.5, 0.8, -0.8, 0.0];
            let paces = [0.97, 0.96, 0.93, 0.95, 0.91, 0.94];
            cars.push(Car {
                name: NAMES[k],
                color: COLORS[k],
                pilot: if k == 0 {
                    Pilot::Player
                } else {
                    Pilot::Computer
                },
                prev_pose: Pose::of(&v),
                vehicle: v,
                // The autopilot drives the player's car at its own pace, whatever the level.
                ai: Ai::new(
                    offsets[k],
                    paces[k] * if k == 0 { 1.0 } else { difficulty.pace() },
                ),
                progress: track.delta_s(0.0, projection.s),
                projection,
                lap_start: 0.0,
                last_lap: None,
                best_lap: None,
                finished: None,
                controls: Controls::default(),
                hits: 0,
                resets: 0,
                upside_down: 0.0,
                laps_counted: 0,
                watchdog: (0.0, 0.0),
            });
        }
        let world = World::new(
            &track,
            &cars.iter().map(|c| &c.vehicle).collect::<Vec<_>>(),
            DT,
        );
        Ok(Race {
            world,
            track,
            cars,
            time: 0.0,
            ticks: 0,
            laps,
            autopilot: false,
            stats: Stats::default(),
            recording: None,
            ghost: None,
            record_ghost: true,
            profile,
            scratch_positions: Vec::new(),
            scratch_others: Vec::new(),
            scratch_contacts: Vec::new(),
            scratch_refused: Vec::new(),
        })
    }

    /// Race time (s): 0 until the countdown ends.
    pub fn race_time(&self) -> f64 {
        (self.time - COUNTDOWN).max(0.0)
    }

    /// Seconds left on the grid, or `None` once racing.
    pub fn countdown(&self) -> Option<f64> {
        (self.time < COUNTDOWN).then_some(COUNTDOWN - self.time)
    }

    /// The computer drivers' speed profile (m/s per centre-line sample).
    pub fn profile(&self) -> &[f64] {
        &self.profile
    }

    /// Advance one fixed step [`DT`] with the player's controls.
    pub fn tick(&mut self, player: Controls) {
        for car in &mut self.cars {
            car.prev_pose = Pose::of(&car.vehicle);
        }
        self.choose_controls(player);
        let recording =
            self.record_ghost && self.time >= COUNTDOWN && self.cars[0].finished.is_none();
        if recording && self.recording.is_none() {
            self.recording = Some(Recording::start(&self.cars[0].vehicle));
        }
        if let Some(g) = &mut self.ghost {
            g.advance(&self.track.ground, DT);
        }
        self.physics();
        if recording {
            if let Some(r) = &mut self.recording {
                r.steps.push(GhostStep {
                    controls: self.cars[0].controls,
                    motion: Motion::of(&self.cars[0].vehicle),
                });
            }
        }
        self.time += DT;
        self.ticks += 1;
        self.laps_and_resets();
    }

    fn choose_controls(&mut self, player: Controls) {
        let racing = self.time >= COUNTDOWN;
        let positions = &mut self.scratch_positions;
        positions.clear();
        positions.extend(self.cars.iter().map(|c| {
            P2::new(
                c.vehicle.body().position_ws.x,
                c.vehicle.body().position_ws.z,
            )
        }));
        let others = &mut self.scratch_others;
        for (i, car) in self.cars.iter_mut().enumerate() {
            car.controls = if !racing {
                Controls {
                    brake: 1.0,
                    ..Default::default()
                }
            } else if car.pilot == Pilot::Player && !self.autopilot && car.finished.is_none() {
                player
            } else {
                others.clear();
                others.extend(
                    positions
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| *j != i)
                        .map(|(_, p)| *p),
                );
                let mut c = car.ai.drive(
                    &car.vehicle,
                    &self.track,
                    &self.profile,
                    car.projection.index,
                    others,
                    DT,
                );
                if car.finished.is_some() {
                    // Cool-down lap.
                    c.throttle = c.throttle.min(0.3);
                }
                c
            };
        }
    }

    /// The physics step: the wheels, Rapier's contacts and integration ([`World::step`]);
    /// then the contact counts. A world that no longer matches the cars (cars added to or
    /// removed from [`Race::cars`] directly) is built again first, its props back at rest.
    fn physics(&mut self) {
        let n = self.cars.len();
        if self.world.cars() != n {
            self.world = World::new(
                &self.track,
                &self.cars.iter().map(|c| &c.vehicle).collect::<Vec<_>>(),
                DT,
            );
        }
        self.scratch_contacts.resize(n, CarContacts::default());
        self.scratch_refused.resize(n, false);
        self.world.step(
            &self.track.ground,
            &mut self.cars,
            &mut self.scratch_contacts,
            &mut self.scratch_refused,
        );
        for (car, c) in self.cars.iter_mut().zip(&self.scratch_contacts) {
            if c.barrier {
                car.hits += 1;
                self.stats.barrier_contacts += 1;
            }
            self.stats.car_contacts += c.cars as u64;
            self.stats.prop_contacts += c.props as u64;
            self.stats.max_barrier_depth = self.stats.max_barrier_depth.max(c.barrier_depth);
        }
    }

    /// Remove car `i` from the race (and its chassis from the world); nothing for an unknown
    /// index.
    pub fn remove_car(&mut self, i: usize) {
        if i < self.cars.len() {
            self.cars.remove(i);
            self.world.remove_car(i);
        }
    }

    /// Props knocked over or pushed aside so far: tilted more than 30° or moved more than
    /// 0.3 m from where the track put them.
    pub fn props_knocked(&self) -> usize {
        (0..self.track.props.len())
            .filter(|&i| {
                let Some((p, q)) = self.world.prop_pose(i) else {
                    return false;
                };
                let up = q.rotate(Vec3::Y);
                let d = p - self.track.props[i].position_ws;
                up.y < libm::cos(30f64.to_radians()) || d.length() > 0.3
            })
            .count()
    }

    fn laps_and_resets(&mut self) {
        let t_race = self.race_time();
        let total = self.laps as f64 * self.track.length;
        for i in 0..self.cars.len() {
            let track = &self.track;
            let car = &mut self.cars[i];
            let b = car.vehicle.body();
            let p = P2::new(b.position_ws.x, b.position_ws.z);
            let finite = b.position_ws.is_finite() && b.velocity_ws.is_finite();
            if finite {
                let mut pr = track.project(p, Some(car.projection.index));
                if pr.lateral.abs() > 2.0 * track.barrier_offset + 30.0 {
                    // Far from where the car was: it was moved; search the whole track (at
                    // the car's level on a layered track).
                    pr = track.project_at_height(p, b.position_ws.y);
                }
                car.progress += track.delta_s(car.projection.s, pr.s);
                car.projection = pr;
            }
            // A lap counts once: backing over the line and crossing it again gains nothing.
            let after = car.laps_done(track);
            if after > car.laps_counted && car.finished.is_none() && t_race > 0.0 {
                car.laps_counted = after;
                let lap = t_race - car.lap_start;
                car.last_lap = Some(lap);
                car.best_lap = Some(car.best_lap.map_or(lap, |b: f64| b.min(lap)));
                car.lap_start = t_race;
                if car.progress >= total {
                    car.finished = Some(t_race);
                }
                if i == 0 {
                    self.player_lap_done(lap, after);
                }
            }
            let track = &self.track;
            let car = &mut self.cars[i];
            let b = car.vehicle.body();
            // Reset checks.
            let up_y = if finite { b.axes_ws().1.y } else { -1.0 };
            car.upside_down = if up_y < 0.3 {
                car.upside_down + DT
            } else {
                0.0
            };
            // Fallen through the ground, or off it. On a layered track: no surface within 2 m
            // above the car or anywhere below it.
            let below = finite
                && match track.ground.height_under(
                    b.position_ws.x,
                    b.position_ws.y,
                    b.position_ws.z,
                ) {
                    Some(h) => b.position_ws.y < h - 2.0,
                    None => true,
                };
            let lat = car.projection.lateral;
            let road = track.sample(car.projection.index);
            let escaped = lat > road.barrier[0] + 3.0 || -lat > road.barrier[1] + 3.0;
            let computer = car.pilot == Pilot::Computer || self.autopilot || car.finished.is_some();
            let mut stalled = false;
            if t_race - car.watchdog.1 >= WATCHDOG_TIME {
                stalled = computer && car.progress - car.watchdog.0 < WATCHDOG_DISTANCE;
                car.watchdog = (car.progress, t_race);
            }
            let refused = self.scratch_refused.get(i).copied().unwrap_or(false);
            if !finite || refused || car.upside_down > 1.5 || below || escaped || stalled {
                self.reset_car(i);
            }
        }
    }

    /// The player finished lap number `lap_number` in `lap` s: keep it as the ghost if it was
    /// a clean flying lap (not the standing start) faster than the ghost; start the next
    /// recording and send the ghost round again.
    fn player_lap_done(&mut self, lap: f64, lap_number: u32) {
        let car = &self.cars[0];
        if let Some(mut rec) = self.recording.take() {
            rec.end = Some(car.vehicle.snapshot());
            rec.lap_time = lap;
            let faster = self
                .ghost
                .as_ref()
                .is_none_or(|g| lap < g.recording.lap_time);
            if rec.clean && lap_number >= 2 && faster {
                self.ghost = Ghost::new(rec);
            }
        }
        if car.finished.is_none() && self.record_ghost {
            self.recording = Some(Recording::start(&car.vehicle));
        }
        if let Some(g) = &mut self.ghost {
            g.restart();
        }
    }

    /// Friction coefficient of every surface of `kind` on the circuit (dimensionless, clamped
    /// to [0.05, 2]); the lap in progress no longer counts for the ghost.
    pub fn set_surface_friction(&mut self, kind: wallwheel::SurfaceKind, friction: f64) {
        let f = if friction.is_finite() {
            friction.clamp(0.05, 2.0)
        } else {
            return;
        };
        // Copies the track first if another race shares it.
        Arc::make_mut(&mut self.track).ground.set_friction(kind, f);
        self.taint_recording();
    }

    /// Friction coefficient of the first surface of `kind` (None if the circuit has none).
    pub fn surface_friction(&self, kind: wallwheel::SurfaceKind) -> Option<f64> {
        self.track
            .ground
            .surfaces()
            .into_iter()
            .find(|s| s.kind == kind)
            .map(|s| s.friction)
    }

    /// Switch the player's wheel model (the lap in progress no longer counts for the ghost).
    pub fn set_player_model(&mut self, model: Model) {
        self.cars[0].vehicle.set_model(model);
        self.taint_recording();
    }

    fn taint_recording(&mut self) {
        if let Some(r) = &mut self.recording {
            r.clean = false;
        }
    }

    /// Put car `i` back on the centre line where it is (or a little behind, clear of other
    /// cars), at rest and facing the racing direction. Does nothing for an unknown index.
    pub fn reset_car(&mut self, i: usize) {
        if i >= self.cars.len() {
            return;
        }
        let mut s = self.cars[i].projection.s;
        for _ in 0..8 {
            let (p, _) = self.track.point_at(s);
            let clear = self.cars.iter().enumerate().all(|(j, c)| {
                let q = c.vehicle.body().position_ws;
                j == i || P2::new(q.x, q.z).minus(p).length() > 7.0
            });
            if clear {
                break;
            }
            s -= 8.0;
        }
        let (p, t) = self.track.point_at(s);
        let heading = libm::atan2(t.x, t.z);
        if i == 0 {
            self.taint_recording();
        }
        let pr = self.project_placed(p, s);
        let car = &mut self.cars[i];
        if car
            .vehicle
            .place(
                &self.track.ground,
                self.track.placement(p, s).facing(heading),
            )
            .is_ok()
        {
            car.progress += self.track.delta_s(car.projection.s, pr.s);
            car.projection = pr;
            car.prev_pose = Pose::of(&car.vehicle);
            car.upside_down = 0.0;
            car.resets += 1;
        }
    }

    /// Put car `i` at distance `s` (m, any value: wrapped) along the track, `lateral` m left of
    /// the centre line (+ left), facing the racing direction turned by `heading_offset` rad
    /// (+ left), moving forward at `speed` m/s. Its progress moves by the distance along the
    /// track, as for [`Race::reset_car`]; the lap in progress no longer counts for the ghost
    /// when it is the player's car. An unknown car, a non-finite number or a spot without ground
    /// is an error, and nothing changes.
    pub fn place_car(
        &mut self,
        i: usize,
        s: f64,
        lateral: f64,
        heading_offset: f64,
        speed: f64,
    ) -> Result<(), RaceError> {
        if i >= self.cars.len() {
            return Err(RaceError(format!(
                "car {i}: the race has {} cars",
                self.cars.len()
            )));
        }
        for (name, v) in [
            ("s", s),
            ("lateral", lateral),
            ("heading_offset", heading_offset),
            ("speed", speed),
        ] {
            if !v.is_finite() {
                return Err(RaceError(format!("`{name}` = {v}: must be finite")));
            }
        }
        let (c, t) = self.track.point_at(s);
        let p = c.plus(t.left().scale(lateral));
        let heading = libm::atan2(t.x, t.z) + heading_offset;
        let t_race = self.race_time();
        let pr = self.project_placed(p, s);
        let car = &mut self.cars[i];
        car.vehicle
            .place(
                &self.track.ground,
                self.track.placement(p, s).facing(heading).moving(speed),
            )
            .map_err(|e| RaceError(e.to_string()))?;
        car.progress += self.track.delta_s(car.projection.s, pr.s);
        car.projection = pr;
        car.prev_pose = Pose::of(&car.vehicle);
        car.upside_down = 0.0;
        car.watchdog = (car.progress, t_race);
        if i == 0 {
            self.taint_recording();
        }
        Ok(())
    }

    /// The projection of a car just put at `p`, `s` m along the track: on a layered track
    /// searched around `s` (at the crossing, the branch it was put on), else anywhere.
    fn project_placed(&self, p: P2, s: f64) -> crate::track::Projection {
        if self.track.layered() {
            self.track.project(p, Some(self.track.index_at(s)))
        } else {
            self.track.project(p, None)
        }
    }

    /// Car indices in race order: finishers by finishing time, then by distance driven.
    pub fn standings(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.cars.len()).collect();
        order.sort_by(|&a, &b| {
            let (ca, cb) = (&self.cars[a], &self.cars[b]);
            match (ca.finished, cb.finished) {
                (Some(x), Some(y)) => x.total_cmp(&y),
                (Some(_), None) => core::cmp::Ordering::Less,
                (None, Some(_)) => core::cmp::Ordering::Greater,
                (None, None) => cb.progress.total_cmp(&ca.progress),
            }
        });
        order
    }

    /// 1-based race position of car `i`.
    pub fn position_of(&self, i: usize) -> usize {
        self.standings().iter().position(|&k| k == i).unwrap_or(i) + 1
    }

    /// Has the player finished?
    pub fn player_finished(&self) -> bool {
        self.cars[0].finished.is_some()
    }

    /// Forward speed of the player's car (m/s).
    pub fn player_speed(&self) -> f64 {
        forward_speed(&self.cars[0].vehicle)
    }

    /// FNV-1a hash over every car's full dynamic state and every prop's pose and velocities
    /// (bit-exact determinism checks).
    pub fn hash(&self) -> u64 {
        let mut h = HASH_SEED;
        for c in &self.cars {
            c.vehicle.state().hash_into(&mut h);
        }
        self.world
            .visit_props(|v| hash_bytes(&mut h, &v.to_bits().to_le_bytes()));
        h
    }

    /// Change the player's car settings with `edit`; refused (returns the error, keeps the old
    /// settings) when the result is invalid.
    pub fn tune_player(
        &mut self,
        edit: impl FnOnce(&mut VehicleSettings),
    ) -> Result<(), wallwheel::SettingsError> {
        let mut s = self.cars[0].vehicle.settings().clone();
        edit(&mut s);
        let body_changed = s.body != self.cars[0].vehicle.settings().body;
        self.cars[0].vehicle.set_settings(s)?;
        if body_changed {
            // Rapier's body and collider follow the car's new mass, inertia and box.
            self.world.retune_car(0, &self.cars[0].vehicle);
        }
        self.taint_recording();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wallwheel::Placement;

    fn run(race: &mut Race, seconds: f64) {
        let n = (seconds / DT) as usize;
        for _ in 0..n {
            race.tick(Controls::default());
        }
    }

    /// Tuning the player's body mid-race (half as heavy again, a longer chassis box) carries
    /// over to Rapier, which resolves the car's contacts with the walls and the other cars: its
    /// body gets the new mass and its collider the new box. A tune that leaves the body alone
    /// (the game's grip slider) leaves Rapier's body as it was.
    #[test]
    fn tuning_the_body_retunes_its_rapier_chassis() {
        let mut race = Race::new(1, Model::Default).unwrap();
        run(&mut race, 0.5);
        let (mass, half) = race.world.chassis_of(0).unwrap();
        let s = race.cars[0].vehicle.settings().body.clone();
        assert!(
            (mass - s.mass).abs() < 1e-9 * s.mass,
            "{mass} vs {}",
            s.mass
        );
        race.tune_player(|t| t.tyre.tyre_grip *= 0.9).unwrap();
        assert_eq!(race.world.chassis_of(0).unwrap(), (mass, half));
        race.tune_player(|t| {
            t.body.mass *= 1.5;
            t.body.chassis_size[2] += 0.4;
        })
        .unwrap();
        let (mass2, half2) = race.world.chassis_of(0).unwrap();
        assert!((mass2 - 1.5 * s.mass).abs() < 1e-9 * s.mass, "{mass2}");
        assert!(
            (half2[2] - (half[2] + 0.2)).abs() < 1e-12,
            "{half2:?} after {half:?}"
        );
        assert_eq!(
            race.world.chassis_of(1).unwrap().0,
            mass,
            "the other car is untouched"
        );
        // It races on: the car keeps its place and Rapier moves the heavier body.
        run(&mut race, 1.0);
        assert!(race.cars[0].vehicle.body().position_ws.is_finite());
    }

    /// Cars wait on the grid during the countdown, then the computer drivers set off.
    #[test]
    fn cars_wait_for_the_start_then_race() {
        let mut race = Race::new(3, Model::Default).unwrap();
        race.autopilot = true;
        let start: Vec<f64> = race.cars.iter().map(|c| c.progress).collect();
        run(&mut race, COUNTDOWN - 0.5);
        for c in &race.cars {
            assert!(
                c.vehicle.body().velocity_ws.length() < 0.3,
                "{} moved",
                c.name
            );
        }
        run(&mut race, 6.0);
        for (c, s0) in race.cars.iter().zip(start) {
            let gained = c.progress - s0;
            assert!(gained > 30.0, "{} only drove {gained:.1} m", c.name);
        }
    }

    /// A computer driver laps the whole circuit: it never needs a reset, never leaves the
    /// track's barriers, and its lap counts and timing come out right.
    #[test]
    fn computer_driver_completes_a_lap() {
        let mut race = Race::new(0, Model::Default).unwrap();
        race.autopilot = true;
        let mut t = 0.0;
        let crest = crate::track::SECTIONS[0];
        let (mut airborne, mut landed) = (false, false);
        while race.cars[0].laps_done(&race.track) < 1 && t < 150.0 {
            race.tick(Controls::default());
            t += DT;
            let c = &race.cars[0];
            let s = c.projection.s;
            let contacts = c
                .vehicle
                .telemetry()
                .iter()
                .filter(|w| w.in_contact)
                .count();
            if c.progress > 0.0 && s > crest.s0 && s < crest.s1 + 20.0 {
                airborne |= contacts < 2;
                landed |= airborne && contacts == 4;
            }
        }
        // Paper, Fig. 5: over the start crest the wheels leave the ground and touch it again.
        assert!(airborne && landed, "airborne {airborne}, landed {landed}");
        let car = &race.cars[0];
        assert_eq!(
            car.laps_done(&race.track),
            1,
            "stuck at {:.0} m",
            car.progress
        );
        assert_eq!(car.resets, 0);
        let lap = car.last_lap.unwrap();
        // ~1.2 km at a racing pace.
        assert!(lap > 25.0 && lap < 90.0, "lap {lap:.1} s");
        assert_eq!(car.best_lap, car.last_lap);
    }

    /// Full throttle straight into the barrier: the car stops at it, never passes through,
    /// whatever the wheel model.
    #[test]
    fn barrier_stops_a_car_driven_straight_at_it() {
        for m in Model::ALL {
            barrier_stops(m);
        }
    }

    /// At 70 m/s (the sport car's top speed is under 70), square on and at 30°, a car hits the
    /// barrier's Rapier boxes and does not pass through them (no continuous collision
    /// detection: a step moves the car 0.58 m, the wall is 1 m thick and the car 1.9 m wide).
    #[test]
    fn no_tunnelling_at_top_speed() {
        for angle in [core::f64::consts::FRAC_PI_2, 0.52] {
            let (mut race, t0) = on_the_straight(angle, 70.0);
            let mut max_lat = f64::MIN;
            for _ in 0..(1.0 / DT) as usize {
                race.tick(Controls::default());
                max_lat = max_lat.max(race.cars[0].projection.lateral);
            }
            let v = race.cars[0].vehicle.body().velocity_ws;
            let left = t0.tangent.left();
            let toward = v.x * left.x + v.z * left.z;
            eprintln!(
                "70 m/s at {angle:.2} rad: furthest {max_lat:.2} m (barrier {} m), depth {:.3} m, \
                 now {toward:.1} m/s toward it",
                t0.barrier[0], race.stats.max_barrier_depth
            );
            assert!(race.stats.barrier_contacts > 0, "never reached the barrier");
            assert!(
                max_lat < t0.barrier[0] + 0.2,
                "through the barrier at {max_lat:.2} m"
            );
            assert!(toward < 1.0, "still driving into it at {toward:.1} m/s");
        }
    }

    /// Where nothing is near (no barrier, prop or other car within reach of the step), the
    /// world's step is the car's own: a car driven down the straight at full throttle for 2 s
    /// ends each tick bit for bit where the library's `Vehicle::step` on the same ground puts
    /// a copy of it, with no contact. Rapier steps only when something is near (the barrier
    /// tests above and below).
    #[test]
    fn free_of_everything_the_race_car_is_the_librarys_car() {
        let (mut race, _) = on_the_straight(0.0, 20.0);
        let mut alone = race.cars[0].vehicle.clone();
        let full = Controls {
            throttle: 1.0,
            ..Default::default()
        };
        for tick in 0..(2.0 / DT) as usize {
            race.tick(full);
            alone.step(&race.track.ground, &full, DT).unwrap();
            assert_eq!(race.cars[0].vehicle.state(), alone.state(), "tick {tick}");
        }
        assert_eq!(race.stats.barrier_contacts, 0);
        assert!(alone.body().velocity_ws.length() > 25.0, "it drove");
    }

    fn barrier_stops(model: Model) {
        let mut race = Race::new(0, model).unwrap();
        let t0 = race.track.samples[0];
        // Aim 90° left of the track direction from the centre line at the start.
        let h = libm::atan2(t0.tangent.x, t0.tangent.z) + core::f64::consts::FRAC_PI_2;
        race.time = COUNTDOWN;
        race.cars[0]
            .vehicle
            .place(
                &race.track.ground,
                Placement::at(t0.pos.x, t0.pos.z).facing(h).moving(20.0),
            )
            .unwrap();
        let full = Controls {
            throttle: 1.0,
            ..Default::default()
        };
        for _ in 0..(4.0 / DT) as usize {
            race.tick(full);
            let lat = race.cars[0].projection.lateral;
            assert!(
                lat < race.track.barrier_offset + 0.2,
                "through at {lat:.2} m"
            );
        }
        assert!(race.stats.barrier_contacts > 0);
        assert!(race.stats.max_barrier_depth < 0.3, "{:?}", race.stats);
        assert_eq!(race.cars[0].resets, 0);
    }

    /// A race after its countdown with its one car on the centre line at the start of the
    /// circuit's straightest stretch, turned `angle` rad left of the track's direction and
    /// moving at `speed` m/s; and the track's sample there.
    fn on_the_straight(angle: f64, speed: f64) -> (Race, crate::track::TrackSample) {
        let mut race = Race::new(0, Model::Default).unwrap();
        let k = straight(&race.track);
        let t0 = *race.track.sample(k);
        let h = libm::atan2(t0.tangent.x, t0.tangent.z) + angle;
        race.time = COUNTDOWN;
        race.cars[0]
            .vehicle
            .place(
                &race.track.ground,
                Placement::at(t0.pos.x, t0.pos.z).facing(h).moving(speed),
            )
            .unwrap();
        race.cars[0].projection = race.track.project(t0.pos, Some(k));
        (race, t0)
    }

    /// A straight, level stretch of the circuit: the sample whose next 60 m curve and climb
    /// least.
    fn straight(track: &Track) -> usize {
        let n = track.len();
        (0..n)
            .min_by(|&a, &b| {
                let cost = |i: usize| {
                    (0..30)
                        .map(|k| {
                            let (p, q) = (track.sample((i + k) % n), track.sample((i + k + 1) % n));
                            p.curvature.abs() * 50.0 + (q.height - p.height).abs()
                        })
                        .sum::<f64>()
                };
                cost(a).total_cmp(&cost(b))
            })
            .unwrap()
    }

    /// A rear-end shunt, narrated: car A coasts at 15 m/s into the back of car B, coasting at
    /// 3 m/s 8 m ahead of it on a straight (both "players" with no input, so neither driver
    /// steers or brakes). Rapier's contact pushes B on and slows A; from the step before the
    /// contact to the step after it ends (a few steps) their total forward momentum changes by
    /// under 2 % (the tyres' and engines' drag over those steps), B leaves faster than A, and
    /// the chassis never overlap by more than a few centimetres.
    #[test]
    fn two_cars_push_each_other_conserving_momentum() {
        let mut race = Race::new(1, Model::Default).unwrap();
        race.time = COUNTDOWN;
        race.cars[1].pilot = Pilot::Player;
        let k = straight(&race.track);
        let t0 = *race.track.sample(k);
        let h = libm::atan2(t0.tangent.x, t0.tangent.z);
        let b = t0.pos.plus(t0.tangent.scale(8.0));
        for (i, p, v) in [(0, t0.pos, 15.0), (1, b, 3.0)] {
            race.cars[i]
                .vehicle
                .place(
                    &race.track.ground,
                    Placement::at(p.x, p.z).facing(h).moving(v),
                )
                .unwrap();
        }
        let along = |race: &Race, i: usize| {
            let v = race.cars[i].vehicle.body().velocity_ws;
            v.x * t0.tangent.x + v.z * t0.tangent.z
        };
        let gap = |race: &Race| {
            let (a, b) = (
                race.cars[0].vehicle.body().position_ws,
                race.cars[1].vehicle.body().position_ws,
            );
            (b.x - a.x) * t0.tangent.x + (b.z - a.z) * t0.tangent.z
        };
        let length = race.cars[0].vehicle.settings().body.chassis_size[2];
        // The shunt: from the step before the first contact to the first step after the last.
        let (mut before, mut first, mut last) = (0.0, None, None);
        let mut min_gap = f64::MAX;
        for k in 0..(1.5 / DT) as usize {
            let p = along(&race, 0) + along(&race, 1);
            let contacts = race.stats.car_contacts;
            race.tick(Controls::default());
            min_gap = min_gap.min(gap(&race));
            let touching = race.stats.car_contacts > contacts;
            if first.is_none() && touching {
                first = Some(k);
                before = p;
            }
            if first.is_some() && !touching {
                last = Some(k);
                break;
            }
        }
        let steps = last.zip(first).map(|(l, f)| l - f);
        assert!(
            steps.is_some_and(|n| n < 30),
            "the shunt lasted {steps:?} steps"
        );
        assert!(first.is_some(), "the cars never touched");
        let after = along(&race, 0) + along(&race, 1);
        let (va, vb) = (along(&race, 0), along(&race, 1));
        eprintln!(
            "shunt over {steps:?} steps: momentum/m {before:.3} -> {after:.3} m/s, \
             A {va:.2} m/s, B {vb:.2} m/s, closest {min_gap:.3} m (chassis {length} m)"
        );
        assert!(
            ((after - before) / before).abs() < 0.02,
            "momentum/m {before:.3} -> {after:.3}"
        );
        assert!(vb > va && vb > 6.0, "A {va:.2} m/s, B {vb:.2} m/s");
        assert!(min_gap > length - 0.05, "overlapped: {min_gap:.3} m apart");
        assert_eq!(race.cars[0].resets + race.cars[1].resets, 0);
    }

    /// The same inputs give the same bits; and a race copied mid-way goes on identically.
    #[test]
    fn races_are_deterministic() {
        let mut a = Race::new(3, Model::Default).unwrap();
        a.autopilot = true;
        let mut b = a.clone();
        run(&mut a, 8.0);
        run(&mut b, 8.0);
        assert_eq!(a.hash(), b.hash());
        let mut c = a.clone();
        run(&mut a, 2.0);
        run(&mut c, 2.0);
        assert_eq!(a.hash(), c.hash());
        assert_ne!(a.hash(), b.hash());
    }

    /// The difficulty levels are different races: a computer car alone on the circuit laps
    /// slower on easy than on medium, and on medium than on hard, by roughly its pace scale.
    #[test]
    fn difficulty_sets_the_computer_pace() {
        let lap = |d: Difficulty| {
            let mut race = Race::setup(RaceSetup {
                difficulty: d,
                ..RaceSetup::new(1, Model::Default)
            })
            .unwrap();
            // Alone: without the player's car, whose contacts with it made the lap times
            // chance (thousands of contact steps; the easy car lapped in 56.4 s or 52.2 s
            // depending on the ground's triangulation).
            race.remove_car(0);
            while race.cars[0].best_lap.is_none() && race.time < 200.0 {
                race.tick(Controls::default());
            }
            assert_eq!(race.cars[0].resets, 0, "{d:?}");
            assert_eq!(race.stats.car_contacts, 0, "{d:?}");
            race.cars[0].best_lap.expect("a lap")
        };
        let [easy, medium, hard] = Difficulty::ALL.map(lap);
        assert!(easy > medium && medium > hard, "{easy} {medium} {hard}");
        // Lap time scales about as 1/pace (the standing start and the power limit blur it).
        let ratio = easy / hard;
        let want = Difficulty::Hard.pace() / Difficulty::Easy.pace();
        assert!(
            (ratio / want - 1.0).abs() < 0.15,
            "easy/hard {ratio:.3}, pace ratio {want:.3}"
        );
        for d in Difficulty::ALL {
            assert_eq!(Difficulty::from_name(d.name()), Some(d));
        }
        assert_eq!(Difficulty::from_name("insane"), None);
    }

    #[test]
    fn standings_follow_progress_and_finish() {
        let mut race = Race::new(2, Model::Default).unwrap();
        race.cars[0].progress = 100.0;
        race.cars[1].progress = 50.0;
        race.cars[2].progress = 10.0;
        assert_eq!(race.standings(), vec![0, 1, 2]);
        race.cars[2].finished = Some(90.0);
        assert_eq!(race.standings(), vec![2, 0, 1]);
        assert_eq!(race.position_of(1), 3);
    }

    #[test]
    fn invalid_tuning_is_refused() {
        let mut race = Race::new(0, Model::Default).unwrap();
        let before = race.cars[0].vehicle.settings().clone();
        assert!(race.tune_player(|s| s.wall.mu_max = 3.0).is_err());
        assert_eq!(*race.cars[0].vehicle.settings(), before);
        race.tune_player(|s| s.wall.v_theta = 40.0).unwrap();
        assert_eq!(race.cars[0].vehicle.settings().wall.v_theta, 40.0);
        assert!(Race::new(6, Model::Default).is_err());
        for laps in [0, MAX_LAPS + 1] {
            let setup = RaceSetup {
                laps,
                ..RaceSetup::new(0, Model::Default)
            };
            let e = Race::setup(setup).unwrap_err();
            assert!(e.0.contains("laps"), "{e}");
        }
        let mut bad = VehicleSettings::sport();
        bad.body.mass = -1.0;
        let setup = RaceSetup {
            car: bad,
            ..RaceSetup::new(0, Model::Default)
        };
        assert!(Race::setup(setup).unwrap_err().0.contains("mass"));
        race.set_surface_friction(wallwheel::SurfaceKind::Grass, 9.0);
        assert_eq!(
            race.surface_friction(wallwheel::SurfaceKind::Grass),
            Some(2.0)
        );
        race.set_surface_friction(wallwheel::SurfaceKind::Grass, f64::NAN);
        assert_eq!(
            race.surface_friction(wallwheel::SurfaceKind::Grass),
            Some(2.0)
        );
    }

    /// Every wheel model can be driven around by the computer for a while without blowing up.
    #[test]
    fn every_model_drives() {
        for m in Model::ALL {
            let mut race = Race::new(0, m).unwrap();
            race.autopilot = true;
            run(&mut race, COUNTDOWN + 8.0);
            let car = &race.cars[0];
            assert!(car.vehicle.body().position_ws.is_finite(), "{}", m.name());
            assert!(car.progress > 30.0, "{}: {:.1} m", m.name(), car.progress);
        }
    }

    fn state_hash(v: &wallwheel::VehicleState) -> u64 {
        let mut h = HASH_SEED;
        v.hash_into(&mut h);
        h
    }

    /// The ghost of the best flying lap, replayed from its recorded controls and chassis
    /// motions, ends bit for bit where the player's car ended that lap; and the ghost the race
    /// keeps is replaying while the next lap is driven.
    #[test]
    fn ghost_replay_equals_the_recorded_run() {
        let mut race = Race::new(3, Model::Default).unwrap();
        race.autopilot = true;
        let mut t = 0.0;
        while race.ghost.is_none() && t < 240.0 {
            race.tick(Controls::default());
            t += DT;
        }
        let ghost = race.ghost.clone().expect("a ghost after the second lap");
        assert_eq!(race.cars[0].laps_done(&race.track), 2);
        let rec = &ghost.recording;
        assert!(rec.clean && (rec.lap_time - race.cars[0].last_lap.unwrap()).abs() < 1e-9);
        assert_eq!(rec.steps.len() as f64, (rec.lap_time / DT).round());
        let mut replay = rec.vehicle().unwrap();
        for k in 0..rec.steps.len() {
            rec.apply(k, &mut replay, &race.track.ground, DT);
        }
        assert_eq!(
            state_hash(&replay.snapshot()),
            state_hash(&rec.end.unwrap())
        );
        // The race's ghost drives the lap again alongside the player.
        for _ in 0..600 {
            race.tick(Controls::default());
        }
        let g = race.ghost.as_ref().unwrap();
        assert_eq!(g.cursor, 600);
        assert!(g.vehicle.body().position_ws.is_finite());
    }

    /// With `record_ghost` off the race keeps no recording, through a whole lap and its line.
    #[test]
    fn no_recording_without_the_ghost() {
        let mut race = Race::new(0, Model::Default).unwrap();
        race.autopilot = true;
        race.record_ghost = false;
        let mut t = 0.0;
        while race.cars[0].laps_done(&race.track) < 1 && t < 150.0 {
            race.tick(Controls::default());
            t += DT;
            assert!(race.recording.is_none(), "recording at {t:.2} s");
        }
        assert_eq!(race.cars[0].laps_done(&race.track), 1);
        assert!(race.ghost.is_none());
    }

    /// Barrier hits are in the recording (the chassis' motion after each step): a lap with
    /// barrier hits replays exactly too.
    #[test]
    fn ghost_replays_barrier_hits() {
        let mut race = Race::new(0, Model::Default).unwrap();
        race.time = COUNTDOWN;
        let t0 = race.track.samples[0];
        let h = libm::atan2(t0.tangent.x, t0.tangent.z) + 0.6;
        race.cars[0]
            .vehicle
            .place(
                &race.track.ground,
                Placement::at(t0.pos.x, t0.pos.z).facing(h).moving(15.0),
            )
            .unwrap();
        let drive = Controls {
            throttle: 0.6,
            ..Default::default()
        };
        for _ in 0..(3.0 / DT) as usize {
            race.tick(drive);
        }
        let rec = race.recording.clone().unwrap();
        assert!(race.cars[0].hits > 0, "the car should have hit the barrier");
        let mut replay = rec.vehicle().unwrap();
        for k in 0..rec.steps.len() {
            rec.apply(k, &mut replay, &race.track.ground, DT);
        }
        assert_eq!(
            state_hash(&replay.snapshot()),
            state_hash(&race.cars[0].vehicle.snapshot())
        );
        // A reset spoils the lap for the ghost.
        race.reset_car(0);
        assert!(!race.recording.as_ref().unwrap().clean);
    }

    /// Playable with digital keys: a driver that only presses keys (full lock or none, full
    /// throttle or none), the way a person on a keyboard does, laps the circuit without a reset.
    /// Like a person, it lifts off the throttle while it holds a steering key (unless it is far
    /// below its target speed): with full throttle through the chicanes the sport car's rear
    /// steps out, and whether a bang-bang driver then catches it is chance (half of eight
    /// nearby lookaheads and target speeds got stuck in a spin, before the ground queries became
    /// casts and after). Lifting, all eight lap in 47–54 s on either.
    #[test]
    fn a_keyboard_only_driver_can_lap() {
        use crate::driver::{controls_from_keys, Keys};
        let mut race = Race::new(0, Model::Default).unwrap();
        let mut t = 0.0;
        while race.cars[0].laps_done(&race.track) < 1 && t < 150.0 {
            let car = &race.cars[0];
            let b = car.vehicle.body();
            let (_, _, fwd) = b.axes_ws();
            let f = P2::new(fwd.x, fwd.z).normalize_or_zero();
            let pos = P2::new(b.position_ws.x, b.position_ws.z);
            let v = forward_speed(&car.vehicle);
            let (c, _) = race.track.point_at(car.projection.s + 8.0 + 0.4 * v.abs());
            let d = c.minus(pos);
            let alpha = libm::atan2(d.dot(f.left()), d.dot(f));
            let target =
                0.8 * race.profile()[race.track.index_at(car.projection.s + 0.4 * v + 5.0)];
            let (left, right) = (alpha > 0.04, alpha < -0.04);
            let keys = Keys {
                accelerate: v < target && !(left || right) || v < 0.5 * target,
                brake: v > target + 3.0,
                left,
                right,
                handbrake: false,
            };
            let controls = controls_from_keys(keys, v, car.vehicle.settings().steering.max_steer);
            race.tick(controls);
            t += DT;
        }
        let car = &race.cars[0];
        assert_eq!(
            car.laps_done(&race.track),
            1,
            "stuck at {:.0} m",
            car.progress
        );
        assert_eq!(car.resets, 0);
        assert!(car.last_lap.unwrap() < 60.0, "lap {:?}", car.last_lap);
    }

    /// Lap counting and timing: a lap counts when the line is crossed a full lap after the
    /// last count, is timed from the previous crossing, and backing over the line and driving
    /// across it again counts nothing.
    #[test]
    fn laps_count_once_and_are_timed() {
        let mut race = Race::new(0, Model::Default).unwrap();
        race.time = COUNTDOWN + 30.0;
        let l = race.track.length;
        let place = |race: &mut Race, s: f64, heading_offset: f64| {
            let (p, t) = race.track.point_at(s);
            let h = libm::atan2(t.x, t.z) + heading_offset;
            race.cars[0]
                .vehicle
                .place(&race.track.ground, Placement::at(p.x, p.z).facing(h))
                .unwrap();
        };
        // Nearly a lap done: 4 m before the line.
        place(&mut race, -4.0, 0.0);
        race.cars[0].projection = race.track.project(race.track.point_at(-4.0).0, None);
        race.cars[0].progress = l - 4.0;
        race.cars[0].lap_start = 5.0;
        let go = Controls {
            throttle: 1.0,
            ..Default::default()
        };
        let mut k = 0;
        while race.cars[0].laps_done(&race.track) < 1 && k < 1000 {
            race.tick(go);
            k += 1;
        }
        let car = &race.cars[0];
        assert_eq!(car.laps_done(&race.track), 1);
        let lap = car.last_lap.unwrap();
        assert!((lap - (race.race_time() - 5.0)).abs() < 1e-9, "lap {lap}");
        // Back over the line, then forward across it again: still one lap.
        let back = Controls {
            throttle: 1.0,
            reverse: true,
            ..Default::default()
        };
        let stop = Controls {
            brake: 1.0,
            ..Default::default()
        };
        for _ in 0..(2.0 / DT) as usize {
            race.tick(stop);
        }
        for _ in 0..(5.0 / DT) as usize {
            race.tick(back);
        }
        let p = race.cars[0].progress - l;
        assert!(p < 0.0, "did not back over the line: {p:.1} m past it");
        for _ in 0..(2.0 / DT) as usize {
            race.tick(stop);
        }
        for _ in 0..(5.0 / DT) as usize {
            race.tick(go);
        }
        let car = &race.cars[0];
        assert!(car.progress > l + 5.0);
        assert_eq!(car.last_lap, Some(lap), "the line was counted twice");
    }

    /// A car on its roof is put back on the track after 1.5 s: upright, on the centre line,
    /// facing the racing direction; `reset_car` does the same at once (the R key).
    #[test]
    fn an_upside_down_car_is_reset_onto_the_track() {
        let mut race = Race::new(0, Model::Default).unwrap();
        race.time = COUNTDOWN;
        let (p, _) = race.track.point_at(150.0);
        race.cars[0]
            .vehicle
            .place(&race.track.ground, Placement::at(p.x + 3.0, p.z))
            .unwrap();
        let mut st = race.cars[0].vehicle.snapshot();
        st.body.orientation = wallwheel::Quat::from_axis_angle(wallwheel::Vec3::Z, 3.0);
        st.body.position_ws.y += 1.0;
        race.cars[0].vehicle.restore(&st).unwrap();
        race.cars[0].projection = race.track.project(P2::new(p.x + 3.0, p.z), None);
        for _ in 0..(1.0 / DT) as usize {
            race.tick(Controls::default());
        }
        assert_eq!(race.cars[0].resets, 0, "reset too early");
        for _ in 0..(1.5 / DT) as usize {
            race.tick(Controls::default());
        }
        let car = &race.cars[0];
        assert_eq!(car.resets, 1);
        let (_, up, fwd) = car.vehicle.body().axes_ws();
        assert!(up.y > 0.9, "not upright: {up:?}");
        let (_, t) = race.track.point_at(car.projection.s);
        assert!(
            fwd.x * t.x + fwd.z * t.z > 0.9,
            "not facing along the track"
        );
        assert!(car.projection.lateral.abs() < 1.0);
        race.reset_car(0);
        assert_eq!(race.cars[0].resets, 2);
        race.reset_car(99); // an unknown car: nothing happens
    }
}
