//! wallwheel for JavaScript: the wasm-bindgen bindings behind the `wallwheel` npm package
//! (`js/`, built by `npm --prefix js run build`).
//!
//! Everything here converts between JS values and the library's types and calls the library;
//! no physics lives here. Settings and controls are read through the library's serde, so a key
//! the library adds needs no change here. Every bad input throws an `Error` whose message names
//! the field (`` `settings.mass` = -1: must be in [1, 1e6] (kg) ``) and whose `field` property
//! holds it (`"settings.mass"`).
//!
//! Two wasm modules are built from this crate, one a feature: `game` (the package's `wallwheel`
//! entry: cars, fleets, grounds, presets, settings; what a game loads) and `files` (its
//! `wallwheel/files` entry: `runScenario` and `meshFile`, the TOML and glTF/OBJ readers, which
//! are most of the code, so that a game does not load them). The helpers below serve both.
//!
//! Conventions are the library's: right-handed, +Y up; vehicle frame +Z forward, +Y up, +X left;
//! heading 0 faces +Z, π/2 faces +X; steering + turns left; SI units, angles in radians; wheels 0
//! front-left, 1 front-right, 2 rear-left, 3 rear-right.

// A module built with one of the features uses some of the helpers only.
#![cfg_attr(not(all(feature = "game", feature = "files")), allow(dead_code))]

#[cfg(feature = "files")]
pub mod files;
#[cfg(feature = "game")]
pub mod game;

use js_sys::{Array, Object, Reflect};
use wallwheel::{Surface, SurfaceKind};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

// ---------------------------------------------------------------------------------------------
// Errors

/// An `Error` whose message starts with the field in backquotes and whose `field` property is
/// the field's name.
pub(crate) fn named(field: &str, message: impl core::fmt::Display) -> JsValue {
    let e = js_sys::Error::new(&format!("`{field}`: {message}"));
    let _ = Reflect::set(&e, &"field".into(), &field.into());
    e.into()
}

/// A value out of its range: `` `field` = value: must be expected ``.
pub(crate) fn out_of_range(field: &str, value: impl core::fmt::Display, expected: &str) -> JsValue {
    let e = js_sys::Error::new(&format!("`{field}` = {value}: must be {expected}"));
    let _ = Reflect::set(&e, &"field".into(), &field.into());
    e.into()
}

/// A JS value as an error message shows it: strings quoted, at most 40 characters.
pub(crate) fn shown(v: &JsValue) -> String {
    let s = if let Some(s) = v.as_string() {
        format!("\"{s}\"")
    } else if let Some(x) = v.as_f64() {
        format!("{x}")
    } else if v.is_undefined() {
        "undefined".into()
    } else if v.is_null() {
        "null".into()
    } else if Array::is_array(v) {
        "an array".into()
    } else if v.is_object() {
        "an object".into()
    } else {
        format!("{v:?}")
    };
    wallwheel::text::one_line(&s)
}

// ---------------------------------------------------------------------------------------------
// Arguments: taken as `JsValue`s and checked here, because wasm-bindgen's own conversions of a
// `&str` or `&[u8]` parameter do not check the value's type (a number given for a string reads
// past the module's memory and traps).

/// A string argument, or an error naming `field`.
pub(crate) fn string_arg(v: &JsValue, field: &str) -> Result<String, JsValue> {
    v.as_string()
        .ok_or_else(|| named(field, format!("must be a string, got {}", shown(v))))
}

/// A Uint8Array argument's bytes, or an error naming `field`.
pub(crate) fn bytes_arg(v: &JsValue, field: &str) -> Result<Vec<u8>, JsValue> {
    v.dyn_ref::<js_sys::Uint8Array>()
        .map(|a| a.to_vec())
        .ok_or_else(|| named(field, format!("must be a Uint8Array, got {}", shown(v))))
}

// ---------------------------------------------------------------------------------------------
// Reading plain JS objects

/// `v` as a plain object (`undefined`/`null` give `None`), or an error naming `field`.
pub(crate) fn object(v: &JsValue, field: &str) -> Result<Option<Object>, JsValue> {
    if v.is_undefined() || v.is_null() {
        Ok(None)
    } else if v.is_object() && !Array::is_array(v) && !v.is_function() {
        Ok(Some(v.clone().unchecked_into()))
    } else {
        Err(named(field, format!("must be an object, got {}", shown(v))))
    }
}

/// Error on a key of `obj` that is not in `allowed` (a typo would otherwise be ignored).
pub(crate) fn check_keys(obj: &Object, allowed: &[&str], field: &str) -> Result<(), JsValue> {
    for k in Object::keys(obj).iter() {
        let key = k.as_string().unwrap_or_default();
        if !allowed.contains(&key.as_str()) {
            return Err(named(
                &format!("{field}.{key}"),
                format!("unknown key: expected one of {}", allowed.join(", ")),
            ));
        }
    }
    Ok(())
}

pub(crate) fn get(obj: &Object, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

/// An optional number: `undefined` gives `default`; anything but a finite number is an error.
pub(crate) fn number(obj: &Object, key: &str, field: &str, default: f64) -> Result<f64, JsValue> {
    let v = get(obj, key);
    if v.is_undefined() {
        return Ok(default);
    }
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(named(
            &format!("{field}.{key}"),
            format!("must be a finite number, got {}", shown(&v)),
        )),
    }
}

/// An optional string.
pub(crate) fn string(obj: &Object, key: &str, field: &str) -> Result<Option<String>, JsValue> {
    let v = get(obj, key);
    if v.is_undefined() {
        return Ok(None);
    }
    string_arg(&v, &format!("{field}.{key}")).map(Some)
}

/// A whole number in `[lo, hi]`.
pub(crate) fn whole(v: &JsValue, field: &str, lo: usize, hi: usize) -> Result<usize, JsValue> {
    match v.as_f64() {
        Some(x) if x.fract() == 0.0 && x >= lo as f64 && x <= hi as f64 => Ok(x as usize),
        _ => Err(out_of_range(
            field,
            shown(v),
            &format!("a whole number in [{lo}, {hi}]"),
        )),
    }
}

// ---------------------------------------------------------------------------------------------
// Grounds

/// A surface from `surface` (a name) and `friction` (overrides the kind's typical value).
pub(crate) fn surface_from(o: &Object, field: &str) -> Result<Surface, JsValue> {
    let mut s = Surface::ASPHALT;
    if let Some(name) = string(o, "surface", field)? {
        s = SurfaceKind::from_name(&name)
            .ok_or_else(|| {
                named(
                    &format!("{field}.surface"),
                    format!(
                        "unknown surface \"{}\": expected one of {}",
                        wallwheel::text::one_line(&name),
                        SurfaceKind::ALL.map(|k| k.name()).join(", ")
                    ),
                )
            })?
            .surface();
    }
    let f = number(o, "friction", field, s.friction)?;
    if !(0.0..=10.0).contains(&f) {
        return Err(out_of_range(&format!("{field}.friction"), f, "in [0, 10]"));
    }
    s.friction = f;
    Ok(s)
}

pub(crate) fn set(o: &Object, key: &str, v: &JsValue) {
    let _ = Reflect::set(o, &JsValue::from_str(key), v);
}

pub(crate) fn hex(h: u64) -> String {
    format!("{h:016x}")
}
