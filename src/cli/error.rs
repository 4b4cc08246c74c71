//! Why a command failed, as one type: [`CliError`]. Each variant is one
//! documented case (docs/cli.md, "Exit codes"), its message the one line
//! printed after `error: ` (with its sources, `: `-separated), and
//! [`CliError::exit_code`] the one place a case becomes an exit code.

use std::path::PathBuf;

use dynimp::crosscheck::CrosscheckError;
use dynimp::ik::{IkError, ParseIkMethodError};
use dynimp::model::ModelError;
use dynimp::params::{FileKeyError, ParamError};
use dynimp::report::out_dir::OutDirError;
use dynimp::report::replay::ReplayError;
use dynimp::scenario::{OverrideError, ScenarioError};
use dynimp::study::{CompareError, ReplayRunError, ReproduceError, RunError};
use dynimp::sweep::builtin::UnknownSweep;
use dynimp::sweep::shard::ShardError;

/// Exit code of invalid input or usage.
pub(crate) const EXIT_INPUT: u8 = 2;

/// Exit code of a failure during a run (and of a stdout that cannot be
/// written).
pub(crate) const EXIT_FAILED: u8 = 1;

/// Exit code of `run --strict` when the run completed but is unhealthy.
pub(crate) const EXIT_UNHEALTHY: u8 = 3;

/// Exit code of a run stopped by SIGINT or SIGTERM (128 + SIGINT, the
/// shell's convention for Ctrl-C).
pub(crate) const EXIT_INTERRUPTED: u8 = 130;

/// A bad value of one flag, named in its message.
#[derive(Debug, thiserror::Error)]
pub(crate) enum FlagError {
    /// An item of a comma-separated list that is not a number.
    #[error("--{flag}: '{text}' is not a number")]
    NotANumber {
        /// The flag, without `--`.
        flag: &'static str,
        /// The item.
        text: String,
    },
    /// A number that is not finite.
    #[error("--{flag}: {text} is not finite")]
    NotFinite {
        /// The flag, without `--`.
        flag: &'static str,
        /// The number as given.
        text: String,
    },
    /// A list of the wrong length.
    #[error("--{flag}: expected {expected} comma-separated numbers, got {got} ('{text}')")]
    Count {
        /// The flag, without `--`.
        flag: &'static str,
        /// How many numbers it takes.
        expected: usize,
        /// How many were given.
        got: usize,
        /// The list as given.
        text: String,
    },
    /// `--trace-every 0`.
    #[error("--trace-every: must be at least 1")]
    TraceEveryZero,
    /// `--jobs` outside `1..=max`.
    #[error("--jobs {jobs}: must be between 1 and {max}")]
    Jobs {
        /// The value given.
        jobs: usize,
        /// The most allowed.
        max: usize,
    },
    /// `dynamics --random` beyond its bound.
    #[error("--random {n}: at most {max} states (use several --seed values)")]
    TooManyStates {
        /// The value given.
        n: usize,
        /// The most allowed.
        max: usize,
    },
    /// `dynamics` given neither `--q` nor `--random`.
    #[error("--q: required unless --random is given")]
    NoState,
    /// A time (s) outside its bounds.
    #[error("--{flag}: {value} must be between {lo:e} and {hi:e} s")]
    OutOfRange {
        /// The flag, without `--`.
        flag: &'static str,
        /// The value given (s).
        value: f64,
        /// The least allowed (s).
        lo: f64,
        /// The most allowed (s).
        hi: f64,
    },
    /// `crosscheck --duration` below `--dt`.
    #[error("--duration: {duration} must be at least --dt {dt}")]
    DurationBelowDt {
        /// The duration given (s).
        duration: f64,
        /// The step given (s).
        dt: f64,
    },
}

/// What `dynimp init` refuses, naming the file.
#[derive(Debug, thiserror::Error)]
pub(crate) enum InitError {
    /// A stem that is no scenario name.
    #[error("{file}: not a scenario file name: its stem is the scenario's name, and {error}")]
    Name {
        /// The file, on one line.
        file: String,
        /// Why its stem is no name.
        error: ParamError,
    },
    /// A file name with a control character.
    #[error("{file}: a file name with a control character (a line break) would not parse")]
    ControlCharacter {
        /// The file, on one line.
        file: String,
    },
    /// `--from` names no built-in scenario.
    #[error("--from {from}: {error}")]
    From {
        /// The name given.
        from: String,
        /// Why it gives no text.
        error: ScenarioError,
    },
    /// The text `init` would write does not load back.
    #[error("{file}: the file `init` would write does not parse: {error}")]
    DoesNotParse {
        /// The file.
        file: String,
        /// Why it does not load.
        error: ScenarioError,
    },
    /// The file exists.
    #[error("{}: exists; refusing to overwrite it", .file.display())]
    Exists {
        /// The file.
        file: PathBuf,
    },
    /// The file cannot be created.
    #[error("{}: {error}", .file.display())]
    Create {
        /// The file.
        file: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// Why a command failed. Its message is one line; its exit code is
/// [`CliError::exit_code`].
#[derive(Debug, thiserror::Error)]
pub(crate) enum CliError {
    // ---- invalid input or usage (exit 2)
    /// A `--set` that does not parse.
    #[error(transparent)]
    Override(OverrideError),
    /// A `--shard` that does not parse.
    #[error("--shard {0}")]
    ShardFlag(ShardError),
    /// An `ik --method` that names no method.
    #[error("--method: {0}")]
    IkMethod(ParseIkMethodError),
    /// Any other bad flag value.
    #[error(transparent)]
    Flag(#[from] FlagError),
    /// A scenario that does not load or refuses its overrides, or a sweep
    /// file that does not load or plan.
    #[error(transparent)]
    File(#[from] FileKeyError),
    /// An `--out` folder the command may not write.
    #[error(transparent)]
    OutDir(#[from] OutDirError),
    /// A default output folder `runs/<name>/` whose name is not a name.
    #[error("the default --out runs/<name>/: {error} (the name is {what}); give --out")]
    DefaultName {
        /// Why the name is refused.
        error: ParamError,
        /// What the name is made of.
        what: &'static str,
    },
    /// Slurm's array variables give no shard.
    #[error(transparent)]
    Slurm(ShardError),
    /// The `--urdf` arm does not load.
    #[error("--urdf {}", .path.display())]
    Urdf {
        /// The file given.
        path: PathBuf,
        /// Why it does not load.
        #[source]
        error: ModelError,
    },
    /// The `ik` pose cannot be reached.
    #[error("--position/--rpy: {0}")]
    Unreachable(IkError),
    /// `scenarios show` of a name that is no built-in.
    #[error("no built-in scenario named '{name}' (built-ins: {names})")]
    UnknownScenario {
        /// The name given.
        name: String,
        /// The built-ins, comma-separated.
        names: String,
    },
    /// `sweeps show` of a name that is no built-in.
    #[error(transparent)]
    UnknownSweep(#[from] UnknownSweep),
    /// What `init` refuses.
    #[error(transparent)]
    Init(Box<InitError>),
    /// `replay` of a folder that does not re-run, or a page not ours (exit
    /// 2); any other replay error is a failure (exit 1).
    #[error(transparent)]
    Replay(Box<ReplayRunError>),
    /// `run`'s replay recorder cannot be set up from the scenario (the
    /// URDF's link geometry, a surface).
    #[error(transparent)]
    ReplaySetup(Box<ReplayError>),
    /// `reproduce`'s cases do not validate (exit 2), or it was stopped
    /// (exit 130).
    #[error(transparent)]
    Reproduce(#[from] ReproduceError),

    // ---- failures during a run (exit 1)
    /// A run that failed at run time; its trace and summary up to the
    /// failure are in `dir`.
    #[error("{message} (trace and summary up to it in {})", .dir.display())]
    RunFailed {
        /// The failure, naming the scenario.
        message: String,
        /// The run folder.
        dir: PathBuf,
    },
    /// A run that could not start (its simulation, or a `matched` run's
    /// dynamic twin, could not be built).
    #[error("{scenario}: the run could not start: {error}")]
    RunNotStarted {
        /// The scenario's name.
        scenario: String,
        /// Why.
        error: Box<RunError>,
    },
    /// A run stopped by Ctrl-C or SIGTERM.
    #[error("{scenario}: interrupted; nothing written")]
    RunInterrupted {
        /// The scenario's name.
        scenario: String,
    },
    /// A run folder that could not be written.
    #[error("{scenario}: writing {}", .dir.display())]
    RunWrite {
        /// The scenario's name.
        scenario: String,
        /// The run folder.
        dir: PathBuf,
        /// Why.
        #[source]
        error: std::io::Error,
    },
    /// A comparison stopped by Ctrl-C or SIGTERM (exit 130) or whose run
    /// could not start (exit 1).
    #[error("{error}{}", if .error.interrupted() { "; nothing written" } else { "" })]
    Compare {
        /// Why.
        error: Box<CompareError>,
    },
    /// A run of `compare` that failed, recorded in the output folder.
    #[error("{message} (recorded in {})", .dir.display())]
    Recorded {
        /// The failure, naming the scenario.
        message: String,
        /// The output folder.
        dir: PathBuf,
    },
    /// Some of `reproduce`'s runs failed.
    #[error("{failed} of {total} runs failed (see {})", .report.display())]
    RunsFailed {
        /// Runs that failed.
        failed: usize,
        /// Runs in all.
        total: usize,
        /// The report that lists them.
        report: PathBuf,
    },
    /// Some of a sweep's runs could not be written (each named on its own
    /// line before).
    #[error("{0} runs could not be written")]
    RunsNotWritten(usize),
    /// An output (a folder or file) that could not be written.
    #[error("writing {}", .path.display())]
    Write {
        /// The output.
        path: PathBuf,
        /// Why.
        #[source]
        error: std::io::Error,
    },
    /// The man page could not be rendered.
    #[error("writing the man page")]
    Man(#[source] std::io::Error),
    /// The built-in arm does not load (a broken build).
    #[error("the built-in arm")]
    BuiltInArm(#[source] ModelError),
    /// A `dynamics` quantity that overflows at the state.
    #[error("dynamics: {0} is not finite at this state (its magnitudes overflow f64)")]
    NonFinite(String),
    /// The crosscheck could not run.
    #[error(transparent)]
    Crosscheck(Box<CrosscheckError>),
    /// Some crosscheck rows failed.
    #[error("{failed} of {total} checks failed")]
    ChecksFailed {
        /// Rows that failed.
        failed: usize,
        /// Rows in all.
        total: usize,
    },
    /// A stdout that cannot be written (not a closed reader: that is quiet).
    #[error("writing to stdout: {0}")]
    Stdout(std::io::Error),

    // ---- a completed but unhealthy run under `run --strict` (exit 3)
    /// The run's health verdict line.
    #[error("{0} (--strict)")]
    Unhealthy(String),
}

/// `From` for the variants that hold their error boxed (to keep
/// [`CliError`] small).
macro_rules! from_boxed {
    ($($variant:ident($error:ty)),* $(,)?) => {
        $(impl From<$error> for CliError {
            fn from(error: $error) -> Self {
                Self::$variant(Box::new(error))
            }
        })*
    };
}

from_boxed!(
    Init(InitError),
    Replay(ReplayRunError),
    Crosscheck(CrosscheckError),
);

impl CliError {
    /// The documented exit code of this case.
    pub(crate) fn exit_code(&self) -> u8 {
        match self {
            Self::Override(_)
            | Self::ShardFlag(_)
            | Self::IkMethod(_)
            | Self::Flag(_)
            | Self::File(_)
            | Self::OutDir(_)
            | Self::DefaultName { .. }
            | Self::Slurm(_)
            | Self::Urdf { .. }
            | Self::Unreachable(_)
            | Self::UnknownScenario { .. }
            | Self::UnknownSweep(_)
            | Self::Init(_)
            | Self::ReplaySetup(_)
            | Self::Reproduce(ReproduceError::Scenario(_)) => EXIT_INPUT,
            Self::Replay(error) if error.is_input() => EXIT_INPUT,
            Self::Reproduce(ReproduceError::Interrupted) | Self::RunInterrupted { .. } => {
                EXIT_INTERRUPTED
            }
            Self::Compare { error } if error.interrupted() => EXIT_INTERRUPTED,
            Self::Replay(_)
            | Self::Reproduce(ReproduceError::Execute(_))
            | Self::RunFailed { .. }
            | Self::RunNotStarted { .. }
            | Self::RunWrite { .. }
            | Self::Compare { .. }
            | Self::Recorded { .. }
            | Self::RunsFailed { .. }
            | Self::RunsNotWritten(_)
            | Self::Write { .. }
            | Self::Man(_)
            | Self::BuiltInArm(_)
            | Self::NonFinite(_)
            | Self::Crosscheck(_)
            | Self::ChecksFailed { .. }
            | Self::Stdout(_) => EXIT_FAILED,
            Self::Unhealthy(_) => EXIT_UNHEALTHY,
        }
    }

    /// The one line printed on stderr: `error: ` and the message with its
    /// sources, each after `: `.
    pub(crate) fn line(&self) -> String {
        let mut line = format!("error: {self}");
        let mut source = std::error::Error::source(self);
        while let Some(cause) = source {
            line.push_str(&format!(": {cause}"));
            source = cause.source();
        }
        line
    }
}
