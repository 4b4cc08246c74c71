//! The finite bounds of a surface's geometry and motion: every size,
//! position, amplitude and frequency a surface is given, in one place.
//!
//! The arm reaches about 1 m from its base; these bounds are a workspace of
//! metres, far beyond any surface the pad can touch, and far below the
//! magnitudes where parry's shape code squares a size into overflow (a
//! cylinder's `half_height_m = 1e200` panics inside parry).

use crate::params::{ParamError, number_text};

/// Largest size (m) of a surface: a radius, a half extent, a half height.
/// A sphere of 100 m radius departs from its tangent plane by
/// `0.12^2 / 200` = 0.07 mm across the paper's 0.24 m wipe, less than the
/// pad's 0.1 mm press: larger is a plane (`shape = "plane"`), and parry
/// projects points on it to ~1e-14 m.
pub const MAX_SIZE_M: f64 = 100.0;

/// Largest distance (m) of a surface position from the world origin (the
/// arm's base) along any axis: a surface's `position_m`, the wall's
/// `offset_m`, the task's points. 100 times the arm's reach leaves room for
/// the centre of a large sphere or cylinder (at most [`MAX_SIZE_M`] from its
/// surface) behind a surface the pad touches.
pub const MAX_POSITION_M: f64 = 100.0;

/// Largest amplitude (m) of a surface's motion, `|A|`: a surface that moves
/// more than the arm's reach leaves it; 1 m is already beyond it.
pub const MAX_AMPLITUDE_M: f64 = 1.0;

/// Largest frequency (Hz) of a surface's motion: 1 kHz is the default
/// control rate (`controller.control_dt_s` = 1 ms), so a faster vibration
/// is one no controller here can follow; the paper's wall moves at 1 Hz.
pub const MAX_FREQUENCY_HZ: f64 = 1e3;

/// Checks a size (m): finite, > 0 and at most [`MAX_SIZE_M`].
pub fn check_size(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 && value <= MAX_SIZE_M {
        Ok(value)
    } else {
        Err(ParamError::new(
            key,
            number_text(value),
            format!("finite, > 0 and at most {MAX_SIZE_M} m (the workspace)"),
        ))
    }
}

/// Checks a position (m, world): every coordinate finite and within
/// [`MAX_POSITION_M`] of the origin.
pub fn check_position(key: &str, value: [f64; 3]) -> Result<[f64; 3], ParamError> {
    if value
        .iter()
        .all(|c| c.is_finite() && c.abs() <= MAX_POSITION_M)
    {
        Ok(value)
    } else {
        Err(ParamError::new(
            key,
            format!("{value:?}"),
            format!(
                "finite, each coordinate within {MAX_POSITION_M} m of the origin (the workspace)"
            ),
        ))
    }
}

/// Checks a scalar offset (m): finite and within [`MAX_POSITION_M`].
pub fn check_offset(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value.abs() <= MAX_POSITION_M {
        Ok(value)
    } else {
        Err(ParamError::new(
            key,
            number_text(value),
            format!("finite and within {MAX_POSITION_M} m (the workspace)"),
        ))
    }
}

/// Checks a motion's signed amplitude (m): finite, `|A|` at most
/// [`MAX_AMPLITUDE_M`].
pub fn check_amplitude(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value.abs() <= MAX_AMPLITUDE_M {
        Ok(value)
    } else {
        Err(ParamError::new(
            key,
            number_text(value),
            format!("finite and between -{MAX_AMPLITUDE_M} and {MAX_AMPLITUDE_M} m"),
        ))
    }
}

/// Checks a motion's frequency (Hz): finite, >= 0 and at most
/// [`MAX_FREQUENCY_HZ`].
pub fn check_frequency(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && (0.0..=MAX_FREQUENCY_HZ).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(
            key,
            number_text(value),
            format!("finite, >= 0 and at most {MAX_FREQUENCY_HZ:e} Hz"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_values_are_refused_in_exponent_form() {
        let e = check_size("radius_m", 1e200).unwrap_err();
        assert_eq!(e.value, "1e200");
        let e = check_position("position_m", [0.0, 1e300, 0.0]).unwrap_err();
        assert!(e.value.contains("1e300"), "{e}");
        assert!(check_frequency("f", 1e300).unwrap_err().value == "1e300");
    }

    #[test]
    fn the_bounds_themselves_pass() {
        assert!(check_size("r", MAX_SIZE_M).is_ok());
        assert!(check_size("r", 0.0).is_err());
        assert!(check_position("p", [-MAX_POSITION_M; 3]).is_ok());
        assert!(check_offset("o", -MAX_POSITION_M).is_ok());
        assert!(check_amplitude("a", -MAX_AMPLITUDE_M).is_ok());
        assert!(check_amplitude("a", 1.01 * MAX_AMPLITUDE_M).is_err());
        assert!(check_frequency("f", -1.0).is_err());
        assert!(check_frequency("f", f64::NAN).is_err());
    }
}
