//! The `dynimp` command line: argument parsing and output only; every
//! computation lives in the library.
//!
//! Exit codes: 0 success, 2 invalid input or usage, 1 a failure during a run,
//! 3 a completed but unhealthy run under `run --strict`, 130 a run stopped
//! by Ctrl-C (SIGINT) or SIGTERM. A sweep records its runs that stop at a
//! run-time error or are unhealthy as results (exit 0); it exits 1 only when
//! it cannot write a run or its table. Text goes out through
//! [`dynimp::console`]: a closed stdout (a broken pipe, `| head`) ends the
//! output quietly and leaves the exit code as it was; a stdout that cannot
//! be written (`> /dev/full`) is exit 1 with a line on stderr.

use std::error::Error as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, anyhow};
use clap::{CommandFactory, Parser, Subcommand, ValueEnum};
use serde_json::{Value, json};

use dynimp::builtins::{self, ScenarioSource};
use dynimp::console;
use dynimp::crosscheck::{self, CrosscheckParams};
use dynimp::dynamics::{bias, gravity_torque, mass_matrix, rnea};
use dynimp::ik::{self, IkMethod, IkOptions};
use dynimp::kinematics::{forward_kinematics, tool_jacobian_from};
use dynimp::math::{Pose, SplitMix64, Vec3, rpy_to_rot};
use dynimp::metrics::Channel;
use dynimp::model::{Arm, JointVec};
use dynimp::names;
use dynimp::report::replay::{self, ReplayRecorder};
use dynimp::report::reproduce::{self, Case, Config, PAPER_CASES};
use dynimp::report::{self, OutputKind, Provenance, RunFiles};
use dynimp::scenario::{Override, OverrideError, Scenario};
use dynimp::sim::{self, RunOptions};
use dynimp::study::{self, ReproduceError, ReproduceOptions, RunOutcome, compare};
use dynimp::sweep::{self, Shard};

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
    Run {
        /// The scenario: a TOML file, or a built-in's name (`dynimp scenarios`);
        /// a file of that name wins.
        scenario: String,
        /// Output folder; default `runs/<scenario file stem>/`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Keep every N-th physics step in trace.csv.
        #[arg(long, default_value_t = 1)]
        trace_every: usize,
        /// Do not write the eight figures (position, posture, force, moment, impedance, joints, torques, contact; .svg and .png).
        #[arg(long)]
        no_plots: bool,
        /// Do not write the 3D replay (replay.html).
        #[arg(long)]
        no_replay: bool,
        /// Override a scenario key: `KEY=VALUE`, VALUE is TOML (repeatable), e.g.
        /// `--set wall.stiffness_n_per_m=2e5 --set 'task.force_n=[0,20,0]'`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<Override>,
        /// Exit 3 when the run completes but its health verdict finds problems.
        #[arg(long)]
        strict: bool,
    },
    /// Write the 3D replay (replay.html) of an existing run folder by re-running its scenario.resolved.toml.
    Replay {
        /// The run folder (holds scenario.resolved.toml).
        run_dir: PathBuf,
        /// Where to write the page; default RUN_DIR/replay.html.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
    /// Run two scenarios and compare them: overlaid figures, a metric table (A, B, B/A).
    Compare {
        /// Scenario A (a TOML file or a built-in's name), e.g. the "before".
        a: String,
        /// Scenario B (a TOML file or a built-in's name), e.g. the "after".
        b: String,
        /// Output folder; default `runs/<A stem>_vs_<B stem>/`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Override a key of both scenarios: `KEY=VALUE`, VALUE is TOML (repeatable), e.g.
        /// `--set wall.stiffness_n_per_m=2e5 --set 'task.force_n=[0,20,0]'`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<Override>,
    },
    /// Run every paper case with every impedance mode and write the reproduction report.
    Reproduce {
        /// Output folder; default `runs/reproduce/`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Folder of the paper's scenario files (`<case>.toml`); default the built-ins.
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Override a key of every case's scenario: `KEY=VALUE`, VALUE is TOML (repeatable), e.g.
        /// `--set wall.stiffness_n_per_m=2e5 --set 'task.force_n=[0,20,0]'`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<Override>,
    },
    /// Run a parameter sweep (grid and/or Monte Carlo) of a sweep file: every run not yet
    /// finished in DIR, then DIR/results.csv, results.jsonl, maps/ and summary.md.
    Sweep {
        /// The sweep file (TOML: `base` or `bases`, `[grid]`, `[random]`), or a built-in
        /// sweep's name (`dynimp sweeps`); a file of that name wins.
        file: PathBuf,
        /// Output folder; default `runs/<sweep file stem or name>/`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs at the same time (at most 256); default the number of cores.
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only shard I of N (`I/N`: the runs k with k mod N = I - 1); default from Slurm's
        /// array variables when set: I = (ID - MIN) / STEP + 1, N = COUNT (SLURM_ARRAY_TASK_*).
        #[arg(long)]
        shard: Option<String>,
        /// Print nothing but errors (no progress bar).
        #[arg(long)]
        quiet: bool,
        /// Write each run's figures (.svg and .png) too (a run's replay: `dynimp replay DIR/runs/ID`).
        #[arg(long)]
        figures: bool,
    },
    /// List the built-in scenarios with their descriptions, or print one.
    Scenarios {
        #[command(subcommand)]
        action: Option<ScenariosAction>,
    },
    /// List the built-in sweeps with what each plans, or print one.
    Sweeps {
        #[command(subcommand)]
        action: Option<ScenariosAction>,
    },
    /// Print every scenario key: unit, default, allowed values or range, meaning.
    Keys {
        /// As Markdown (`dynimp keys --markdown > docs/scenario-keys.md`).
        #[arg(long)]
        markdown: bool,
    },
    /// Write a commented scenario file to start from (never overwrites).
    Init {
        /// The file to write, e.g. `my.toml`.
        file: PathBuf,
        /// The built-in scenario to start from.
        #[arg(long, default_value = "wipe_dynamic")]
        from: String,
    },
    /// Print a shell completion script, or the man page (`man`), to stdout.
    Completions {
        /// bash, zsh, fish, elvish, powershell, or man (a roff man page).
        shell: CompletionTarget,
    },
    /// Check Rapier against the analytic dynamics and the contact formulas.
    Crosscheck {
        /// URDF of the arm; default the built-in arm.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Physics step (s).
        #[arg(long, default_value_t = 1e-4)]
        dt: f64,
        /// Duration of the trajectory and energy checks (s).
        #[arg(long, default_value_t = 0.5)]
        duration: f64,
    },
    /// Analytic dynamics and kinematics at one state, as JSON.
    Dynamics {
        /// URDF of the arm; default the built-in arm.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Joint angles q1..q6 (rad), comma-separated.
        #[arg(long, allow_hyphen_values = true)]
        q: Option<String>,
        /// Joint rates (rad/s); default zero.
        #[arg(long, allow_hyphen_values = true)]
        v: Option<String>,
        /// Joint accelerations (rad/s^2); default zero.
        #[arg(long, allow_hyphen_values = true)]
        a: Option<String>,
        /// Gravity magnitude (m/s^2), acting along -z.
        #[arg(long, default_value_t = 9.81, allow_hyphen_values = true)]
        gravity: f64,
        /// Print N random states instead (one JSON object per line; N at most 1,000,000).
        #[arg(long)]
        random: Option<usize>,
        /// Seed of the random states.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Inverse kinematics of one tool pose, as JSON.
    Ik {
        /// URDF of the arm; default the built-in arm.
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// Tool position x,y,z (m, world).
        #[arg(long, allow_hyphen_values = true)]
        position: String,
        /// Tool roll,pitch,yaw (rad, URDF convention R = Rz Ry Rx).
        #[arg(long, allow_hyphen_values = true)]
        rpy: String,
        /// Seed joints q1..q6 (rad); default the zero pose.
        #[arg(long, allow_hyphen_values = true)]
        seed: Option<String>,
        /// Method: `search` (the paper's) or `dls`.
        #[arg(long, default_value = "search")]
        method: String,
    },
}

/// What `dynimp scenarios` and `dynimp sweeps` do besides listing.
#[derive(Subcommand)]
enum ScenariosAction {
    /// Print a built-in's TOML.
    Show {
        /// The built-in's name, e.g. `wipe_dynamic`, `robustness_envelope`.
        name: String,
    },
}

/// What `dynimp completions` prints.
#[derive(Clone, Copy, ValueEnum)]
enum CompletionTarget {
    /// Bash completions.
    Bash,
    /// Zsh completions.
    Zsh,
    /// Fish completions.
    Fish,
    /// Elvish completions.
    Elvish,
    /// PowerShell completions.
    Powershell,
    /// The man page (roff), e.g. `dynimp completions man > dynimp.1`.
    Man,
}

/// Exit code of `run --strict` when the run completed but is unhealthy.
const EXIT_UNHEALTHY: u8 = 3;

/// Exit code of a run stopped by SIGINT or SIGTERM (128 + SIGINT, the
/// shell's convention for Ctrl-C).
const EXIT_INTERRUPTED: u8 = 130;

/// The flag set on SIGINT or SIGTERM (the `ctrlc` crate's handler, installed
/// on the first call): runs check it between steps and stop.
fn interrupt_flag() -> &'static AtomicBool {
    static FLAG: AtomicBool = AtomicBool::new(false);
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        // Without a handler (one already installed by the host process), a
        // signal ends the process the default way; the run itself is fine.
        let _ = ctrlc::set_handler(|| FLAG.store(true, Ordering::Relaxed));
    });
    &FLAG
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    fn input(error: anyhow::Error) -> Self {
        Self { code: 2, error }
    }

    fn run(error: anyhow::Error) -> Self {
        Self { code: 1, error }
    }

    /// A write to stdout that failed (not a closed reader: that is quiet).
    fn stdout(error: std::io::Error) -> Self {
        Self::run(anyhow!("writing to stdout: {error}"))
    }

    fn interrupted(error: anyhow::Error) -> Self {
        Self {
            code: EXIT_INTERRUPTED,
            error,
        }
    }

    fn unhealthy(error: anyhow::Error) -> Self {
        Self {
            code: EXIT_UNHEALTHY,
            error,
        }
    }
}

/// `println!` through [`console::println`]; a failed write returns its [`Failure`].
macro_rules! outln {
    ($($arg:tt)*) => {
        console::println(&format!($($arg)*)).map_err(Failure::stdout)?
    };
}

/// `print!` through [`console::print`]; a failed write returns its [`Failure`].
macro_rules! out {
    ($($arg:tt)*) => {
        console::print(&format!($($arg)*)).map_err(Failure::stdout)?
    };
}

/// `eprintln!` through [`console::eprintln`] (never fails).
macro_rules! errln {
    ($($arg:tt)*) => {
        console::eprintln(&format!($($arg)*))
    };
}

mod cli;
use cli::inspect::{cmd_crosscheck, cmd_dynamics, cmd_ik};
use cli::listing::{cmd_completions, cmd_init, cmd_scenarios, cmd_sweeps};
use cli::study::{cmd_reproduce, cmd_sweep};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match e.source().and_then(|s| s.downcast_ref::<OverrideError>()) {
            // A bad `--set` on one line: clap's own message quotes the raw
            // argument, line breaks and all.
            Some(bad) => {
                errln!("error: {bad}");
                return ExitCode::from(2);
            }
            None => e.exit(),
        },
    };
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            quiet,
            trace_every,
            no_plots,
            no_replay,
            set,
            strict,
        } => cmd_run(
            &scenario,
            &set,
            out,
            quiet,
            trace_every,
            no_plots,
            no_replay,
            strict,
        ),
        Command::Replay {
            run_dir,
            out,
            quiet,
        } => cmd_replay(&run_dir, out, quiet),
        Command::Compare {
            a,
            b,
            out,
            quiet,
            set,
        } => cmd_compare(&a, &b, &set, out, quiet),
        Command::Reproduce {
            out,
            quiet,
            scenarios,
            set,
        } => cmd_reproduce(scenarios, &set, out, quiet),
        Command::Sweep {
            file,
            out,
            jobs,
            shard,
            quiet,
            figures,
        } => cmd_sweep(&file, out, jobs, shard.as_deref(), quiet, figures),
        Command::Scenarios { action } => cmd_scenarios(action),
        Command::Sweeps { action } => cmd_sweeps(action),
        Command::Keys { markdown } => {
            console::print(&dynimp::scenario::keys::listing(markdown)).map_err(Failure::stdout)
        }
        Command::Init { file, from } => cmd_init(&file, &from),
        Command::Completions { shell } => cmd_completions(shell),
        Command::Crosscheck { urdf, dt, duration } => cmd_crosscheck(urdf.as_deref(), dt, duration),
        Command::Dynamics {
            urdf,
            q,
            v,
            a,
            gravity,
            random,
            seed,
        } => cmd_dynamics(
            urdf.as_deref(),
            q.as_deref(),
            v.as_deref(),
            a.as_deref(),
            gravity,
            random,
            seed,
        ),
        Command::Ik {
            urdf,
            position,
            rpy,
            seed,
            method,
        } => cmd_ik(urdf.as_deref(), &position, &rpy, seed.as_deref(), &method),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            errln!("error: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}

/// A progress bar (`indicatif`) on stderr when it is a terminal and output
/// is not quiet.
fn progress_bar(quiet: bool, label: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(PROGRESS_STEPS);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}%")
            .expect("a valid progress template")
            .progress_chars("#>-"),
    );
    bar.set_prefix(label.to_string());
    Some(bar)
}

/// The resolution of the progress bar.
const PROGRESS_STEPS: u64 = 1000;

/// The fraction-done callback that moves `bar`.
fn progress_update(bar: &indicatif::ProgressBar) -> impl Fn(f64) + Sync + '_ {
    move |f: f64| bar.set_position((f.clamp(0.0, 1.0) * PROGRESS_STEPS as f64) as u64)
}

/// The default output folder `runs/<name>/` of a command given no `--out`;
/// `name` (made of `what`) must follow [`names::check_name`], so that the
/// folder stays under `runs/`.
fn default_dir(name: &str, what: &str) -> Result<PathBuf, Failure> {
    names::check_name("name", name).map_err(|e| {
        Failure::input(anyhow!(
            "the default --out runs/<name>/: {e} (the name is {what}); give --out"
        ))
    })?;
    Ok(PathBuf::from("runs").join(name))
}

/// The scenario a command-line argument names, with the `--set` overrides.
fn load_scenario(arg: &str, set: &[Override]) -> Result<Scenario, Failure> {
    builtins::resolve(arg)
        .and_then(|s| s.with_overrides(set))
        .map_err(|e| Failure::input(e.into()))
}

// One parameter per `run` flag, as clap parses them.
#[allow(clippy::too_many_arguments)]
fn cmd_run(
    scenario: &str,
    set: &[Override],
    out: Option<PathBuf>,
    quiet: bool,
    trace_every: usize,
    no_plots: bool,
    no_replay: bool,
    strict: bool,
) -> Result<(), Failure> {
    if trace_every == 0 {
        return Err(Failure::input(anyhow!("--trace-every: must be at least 1")));
    }
    let scenario = load_scenario(scenario, set)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));
    report::check_output_dir(&dir, OutputKind::Run).map_err(|m| Failure::input(anyhow!(m)))?;
    report::check_writable(&dir).map_err(|m| Failure::input(anyhow!(m)))?;
    let bar = progress_bar(quiet, &scenario.name);
    let update = bar.as_ref().map(progress_update);
    let options = RunOptions {
        trace_every,
        progress: update.as_ref().map(|u| u as &dyn Fn(f64)),
        stop: Some(interrupt_flag()),
        ..RunOptions::default()
    };
    // Its page is written into the staging folder with the rest of the run.
    let mut recorder = (!no_replay)
        .then(|| ReplayRecorder::new(&scenario, replay::DISPLAY_RATE_HZ))
        .transpose()
        .map_err(|e| Failure::input(e.into()))?;
    let mut extra: Vec<&mut dyn sim::Recorder> = Vec::new();
    if let Some(r) = recorder.as_mut() {
        extra.push(r);
    }
    let provenance = Provenance::current(&scenario.name);
    let files = RunFiles {
        trace: true,
        plots: !no_plots,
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
            return Err(Failure::run(anyhow!(
                "{} (trace and summary up to it in {})",
                study::failure_message(&scenario, &error),
                dir.display()
            )));
        }
        Ok(RunOutcome::Failed {
            error,
            partial: None,
        }) => {
            return Err(Failure::run(anyhow!(
                "{}: the run could not start: {error}",
                scenario.name
            )));
        }
        Ok(RunOutcome::NotStarted | RunOutcome::Interrupted) => {
            return Err(Failure::interrupted(anyhow!(
                "{}: interrupted; nothing written",
                scenario.name
            )));
        }
        Err(e) => {
            return Err(Failure::run(anyhow!(e).context(format!(
                "{}: writing {}",
                scenario.name,
                dir.display()
            ))));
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
    if strict && !s.health.ok {
        return Err(Failure::unhealthy(anyhow!("{verdict} (--strict)")));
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

fn cmd_replay(run_dir: &Path, out: Option<PathBuf>, quiet: bool) -> Result<(), Failure> {
    let page = out.unwrap_or_else(|| run_dir.join(replay::REPLAY_FILE));
    let written = study::replay_run_dir(run_dir, &page).map_err(|e| {
        if e.is_input() {
            Failure::input(e.into())
        } else {
            Failure::run(e.into())
        }
    })?;
    if !quiet {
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

fn cmd_compare(
    a: &str,
    b: &str,
    set: &[Override],
    out: Option<PathBuf>,
    quiet: bool,
) -> Result<(), Failure> {
    let sa = load_scenario(a, set)?;
    let sb = load_scenario(b, set)?;
    let dir = match out {
        Some(dir) => dir,
        None => default_dir(
            &format!("{}_vs_{}", sa.name, sb.name),
            "the two scenarios' names",
        )?,
    };
    report::check_output_dir(&dir, OutputKind::Compare).map_err(|m| Failure::input(anyhow!(m)))?;
    let result = compare::compare(&sa, &sb, Some(interrupt_flag())).map_err(|e| {
        if e.interrupted() {
            Failure::interrupted(anyhow!("{e}; nothing written"))
        } else {
            Failure::run(e.into())
        }
    })?;
    report::compare::write_compare(&dir, &sa, &sb, &result)
        .with_context(|| format!("writing {}", dir.display()))
        .map_err(Failure::run)?;
    if !quiet {
        out!("{}", result.comparison.to_markdown());
        outln!("-> {}", dir.display());
    }
    if let Some(e) = result.comparison.errors.iter().flatten().next() {
        return Err(Failure::run(anyhow!("{e} (recorded in {})", dir.display())));
    }
    Ok(())
}
