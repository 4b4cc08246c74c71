//! The flags several commands share, each defined once here and flattened
//! into every command that takes it; a command that words one differently
//! says so with `mut_arg` on its own arguments.

use std::path::PathBuf;

use clap::Args;
use dynimp::builtins;
use dynimp::model::Arm;
use dynimp::scenario::Override;
use dynimp::sweep::MAX_JOBS;

use super::error::{CliError, FlagError};

/// The help of `--set`, given what it overrides (`"a scenario key"`).
macro_rules! set_help {
    ($what:literal) => {
        concat!(
            "Override ",
            $what,
            ": `KEY=VALUE`, VALUE is TOML (repeatable), e.g. ",
            "`--set wall.stiffness_n_per_m=2e5 --set 'task.force_n=[0,20,0]'`"
        )
    };
}
pub(crate) use set_help;

/// `--set KEY=VALUE` (repeatable): scenario overrides, applied in order.
#[derive(Args)]
pub(crate) struct Overrides {
    #[arg(long = "set", value_name = "KEY=VALUE", help = set_help!("a scenario key"))]
    pub(crate) set: Vec<Override>,
}

/// `--quiet`: print nothing but errors.
#[derive(Args)]
pub(crate) struct Quiet {
    /// Print nothing but errors.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// `--urdf PATH`: the arm, or the built-in arm.
#[derive(Args)]
pub(crate) struct Urdf {
    /// URDF of the arm; default the built-in arm.
    #[arg(long)]
    pub(crate) urdf: Option<PathBuf>,
}

impl Urdf {
    /// The arm of `--urdf`, or the built-in arm.
    pub(crate) fn arm(&self) -> Result<Arm, CliError> {
        match &self.urdf {
            Some(path) => Arm::from_urdf_file(path).map_err(|error| CliError::Urdf {
                path: path.clone(),
                error,
            }),
            None => builtins::arm().map_err(CliError::BuiltInArm),
        }
    }
}

/// `--jobs N`: runs at the same time.
#[derive(Args)]
pub(crate) struct Jobs {
    /// Runs at the same time (at most 256); default the number of cores.
    #[arg(long)]
    pub(crate) jobs: Option<usize>,
}

impl Jobs {
    /// The runs at the same time: `--jobs` (1 to [`MAX_JOBS`]), or the
    /// number of cores.
    pub(crate) fn count(&self) -> Result<usize, FlagError> {
        match self.jobs {
            Some(jobs) if !(1..=MAX_JOBS).contains(&jobs) => Err(FlagError::Jobs {
                jobs,
                max: MAX_JOBS,
            }),
            Some(jobs) => Ok(jobs),
            None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
        }
    }
}
