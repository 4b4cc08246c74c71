//! The replay of a run folder after the fact: the folder's scenario run
//! again (runs are deterministic, so the re-run is the run; a `matched`
//! scenario's dynamic twin first, as [`super::run`] does) with a
//! [`ReplayRecorder`], and the page written by [`crate::report::replay`].

use std::path::Path;

use crate::report::SummaryFile;
use crate::report::replay::{
    DISPLAY_RATE_HZ, ReplayError, ReplayRecorder, check_page_replaceable, write_html,
};
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{RunError, RunOptions, RunOutcome};

use super::run::run;

/// What [`replay_run_dir`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenReplay {
    /// The scenario's name (the run folder's name).
    pub scenario: String,
    /// Frames in the page.
    pub frames: usize,
    /// Size of the page (bytes).
    pub bytes: u64,
    /// The run's failure, for a run that failed (the page ends there).
    pub failure: Option<String>,
}

/// Why [`replay_run_dir`] wrote no page.
#[derive(Debug, thiserror::Error)]
pub enum ReplayRunError {
    /// The run folder's scenario could not be loaded.
    #[error("replay: {0}")]
    Scenario(#[from] ScenarioError),
    /// The re-run could not start, or was stopped.
    #[error("replay: the re-run failed: {0}")]
    Run(#[from] RunError),
    /// The page could not be made or written.
    #[error(transparent)]
    Replay(#[from] ReplayError),
}

impl ReplayRunError {
    /// Whether the user's input is at fault (the folder's scenario, or a
    /// page path that holds something no replay wrote).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            ReplayRunError::Scenario(_) | ReplayRunError::Replay(ReplayError::NotOurs(_))
        )
    }
}

/// Writes the replay of the run in `run_dir` to `page`: re-runs the
/// folder's `scenario.resolved.toml` with a [`ReplayRecorder`]. A run that
/// failed gets its replay up to the failure, which the page states.
/// Refused before any work when `page` holds a file that is not a replay
/// page ([`check_page_replaceable`]).
pub fn replay_run_dir(run_dir: &Path, page: &Path) -> Result<WrittenReplay, ReplayRunError> {
    check_page_replaceable(page)?;
    let mut scenario = Scenario::load(&run_dir.join("scenario.resolved.toml"))?;
    // The run's own name (summary.json's `scenario`), else the folder's.
    let summary = std::fs::read_to_string(run_dir.join("summary.json"))
        .ok()
        .and_then(|text| SummaryFile::from_json(&text).ok());
    let named = summary.as_ref().and_then(SummaryFile::scenario);
    if let Some(name) = named.map(String::from).or_else(|| {
        run_dir
            .canonicalize()
            .ok()?
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
    }) {
        scenario.name = name;
    }
    let mut recorder = ReplayRecorder::new(&scenario, DISPLAY_RATE_HZ)?;
    let failure = match run(&scenario, &RunOptions::default(), &mut [&mut recorder]) {
        RunOutcome::Completed(_) => None,
        RunOutcome::Failed {
            error: e @ RunError::Physics(_),
            ..
        } => Some(e.to_string()),
        RunOutcome::Failed { error, .. } => return Err(error.into()),
        RunOutcome::NotStarted | RunOutcome::Interrupted => return Err(RunError::Stopped.into()),
    };
    let (mut scene, frames) = recorder.finish();
    scene.failure.clone_from(&failure);
    write_html(page, &scene, &frames).map_err(ReplayError::from)?;
    Ok(WrittenReplay {
        scenario: scene.scenario,
        frames: frames.len(),
        bytes: std::fs::metadata(page).map_err(ReplayError::from)?.len(),
        failure,
    })
}
