//! The commands of the `dynimp` binary, one file per group, with their
//! `#[derive(Args)]` structs; `main.rs` parses the arguments, dispatches
//! and turns a [`error::CliError`] into its line and exit code.
//!
//! - `flags`: the flags several commands share (`--set`, `--quiet`,
//!   `--urdf`, `--jobs`), defined once.
//! - `run`: `run`, `replay` and `compare`, the one- and two-run commands.
//! - `study`: `reproduce` and `sweep`, the many-run commands.
//! - `listing`: `scenarios`, `sweeps`, `keys`, `init`, `completions`.
//! - `inspect`: `dynamics`, `ik`, `crosscheck`.
//! - `error`: why a command failed, and its exit code.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use dynimp::names;
use dynimp::scenario::{Override, Scenario};

use error::CliError;

/// `println!` through [`dynimp::console::println`]; a failed write returns
/// [`CliError::Stdout`].
macro_rules! outln {
    ($($arg:tt)*) => {
        dynimp::console::println(&format!($($arg)*))
            .map_err($crate::cli::error::CliError::Stdout)?
    };
}

/// `print!` through [`dynimp::console::print`]; a failed write returns
/// [`CliError::Stdout`].
macro_rules! out {
    ($($arg:tt)*) => {
        dynimp::console::print(&format!($($arg)*))
            .map_err($crate::cli::error::CliError::Stdout)?
    };
}

/// `eprintln!` through [`dynimp::console::eprintln`] (never fails).
macro_rules! errln {
    ($($arg:tt)*) => {
        dynimp::console::eprintln(&format!($($arg)*))
    };
}

pub(crate) mod error;
pub(crate) mod flags;
pub(crate) mod inspect;
pub(crate) mod listing;
pub(crate) mod run;
pub(crate) mod study;

/// The flag set on SIGINT or SIGTERM (the `ctrlc` crate's handler, installed
/// on the first call): runs check it between steps and stop.
pub(crate) fn interrupt_flag() -> &'static AtomicBool {
    static FLAG: AtomicBool = AtomicBool::new(false);
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        // Without a handler (one already installed by the host process), a
        // signal ends the process the default way; the run itself is fine.
        let _ = ctrlc::set_handler(|| FLAG.store(true, Ordering::Relaxed));
    });
    &FLAG
}

/// The resolution of the progress bars.
const PROGRESS_STEPS: u64 = 1000;

/// A progress bar (`indicatif`) on stderr drawn with `template`, prefixed
/// `label`.
pub(crate) fn progress_bar_with(template: &str, label: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(PROGRESS_STEPS);
    bar.set_style(
        indicatif::ProgressStyle::with_template(template)
            .expect("a valid progress template")
            .progress_chars("#>-"),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// A progress bar on stderr when it is a terminal and output is not quiet.
pub(crate) fn progress_bar(quiet: bool, label: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    (!quiet && std::io::stderr().is_terminal())
        .then(|| progress_bar_with("{prefix} [{bar:40}] {percent:>3}%", label))
}

/// The fraction-done callback that moves `bar`.
pub(crate) fn progress_update(bar: &indicatif::ProgressBar) -> impl Fn(f64) + Sync + '_ {
    move |f: f64| bar.set_position((f.clamp(0.0, 1.0) * PROGRESS_STEPS as f64) as u64)
}

/// The default output folder `runs/<name>/` of a command given no `--out`;
/// `name` (made of `what`) must follow [`names::check_name`], so that the
/// folder stays under `runs/`.
pub(crate) fn default_dir(name: &str, what: &'static str) -> Result<PathBuf, CliError> {
    names::check_name("name", name).map_err(|error| CliError::DefaultName { error, what })?;
    Ok(PathBuf::from("runs").join(name))
}

/// The scenario a command-line argument names, with the `--set` overrides.
pub(crate) fn load_scenario(arg: &str, set: &[Override]) -> Result<Scenario, CliError> {
    Ok(dynimp::scenario::resolve_arg(arg)?.with_overrides(set)?)
}
