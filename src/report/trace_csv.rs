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
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v}")
    }
}

/// A [`TraceSink`] writing CSV to `W`: the header row, then one row per
/// kept step, through the `csv` crate's fixed-size buffer (8 KB) and
/// whatever buffer `W` has, so memory does not grow with the run.
pub struct CsvTraceSink<W: Write> {
    writer: csv::Writer<W>,
    record: csv::StringRecord,
}

impl<W: Write> CsvTraceSink<W> {
    /// A sink writing to `out`.
    pub fn new(out: W) -> Self {
        Self {
            writer: csv::WriterBuilder::new()
                .terminator(csv::Terminator::Any(b'\n'))
                .from_writer(out),
            record: csv::StringRecord::new(),
        }
    }
}

impl<W: Write> TraceSink for CsvTraceSink<W> {
    fn begin(&mut self, columns: &[Column]) -> std::io::Result<()> {
        self.writer
            .write_record(columns.iter().map(|c| c.name.as_str()))
            .map_err(std::io::Error::other)
    }

    fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        self.record.clear();
        for &v in values {
            self.record.push_field(&number_text(v));
        }
        self.writer
            .write_record(&self.record)
            .map_err(std::io::Error::other)
    }

    fn finish(&mut self) -> std::io::Result<()> {
        self.writer.flush()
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
