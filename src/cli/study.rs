//! `dynimp reproduce` and `dynimp sweep`: the many-run commands.

use crate::*;
use dynimp::report::RunStatus;

pub(crate) fn cmd_reproduce(
    scenarios: Option<PathBuf>,
    set: &[Override],
    out: Option<PathBuf>,
    quiet: bool,
) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let source = scenarios.map_or(ScenarioSource::BuiltIn, ScenarioSource::Dir);
    let cases = Config::ALL
        .iter()
        .flat_map(|&config| PAPER_CASES.iter().map(move |spec| (config, spec)))
        .map(|(config, spec)| {
            Ok(Case {
                spec: *spec,
                config,
                scenario: source.load(&config.key(spec.stem))?.with_overrides(set)?,
            })
        })
        .collect::<Result<Vec<_>, dynimp::scenario::ScenarioError>>()
        .map_err(|e| Failure::input(e.into()))?;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join("reproduce"));
    report::check_output_dir(&dir, OutputKind::Reproduce)
        .map_err(|m| Failure::input(anyhow!(m)))?;
    let bar = progress_bar(quiet, "reproduce");
    let update = bar.as_ref().map(progress_update);
    let options = ReproduceOptions {
        progress: update.as_ref().map(|u| u as &(dyn Fn(f64) + Sync)),
        stop: Some(interrupt_flag()),
        ..ReproduceOptions::default()
    };
    let result = study::reproduce(&cases, &options).map_err(|e| match e {
        ReproduceError::Interrupted => Failure::interrupted(anyhow!("reproduce: {e}")),
        ReproduceError::Scenario(_) => Failure::input(e.into()),
        ReproduceError::Execute(_) => Failure::run(e.into()),
    })?;
    if let Some(bar) = &bar {
        bar.finish();
    }
    reproduce::write_reproduction(&dir, &result)
        .with_context(|| format!("writing {}", dir.display()))
        .map_err(Failure::run)?;
    if !quiet {
        let r = &result.report;
        out!("{}", r.rows_markdown());
        let met = r.rows.iter().filter(|row| row.verdict.reaches()).count();
        let failed = r
            .runs
            .iter()
            .filter(|run| run.status != RunStatus::Ok)
            .count();
        outln!(
            "{} runs ({failed} failed) in {:.2} s, {:.2} s in all; {met} of {} paper figures reproduced or better -> {}",
            r.runs.len(),
            r.wall_time_s,
            started.elapsed().as_secs_f64(),
            r.rows.len(),
            dir.join("report.md").display()
        );
    }
    let failed = result
        .report
        .runs
        .iter()
        .filter(|run| run.status != RunStatus::Ok)
        .count();
    if failed > 0 {
        return Err(Failure::run(anyhow!(
            "{failed} of {} runs failed (see {})",
            result.report.runs.len(),
            dir.join("report.md").display()
        )));
    }
    Ok(())
}

pub(crate) fn cmd_sweep(
    file: &Path,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<&str>,
    quiet: bool,
    figures: bool,
) -> Result<(), Failure> {
    let input = |m: String| Failure::input(anyhow!(m));
    let shard = match shard {
        Some(s) => Some(
            s.parse::<Shard>()
                .map_err(|m| input(format!("--shard {m}")))?,
        ),
        None => Shard::from_slurm(|name| std::env::var(name).ok()).map_err(input)?,
    };
    let jobs = match jobs {
        Some(n) if !(1..=sweep::MAX_JOBS).contains(&n) => {
            return Err(input(format!(
                "--jobs {n}: must be between 1 and {}",
                sweep::MAX_JOBS
            )));
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let stem = file.file_stem().unwrap_or_default().to_string_lossy();
    let dir = match out {
        Some(dir) => dir,
        None => default_dir(&stem, "the sweep file's stem")?,
    };
    // The folder is checked before the (possibly long) planning.
    report::check_output_dir(&dir, OutputKind::Sweep).map_err(input)?;
    report::check_writable(&dir).map_err(input)?;
    let planning = progress_bar(quiet, &format!("planning {stem}"));
    let planned = planning.as_ref().map(progress_update);
    let plan =
        sweep::load_with_progress(file, planned.as_ref().map(|u| u as &(dyn Fn(f64) + Sync)))
            .map_err(|e| Failure::input(e.into()))?;
    if let Some(bar) = &planning {
        bar.finish_and_clear();
    }
    let bar = (!quiet).then(|| {
        let bar = indicatif::ProgressBar::new(PROGRESS_STEPS);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:40}] {percent:>3}% {elapsed_precise} ETA {eta_precise}",
            )
            .expect("a valid progress template")
            .progress_chars("#>-"),
        );
        bar.set_prefix(format!("sweep {stem}"));
        bar
    });
    let update = bar.as_ref().map(progress_update);
    let options = sweep::SweepOptions {
        out: &dir,
        jobs,
        shard,
        figures,
        progress: update.as_ref().map(|u| u as &(dyn Fn(f64) + Sync)),
    };
    let outcome = sweep::run_sweep(&plan, &options)
        .with_context(|| format!("writing {}", dir.display()))
        .map_err(Failure::run)?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    for e in &outcome.write_errors {
        errln!("error: {e}");
    }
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
        return if outcome.write_errors.is_empty() {
            Ok(())
        } else {
            Err(Failure::run(anyhow!(
                "{} runs could not be written",
                outcome.write_errors.len()
            )))
        };
    };
    let failed = rows.iter().filter(|r| r.status != RunStatus::Ok).count();
    let unhealthy = rows
        .iter()
        .filter(|r| r.status == RunStatus::Ok && !r.is_good())
        .count();
    if !quiet {
        outln!(
            "{failed} stopped at a run-time error, {unhealthy} unhealthy (both recorded as results) -> {}",
            dir.join("results.csv").display()
        );
    }
    if !outcome.write_errors.is_empty() {
        return Err(Failure::run(anyhow!(
            "{} runs could not be written",
            outcome.write_errors.len()
        )));
    }
    Ok(())
}
