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
pub mod plot;
pub mod raster;
pub mod replay;
pub mod reproduce;
pub mod run_dir;
pub mod trace_csv;

use std::fs;
use std::path::{Path, PathBuf};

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

/// Name of the marker file in every folder dynimp writes: only a folder
/// holding it (or an empty one) is ever replaced.
pub const OUTPUT_MARKER: &str = ".dynimp-output";

/// Checks that `dir` may be (re)written: it does not exist, or it is an
/// empty folder, or a folder dynimp wrote before (it holds
/// [`OUTPUT_MARKER`]); and it is neither the working directory nor one of
/// its parents. Returns a message naming the folder otherwise.
pub fn check_output_dir(dir: &Path) -> Result<(), String> {
    if !dir.exists() {
        return Ok(());
    }
    let shown = dir.display();
    if !dir.is_dir() {
        return Err(format!("--out {shown}: exists and is not a folder"));
    }
    if let (Ok(d), Ok(cwd)) = (
        dir.canonicalize(),
        std::env::current_dir().and_then(|c| c.canonicalize()),
    ) && cwd.starts_with(&d)
    {
        return Err(format!(
            "--out {shown}: is the working directory or one of its parents"
        ));
    }
    let empty = fs::read_dir(dir)
        .map(|mut it| it.next().is_none())
        .unwrap_or(false);
    if empty || dir.join(OUTPUT_MARKER).is_file() {
        Ok(())
    } else {
        Err(format!(
            "--out {shown}: exists and was not written by dynimp (no {OUTPUT_MARKER} in it); refusing to replace it"
        ))
    }
}

/// Checks before a run that `dir` can be written: its nearest existing
/// ancestor (the folder the staging folder goes into, or the one it will be
/// created under) takes a probe file. Returns a message naming `--out`
/// otherwise. Creates nothing that stays.
pub fn check_writable(dir: &Path) -> Result<(), String> {
    let shown = dir.display();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut base = parent.as_path();
    while !base.exists() {
        match base.parent() {
            Some(p) if !p.as_os_str().is_empty() => base = p,
            _ => {
                base = Path::new(".");
                break;
            }
        }
    }
    if !base.is_dir() {
        return Err(format!("--out {shown}: {} is not a folder", base.display()));
    }
    let probe = base.join(format!(
        ".dynimp-write-probe-{}-{}",
        host_name(),
        std::process::id()
    ));
    match fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(format!(
            "--out {shown}: cannot write in {}: {e}",
            base.display()
        )),
    }
}

/// This host's name (`/proc/sys/kernel/hostname`, `$HOSTNAME`, or
/// `localhost`), with anything but `[A-Za-z0-9_-]` replaced by `_` so that it
/// can sit in a folder name.
pub fn host_name() -> String {
    let raw = fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_default();
    let name: String = raw
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if name.is_empty() {
        "localhost".into()
    } else {
        name
    }
}

/// Fills a fresh temporary sibling of `dir` with `fill`, then puts it in
/// place of `dir`: the old `dir` (allowed by [`check_output_dir`]) is moved
/// aside first and removed only once the new one is in place. On an error
/// the sibling is removed and `dir` is left as it was.
pub fn write_atomically(
    dir: &Path,
    fill: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    check_output_dir(dir).map_err(std::io::Error::other)?;
    remove_stale_staging(dir);
    let tmp = temporary_sibling(dir, "tmp");
    let result = (|| {
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir_all(&tmp)?;
        fill(&tmp)?;
        fs::write(
            tmp.join(OUTPUT_MARKER),
            "written by dynimp; this folder may be replaced by the next run\n",
        )?;
        let old = temporary_sibling(dir, "old");
        if dir.exists() {
            fs::rename(dir, &old)?;
        }
        fs::rename(&tmp, dir)?;
        if old.exists() {
            fs::remove_dir_all(&old)?;
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    result
}

/// A not-yet-existing folder beside `dir` for staging its contents:
/// `.NAME.KIND-HOST-PID`, so that a later run can tell a dead run's leftover
/// of this host from a live one's (or another host's, on a shared folder).
fn temporary_sibling(dir: &Path, kind: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.with_file_name(format!(
        ".{name}.{kind}-{}-{}",
        host_name(),
        std::process::id()
    ))
}

/// The host and the PID of a staging folder's name (`.NAME.tmp-HOST-PID`
/// or `.NAME.old-HOST-PID`), if it is one.
pub fn staging_owner(file_name: &str) -> Option<(String, u32)> {
    let rest = file_name.strip_prefix('.')?;
    let at = rest.rfind(".tmp-").or_else(|| rest.rfind(".old-"))?;
    let (host, pid) = rest[at + 5..].rsplit_once('-')?;
    if host.is_empty() {
        return None;
    }
    Some((host.to_string(), pid.parse().ok()?))
}

/// Removes the staging folders beside `dir` left by dead dynimp processes
/// of this host (their PID is gone from `/proc`). Another host's are never
/// touched (the folder may be shared), nor anything when `/proc` is absent.
fn remove_stale_staging(dir: &Path) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    let host = host_name();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((h, pid)) = staging_owner(&name) else {
            continue;
        };
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if h == host && pid != std::process::id() && is_dir && !proc.join(pid.to_string()).exists()
        {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}
