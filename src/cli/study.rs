//! `dynimp reproduce` and `dynimp sweep`: the many-run commands.

use std::path::PathBuf;

use clap::Args;
use dynimp::report::RunStatus;
use dynimp::report::reproduce::{self, Case, Config, PAPER_CASES};
use dynimp::report::{self, OutputKind};
use dynimp::scenario::ScenarioError;
use dynimp::scenario::ScenarioSource;
use dynimp::study::{self, ReproduceOptions};
use dynimp::sweep::{self, Shard};

use super::error::CliError;
use super::flags::{Jobs, Overrides, Quiet, set_help};
use super::{default_dir, interrupt_flag, progress_bar, progress_bar_with, progress_update};

/// `dynimp reproduce`.
#[derive(Args)]
#[command(mut_arg("set", |a| a.help(set_help!("a key of every case's scenario"))))]
pub(crate) struct ReproduceArgs {
    /// Output folder; default `runs/reproduce/`.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    quiet: Quiet,
    /// Folder of the paper's scenario files (`<case>.toml`); default the built-ins.
    #[arg(long)]
    scenarios: Option<PathBuf>,
    #[command(flatten)]
    overrides: Overrides,
}

/// `dynimp sweep`.
#[derive(Args)]
#[command(mut_arg("quiet", |a| a.help("Print nothing but errors (no progress bar)")))]
pub(crate) struct SweepArgs {
    /// The sweep file (TOML: `base` or `bases`, `[grid]`, `[random]`), or a built-in
    /// sweep's name (`dynimp sweeps`); a file of that name wins.
    file: PathBuf,
    /// Output folder; default `runs/<sweep file stem or name>/`.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    jobs: Jobs,
    /// Run only shard I of N (`I/N`: the runs k with k mod N = I - 1); default from Slurm's
    /// array variables when set: I = (ID - MIN) / STEP + 1, N = COUNT (SLURM_ARRAY_TASK_*).
    #[arg(long)]
    shard: Option<Shard>,
    #[command(flatten)]
    quiet: Quiet,
    /// Write each run's figures (.svg and .png) too (a run's replay: `dynimp replay DIR/runs/ID`).
    #[arg(long)]
    figures: bool,
}

/// `dynimp reproduce`: every paper case in every configuration, the
/// report, and a line of what it found.
pub(crate) fn reproduce(args: ReproduceArgs) -> Result<(), CliError> {
    let started = std::time::Instant::now();
    let quiet = args.quiet.quiet;
    let source = args
        .scenarios
        .map_or(ScenarioSource::BuiltIn, ScenarioSource::Dir);
    let cases = Config::ALL
        .iter()
        .flat_map(|&config| PAPER_CASES.iter().map(move |spec| (config, spec)))
        .map(|(config, spec)| {
            Ok(Case {
                spec: *spec,
                config,
                scenario: source
                    .load(&config.key(spec.stem))?
                    .with_overrides(&args.overrides.set)?,
            })
        })
        .collect::<Result<Vec<_>, ScenarioError>>()?;
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("runs").join("reproduce"));
    report::check_output_dir(&dir, OutputKind::Reproduce)?;
    let bar = progress_bar(quiet, "reproduce");
    let update = bar.as_ref().map(progress_update);
    let options = ReproduceOptions {
        progress: update.as_ref().map(|u| u as &(dyn Fn(f64) + Sync)),
        stop: Some(interrupt_flag()),
        ..ReproduceOptions::default()
    };
    let result = study::reproduce(&cases, &options)?;
    if let Some(bar) = &bar {
        bar.finish();
    }
    reproduce::write_reproduction(&dir, &result).map_err(|error| CliError::Write {
        path: dir.clone(),
        error,
    })?;
    let r = &result.report;
    let failed = r
        .runs
        .iter()
        .filter(|run| run.status != RunStatus::Ok)
        .count();
    let report = dir.join("report.md");
    if !quiet {
        out!("{}", r.rows_markdown());
        let met = r.rows.iter().filter(|row| row.verdict.reaches()).count();
        outln!(
            "{} runs ({failed} failed) in {:.2} s, {:.2} s in all; {met} of {} paper figures reproduced or better -> {}",
            r.runs.len(),
            r.wall_time_s,
            started.elapsed().as_secs_f64(),
            r.rows.len(),
            report.display()
        );
    }
    if failed > 0 {
        return Err(CliError::RunsFailed {
            failed,
            total: r.runs.len(),
            report,
        });
    }
    Ok(())
}

/// `dynimp sweep`: the runs of this shard not yet finished, then the
/// table once every shard's runs are.
pub(crate) fn sweep(args: SweepArgs) -> Result<(), CliError> {
    let quiet = args.quiet.quiet;
    let file = args.file.as_path();
    let shard = match args.shard {
        Some(shard) => Some(shard),
        None => Shard::from_slurm(|name| std::env::var(name).ok()).map_err(CliError::Slurm)?,
    };
    let jobs = args.jobs.count()?;
    let stem = file.file_stem().unwrap_or_default().to_string_lossy();
    let dir = match args.out {
        Some(dir) => dir,
        None => default_dir(&stem, "the sweep file's stem")?,
    };
    // The folder is checked before the (possibly long) planning.
    report::check_output_dir(&dir, OutputKind::Sweep)?;
    report::check_writable(&dir)?;
    let planning = progress_bar(quiet, &format!("planning {stem}"));
    let planned = planning.as_ref().map(progress_update);
    let plan =
        sweep::load_with_progress(file, planned.as_ref().map(|u| u as &(dyn Fn(f64) + Sync)))?;
    if let Some(bar) = &planning {
        bar.finish_and_clear();
    }
    let bar = (!quiet).then(|| {
        progress_bar_with(
            "{prefix} [{bar:40}] {percent:>3}% {elapsed_precise} ETA {eta_precise}",
            &format!("sweep {stem}"),
        )
    });
    let update = bar.as_ref().map(progress_update);
    let options = sweep::SweepOptions {
        out: &dir,
        jobs,
        shard,
        figures: args.figures,
        progress: update.as_ref().map(|u| u as &(dyn Fn(f64) + Sync)),
    };
    let outcome = sweep::run_sweep(&plan, &options).map_err(|error| CliError::Write {
        path: dir.clone(),
        error,
    })?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    for e in &outcome.write_errors {
        errln!("error: {e}");
    }
    let not_written = || match outcome.write_errors.len() {
        0 => Ok(()),
        n => Err(CliError::RunsNotWritten(n)),
    };
    let shard_text = shard.map_or(String::new(), |s| {
        format!(" (shard {s}: {} runs)", outcome.in_shard)
    });
    if !quiet {
        outln!(
            "{}: {} runs{shard_text}; ran {}, {} already finished",
            file.display(),
            outcome.total,
            outcome.ran,
            outcome.skipped
        );
    }
    let Some(rows) = &outcome.rows else {
        if !quiet {
            outln!(
                "other shards' runs are not finished yet; `dynimp sweep {} --out {}` writes the table once they are",
                file.display(),
                dir.display()
            );
        }
        return not_written();
    };
    if !quiet {
        let failed = rows.iter().filter(|r| r.status != RunStatus::Ok).count();
        let unhealthy = rows
            .iter()
            .filter(|r| r.status == RunStatus::Ok && !r.is_good())
            .count();
        outln!(
            "{failed} stopped at a run-time error, {unhealthy} unhealthy (both recorded as results) -> {}",
            dir.join("results.csv").display()
        );
    }
    not_written()
}
