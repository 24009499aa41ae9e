//! A reinforcement-learning environment on the race: the player's car (optionally with computer
//! opponents) on the circuit, driven by an agent through [`Action`]s, observed through a flat
//! `f32` vector, rewarded for progress along the centre line. [`VecEnv`] holds many independent
//! environments on one shared track and steps them together (in parallel with the `rayon`
//! feature), with Gymnasium's next-step autoreset. The Python package's `wallwheel/Race-v0` is a
//! thin layer over this module; nothing here knows about Python.
//!
//! **Step.** One environment step applies the action for [`EnvConfig::frame_skip`] race ticks of
//! [`DT`](crate::DT) s each ([`Race::tick`]: the library's vehicle step, collisions, laps, resets), summing
//! the reward and stopping early when the episode ends.
//!
//! **Reward** per tick: the progress along the centre line (m, + in the racing direction, − when
//! going backwards), minus [`EnvConfig::barrier_penalty`] on a tick in which the car hit a
//! barrier, minus [`EnvConfig::reverse_penalty`] on a tick after which it moves against the
//! racing direction (velocity along the centre line's tangent) faster than [`REVERSE_SPEED`].
//!
//! **Termination**: the car flipped over (its up axis less than [`FLIPPED_UP_Y`] above the
//! horizontal), the race had to put it back on the track (it left the circuit over a barrier,
//! fell below the terrain or its state stopped being finite), or, with
//! [`EnvConfig::terminate_off_track`], its centre is more than [`OFF_TRACK_MARGIN`] beyond the
//! kerb. **Truncation**: [`EnvConfig::max_steps`] steps.
//!
//! **Determinism.** An environment's episodes are a pure function of its seed and its actions:
//! the random start comes from a SplitMix64 stream seeded at [`Env::reset`], continued by every
//! later reset without a seed; stepping many environments in parallel gives the same bits as
//! stepping each alone.

use crate::driver::forward_speed;
use crate::race::{Difficulty, Race, RaceError, RaceSetup, COUNTDOWN, MAX_LAPS};
use crate::track::{Track, P2};
use std::sync::Arc;
use wallwheel::{Controls, Model, VehicleSettings};

/// Up-axis height below which the car counts as flipped over (dimensionless, the world-Y
/// component of the body's up axis: 0.3 is about 73° of roll or pitch).
pub const FLIPPED_UP_Y: f64 = 0.3;
/// How far beyond the kerb the car's centre may go before it is off the track (m).
pub const OFF_TRACK_MARGIN: f64 = 1.0;
/// Backwards speed along the track above which a tick counts as reversing (m/s).
pub const REVERSE_SPEED: f64 = 1.0;
/// Numbers in an observation before the curvatures: speed, body slip, yaw rate, steering angle,
/// heading error, lateral offset.
pub const OBS_HEAD: usize = 6;
/// Numbers per wheel at the end of an observation: contact (0 or 1), then slip angle; both
/// from the last tick, so 0 in the first observation of an episode.
pub const OBS_WHEELS: usize = 8;
/// Number of discrete actions (see [`Action::discrete`]).
pub const DISCRETE_ACTIONS: usize = 9;

/// How the environments are set up. Every field is checked by [`EnvConfig::validate`].
#[derive(Clone, Debug, PartialEq)]
pub struct EnvConfig {
    /// Computer opponents on the track, 0–5.
    pub opponents: usize,
    /// How fast the opponents drive.
    pub difficulty: Difficulty,
    /// The car (the opponents drive the same one).
    pub car: VehicleSettings,
    /// The player's wheel model (the opponents use the default).
    pub model: Model,
    /// Race ticks of [`DT`](crate::DT) s per environment step, 1–120.
    pub frame_skip: u32,
    /// Steps before an episode is truncated, ≥ 1.
    pub max_steps: u32,
    /// Distances ahead along the centre line at which the observation gives the track's
    /// curvature (m), each in (0, 1000].
    pub lookahead: Vec<f64>,
    /// Directions of the barrier rays relative to the car's heading (rad, + left), each in
    /// [−π, π].
    pub ray_angles: Vec<f64>,
    /// Longest ray (m), in (0, 1000]; a ray that meets no barrier reads this.
    pub ray_range: f64,
    /// Subtracted from the reward on every tick with a barrier hit, ≥ 0.
    pub barrier_penalty: f64,
    /// Subtracted from the reward on every tick spent going backwards, ≥ 0.
    pub reverse_penalty: f64,
    /// Start each episode at a random place on the track (position along it, offset from the
    /// centre, heading and speed from the seed); otherwise on the race's grid, at rest.
    pub random_start: bool,
    /// End the episode when the car leaves the asphalt and kerbs.
    pub terminate_off_track: bool,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            opponents: 0,
            difficulty: Difficulty::default(),
            car: VehicleSettings::sport(),
            model: Model::Default,
            frame_skip: 1,
            max_steps: 7200,
            lookahead: vec![10.0, 20.0, 40.0, 70.0, 100.0],
            ray_angles: [-90.0f64, -60.0, -35.0, -15.0, 0.0, 15.0, 35.0, 60.0, 90.0]
                .map(f64::to_radians)
                .to_vec(),
            ray_range: 60.0,
            barrier_penalty: 0.5,
            reverse_penalty: 0.1,
            random_start: true,
            terminate_off_track: true,
        }
    }
}

/// A bad configuration or argument: which one, its value, and what it must be.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvError {
    /// The field or argument, as the Python package names it (e.g. `frame_skip`).
    pub field: String,
    pub message: String,
}

impl core::fmt::Display for EnvError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "`{}`: {}", self.field, self.message)
    }
}
impl std::error::Error for EnvError {}

fn err(field: &str, message: String) -> EnvError {
    EnvError {
        field: field.to_string(),
        message,
    }
}

impl EnvConfig {
    /// Check every field; the first bad one is named.
    pub fn validate(&self) -> Result<(), EnvError> {
        if self.opponents > 5 {
            return Err(err(
                "opponents",
                format!("{}: must be 0 to 5", self.opponents),
            ));
        }
        self.car
            .validate()
            .map_err(|e| err(&format!("car.{}", e.field), e.to_string()))?;
        if !(1..=120).contains(&self.frame_skip) {
            return Err(err(
                "frame_skip",
                format!("{}: must be 1 to 120", self.frame_skip),
            ));
        }
        if self.max_steps == 0 {
            return Err(err("max_steps", "0: must be at least 1".into()));
        }
        for (k, d) in self.lookahead.iter().enumerate() {
            if !(*d > 0.0 && *d <= 1000.0) {
                return Err(err(
                    "lookahead",
                    format!("entry {k} = {d}: must be in (0, 1000] (m)"),
                ));
            }
        }
        for (k, a) in self.ray_angles.iter().enumerate() {
            if !(-core::f64::consts::PI..=core::f64::consts::PI).contains(a) {
                return Err(err(
                    "ray_angles",
                    format!("entry {k} = {a}: must be in [-pi, pi] (rad)"),
                ));
            }
        }
        if !(self.ray_range > 0.0 && self.ray_range <= 1000.0) {
            return Err(err(
                "ray_range",
                format!("{}: must be in (0, 1000] (m)", self.ray_range),
            ));
        }
        for (name, v) in [
            ("barrier_penalty", self.barrier_penalty),
            ("reverse_penalty", self.reverse_penalty),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(err(name, format!("{v}: must be finite and >= 0")));
            }
        }
        Ok(())
    }

    /// Length of an observation: [`OBS_HEAD`] + curvatures + rays + [`OBS_WHEELS`].
    pub fn obs_len(&self) -> usize {
        OBS_HEAD + self.lookahead.len() + self.ray_angles.len() + OBS_WHEELS
    }

    /// Names of the observation's entries, in order, with their units.
    pub fn obs_names(&self) -> Vec<String> {
        let mut v: Vec<String> = [
            "speed (m/s)",
            "slip (rad)",
            "yaw_rate (rad/s)",
            "steer (rad)",
            "heading_error (rad)",
            "lateral (m)",
        ]
        .map(String::from)
        .to_vec();
        for d in &self.lookahead {
            v.push(format!("curvature_{d}m (1/m)"));
        }
        for a in &self.ray_angles {
            v.push(format!("ray_{:+.0}deg (m)", a.to_degrees()));
        }
        for i in 0..4 {
            v.push(format!("contact_{i} (0/1)"));
        }
        for i in 0..4 {
            v.push(format!("wheel_slip_{i} (rad)"));
        }
        v
    }
}

/// One environment step's action. Out-of-range values are clamped; NaN or infinite values are
/// refused before anything is stepped ([`Action::check`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Action {
    /// Steering, [−1, 1] of the car's largest steering angle, + left.
    pub steer: f64,
    /// Accelerator, [0, 1].
    pub throttle: f64,
    /// Brake, [0, 1].
    pub brake: f64,
}

impl Action {
    /// Discrete action `k` in 0..[`DISCRETE_ACTIONS`]: steering `k / 3` (0 left, 1 straight,
    /// 2 right) at full lock, pedal `k % 3` (0 full throttle, 1 coast, 2 full brake).
    pub fn discrete(k: usize) -> Option<Action> {
        (k < DISCRETE_ACTIONS).then(|| Action {
            steer: [1.0, 0.0, -1.0][k / 3],
            throttle: [1.0, 0.0, 0.0][k % 3],
            brake: [0.0, 0.0, 1.0][k % 3],
        })
    }

    /// Error naming the first component that is NaN or infinite.
    pub fn check(&self) -> Result<(), EnvError> {
        for (name, v) in [
            ("steer", self.steer),
            ("throttle", self.throttle),
            ("brake", self.brake),
        ] {
            if !v.is_finite() {
                return Err(err(name, format!("{v}: must be finite")));
            }
        }
        Ok(())
    }

    fn controls(&self, max_steer: f64) -> Controls {
        Controls {
            steer: self.steer.clamp(-1.0, 1.0) * max_steer,
            throttle: self.throttle.clamp(0.0, 1.0),
            brake: self.brake.clamp(0.0, 1.0),
            ..Default::default()
        }
    }
}

/// What one step gave.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepResult {
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
}

/// Counters of the episode in progress.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Episode {
    /// Steps taken.
    pub steps: u32,
    /// Progress along the centre line since the start (m, + in the racing direction).
    pub progress: f64,
    /// Whole laps driven since the start (`progress / track length`, floored, ≥ 0).
    pub laps: u32,
    /// Ticks with a barrier hit.
    pub barrier_hits: u32,
    /// Sum of the rewards.
    pub reward: f64,
}

/// SplitMix64: a small, fast, portable generator (same stream on every platform).
#[derive(Clone, Copy, Debug)]
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Geometry of the observation, computed once per configuration.
#[derive(Clone, Debug)]
struct Sensors {
    /// (cos, sin) of each ray angle.
    rays: Vec<(f64, f64)>,
    lookahead: Vec<f64>,
    range: f64,
    /// Centre-line curvature averaged over ±3 samples (±6 m), per sample (1/m).
    curvature: Vec<f64>,
}

impl Sensors {
    fn new(config: &EnvConfig, track: &Track) -> Sensors {
        let n = track.len();
        let curvature = (0..n)
            .map(|i| {
                (0..7)
                    .map(|d| track.samples[(i + n + d - 3) % n].curvature)
                    .sum::<f64>()
                    / 7.0
            })
            .collect();
        Sensors {
            rays: config
                .ray_angles
                .iter()
                .map(|a| (libm::cos(*a), libm::sin(*a)))
                .collect(),
            lookahead: config.lookahead.clone(),
            range: config.ray_range,
            curvature,
        }
    }
}

/// One environment: a race, its random stream and the episode's counters.
#[derive(Clone, Debug)]
pub struct Env {
    config: Arc<EnvConfig>,
    sensors: Arc<Sensors>,
    race: Race,
    rng: Rng,
    episode: Episode,
    /// The last step ended the episode: the next [`VecEnv::step`] resets instead.
    done: bool,
}

impl Env {
    fn new(
        config: Arc<EnvConfig>,
        sensors: Arc<Sensors>,
        track: Arc<Track>,
    ) -> Result<Env, EnvError> {
        let race = new_race(&config, track)?;
        Ok(Env {
            config,
            sensors,
            race,
            rng: Rng(0),
            episode: Episode::default(),
            done: false,
        })
    }

    /// The race (for drawing and inspection).
    pub fn race(&self) -> &Race {
        &self.race
    }

    /// The episode in progress.
    pub fn episode(&self) -> &Episode {
        &self.episode
    }

    /// Start a new episode, writing the first observation into `obs` (length
    /// [`EnvConfig::obs_len`]). With `seed` the random stream starts again from it; without, it
    /// goes on from where the last episode left it.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        if let Some(s) = seed {
            self.rng = Rng(s);
        }
        let track = self.race.track.clone();
        self.race = new_race(&self.config, track)?;
        if self.config.random_start {
            let r = &mut self.rng;
            let len = self.race.track.length;
            let s = r.uniform(0.0, len);
            let lateral = r.uniform(-2.0, 2.0);
            let heading = r.uniform(-0.15, 0.15);
            let speed = r.uniform(0.0, 12.0);
            self.race
                .place_car(0, s, lateral, heading, speed)
                .map_err(|e| err("reset", e.0))?;
            for k in 1..self.race.cars.len() {
                let side = if k % 2 == 1 { 2.5 } else { -2.5 };
                let ahead = s + 12.0 + 9.0 * k as f64;
                self.race
                    .place_car(k, ahead, side, 0.0, speed)
                    .map_err(|e| err("reset", e.0))?;
            }
        }
        self.episode = Episode::default();
        self.done = false;
        self.observe(obs);
        Ok(())
    }

    /// Take one step (the caller has checked the action); writes the observation after it.
    pub fn step(&mut self, action: &Action, obs: &mut [f32]) -> StepResult {
        let c = &self.config;
        let controls = action.controls(self.race.cars[0].vehicle.settings().steering.max_steer);
        let mut result = StepResult::default();
        let length = self.race.track.length;
        // The centre line's direction at the car's projection after the last tick (what the
        // observation needs: the projection does not change after it).
        let mut tangent = P2::new(0.0, 0.0);
        for _ in 0..c.frame_skip {
            let (progress, hits, resets) = {
                let car = &self.race.cars[0];
                (car.progress, car.hits, car.resets)
            };
            self.race.tick(controls);
            let car = &self.race.cars[0];
            let mut ds = car.progress - progress;
            if !ds.is_finite() {
                ds = 0.0;
            }
            let hit = car.hits > hits;
            let mut r = ds;
            if hit {
                r -= c.barrier_penalty;
                self.episode.barrier_hits += 1;
            }
            let v = car.vehicle.body().velocity_ws;
            tangent = self.race.track.point_at(car.projection.s).1;
            if v.x * tangent.x + v.z * tangent.z < -REVERSE_SPEED {
                r -= c.reverse_penalty;
            }
            result.reward += r;
            self.episode.progress += ds;
            let up_y = car.vehicle.body().axes_ws().1.y;
            let flipped = up_y.is_nan() || up_y < FLIPPED_UP_Y;
            let reset_by_race = car.resets > resets;
            let off_track = c.terminate_off_track && {
                let lat = car.projection.lateral;
                let road = self.race.track.sample(car.projection.index);
                let side = if lat >= 0.0 { 0 } else { 1 };
                lat.abs() > road.width[side] + self.race.track.kerb_width + OFF_TRACK_MARGIN
            };
            if flipped || reset_by_race || off_track {
                result.terminated = true;
                break;
            }
        }
        self.episode.steps += 1;
        self.episode.reward += result.reward;
        self.episode.laps = (self.episode.progress.max(0.0) / length) as u32;
        result.truncated = !result.terminated && self.episode.steps >= c.max_steps;
        self.done = result.terminated || result.truncated;
        self.observe_along(obs, tangent);
        result
    }

    /// Write the observation of the player's car into `obs`.
    pub fn observe(&self, obs: &mut [f32]) {
        let tangent = self.race.track.point_at(self.race.cars[0].projection.s).1;
        self.observe_along(obs, tangent);
    }

    /// [`Env::observe`] with the centre line's direction at the car's projection,
    /// `track.point_at(projection.s).1`, already found.
    fn observe_along(&self, obs: &mut [f32], tangent: P2) {
        let track = &self.race.track;
        let car = &self.race.cars[0];
        let b = car.vehicle.body();
        let (_, up, fwd) = b.axes_ws();
        let f = P2::new(fwd.x, fwd.z).normalize_or_zero();
        let vel = P2::new(b.velocity_ws.x, b.velocity_ws.z);
        let slip = if vel.length() > 0.5 {
            libm::atan2(vel.dot(f.left()), vel.dot(f))
        } else {
            0.0
        };
        let pr = car.projection;
        // + when the car points left of the racing direction.
        let heading_error = libm::atan2(f.dot(tangent.left()), f.dot(tangent));
        let head = [
            forward_speed(&car.vehicle),
            slip,
            b.angular_velocity_ws.dot(up),
            car.vehicle.state().steer,
            heading_error,
            pr.lateral,
        ];
        let s = &self.sensors;
        let mut k = 0;
        let mut put = |v: f64| {
            obs[k] = if v.is_finite() { v as f32 } else { 0.0 };
            k += 1;
        };
        head.into_iter().for_each(&mut put);
        for d in &s.lookahead {
            put(s.curvature[track.index_at(pr.s + d)]);
        }
        let fan = track.barrier_fan_at(P2::new(b.position_ws.x, b.position_ws.z), b.position_ws.y);
        for (c, sn) in &s.rays {
            let dir = f.scale(*c).plus(f.left().scale(*sn));
            put(fan.distance(dir, s.range));
        }
        let tl = car.vehicle.telemetry();
        for w in tl {
            put(if w.in_contact { 1.0 } else { 0.0 });
        }
        for w in tl {
            put(w.slip_angle);
        }
    }
}

/// The race an episode runs in: the countdown skipped, laps enough that the car never
/// finishes, no ghost recording.
fn new_race(config: &EnvConfig, track: Arc<Track>) -> Result<Race, EnvError> {
    let mut race = Race::setup(RaceSetup {
        track,
        opponents: config.opponents,
        car: config.car.clone(),
        model: config.model,
        difficulty: config.difficulty,
        laps: MAX_LAPS,
    })
    .map_err(|RaceError(m)| err("config", m))?;
    race.time = COUNTDOWN;
    race.record_ghost = false;
    Ok(race)
}

/// Output buffers of one [`VecEnv::step`], one entry (or row) per environment.
pub struct StepOut<'a> {
    /// `n × obs_len`, row-major.
    pub obs: &'a mut [f32],
    pub reward: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
}

/// Many environments on one shared track, stepped together.
#[derive(Clone, Debug)]
pub struct VecEnv {
    config: Arc<EnvConfig>,
    envs: Vec<Env>,
}

impl VecEnv {
    /// `n` (≥ 1) environments on the game's circuit. Call [`VecEnv::reset`] before stepping.
    pub fn new(config: EnvConfig, n: usize) -> Result<VecEnv, EnvError> {
        VecEnv::on_track(config, n, Arc::new(Track::circuit()))
    }

    /// The same on another (shared) track.
    pub fn on_track(config: EnvConfig, n: usize, track: Arc<Track>) -> Result<VecEnv, EnvError> {
        config.validate()?;
        if n == 0 {
            return Err(err("num_envs", "0: must be at least 1".into()));
        }
        let sensors = Arc::new(Sensors::new(&config, &track));
        let config = Arc::new(config);
        let envs = (0..n)
            .map(|_| Env::new(config.clone(), sensors.clone(), track.clone()))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(VecEnv { config, envs })
    }

    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    pub fn obs_len(&self) -> usize {
        self.config.obs_len()
    }

    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// The shared track.
    pub fn track(&self) -> &Arc<Track> {
        &self.envs[0].race.track
    }

    fn check_len(&self, name: &str, got: usize, want: usize) -> Result<(), EnvError> {
        if got == want {
            Ok(())
        } else {
            Err(err(name, format!("{got} entries: must be {want}")))
        }
    }

    /// Reset every environment; with `seed`, environment `i` starts from `seed + i` (wrapping),
    /// Gymnasium's convention. Writes `n × obs_len` observations.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        let m = self.obs_len();
        self.check_len("obs", obs.len(), self.len() * m)?;
        for (i, (env, o)) in self.envs.iter_mut().zip(obs.chunks_mut(m)).enumerate() {
            env.reset(seed.map(|s| s.wrapping_add(i as u64)), o)?;
        }
        Ok(())
    }

    /// Reset environment `i` alone (seeded as [`Env::reset`]); writes its observation.
    pub fn reset_one(
        &mut self,
        i: usize,
        seed: Option<u64>,
        obs: &mut [f32],
    ) -> Result<(), EnvError> {
        let m = self.obs_len();
        self.check_len("obs", obs.len(), m)?;
        let n = self.len();
        let env = self
            .envs
            .get_mut(i)
            .ok_or_else(|| err("index", format!("{i}: there are {n} environments")))?;
        env.reset(seed, obs)
    }

    /// Step every environment with its action (`actions[i]`), Gymnasium's next-step autoreset:
    /// an environment whose last step ended its episode is reset instead of stepped (its action
    /// is ignored), reporting the new episode's first observation, reward 0, and neither
    /// terminated nor truncated. Every action is checked before anything moves; a bad one is an
    /// error naming it. With `autoreset` false an ended episode is stepped on as it is.
    pub fn step(
        &mut self,
        actions: &[Action],
        autoreset: bool,
        out: StepOut<'_>,
    ) -> Result<(), EnvError> {
        let n = self.len();
        let m = self.obs_len();
        self.check_len("actions", actions.len(), n)?;
        self.check_len("obs", out.obs.len(), n * m)?;
        self.check_len("reward", out.reward.len(), n)?;
        self.check_len("terminated", out.terminated.len(), n)?;
        self.check_len("truncated", out.truncated.len(), n)?;
        for (i, a) in actions.iter().enumerate() {
            a.check()
                .map_err(|e| err("actions", format!("row {i}: `{}` {}", e.field, e.message)))?;
        }
        let one = |env: &mut Env,
                   a: &Action,
                   o: &mut [f32],
                   r: &mut f64,
                   te: &mut bool,
                   tr: &mut bool| {
            if autoreset && env.done {
                // Never fails: the configuration was checked when the environments were built.
                let _ = env.reset(None, o);
                (*r, *te, *tr) = (0.0, false, false);
            } else {
                let s = env.step(a, o);
                (*r, *te, *tr) = (s.reward, s.terminated, s.truncated);
            }
        };
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            self.envs
                .par_iter_mut()
                .zip(actions.par_iter())
                .zip(out.obs.par_chunks_mut(m))
                .zip(out.reward.par_iter_mut())
                .zip(out.terminated.par_iter_mut())
                .zip(out.truncated.par_iter_mut())
                .with_min_len(4)
                .for_each(|(((((env, a), o), r), te), tr)| one(env, a, o, r, te, tr));
        }
        #[cfg(not(feature = "rayon"))]
        {
            for (((((env, a), o), r), te), tr) in self
                .envs
                .iter_mut()
                .zip(actions)
                .zip(out.obs.chunks_mut(m))
                .zip(out.reward.iter_mut())
                .zip(out.terminated.iter_mut())
                .zip(out.truncated.iter_mut())
            {
                one(env, a, o, r, te, tr);
            }
        }
        Ok(())
    }
}
