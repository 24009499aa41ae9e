//! # race
//!
//! The simulation of the wallwheel racing game, with no window, no clock and no graphics
//! dependency: the circuit ([`track`]: centre line, barriers, surfaces, terrain), the drivers
//! ([`driver`]: the computer's pure-pursuit driver and the keyboard mapping), the Rapier world
//! of the cars' chassis, the barriers and the props ([`world`]), the race itself ([`race`]: rules, laps, timing, resets),
//! the ghost of the best lap ([`ghost`]) and the skid marks ([`skids`]), all stepped at a fixed
//! [`DT`]. The game (`crates/racer`) draws it and feeds it the player's input. It builds natively
//! and for wasm32, and a race is bit-identical on both.
//!
//! Conventions are the library's: right-handed, +Y up; vehicle +Z forward, +X left; heading
//! about +Y (0 faces +Z); steering + turns left; SI units.

pub mod driver;
pub mod env;
pub mod figure8;
pub mod ghost;
pub mod race;
pub mod skids;
pub mod track;
pub mod world;

pub use race::{
    Car, Difficulty, Pilot, Pose, Race, RaceError, RaceSetup, Stats, COUNTDOWN, DT, LAPS, MAX_LAPS,
};
