//! A `dynimp run` folder, written while the run goes: the run streams its
//! `trace.csv` into the staging folder ([`super::write_atomically`]), then
//! `trace.columns.json`, `summary.json`, the figures (from the trace's
//! bounded in-memory copy, [`crate::sim::trace::MAX_MEMORY_ROWS`]) and
//! every recorder's own output ([`Recorder::write_output`], the replay
//! page) join it, and the staging folder is renamed into place.
//!
//! How each ending leaves the output folder:
//! - the run reaches its end: the complete folder;
//! - it fails at run time (divergence, penetration): the folder with the
//!   trace up to the failure and `summary.json` with `status: "failed"`
//!   and the error (no figures; each recorder's output up to the failure,
//!   [`Recorder::write_failed_output`], such as the replay page);
//! - it is interrupted (Ctrl-C, [`crate::sim::RunOptions::stop`]) or a
//!   file cannot be written: nothing; the staging folder is removed and an
//!   earlier output folder of the same name is left as it was (an
//!   interrupted run is not a result worth replacing the last one with).

use std::fs;
use std::path::Path;

use super::trace_csv::{columns_json, create_trace_csv};
use super::{Provenance, RunFiles, figures, summary_json, summary_json_with_error};
use crate::physics::PhysicsError;
use crate::scenario::Scenario;
use crate::sim::{self, Recorder, RunOptions, RunOutput, RunStop};

/// A run whose folder [`run_into`] wrote.
#[derive(Debug)]
pub enum RunWritten {
    /// The run reached its end.
    Completed(RunOutput),
    /// The run failed at run time; its folder says so.
    Failed {
        /// The output up to the failure.
        output: RunOutput,
        /// The message in `summary.json`'s `error`.
        message: String,
    },
}

/// Why [`run_into`] wrote no folder.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The simulation could not be built.
    #[error("the run could not start: {0}")]
    Build(PhysicsError),
    /// The run was interrupted ([`RunOptions::stop`]).
    #[error("{0}; nothing written")]
    Interrupted(RunStop),
    /// A file could not be written.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// The message of a run that failed at run time.
pub fn failure_message(scenario: &Scenario, error: &dyn std::fmt::Display) -> String {
    format!("{}: the run failed: {error}", scenario.name)
}

/// Runs `scenario` into the folder `dir`, atomically: the trace streams to
/// the staging folder's `trace.csv` (when `files.trace`), `extra` recorders
/// watch the loop. See the module documentation for what each ending leaves.
pub fn run_into(
    dir: &Path,
    scenario: &Scenario,
    options: &RunOptions,
    extra: &mut [&mut dyn Recorder],
    provenance: &Provenance,
    files: RunFiles,
) -> Result<RunWritten, RunDirError> {
    let mut ended: Option<Result<RunWritten, RunDirError>> = None;
    let written = super::write_atomically(dir, super::OutputKind::Run, |tmp| {
        scenario.write_run_folder_files(tmp)?;
        let mut sink = if files.trace {
            Some(create_trace_csv(tmp)?)
        } else {
            None
        };
        let attempt = sim::run_attempt(
            scenario,
            options,
            extra,
            sink.as_mut().map(|s| s as &mut dyn sim::TraceSink),
        );
        drop(sink);
        let attempt = match attempt {
            Ok(a) => a,
            Err(e) => {
                ended = Some(Err(RunDirError::Build(e)));
                return Err(std::io::Error::other("the run could not start"));
            }
        };
        let output = attempt.output;
        if files.trace {
            fs::write(tmp.join("trace.columns.json"), columns_json(&output.trace))?;
        }
        match attempt.error {
            None => {
                fs::write(tmp.join("summary.json"), summary_json(&output, provenance))?;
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
                ended = Some(Ok(RunWritten::Completed(output)));
                Ok(())
            }
            Some(RunStop::Failed(e)) => {
                let message = failure_message(scenario, &e);
                fs::write(
                    tmp.join("summary.json"),
                    summary_json_with_error(&output, provenance, Some(&message)),
                )?;
                for recorder in extra.iter_mut() {
                    recorder.write_failed_output(tmp, &e.to_string())?;
                }
                ended = Some(Ok(RunWritten::Failed { output, message }));
                Ok(())
            }
            Some(stop @ RunStop::Interrupted { .. }) => {
                ended = Some(Err(RunDirError::Interrupted(stop)));
                Err(std::io::Error::other("interrupted"))
            }
            Some(RunStop::Trace(e)) => Err(e),
        }
    });
    match (written, ended) {
        (Ok(()), Some(end)) => end,
        (Err(_), Some(Err(e))) => Err(e),
        (Err(e), _) => Err(RunDirError::Io(e)),
        (Ok(()), None) => unreachable!("the staging closure always records how the run ended"),
    }
}
