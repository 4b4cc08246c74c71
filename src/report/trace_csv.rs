//! `trace.csv` (written with the `csv` crate) and `trace.columns.json`
//! (the name, unit, frame and meaning of every column), both from the
//! trace's one column table ([`crate::sim::trace::base_groups`] and the
//! controller's columns).
//!
//! Numbers are written as Rust's shortest round-trip decimal text (`{}`),
//! the same text the earlier hand-written writer produced, except that a
//! negative zero is written as `0`.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

use serde::Serialize;

use crate::columns::Column;
use crate::sim::{Trace, TraceSink};

/// What `roll pitch yaw` (and their `_ref`) are, as `trace.columns.json` says.
pub const POSTURE_NOTE: &str = "roll, pitch, yaw (and roll_ref, pitch_ref, yaw_ref) are the components of the rotation vector of R_ref^T R in degrees (tool axes x, y = pad normal, z; R_ref = the task frame, the flush posture): axis times angle of the tool's rotation away from the reference. They are NOT roll-pitch-yaw (Euler) angles; `dynimp ik --rpy` keeps its URDF RPY convention (R = Rz(yaw) Ry(pitch) Rx(roll), rad).";

/// One number as trace text: shortest round-trip decimal, `-0` written as `0`.
pub fn number_text(v: f64) -> String {
    let mut out = Vec::new();
    push_number_text(&mut out, v);
    // Only ASCII is ever pushed.
    String::from_utf8(out).unwrap_or_default()
}

/// From this magnitude on Rust's `{}` takes std's own path. ryu and Rust
/// pick the same shortest digits except when the value lies exactly halfway
/// between two shortest candidates (ryu rounds the tie to even, Rust up:
/// 1.3085487957268623e15 is `...862.25`); that needs an ulp of at least
/// about 1/8, so |v| >= 2^49 = 5.6e14. 1e13 leaves a margin; no trace value
/// comes near it.
const TIES_POSSIBLE_FROM: f64 = 1e13;

/// Most digits of a shortest round-trip `f64` (17) plus slack.
const MAX_DIGITS: usize = 24;

/// Appends [`number_text`] of `v` to `out`, allocation-free: the digits
/// from `ryu` (the shortest round-trip digits, as Rust's `{}` finds them),
/// laid out as Rust's `{}` lays them out (never an exponent, no trailing
/// `.0`: `100`, `0.00001`); `NaN`, `inf`, `-inf` and magnitudes from
/// [`TIES_POSSIBLE_FROM`] on through Rust's `{}` itself.
pub fn push_number_text(out: &mut Vec<u8>, v: f64) {
    if v == 0.0 {
        out.push(b'0');
        return;
    }
    if !v.is_finite() || v.abs() >= TIES_POSSIBLE_FROM {
        // Writing to a Vec cannot fail.
        let _ = write!(out, "{v}");
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(v).as_bytes();
    let Some(e) = text.iter().position(|&c| c == b'e') else {
        // Plain decimal (1e-5 <= |v| < 1e16): Rust's text, but for the
        // `.0` ryu gives whole numbers.
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        return;
    };
    push_plain(out, &text[..e], parse_exponent(&text[e + 1..]));
}

/// Appends `mantissa` x 10^`exponent` (ryu's text before and after its
/// `e`: `-d.ddd` or `-d`) as Rust's `{}` lays it out.
fn push_plain(out: &mut Vec<u8>, mantissa: &[u8], exponent: i32) {
    let (negative, text) = match mantissa.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, mantissa),
    };
    // The value is 0.D x 10^point with D the significant digits.
    let mut digits = [0u8; MAX_DIGITS];
    let mut len = 0;
    let mut point = exponent;
    let mut before_point = true;
    for &c in text {
        if c == b'.' {
            before_point = false;
            continue;
        }
        if len == 0 && c == b'0' {
            if !before_point {
                point -= 1;
            }
            continue;
        }
        digits[len] = c;
        len += 1;
        if before_point {
            point += 1;
        }
    }
    while len > 0 && digits[len - 1] == b'0' {
        len -= 1;
    }
    let digits = &digits[..len];
    if negative {
        out.push(b'-');
    }
    if point <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', point.unsigned_abs() as usize));
        out.extend_from_slice(digits);
    } else if point as usize >= len {
        out.extend_from_slice(digits);
        out.extend(std::iter::repeat_n(b'0', point as usize - len));
    } else {
        let (int, frac) = digits.split_at(point as usize);
        out.extend_from_slice(int);
        out.push(b'.');
        out.extend_from_slice(frac);
    }
}

/// The decimal exponent after ryu's `e` (ASCII digits, maybe a `-`).
fn parse_exponent(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |acc, &c| acc * 10 + i32::from(c - b'0'))
}

/// A [`TraceSink`] writing CSV to `W`: the header row (through the `csv`
/// crate), then one row per kept step written straight to `W` through one
/// reused line buffer: a number never needs CSV quoting (digits, `.`, `-`,
/// `NaN`, `inf`), so the bytes are those the `csv` crate writes, and memory
/// does not grow with the run.
pub struct CsvTraceSink<W: Write> {
    out: W,
    line: Vec<u8>,
}

impl<W: Write> CsvTraceSink<W> {
    /// A sink writing to `out`.
    pub fn new(out: W) -> Self {
        Self {
            out,
            line: Vec::new(),
        }
    }
}

impl<W: Write> TraceSink for CsvTraceSink<W> {
    fn begin(&mut self, columns: &[Column]) -> std::io::Result<()> {
        let mut header = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        header
            .write_record(columns.iter().map(|c| c.name.as_str()))
            .map_err(std::io::Error::other)?;
        let header = header
            .into_inner()
            .map_err(|e| std::io::Error::other(e.into_error()))?;
        self.out.write_all(&header)
    }

    fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        self.line.clear();
        for (k, &v) in values.iter().enumerate() {
            if k > 0 {
                self.line.push(b',');
            }
            push_number_text(&mut self.line, v);
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    fn finish(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Writes an in-memory `trace` as CSV to `out` (the same text as the
/// [`CsvTraceSink`] a run streams to).
pub fn write_trace<W: Write>(trace: &Trace, out: W) -> std::io::Result<()> {
    let mut sink = CsvTraceSink::new(out);
    sink.begin(&trace.columns)?;
    for row in trace.rows() {
        sink.row(row)?;
    }
    sink.finish()
}

/// The `trace.csv` of a run folder `dir`, opened for streaming.
pub fn create_trace_csv(dir: &Path) -> std::io::Result<CsvTraceSink<BufWriter<fs::File>>> {
    Ok(CsvTraceSink::new(BufWriter::new(fs::File::create(
        dir.join(TRACE_FILE),
    )?)))
}

/// The trace's file name in a run folder.
pub const TRACE_FILE: &str = "trace.csv";

/// The document `trace.columns.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ColumnsDoc<'a> {
    /// The file the columns describe.
    pub file: &'static str,
    /// What the posture columns are.
    pub posture_note: &'static str,
    /// Every column, in the CSV's order.
    pub columns: &'a [Column],
}

/// The text of `trace.columns.json` for `trace`.
pub fn columns_json(trace: &Trace) -> String {
    let doc = ColumnsDoc {
        file: "trace.csv",
        posture_note: POSTURE_NOTE,
        columns: &trace.columns,
    };
    serde_json::to_string_pretty(&doc).expect("the column table serialises") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random `f64` bit patterns checked against Rust's own `{}` (each a
    /// few hundred ns: well under a second).
    const RANDOM_PATTERNS: usize = 200_000;

    /// The reference: Rust's `{}` text, `-0` as `0`.
    fn rust_text(v: f64) -> String {
        if v == 0.0 { "0".into() } else { format!("{v}") }
    }

    #[test]
    fn number_text_is_rusts_shortest_text() {
        let mut special = vec![
            0.0,
            -0.0,
            1.0,
            -1.5,
            1e-5,
            0.1,
            100.0,
            1e20,
            1e21,
            1e-7,
            123456789.0,
            0.30000000000000004,
            // A tie between two shortest candidates (ryu and Rust differ).
            1.3085487957268623e15,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        special.extend((-30..=30).map(|e| 10f64.powi(e)));
        special.extend((-30..=30).map(|e| -2.5 * 10f64.powi(e)));
        for v in special {
            assert_eq!(number_text(v), rust_text(v), "{:e}", v);
        }
        // splitmix64 over every bit pattern class (subnormals, NaNs included).
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..RANDOM_PATTERNS {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            let v = f64::from_bits(z);
            assert_eq!(number_text(v), rust_text(v), "{:e}", v);
            // Values of a trace's magnitudes too: random mantissas near 1.
            let w = (v.to_bits() >> 12) as f64 / (1u64 << 52) as f64 * 10.0 - 5.0;
            assert_eq!(number_text(w), rust_text(w), "{:e}", w);
        }
    }
}
