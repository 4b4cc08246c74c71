//! How a run ended: the one [`RunOutcome`] every runner returns (a single
//! run, a run into its folder, every run of a study), and the one
//! [`RunError`] that says why a run did not reach its end.

use crate::physics::PhysicsError;

/// How one run ended. `T` is what a run gives when it ends (a
/// [`super::RunOutput`], or a smaller record of it).
#[derive(Debug)]
pub enum RunOutcome<T> {
    /// The run reached the end of its scenario.
    Completed(T),
    /// The run stopped at an error.
    Failed {
        /// Why it stopped.
        error: RunError,
        /// What it gave up to the error (`None` when it could not even
        /// start); boxed, so that an outcome stays small.
        partial: Option<Box<T>>,
    },
    /// The run was never started: the study was stopped before its turn.
    NotStarted,
    /// The run was stopped (Ctrl-C, [`super::RunOptions::stop`]) before its end.
    Interrupted,
}

impl<T> RunOutcome<T> {
    /// What the run gave at its end, if it completed.
    pub fn completed(&self) -> Option<&T> {
        match self {
            RunOutcome::Completed(t) => Some(t),
            _ => None,
        }
    }

    /// What the run gave, at its end or up to its failure.
    pub fn output(&self) -> Option<&T> {
        match self {
            RunOutcome::Completed(t) => Some(t),
            RunOutcome::Failed { partial, .. } => partial.as_deref(),
            RunOutcome::NotStarted | RunOutcome::Interrupted => None,
        }
    }

    /// The error of a failed run.
    pub fn error(&self) -> Option<&RunError> {
        match self {
            RunOutcome::Failed { error, .. } => Some(error),
            _ => None,
        }
    }

    /// Whether the run was stopped or never started (a study cut short).
    pub fn stopped(&self) -> bool {
        matches!(self, RunOutcome::NotStarted | RunOutcome::Interrupted)
    }

    /// The outcome with what the run gave mapped by `f`.
    pub fn map<U>(self, f: impl Fn(T) -> U) -> RunOutcome<U> {
        match self {
            RunOutcome::Completed(t) => RunOutcome::Completed(f(t)),
            RunOutcome::Failed { error, partial } => RunOutcome::Failed {
                error,
                partial: partial.map(|p| Box::new(f(*p))),
            },
            RunOutcome::NotStarted => RunOutcome::NotStarted,
            RunOutcome::Interrupted => RunOutcome::Interrupted,
        }
    }
}

/// Why a run did not reach its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation could not be built (nor, for a `matched` run, its
    /// dynamic twin run).
    #[error(transparent)]
    Build(PhysicsError),
    /// The physics failed at run time (divergence, quarantine, penetration).
    #[error(transparent)]
    Physics(PhysicsError),
    /// The trace sink failed (a full disk, say).
    #[error("writing the trace failed: {0}")]
    Trace(std::io::Error),
    /// The run's folder could not be written.
    #[error("{0}")]
    Write(std::io::Error),
    /// The run was stopped before its end ([`super::RunOptions::stop`]);
    /// the error of [`super::run`], whose outcome is a `Result`.
    #[error("the run was stopped before its end")]
    Stopped,
    /// The run panicked (a bug); the message is the panic's.
    #[error("the run panicked: {0}")]
    Panicked(String),
}
