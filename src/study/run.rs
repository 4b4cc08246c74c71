//! One run: a `matched` scenario's dynamic twin first ([`twin_stiffness`]),
//! then the run itself ([`run`]), or the run streamed into its folder
//! ([`run_into`]).
//!
//! How each ending leaves the output folder of [`run_into`]:
//! - the run reaches its end: the complete folder (`trace.csv`,
//!   `trace.columns.json`, `summary.json`, the figures from the trace's
//!   bounded in-memory copy, [`crate::sim::trace::MAX_MEMORY_ROWS`], and
//!   every recorder's own output, [`Recorder::write_output`]);
//! - it fails at run time (divergence, penetration): the folder with the
//!   trace up to the failure and `summary.json` with `status: "failed"`
//!   and the error (no figures; each recorder's output up to the failure,
//!   [`Recorder::write_failed_output`], such as the replay page);
//! - it cannot start, or it is interrupted (Ctrl-C,
//!   [`crate::sim::RunOptions::stop`]): nothing; the staging folder is
//!   removed and an earlier output folder of the same name is left as it
//!   was (an interrupted run is not a result worth replacing the last one
//!   with);
//! - a file cannot be written (the trace included): an `Err`, and nothing.

use std::fs;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::impedance::TASK_AXES;
use crate::report::figures;
use crate::report::trace_csv::{columns_json, create_trace_csv};
use crate::report::{OutputKind, Provenance, RunFiles, Staged, SummaryFile, stage};
use crate::scenario::Scenario;
use crate::sim::matched::{self, StiffnessMean};
use crate::sim::{self, Recorder, RunError, RunOptions, RunOutcome, RunOutput};

/// The mean |K_i| per task axis that the dynamic twin of a `matched`
/// `scenario` takes ([`StiffnessMean`]; N/m on the translational task
/// axes, N m/rad on the rotational ones, compliance-frame axes); `None`
/// for another mode. The twin steps with no recorder but the mean, and
/// checks `stop` (Ctrl-C) between steps: a stopped twin is
/// [`RunError::Stopped`], a twin that cannot be built or fails at run time
/// [`RunError::Build`] (the matched run cannot be built without it).
pub fn twin_stiffness(
    scenario: &Scenario,
    stop: Option<&AtomicBool>,
) -> Result<Option<[f64; TASK_AXES]>, RunError> {
    let Some(twin) = matched::twin(scenario) else {
        return Ok(None);
    };
    let mut sim = sim::build(&twin).map_err(RunError::Build)?;
    let mut mean = StiffnessMean::new(twin.task().duration_s);
    for _ in 0..sim::steps(&twin) {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return Err(RunError::Stopped);
        }
        sim.step(&mut [&mut mean]).map_err(RunError::Build)?;
    }
    sim.observe(&mut [&mut mean]);
    Ok(Some(mean.mean()))
}

/// `options` with the twin's stiffness of a `matched` scenario, measured
/// here unless `options` already has it.
fn with_twin<'a>(
    scenario: &Scenario,
    options: &RunOptions<'a>,
) -> Result<RunOptions<'a>, RunError> {
    let mut options = *options;
    if options.matched_stiffness.is_none() {
        options.matched_stiffness = twin_stiffness(scenario, options.stop)?;
    }
    Ok(options)
}

/// The outcome of a run whose twin did not give its stiffness.
fn without_twin<T>(error: RunError) -> RunOutcome<T> {
    match error {
        RunError::Stopped => RunOutcome::Interrupted,
        error => RunOutcome::Failed {
            error,
            partial: None,
        },
    }
}

/// Runs `scenario` to its end ([`sim::run_attempt`]), its dynamic twin
/// first when it is `matched`; `extra` recorders watch the loop.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    extra: &mut [&mut dyn Recorder],
) -> RunOutcome<RunOutput> {
    match with_twin(scenario, options) {
        Ok(options) => sim::run_attempt(scenario, &options, extra, None),
        Err(error) => without_twin(error),
    }
}

/// The message of a run that failed at run time.
pub fn failure_message(scenario: &Scenario, error: &RunError) -> String {
    format!("{}: the run failed: {error}", scenario.name)
}

/// Runs `scenario` into the folder `dir`, atomically: the trace streams to
/// the staging folder's `trace.csv` (when `files.trace`), `extra` recorders
/// watch the loop. See the module documentation for what each ending
/// leaves; a [`RunOutcome::Failed`] with a partial output is a folder
/// written.
pub fn run_into(
    dir: &Path,
    scenario: &Scenario,
    options: &RunOptions,
    extra: &mut [&mut dyn Recorder],
    provenance: &Provenance,
    files: RunFiles,
) -> std::io::Result<RunOutcome<RunOutput>> {
    let options = match with_twin(scenario, options) {
        Ok(options) => options,
        Err(error) => return Ok(without_twin(error)),
    };
    stage(dir, OutputKind::Run, |tmp| {
        scenario.write_run_folder_files(tmp)?;
        let mut sink = if files.trace {
            Some(create_trace_csv(tmp)?)
        } else {
            None
        };
        let outcome = sim::run_attempt(
            scenario,
            &options,
            extra,
            sink.as_mut().map(|s| s as &mut dyn sim::TraceSink),
        );
        drop(sink);
        match outcome {
            RunOutcome::Completed(output) => {
                if files.trace {
                    fs::write(tmp.join("trace.columns.json"), columns_json(&output.trace))?;
                }
                let summary = SummaryFile::completed(provenance, &output.summary);
                fs::write(tmp.join("summary.json"), summary.to_json())?;
                if files.plots {
                    let run = figures::PlotRun {
                        label: &scenario.name,
                        style: 0,
                        scenario,
                        output: &output,
                    };
                    figures::write_figures(tmp, &[run], &scenario.name)?;
                }
                for recorder in extra.iter_mut() {
                    recorder.write_output(tmp)?;
                }
                Ok(Staged::Keep(RunOutcome::Completed(output)))
            }
            RunOutcome::Failed {
                error: RunError::Trace(e),
                ..
            } => Err(e),
            RunOutcome::Failed {
                error,
                partial: Some(output),
            } => {
                if files.trace {
                    fs::write(tmp.join("trace.columns.json"), columns_json(&output.trace))?;
                }
                let message = failure_message(scenario, &error);
                let summary = SummaryFile::failed(provenance, &message, &output.summary);
                fs::write(tmp.join("summary.json"), summary.to_json())?;
                for recorder in extra.iter_mut() {
                    recorder.write_failed_output(tmp, &error.to_string())?;
                }
                Ok(Staged::Keep(RunOutcome::Failed {
                    error,
                    partial: Some(output),
                }))
            }
            ended => Ok(Staged::Discard(ended)),
        }
    })
}
