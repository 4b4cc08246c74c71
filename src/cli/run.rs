//! `dynimp run`, `dynimp replay` and `dynimp compare`: one run into its
//! folder, the replay page of a run folder, and two runs side by side.

use std::path::PathBuf;

use clap::Args;
use dynimp::metrics::Channel;
use dynimp::report::replay::{self, ReplayRecorder};
use dynimp::report::{self, OutputKind, Provenance, RunFiles, compare};
use dynimp::sim::{self, RunOptions};
use dynimp::study::{self, RunOutcome};

use super::error::{CliError, FlagError};
use super::flags::{Overrides, Quiet, set_help};
use super::{default_dir, interrupt_flag, load_scenario, progress_bar, progress_update};

/// `dynimp run`.
#[derive(Args)]
pub(crate) struct RunArgs {
    /// The scenario: a TOML file, or a built-in's name (`dynimp scenarios`);
    /// a file of that name wins.
    scenario: String,
    /// Output folder; default `runs/<scenario file stem>/`.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    quiet: Quiet,
    /// Keep every N-th physics step in trace.csv.
    #[arg(long, default_value_t = 1)]
    trace_every: usize,
    /// Do not write the eight figures (position, posture, force, moment, impedance, joints, torques, contact; .svg and .png).
    #[arg(long)]
    no_plots: bool,
    /// Do not write the 3D replay (replay.html).
    #[arg(long)]
    no_replay: bool,
    #[command(flatten)]
    overrides: Overrides,
    /// Exit 3 when the run completes but its health verdict finds problems.
    #[arg(long)]
    strict: bool,
}

/// `dynimp replay`.
#[derive(Args)]
pub(crate) struct ReplayArgs {
    /// The run folder (holds scenario.resolved.toml).
    run_dir: PathBuf,
    /// Where to write the page; default RUN_DIR/replay.html.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    quiet: Quiet,
}

/// `dynimp compare`.
#[derive(Args)]
#[command(mut_arg("set", |a| a.help(set_help!("a key of both scenarios"))))]
pub(crate) struct CompareArgs {
    /// Scenario A (a TOML file or a built-in's name), e.g. the "before".
    a: String,
    /// Scenario B (a TOML file or a built-in's name), e.g. the "after".
    b: String,
    /// Output folder; default `runs/<A stem>_vs_<B stem>/`.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    quiet: Quiet,
    #[command(flatten)]
    overrides: Overrides,
}

/// `dynimp run`: the run into its folder, a line of its numbers, its
/// health warnings and verdict.
pub(crate) fn run(args: RunArgs) -> Result<(), CliError> {
    if args.trace_every == 0 {
        return Err(FlagError::TraceEveryZero.into());
    }
    let quiet = args.quiet.quiet;
    let scenario = load_scenario(&args.scenario, &args.overrides.set)?;
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));
    report::check_output_dir(&dir, OutputKind::Run)?;
    report::check_writable(&dir)?;
    let bar = progress_bar(quiet, &scenario.name);
    let update = bar.as_ref().map(progress_update);
    let options = RunOptions {
        trace_every: args.trace_every,
        progress: update.as_ref().map(|u| u as &dyn Fn(f64)),
        stop: Some(interrupt_flag()),
        ..RunOptions::default()
    };
    // Its page is written into the staging folder with the rest of the run.
    let mut recorder = (!args.no_replay)
        .then(|| ReplayRecorder::new(&scenario, replay::DISPLAY_RATE_HZ))
        .transpose()
        .map_err(|error| CliError::ReplaySetup(Box::new(error)))?;
    let mut extra: Vec<&mut dyn sim::Recorder> = Vec::new();
    if let Some(r) = recorder.as_mut() {
        extra.push(r);
    }
    let provenance = Provenance::current(&scenario.name);
    let files = RunFiles {
        trace: true,
        plots: !args.no_plots,
    };
    let result = study::run_into(&dir, &scenario, &options, &mut extra, &provenance, files);
    if let Some(bar) = &bar {
        bar.finish();
    }
    let output = match result {
        Ok(RunOutcome::Completed(output)) => output,
        Ok(RunOutcome::Failed {
            error,
            partial: Some(_),
        }) => {
            let message = study::failure_message(&scenario, &error);
            return Err(CliError::RunFailed { message, dir });
        }
        Ok(RunOutcome::Failed {
            error,
            partial: None,
        }) => {
            return Err(CliError::RunNotStarted {
                scenario: scenario.name,
                error: Box::new(error),
            });
        }
        Ok(RunOutcome::NotStarted | RunOutcome::Interrupted) => {
            return Err(CliError::RunInterrupted {
                scenario: scenario.name,
            });
        }
        Err(error) => {
            return Err(CliError::RunWrite {
                scenario: scenario.name,
                dir,
                error,
            });
        }
    };
    let s = &output.summary;
    if !quiet {
        let fy = s.metrics.get(Channel::Fy).expect("Fy is a channel");
        let x = s.metrics.get(Channel::X).expect("x is a channel");
        outln!(
            "{}: {} steps in {:.3} s; Fy max error after transient {:.2e} N ({:.2e} %), x error at end {:.2e} m -> {}",
            scenario.name,
            s.steps,
            s.wall_time_s,
            fy.max_abs_error_after_transient.unwrap_or(f64::NAN),
            fy.max_abs_error_after_transient_pct.unwrap_or(f64::NAN),
            x.final_error,
            dir.display()
        );
    }
    for line in s.health.warning_lines(&scenario.name) {
        errln!("{line}");
    }
    let verdict = s.health.verdict_line(&scenario.name);
    if args.strict && !s.health.ok {
        return Err(CliError::Unhealthy(verdict));
    }
    if s.health.ok {
        if !quiet {
            outln!("{verdict}");
        }
    } else {
        errln!("{verdict}");
    }
    Ok(())
}

/// `dynimp replay`: the page of a run folder, re-run from its
/// `scenario.resolved.toml`.
pub(crate) fn replay(args: ReplayArgs) -> Result<(), CliError> {
    let page = args
        .out
        .unwrap_or_else(|| args.run_dir.join(replay::REPLAY_FILE));
    let written = study::replay_run_dir(&args.run_dir, &page)?;
    if !args.quiet.quiet {
        outln!(
            "{}: {} frames, {} bytes -> {}",
            written.scenario,
            written.frames,
            written.bytes,
            page.display()
        );
    }
    if let Some(failure) = &written.failure {
        errln!(
            "warning: {}: the run failed ({failure}); the replay ends at the failure",
            written.scenario
        );
    }
    Ok(())
}

/// `dynimp compare`: both runs, their overlaid figures and metric table.
pub(crate) fn compare(args: CompareArgs) -> Result<(), CliError> {
    let sa = load_scenario(&args.a, &args.overrides.set)?;
    let sb = load_scenario(&args.b, &args.overrides.set)?;
    let dir = match args.out {
        Some(dir) => dir,
        None => default_dir(
            &format!("{}_vs_{}", sa.name, sb.name),
            "the two scenarios' names",
        )?,
    };
    report::check_output_dir(&dir, OutputKind::Compare)?;
    let result =
        study::compare(&sa, &sb, Some(interrupt_flag())).map_err(|error| CliError::Compare {
            error: Box::new(error),
        })?;
    compare::write_compare(&dir, &sa, &sb, &result).map_err(|error| CliError::Write {
        path: dir.clone(),
        error,
    })?;
    if !args.quiet.quiet {
        out!("{}", result.comparison.to_markdown());
        outln!("-> {}", dir.display());
    }
    if let Some(message) = result.comparison.errors.iter().flatten().next() {
        return Err(CliError::Recorded {
            message: message.clone(),
            dir,
        });
    }
    Ok(())
}
