//! Checks of single values, each failing with the value's place.
//!
//! Every number reaches the shader as an f32 literal, so "valid" means
//! finite and within f32's range, not just finite in f64.

use super::LowerError;
use super::place::Place;
use crate::scene::Vec3;
use glam::DVec3;

pub(crate) const AXES: [&str; 3] = ["x", "y", "z"];

/// A finite number that fits an f32.
pub(crate) fn number(place: &Place, v: f64) -> Result<f64, LowerError> {
    describe(v).map_or(Ok(v), |problem| Err(place.error(format!("{} {problem}", show(v)))))
}

/// A number for a message: `1e300`, not three hundred digits.
pub(crate) fn show(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) { format!("{v}") } else { format!("{v:e}") }
}

/// What is wrong with a number, if anything.
fn describe(v: f64) -> Option<String> {
    if !v.is_finite() {
        Some("is not a finite number".into())
    } else if v.abs() > f32::MAX as f64 {
        Some(format!("is too large for the shader's 32-bit floats (at most {:e})", f32::MAX))
    } else {
        None
    }
}

/// Three numbers; a bad one is pointed at by its own place.
pub(crate) fn vector(place: &Place, v: Vec3) -> Result<DVec3, LowerError> {
    let v = DVec3::new(v.0, v.1, v.2);
    for (i, axis) in AXES.iter().enumerate() {
        if let Some(problem) = describe(v[i]) {
            return Err(place.component(i).error(format!("{axis} is {}, which {problem}", show(v[i]))));
        }
    }
    Ok(v)
}

/// A vector of non-zero length, normalised.
pub(crate) fn direction(place: &Place, v: Vec3) -> Result<DVec3, LowerError> {
    let v = vector(place, v)?;
    v.try_normalize().filter(|_| v.length() > 1e-12).ok_or_else(|| {
        place.error(format!("({}, {}, {}) has zero length, so it gives no direction", show(v.x), show(v.y), show(v.z)))
    })
}

/// A colour: every component in [0, ∞).
pub(crate) fn color(place: &Place, v: Vec3) -> Result<DVec3, LowerError> {
    let c = vector(place, v)?;
    match (0..3).find(|&i| c[i] < 0.0) {
        Some(i) => {
            Err(place.component(i).error(format!("{} is {}; colour components must be >= 0", AXES[i], show(c[i]))))
        }
        None => Ok(c),
    }
}

/// A number > 0, large enough that f32 does not flush it to zero.
pub(crate) fn positive(place: &Place, v: f64) -> Result<f64, LowerError> {
    let v = number(place, v)?;
    if v <= 0.0 {
        Err(place.error(format!("{} must be > 0", show(v))))
    } else if v < f32::MIN_POSITIVE as f64 {
        Err(place.error(format!("{} is too small for the shader's 32-bit floats", show(v))))
    } else {
        Ok(v)
    }
}

pub(crate) fn non_negative(place: &Place, v: f64) -> Result<f64, LowerError> {
    let v = number(place, v)?;
    if v < 0.0 { Err(place.error(format!("{} must be >= 0", show(v)))) } else { Ok(v) }
}
