//! Run outputs on disk: `scenario.resolved.toml`, `trace.csv`, `summary.json`.
//!
//! Everything is written into a temporary sibling folder that is renamed
//! onto the output folder only when complete, so a failure never leaves a
//! half-written output behind.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::scenario::Scenario;
use crate::sim::{RunOutput, RunSummary, trace_columns};

/// Provenance of a run, added to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// The scenario's name (file stem).
    pub scenario: String,
    /// The dynimp version.
    pub dynimp_version: String,
    /// The git commit of the source tree, or null.
    pub git_commit: Option<String>,
}

/// `summary.json`: provenance plus the run's summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    /// Provenance keys.
    #[serde(flatten)]
    pub provenance: &'a Provenance,
    /// The run's own keys.
    #[serde(flatten)]
    pub run: &'a RunSummary,
}

/// Writes the trace as CSV (header row, then one row per kept step).
pub fn write_trace_csv(output: &RunOutput, path: &Path) -> std::io::Result<()> {
    let mut w = BufWriter::new(fs::File::create(path)?);
    writeln!(w, "{}", trace_columns().join(","))?;
    for row in output.trace.rows() {
        let mut first = true;
        for v in row {
            if !first {
                w.write_all(b",")?;
            }
            first = false;
            write!(w, "{v}")?;
        }
        w.write_all(b"\n")?;
    }
    w.flush()
}

/// Writes a run's files into `dir` atomically (replacing an existing `dir`).
pub fn write_run(
    dir: &Path,
    scenario: &Scenario,
    output: &RunOutput,
    provenance: &Provenance,
) -> std::io::Result<()> {
    let tmp = temporary_sibling(dir);
    let result = (|| {
        fs::create_dir_all(&tmp)?;
        fs::write(tmp.join("scenario.resolved.toml"), scenario.resolved_toml())?;
        write_trace_csv(output, &tmp.join("trace.csv"))?;
        let summary = Summary {
            provenance,
            run: &output.summary,
        };
        let json = serde_json::to_string_pretty(&summary).map_err(std::io::Error::other)?;
        fs::write(tmp.join("summary.json"), json + "\n")?;
        if dir.exists() {
            fs::remove_dir_all(dir)?;
        }
        fs::rename(&tmp, dir)
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    result
}

/// A not-yet-existing folder beside `dir` for staging its contents.
fn temporary_sibling(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}
