//! The writers of run outputs: `scenario.resolved.toml` and `robot.urdf`,
//! `trace.csv` and `trace.columns.json` ([`trace_csv`]), `summary.json`
//! ([`summary_file`], also read back by the sweep), the figures
//! ([`figures`], drawn by [`plot`]), the replay page ([`replay`]), the
//! before/after comparison's table ([`compare`]) and the paper
//! reproduction's report ([`reproduce`]). Nothing here runs a simulation:
//! the runs are made by [`crate::study`].
//!
//! Everything is written into a temporary sibling folder that is renamed
//! onto the output folder only when complete ([`out_dir`]), so a failure
//! never leaves a half-written output behind; a run streams its trace into
//! that folder as it goes.

pub mod compare;
pub mod figures;
pub mod out_dir;
pub mod plot;
pub mod raster;
pub mod replay;
pub mod reproduce;
pub mod summary_file;
pub mod trace_csv;

use serde::Serialize;

/// Provenance of a run, added to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

pub use out_dir::{
    OUTPUT_MARKER, OutputKind, Staged, check_output_dir, check_writable, host_name, stage,
    staging_owner, write_atomically,
};
pub use summary_file::{RunStatus, SummaryFile};

/// Which of a run's files [`crate::study::run_into`] writes besides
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
