//! # racer
//!
//! A small racing game on the [`wallwheel`] physics: a hilly circuit with kerbs, grass and
//! barriers, the player against computer drivers, three laps. This library is the game's
//! simulation, with no window and no clock: the track ([`track`]), the drivers ([`driver`]),
//! car–barrier and car–car collisions ([`collide`]) and the race itself ([`race`]), stepped at
//! a fixed [`race::DT`]. The binary (`src/main.rs`) adds the window, input, camera and drawing
//! with macroquad, natively and in the browser.
//!
//! Conventions are the library's: right-handed, +Y up; vehicle +Z forward, +X left; heading
//! about +Y (0 faces +Z); steering + turns left; SI units.

pub mod collide;
pub mod driver;
pub mod ghost;
pub mod options;
pub mod race;
pub mod skids;
pub mod track;
