//! The one error for a bad parameter, and the checks that produce it.
//!
//! Every layer validates its own parameters once, when it is built, and
//! reports a [`ParamError`] naming the dotted scenario key (for example
//! `wall.stiffness_n_per_m`), the value given and what it must be. The
//! scenario layer adds the file name; nothing else rewraps it.

use std::fmt;

use crate::math::Vec3;

/// Longest value text (characters) an error echoes; longer values are cut,
/// so that a huge value cannot make a huge error line.
pub const MAX_VALUE_CHARS: usize = 80;

/// Largest scenario or URDF file read (bytes, 16 MB): the built-in files
/// are a few kB; a bigger file is a mistake (or `/dev/zero`).
pub const MAX_INPUT_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Reads a regular file of at most [`MAX_INPUT_FILE_BYTES`] as UTF-8 text,
/// through a limited reader, so that a device (`/dev/zero`), a FIFO or a
/// huge file is refused instead of read without end.
pub fn read_limited(path: &std::path::Path) -> std::io::Result<String> {
    String::from_utf8(read_limited_bytes(path)?)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()))
}

/// [`read_limited`] without the UTF-8 decoding (mesh files).
pub fn read_limited_bytes(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::other(
            "not a regular file (a device, FIFO or folder is not read)",
        ));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(MAX_INPUT_FILE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_FILE_BYTES {
        return Err(std::io::Error::other(format!(
            "larger than {MAX_INPUT_FILE_BYTES} bytes (16 MB)"
        )));
    }
    Ok(bytes)
}

/// Norm below which a direction (a normal, an axis) counts as zero.
pub const MIN_DIRECTION_NORM: f64 = 1e-12;

/// A parameter outside its domain.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamError {
    /// The dotted scenario key (`physics.dt`, `controller.kp[2]`).
    pub key: String,
    /// The value given, as text (cut to [`MAX_VALUE_CHARS`]).
    pub value: String,
    /// What it must be ("finite and > 0").
    pub requirement: String,
}

impl ParamError {
    /// A bad value of `key`; `value` is cut to [`MAX_VALUE_CHARS`] characters.
    pub fn new(
        key: impl Into<String>,
        value: impl fmt::Display,
        requirement: impl Into<String>,
    ) -> Self {
        Self {
            key: key.into(),
            value: clip_value(&value.to_string()),
            requirement: requirement.into(),
        }
    }

    /// The same error under `prefix.` (a table's checks report their own
    /// keys; the caller knows the table's name).
    pub fn under(mut self, prefix: &str) -> Self {
        if !prefix.is_empty() {
            self.key = format!("{prefix}.{}", self.key);
        }
        self
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is invalid: it must be {}",
            self.key, self.value, self.requirement
        )
    }
}

impl std::error::Error for ParamError {}

/// A bad input file (a scenario, a sweep): names the file, the key and the
/// value, on one line. The scenario layer's `ScenarioError` and the sweep
/// layer's `SweepError` are this type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {key} = {value}: {message}")]
pub struct FileKeyError {
    /// The file (a sweep's run: `FILE: run N (...)`).
    pub file: String,
    /// The offending key (dotted path), `(line N)` or `(file)`.
    pub key: String,
    /// The offending value, as text.
    pub value: String,
    /// What is wrong.
    pub message: String,
}

impl FileKeyError {
    /// An error of `file` at `key` = `value`.
    pub fn new(file: &str, key: &str, value: &str, message: String) -> Self {
        Self {
            file: file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            message,
        }
    }

    /// A parameter error of the file `file` (a path's `display()`, or a
    /// scenario's origin).
    pub fn param(file: impl std::fmt::Display, e: ParamError) -> Self {
        Self {
            file: file.to_string(),
            key: e.key,
            value: e.value,
            message: format!("it must be {}", e.requirement),
        }
    }
}

/// `text` cut to [`MAX_VALUE_CHARS`] characters, with an ellipsis when cut.
pub fn clip_value(text: &str) -> String {
    clip_text(text, MAX_VALUE_CHARS)
}

/// `text` on one line: line breaks written as `\n`, `\r`.
pub fn one_line(text: &str) -> String {
    text.replace('\r', "\\r").replace('\n', "\\n")
}

/// `text` on one line ([`one_line`]), cut to `max` characters, with an
/// ellipsis when cut.
pub fn clip_text(text: &str, max: usize) -> String {
    let text = &one_line(text);
    if text.chars().count() <= max {
        text.to_string()
    } else {
        let head: String = text.chars().take(max).collect();
        format!("{head}...")
    }
}

/// A number as an error shows it: Rust's shortest text, in exponent form
/// for magnitudes of 1e16 and above or below 1e-5 (`1e300`, not 301
/// digits; `1e-300`, not 300 zeros), where the plain text would be
/// unreadable or cut.
pub fn number_text(value: f64) -> String {
    let a = value.abs();
    if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// Checks a scalar is finite and returns it.
pub fn check_finite(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::new(key, number_text(value), "finite"))
    }
}

/// Checks a scalar is finite and >= 0 (stiffness, damping, frequency, ...).
pub fn check_nonneg(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(key, number_text(value), "finite and >= 0"))
    }
}

/// Checks a scalar is finite and > 0 (a time step, a frequency cut-off, ...).
pub fn check_positive(key: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(
            key,
            number_text(value),
            "finite and positive (> 0)",
        ))
    }
}

/// Checks every entry of a slice is finite; the error names `key[i]`.
pub fn check_all_finite(key: &str, values: &[f64]) -> Result<(), ParamError> {
    match values.iter().position(|c| !c.is_finite()) {
        Some(i) => Err(ParamError::new(
            format!("{key}[{i}]"),
            number_text(values[i]),
            "finite",
        )),
        None => Ok(()),
    }
}

/// Checks a 3-vector is finite (and, if `direction`, not zero) and returns it.
pub fn check_vector(key: &str, value: [f64; 3], direction: bool) -> Result<Vec3, ParamError> {
    let v = Vec3::from(value);
    let ok = v.iter().all(|c| c.is_finite()) && (!direction || v.norm() > MIN_DIRECTION_NORM);
    if ok {
        Ok(v)
    } else {
        let requirement = if direction {
            "finite and non-zero"
        } else {
            "finite"
        };
        Err(ParamError::new(key, format!("{value:?}"), requirement))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_cut() {
        let e = ParamError::new("task.force_n", "x".repeat(10_000), "short");
        assert_eq!(e.value.chars().count(), MAX_VALUE_CHARS + 3);
        assert!(e.to_string().len() < 200);
    }

    #[test]
    fn prefix_is_dotted() {
        let e = check_nonneg("mu_static", -1.0)
            .unwrap_err()
            .under("wall.friction");
        assert_eq!(e.key, "wall.friction.mu_static");
        assert_eq!(e.value, "-1");
    }

    #[test]
    fn huge_and_tiny_values_are_shown_in_exponent_form() {
        assert_eq!(
            check_positive("wall.offset_m", -1e300).unwrap_err().value,
            "-1e300"
        );
        assert_eq!(check_nonneg("k", -1e-300).unwrap_err().value, "-1e-300");
        assert_eq!(number_text(0.37), "0.37");
        assert_eq!(number_text(1e5), "100000");
        assert_eq!(number_text(0.0), "0");
        assert_eq!(number_text(f64::INFINITY), "inf");
    }

    #[test]
    fn zero_direction_is_refused() {
        assert!(check_vector("wall.normal", [0.0; 3], true).is_err());
        assert!(check_vector("wall.point_m", [0.0; 3], false).is_ok());
        let e = check_all_finite("kd", &[1.0, f64::NAN]).unwrap_err();
        assert_eq!(e.key, "kd[1]");
    }
}
