//! Run outputs on disk: `scenario.resolved.toml` and `robot.urdf`, `trace.csv`
//! and `trace.columns.json` ([`trace_csv`]),
//! `summary.json` and the figures ([`figures`], drawn by [`plot`]); the
//! before/after comparison ([`compare`]) and the paper reproduction
//! ([`reproduce`]).
//!
//! Everything is written into a temporary sibling folder that is renamed
//! onto the output folder only when complete, so a failure never leaves a
//! half-written output behind; a run ([`run_dir`]) streams its trace into
//! that folder as it goes.

pub mod batch;
pub mod compare;
pub mod figures;
pub mod out_dir;
pub mod plot;
pub mod raster;
pub mod replay;
pub mod reproduce;
pub mod run_dir;
pub mod trace_csv;

use serde::Serialize;

use crate::sim::{RunOutput, RunSummary};

/// Provenance of a run, added to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// The scenario's name (file stem).
    pub scenario: String,
    /// The dynimp version.
    pub dynimp_version: String,
    /// The git commit of the build ([`git_commit`]).
    pub git_commit: Option<String>,
}

impl Provenance {
    /// The provenance of a run of `scenario` by this build, in this checkout.
    pub fn current(scenario: &str) -> Self {
        Self {
            scenario: scenario.to_string(),
            dynimp_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: git_commit(),
        }
    }
}

/// The git commit this binary was built from (`<hash>`, `<hash>-dirty` or
/// `unknown`), fixed at build time ([`crate::PROVENANCE`]); always `Some`.
pub fn git_commit() -> Option<String> {
    Some(crate::PROVENANCE.git_commit.to_string())
}

/// A table number: four significant digits, `-` for null.
pub fn fmt_number(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(0.0) => "0".into(),
        Some(v) if v.fract() == 0.0 && v.abs() < 1e9 => format!("{v:.0}"),
        Some(v) if v.abs() >= 1e4 || v.abs() < 1e-2 => format!("{v:.3e}"),
        Some(v) => format!("{v:.4}"),
    }
}

/// `summary.json`: provenance plus the run's summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    /// Provenance keys.
    #[serde(flatten)]
    pub provenance: &'a Provenance,
    /// `failed` for a run that stopped at a run-time error (absent for a
    /// run that reached its end).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub status: Option<&'a str>,
    /// The run-time error of a failed run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<&'a str>,
    /// The run's own keys.
    #[serde(flatten)]
    pub run: &'a RunSummary,
}

pub use out_dir::{
    OUTPUT_MARKER, OutputKind, check_output_dir, check_writable, host_name, staging_owner,
    write_atomically,
};
pub use run_dir::{RunDirError, RunWritten, run_into};

/// Which of a run's files [`run_into`] writes besides
/// `scenario.resolved.toml` and `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunFiles {
    /// `trace.csv` and `trace.columns.json`.
    pub trace: bool,
    /// The figures ([`figures::FigureKind::ALL`]), each as `<name>.svg`
    /// and `<name>.png`.
    pub plots: bool,
}

impl Default for RunFiles {
    fn default() -> Self {
        Self {
            trace: true,
            plots: true,
        }
    }
}

/// The text of `summary.json`.
pub fn summary_json(output: &RunOutput, provenance: &Provenance) -> String {
    summary_json_with_error(output, provenance, None)
}

/// The text of `summary.json`, with `status: "failed"` and the `error`
/// when the run stopped at one.
pub fn summary_json_with_error(
    output: &RunOutput,
    provenance: &Provenance,
    error: Option<&str>,
) -> String {
    let summary = Summary {
        provenance,
        status: error.map(|_| "failed"),
        error,
        run: &output.summary,
    };
    serde_json::to_string_pretty(&summary).expect("a summary serialises") + "\n"
}
