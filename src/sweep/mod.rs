//! `dynimp sweep FILE`: a grid and/or Monte Carlo study over scenario keys
//! ([`file`]; FILE may name a built-in sweep, [`builtin`]), expanded into runs in a canonical order ([`plan`]), each
//! identified by a hash of what determines it ([`run_id`]), split into
//! array-job shards ([`shard`]), run in parallel on the study executor
//! ([`crate::study::execute`], resuming) and written one folder per run
//! under `DIR/runs/<run_id>/`, then tabulated ([`results`]), mapped
//! ([`maps`]) and summarised ([`summary_md`]).
//!
//! Resuming is the normal path: a run whose folder is in place (staged and
//! renamed by [`crate::report::write_atomically`], so a folder is there
//! only when complete) is never rerun; a run killed half-way left only a
//! staging folder, which is removed and redone. Shards write into the same
//! `DIR` at the same time; the table, the maps and `summary.md` are written
//! (each staged and renamed) by whichever process finds every run finished.

pub mod builtin;
pub mod file;
pub mod heatmap;
pub mod maps;
pub mod plan;
pub mod results;
pub mod run_id;
pub mod shard;
pub mod summary_md;

use std::fs;
use std::path::{Path, PathBuf};

use crate::report::{self, OUTPUT_MARKER, OutputKind, Provenance, RunFiles, SummaryFile};
use crate::scenario::Scenario;
use crate::sim::{RunError, RunOptions, RunOutcome, RunOutput};
use crate::study::{self, ExecuteOptions};

pub use file::SweepFile;
pub use plan::{Plan, PlannedRun, plan};
pub use results::Row;
pub use shard::Shard;

/// A bad sweep: names the file (or the run), the key and the value.
pub type SweepError = crate::params::FileKeyError;

/// Loads, expands and validates the sweep file at `path`, or the built-in
/// sweep of that name ([`builtin::resolve`]); every run is checked before
/// anything runs, and the first bad one is named.
pub fn load(path: &Path) -> Result<Plan, SweepError> {
    load_with_progress(path, None)
}

/// [`load`], calling `progress` with the fraction of runs validated (0..1).
pub fn load_with_progress(
    path: &Path,
    progress: Option<&(dyn Fn(f64) + Sync)>,
) -> Result<Plan, SweepError> {
    let file = builtin::resolve(path)?;
    plan::plan_with_progress(&file, progress).map_err(|mut e| {
        if !e.file.starts_with(&file.origin.to_string()) {
            e.file = format!("{}: {}", file.origin, e.file);
        }
        e
    })
}

/// Most runs a sweep makes at the same time (`--jobs`): each is a thread
/// holding a whole simulation, and 256 is more cores than a cluster node
/// has; more threads than cores only add memory.
pub const MAX_JOBS: usize = 256;

/// Options of [`run_sweep`].
#[derive(Clone, Copy)]
pub struct SweepOptions<'a> {
    /// The output folder `DIR`.
    pub out: &'a Path,
    /// Threads (1 to [`MAX_JOBS`]).
    pub jobs: usize,
    /// This process's shard; `None` runs every run.
    pub shard: Option<Shard>,
    /// Write each run's figures too.
    pub figures: bool,
    /// Called with the fraction of this process's runs done (0..1).
    pub progress: Option<&'a (dyn Fn(f64) + Sync)>,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome {
    /// Runs of the sweep.
    pub total: usize,
    /// Runs of this shard (all without a shard).
    pub in_shard: usize,
    /// Runs this process made.
    pub ran: usize,
    /// Runs of this shard found finished and skipped.
    pub skipped: usize,
    /// Errors writing a run's folder (the run is then not finished).
    pub write_errors: Vec<String>,
    /// The table, when every run of the sweep is finished (else `None`:
    /// other shards still have runs to do).
    pub rows: Option<Vec<Row>>,
}

/// The folder of `run` under `dir`.
pub fn run_dir(dir: &Path, run: &PlannedRun) -> PathBuf {
    dir.join("runs").join(&run.run_id)
}

/// The `summary.json` of a finished run in `folder`: the folder was
/// renamed into place (it holds the marker written last before the rename)
/// and its summary reads as a [`SummaryFile`].
pub fn finished_summary(folder: &Path) -> Option<SummaryFile> {
    if !folder.join(OUTPUT_MARKER).is_file() {
        return None;
    }
    let text = fs::read_to_string(folder.join("summary.json")).ok()?;
    SummaryFile::from_json(&text).ok()
}

/// What makes one run's folder: the run of a scenario written into the
/// folder, as [`study::run_into`] does.
type Simulate<'a> = dyn Fn(&Scenario, &Path) -> std::io::Result<RunOutcome<RunOutput>> + Sync + 'a;

/// Runs every run of `plan` in `options.shard` that `options.out` does not
/// hold finished, then, if every run of the sweep is finished, writes
/// `results.csv`, `results.jsonl`, `maps/` and `summary.md`. Each run is
/// isolated by the executor: one that panics is a failed run with the
/// panic's message, and the others carry on. An `Err` is a failure to create `DIR` or to write
/// the table.
pub fn run_sweep(plan: &Plan, options: &SweepOptions) -> std::io::Result<SweepOutcome> {
    let files = RunFiles {
        trace: true,
        plots: options.figures,
    };
    run_sweep_with(plan, options, &|scenario, folder| {
        let provenance = Provenance::current(&scenario.name);
        let run_options = RunOptions::default();
        study::run_into(folder, scenario, &run_options, &mut [], &provenance, files)
    })
}

/// [`run_sweep`] with `simulate` making each run's folder.
fn run_sweep_with(
    plan: &Plan,
    options: &SweepOptions,
    simulate: &Simulate,
) -> std::io::Result<SweepOutcome> {
    let dir = options.out;
    report::check_output_dir(dir, OutputKind::Sweep).map_err(std::io::Error::other)?;
    fs::create_dir_all(dir.join("runs"))?;
    let marker = dir.join(OUTPUT_MARKER);
    if !marker.is_file() {
        fs::write(&marker, OutputKind::Sweep.marker_text())?;
    }
    let mine: Vec<&PlannedRun> = plan
        .runs
        .iter()
        .filter(|r| options.shard.is_none_or(|s| s.has(r.index)))
        .collect();
    let in_shard = mine.len();
    let runs: study::Plan<&PlannedRun> = mine.into_iter().collect();
    let execute_options = ExecuteOptions {
        jobs: Some(options.jobs.max(1)),
        progress: options.progress,
        stop: None,
    };
    let finished = |run: &&PlannedRun| finished_summary(&run_dir(dir, run)).map(|_| ());
    let executed = study::execute(&runs, &execute_options, Some(&finished), |run, _| {
        execute(plan, run, &run_dir(dir, run), simulate)
    })
    .map_err(std::io::Error::other)?;
    let mut write_errors = Vec::new();
    for (run, outcome) in runs.specs().iter().zip(&executed.outcomes) {
        let failure = match outcome.error() {
            None => None,
            Some(e @ RunError::Write(_)) => Some(e.to_string()),
            // It could not start, or it panicked (the executor's isolation).
            Some(error) => write_not_run(plan, run, &run_dir(dir, run), error)
                .err()
                .map(|e| e.to_string()),
        };
        if let Some(e) = failure {
            write_errors.push(format!(
                "{}: writing {}: {e}",
                plan.describe(run),
                run.run_id
            ));
        }
    }
    let ran = in_shard - executed.resumed;
    let rows = plan
        .runs
        .iter()
        .map(|r| finished_summary(&run_dir(dir, r)).map(|s| Row::new(plan, r, &s)))
        .collect::<Option<Vec<Row>>>();
    if let Some(rows) = &rows {
        write_study(dir, plan, rows)?;
    }
    Ok(SweepOutcome {
        total: plan.runs.len(),
        in_shard,
        ran,
        skipped: executed.resumed,
        write_errors,
        rows,
    })
}

/// Makes one run's folder with `simulate`: [`RunOutcome::Completed`] once
/// its folder is written (completed or failed at run time), a
/// [`RunOutcome::Failed`] with no output for a run that could not start
/// (its folder is written by [`write_not_run`]), or with
/// [`RunError::Write`] for a folder that could not be written.
fn execute(plan: &Plan, run: &PlannedRun, folder: &Path, simulate: &Simulate) -> RunOutcome<()> {
    let write_error = |e: std::io::Error| RunOutcome::Failed {
        error: RunError::Write(e),
        partial: None,
    };
    let scenario = match plan.scenario(run) {
        Ok(scenario) => scenario,
        Err(e) => return write_error(std::io::Error::other(e)),
    };
    match simulate(&scenario, folder) {
        Ok(
            RunOutcome::Completed(_)
            | RunOutcome::Failed {
                partial: Some(_), ..
            },
        ) => RunOutcome::Completed(()),
        Ok(RunOutcome::Failed {
            error,
            partial: None,
        }) => RunOutcome::Failed {
            error,
            partial: None,
        },
        Ok(RunOutcome::NotStarted | RunOutcome::Interrupted) => {
            write_error(std::io::Error::other("the run was stopped before its end"))
        }
        Err(e) => write_error(e),
    }
}

/// Writes the folder of a run that could not start or that panicked, as a
/// failed run (its `summary.json` holds `status = failed` and the
/// message), which a resume finds finished. It replaces whatever staging
/// folder the run left.
fn write_not_run(
    plan: &Plan,
    run: &PlannedRun,
    folder: &Path,
    error: &RunError,
) -> std::io::Result<()> {
    let scenario = plan.scenario(run).map_err(std::io::Error::other)?;
    report::write_atomically(folder, OutputKind::Run, |tmp| {
        scenario.write_run_folder_files(tmp)?;
        let summary = SummaryFile::not_run(&error.to_string());
        fs::write(tmp.join("summary.json"), summary.to_json())
    })
}

/// Writes the study's files into `dir`: the table, the maps, `summary.md`.
fn write_study(dir: &Path, plan: &Plan, rows: &[Row]) -> std::io::Result<()> {
    use report::out_dir::write_file_atomically;
    let csv = results::to_csv(plan, rows).map_err(std::io::Error::other)?;
    write_file_atomically(&dir.join("results.csv"), &csv)?;
    write_file_atomically(
        &dir.join("results.jsonl"),
        results::to_jsonl(plan, rows).as_bytes(),
    )?;
    report::write_atomically(&dir.join("maps"), OutputKind::Sweep, |tmp| {
        maps::write_maps(tmp, plan, rows)
    })?;
    write_file_atomically(
        &dir.join("summary.md"),
        summary_md::summary_md(plan, rows).as_bytes(),
    )
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::RunStatus;

    /// A sweep whose middle run panics: the panic is that run's failed row,
    /// the other runs and the table are written, and a resume reruns
    /// nothing (the failed row is a finished result).
    #[test]
    fn a_panicking_run_is_a_failed_row_and_the_sweep_finishes() {
        let dir = tempfile::tempdir().unwrap();
        let text = "base = \"wipe_dynamic\"\n[grid]\n\"task.duration_s\" = [0.02, 0.03, 0.04]\n";
        let file = SweepFile::parse(text, dir.path().join("s.toml")).unwrap();
        let plan = plan::plan(&file).unwrap();
        let out = dir.path().join("out");
        let options = SweepOptions {
            out: &out,
            jobs: 2,
            shard: None,
            figures: false,
            progress: None,
        };
        let doomed = plan.runs[1].run_id.clone();
        let simulate = |scenario: &Scenario, folder: &Path| {
            if folder.ends_with(&doomed) {
                panic!("a bug met by one run");
            }
            let provenance = Provenance::current(&scenario.name);
            let files = RunFiles {
                trace: false,
                plots: false,
            };
            study::run_into(
                folder,
                scenario,
                &RunOptions::default(),
                &mut [],
                &provenance,
                files,
            )
        };
        let outcome = run_sweep_with(&plan, &options, &simulate).unwrap();
        assert!(
            outcome.write_errors.is_empty(),
            "{:?}",
            outcome.write_errors
        );
        let rows = outcome
            .rows
            .expect("every run finished: the table is written");
        let status: Vec<RunStatus> = rows.iter().map(|r| r.status).collect();
        assert_eq!(status, [RunStatus::Ok, RunStatus::Failed, RunStatus::Ok]);
        assert!(out.join("results.csv").is_file() && out.join("summary.md").is_file());
        let summary = finished_summary(&out.join("runs").join(&doomed)).unwrap();
        let error = summary.error().unwrap();
        assert!(error.contains("a bug met by one run"), "{error}");

        let resumed = run_sweep_with(&plan, &options, &|_, _| panic!("rerun")).unwrap();
        assert_eq!((resumed.ran, resumed.skipped), (0, 3));
        assert_eq!(resumed.rows, Some(rows));
    }
}
