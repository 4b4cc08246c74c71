//! The `dynimp` command line: argument parsing and output only; every
//! computation lives in the library. Each command's arguments and its
//! function are in `cli/` (see there).
//!
//! Exit codes: 0 success, 2 invalid input or usage, 1 a failure during a run,
//! 3 a completed but unhealthy run under `run --strict`, 130 a run stopped
//! by Ctrl-C (SIGINT) or SIGTERM. A sweep records its runs that stop at a
//! run-time error or are unhealthy as results (exit 0); it exits 1 only when
//! it cannot write a run or its table. Every failure is one `CliError`
//! (`cli/error.rs`), printed as one line on stderr; `CliError::exit_code` is
//! the one map from a case to its code. Text goes out through
//! [`dynimp::console`]: a closed stdout (a broken pipe, `| head`) ends the
//! output quietly and leaves the exit code as it was; a stdout that cannot
//! be written (`> /dev/full`) is exit 1 with a line on stderr.

use std::error::Error as _;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;
use cli::error::CliError;
use cli::inspect::{self, CrosscheckArgs, DynamicsArgs, IkArgs};
use cli::listing::{self, CompletionsArgs, InitArgs, KeysArgs, ScenariosArgs, SweepsArgs};
use cli::run::{self as single, CompareArgs, ReplayArgs, RunArgs};
use cli::study::{self, ReproduceArgs, SweepArgs};

#[derive(Parser)]
#[command(
    name = "dynimp",
    version = dynimp::provenance::VERSION,
    about = "Force-controlled contact simulation of a 6-DOF arm (Hosoyama & Huang 2026)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and write its trace, summary and resolved scenario.
    Run(RunArgs),
    /// Write the 3D replay (replay.html) of an existing run folder by re-running its scenario.resolved.toml.
    Replay(ReplayArgs),
    /// Run two scenarios and compare them: overlaid figures, a metric table (A, B, B/A).
    Compare(CompareArgs),
    /// Run every paper case with every impedance mode and write the reproduction report.
    Reproduce(ReproduceArgs),
    /// Run a parameter sweep (grid and/or Monte Carlo) of a sweep file: every run not yet
    /// finished in DIR, then DIR/results.csv, results.jsonl, maps/ and summary.md.
    Sweep(SweepArgs),
    /// List the built-in scenarios with their descriptions, or print one.
    Scenarios(ScenariosArgs),
    /// List the built-in sweeps with what each plans, or print one.
    Sweeps(SweepsArgs),
    /// Print every scenario key: unit, default, allowed values or range, meaning.
    Keys(KeysArgs),
    /// Write a commented scenario file to start from (never overwrites).
    Init(InitArgs),
    /// Print a shell completion script, or the man page (`man`), to stdout.
    Completions(CompletionsArgs),
    /// Check Rapier against the analytic dynamics and the contact formulas.
    Crosscheck(CrosscheckArgs),
    /// Analytic dynamics and kinematics at one state, as JSON.
    Dynamics(DynamicsArgs),
    /// Inverse kinematics of one tool pose, as JSON.
    Ik(IkArgs),
}

/// A flag value that one of our value parsers refused, as the
/// [`CliError`] whose one line names it (clap's own message would quote
/// the raw argument over several lines); `None` for clap's other errors.
fn refused_value(e: &clap::Error) -> Option<CliError> {
    let source = e.source()?;
    if let Some(bad) = source.downcast_ref::<dynimp::scenario::OverrideError>() {
        return Some(CliError::Override(bad.clone()));
    }
    if let Some(bad) = source.downcast_ref::<dynimp::sweep::shard::ShardError>() {
        return Some(CliError::ShardFlag(bad.clone()));
    }
    let bad = source.downcast_ref::<dynimp::ik::ParseIkMethodError>()?;
    Some(CliError::IkMethod(bad.clone()))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match refused_value(&e) {
            Some(error) => {
                dynimp::console::eprintln(&error.line());
                return ExitCode::from(error.exit_code());
            }
            None => e.exit(),
        },
    };
    let result = match cli.command {
        Command::Run(args) => single::run(args),
        Command::Replay(args) => single::replay(args),
        Command::Compare(args) => single::compare(args),
        Command::Reproduce(args) => study::reproduce(args),
        Command::Sweep(args) => study::sweep(args),
        Command::Scenarios(args) => listing::scenarios(args),
        Command::Sweeps(args) => listing::sweeps(args),
        Command::Keys(args) => listing::keys(args),
        Command::Init(args) => listing::init(args),
        Command::Completions(args) => listing::completions(args),
        Command::Crosscheck(args) => inspect::crosscheck(args),
        Command::Dynamics(args) => inspect::dynamics(args),
        Command::Ik(args) => inspect::ik(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            dynimp::console::eprintln(&error.line());
            ExitCode::from(error.exit_code())
        }
    }
}
