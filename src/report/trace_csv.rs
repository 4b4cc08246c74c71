//! `trace.csv` (written with the `csv` crate) and `trace.columns.json`
//! (the name, unit, frame and meaning of every column), both from the
//! trace's one column table ([`crate::sim::trace::base_groups`] and the
//! controller's columns).
//!
//! Numbers are written as Rust's shortest round-trip decimal text (`{}`),
//! the same text the earlier hand-written writer produced, except that a
//! negative zero is written as `0`.

use std::fs;
use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::columns::Column;
use crate::sim::{RunOutput, Trace};

/// What `roll pitch yaw` (and their `_ref`) are, as `trace.columns.json` says.
pub const POSTURE_NOTE: &str = "roll, pitch, yaw (and roll_ref, pitch_ref, yaw_ref) are the components of the rotation vector of R_ref^T R in degrees (tool axes x, y = pad normal, z; R_ref = the task frame, the flush posture): axis times angle of the tool's rotation away from the reference. They are NOT roll-pitch-yaw (Euler) angles; `dynimp ik --rpy` keeps its URDF RPY convention (R = Rz(yaw) Ry(pitch) Rx(roll), rad).";

/// One number as trace text: shortest round-trip decimal, `-0` written as `0`.
pub fn number_text(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v}")
    }
}

/// Writes `trace` as CSV to `out`: the header row, then one row per kept step.
pub fn write_trace<W: Write>(trace: &Trace, out: W) -> csv::Result<()> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out);
    w.write_record(trace.names())?;
    let mut record =
        csv::StringRecord::with_capacity(trace.columns.len() * 12, trace.columns.len());
    for row in trace.rows() {
        record.clear();
        for &v in row {
            record.push_field(&number_text(v));
        }
        w.write_record(&record)?;
    }
    w.flush()?;
    Ok(())
}

/// Writes the run's trace as CSV to `path`.
pub fn write_trace_csv(output: &RunOutput, path: &Path) -> std::io::Result<()> {
    let file = std::io::BufWriter::new(fs::File::create(path)?);
    write_trace(&output.trace, file).map_err(std::io::Error::other)
}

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

/// Writes `trace.columns.json` for the run's trace to `path`.
pub fn write_columns_json(output: &RunOutput, path: &Path) -> std::io::Result<()> {
    fs::write(path, columns_json(&output.trace))
}
