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
use dynimp::report::replay::{self, ReplayError, ReplayRecorder};
use dynimp::report::reproduce::{
    self, Case, Config, PAPER_CASES, ReproduceError, ReproduceOptions,
};
use dynimp::report::{self, OutputKind, Provenance, RunDirError, RunFiles, RunWritten, compare};
use dynimp::scenario::{Override, OverrideError, Scenario};
use dynimp::sim::{self, RunOptions};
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
        /// Do not write the figures (position, posture, force, moment, impedance .svg).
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
        /// Write each run's figures (.svg) too (a run's replay: `dynimp replay DIR/runs/ID`).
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

/// Parses `n` comma-separated finite numbers given to `--name`.
fn parse_list(name: &str, text: &str, n: usize) -> Result<Vec<f64>, Failure> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            let v: f64 = s
                .parse()
                .map_err(|_| anyhow!("--{name}: '{s}' is not a number"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(anyhow!("--{name}: {s} is not finite"))
            }
        })
        .collect::<Result<_, _>>()
        .map_err(Failure::input)?;
    if values.len() != n {
        return Err(Failure::input(anyhow!(
            "--{name}: expected {n} comma-separated numbers, got {} ('{text}')",
            values.len()
        )));
    }
    Ok(values)
}

fn parse_joints(name: &str, text: Option<&str>) -> Result<JointVec<6>, Failure> {
    match text {
        None => Ok(JointVec::zeros()),
        Some(t) => Ok(JointVec::from_column_slice(&parse_list(name, t, 6)?)),
    }
}

/// The arm of `--urdf`, or the built-in arm.
fn load_arm(path: Option<&Path>) -> Result<Arm, Failure> {
    match path {
        Some(path) => Arm::from_urdf_file(path)
            .with_context(|| format!("--urdf {}", path.display()))
            .map_err(Failure::input),
        None => builtins::arm()
            .context("the built-in arm")
            .map_err(Failure::run),
    }
}

fn rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Value {
    json!(
        (0..R)
            .map(|i| (0..C).map(|j| m[(i, j)]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

fn vec_json(v: &[f64]) -> Value {
    json!(v)
}

/// The `dynamics` JSON object of one state.
fn dynamics_json(
    arm: &Arm,
    q: &JointVec<6>,
    v: &JointVec<6>,
    a: &JointVec<6>,
    gravity: f64,
) -> Value {
    let g_w = Vec3::new(0.0, 0.0, -gravity);
    let poses = forward_kinematics(arm, q);
    let h = bias(arm, q, v, &g_w);
    json!({
        "q": vec_json(q.as_slice()),
        "v": vec_json(v.as_slice()),
        "a": vec_json(a.as_slice()),
        "mass_matrix": rows(&mass_matrix(arm, q)),
        "gravity": vec_json(gravity_torque(arm, q, &g_w).as_slice()),
        "bias": vec_json(h.as_slice()),
        "tau": vec_json(rnea(arm, q, v, a, &g_w).as_slice()),
        "friction": vec_json(arm.friction_torque(v).as_slice()),
        "tool_position": vec_json(poses.tool.translation.as_slice()),
        "tool_rotation": rows(&poses.tool.rotation),
        "jacobian": rows(&tool_jacobian_from(&poses)),
    })
}

/// Most states `dynamics --random` prints: a million take about 25 s and
/// 2.6 GB of JSON lines (measured: 100,000 in 2.3 s, 260 MB); more is a
/// mistake (several seeds split a larger study).
const DYNAMICS_MAX_RANDOM: usize = 1_000_000;

/// The first quantity of a `dynamics` object that is not finite (JSON
/// writes a non-finite number as `null`), e.g. `bias` at `--v 1e200,...`.
fn non_finite_quantity(object: &Value) -> Option<&str> {
    fn has_null(v: &Value) -> bool {
        v.is_null() || v.as_array().is_some_and(|a| a.iter().any(has_null))
    }
    let map = object.as_object()?;
    map.iter()
        .find(|(_, v)| has_null(v))
        .map(|(k, _)| k.as_str())
}

/// [`dynamics_json`], or exit 1 naming the first quantity that is not finite.
fn finite_dynamics(object: Value) -> Result<Value, Failure> {
    match non_finite_quantity(&object) {
        Some(name) => Err(Failure::run(anyhow!(
            "dynamics: {name} is not finite at this state (its magnitudes overflow f64)"
        ))),
        None => Ok(object),
    }
}

fn cmd_dynamics(
    urdf: Option<&Path>,
    q: Option<&str>,
    v: Option<&str>,
    a: Option<&str>,
    gravity: f64,
    random: Option<usize>,
    seed: u64,
) -> Result<(), Failure> {
    if !gravity.is_finite() {
        return Err(Failure::input(anyhow!(
            "--gravity: {gravity} is not finite"
        )));
    }
    if let Some(n) = random.filter(|&n| n > DYNAMICS_MAX_RANDOM) {
        return Err(Failure::input(anyhow!(
            "--random {n}: at most {DYNAMICS_MAX_RANDOM} states (use several --seed values)"
        )));
    }
    let arm = load_arm(urdf)?;
    if let Some(n) = random {
        let mut rng = SplitMix64::new(seed);
        for _ in 0..n {
            let mut sample = |lo: f64, hi: f64| JointVec::<6>::from_fn(|_, _| rng.range(lo, hi));
            let pi = std::f64::consts::PI;
            let (q, v, a) = (sample(-pi, pi), sample(-2.0, 2.0), sample(-5.0, 5.0));
            outln!(
                "{}",
                finite_dynamics(dynamics_json(&arm, &q, &v, &a, gravity))?
            );
            if console::stdout_closed() {
                break;
            }
        }
        return Ok(());
    }
    let Some(q) = q else {
        return Err(Failure::input(anyhow!(
            "--q: required unless --random is given"
        )));
    };
    let q = parse_joints("q", Some(q))?;
    let v = parse_joints("v", v)?;
    let a = parse_joints("a", a)?;
    outln!(
        "{}",
        serde_json::to_string_pretty(&finite_dynamics(dynamics_json(&arm, &q, &v, &a, gravity))?)
            .expect("JSON of numbers")
    );
    Ok(())
}

fn cmd_ik(
    urdf: Option<&Path>,
    position: &str,
    rpy: &str,
    seed: Option<&str>,
    method: &str,
) -> Result<(), Failure> {
    let arm = load_arm(urdf)?;
    let p = parse_list("position", position, 3)?;
    let r = parse_list("rpy", rpy, 3)?;
    let seed = parse_joints("seed", seed)?;
    let method: IkMethod = method
        .parse()
        .map_err(|_| Failure::input(anyhow!("--method: '{method}' is not one of search, dls")))?;
    let target = Pose::new(
        rpy_to_rot(&Vec3::new(r[0], r[1], r[2])),
        Vec3::new(p[0], p[1], p[2]),
    );
    let sol = ik::solve(&arm, &target, &seed, method, &IkOptions::default())
        .map_err(|e| Failure::input(anyhow!("--position/--rpy: {e}")))?;
    let out = json!({
        "q": vec_json(sol.q.as_slice()),
        "iterations": sol.iterations,
        "position_error": sol.position_error_m,
        "orientation_error": sol.orientation_error_rad,
        "method": sol.method.to_string(),
    });
    outln!(
        "{}",
        serde_json::to_string_pretty(&out).expect("JSON of numbers")
    );
    Ok(())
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
    let result = report::run_into(&dir, &scenario, &options, &mut extra, &provenance, files);
    if let Some(bar) = &bar {
        bar.finish();
    }
    let output = match result {
        Ok(RunWritten::Completed(output)) => output,
        Ok(RunWritten::Failed { message, .. }) => {
            return Err(Failure::run(anyhow!(
                "{message} (trace and summary up to it in {})",
                dir.display()
            )));
        }
        Err(e @ RunDirError::Interrupted(_)) => {
            return Err(Failure::interrupted(anyhow!("{}: {e}", scenario.name)));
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
    let written = replay::replay_run_dir(run_dir, &page).map_err(|e| match e {
        ReplayError::Scenario(_) | ReplayError::NotOurs(_) => Failure::input(e.into()),
        _ => Failure::run(e.into()),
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
    compare::write_compare(&dir, &sa, &sb, &result)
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

fn cmd_reproduce(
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
    let result = reproduce::reproduce(&cases, &options).map_err(|e| match e {
        ReproduceError::Interrupted => Failure::interrupted(anyhow!("reproduce: {e}")),
        ReproduceError::Scenario(_) => Failure::input(e.into()),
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
        let failed = r.runs.iter().filter(|run| run.status != "ok").count();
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
        .filter(|run| run.status != "ok")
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

fn cmd_sweep(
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
    let failed = rows.iter().filter(|r| r.status != "ok").count();
    let unhealthy = rows
        .iter()
        .filter(|r| r.status == "ok" && !r.is_good())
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

/// `crosscheck --dt` bounds (s): its convergence rows step down to dt/1000
/// and are calibrated around the default 1e-4 s.
const CROSSCHECK_DT_S: [f64; 2] = [1e-6, 1e-3];
/// `crosscheck --duration` bounds (s): the trajectory and energy checks run
/// at dt and finer, so their work grows with the duration.
const CROSSCHECK_DURATION_S: [f64; 2] = [1e-3, 10.0];

fn cmd_crosscheck(urdf: Option<&Path>, dt: f64, duration: f64) -> Result<(), Failure> {
    for (name, v, [lo, hi]) in [
        ("dt", dt, CROSSCHECK_DT_S),
        ("duration", duration, CROSSCHECK_DURATION_S),
    ] {
        if !(lo..=hi).contains(&v) {
            return Err(Failure::input(anyhow!(
                "--{name}: {v} must be between {lo:e} and {hi:e} s"
            )));
        }
    }
    if duration < dt {
        return Err(Failure::input(anyhow!(
            "--duration: {duration} must be at least --dt {dt}"
        )));
    }
    let arm = load_arm(urdf)?;
    let params = CrosscheckParams {
        dt,
        duration_s: duration,
        ..CrosscheckParams::default()
    };
    let rows = crosscheck::run(&arm, &params).map_err(|e| Failure::run(e.into()))?;
    outln!("{}", crosscheck::format_table(&rows));
    let failed = rows.iter().filter(|r| !r.pass).count();
    if failed == 0 {
        Ok(())
    } else {
        Err(Failure::run(anyhow!(
            "{failed} of {} checks failed",
            rows.len()
        )))
    }
}

fn cmd_scenarios(action: Option<ScenariosAction>) -> Result<(), Failure> {
    match action {
        None => {
            let width = builtins::names().map(str::len).max().unwrap_or(0);
            for (name, text) in builtins::SCENARIOS {
                outln!("{name:width$}  {}", builtins::description(text));
            }
        }
        Some(ScenariosAction::Show { name }) => {
            let text = builtins::scenario_text(&name).ok_or_else(|| {
                Failure::input(anyhow!(
                    "no built-in scenario named '{name}' (built-ins: {})",
                    builtins::names().collect::<Vec<_>>().join(", ")
                ))
            })?;
            out!("{text}");
        }
    }
    Ok(())
}

fn cmd_sweeps(action: Option<ScenariosAction>) -> Result<(), Failure> {
    let text = match action {
        None => sweep::builtin::listing(),
        Some(ScenariosAction::Show { name }) => sweep::builtin::show(&name)
            .map_err(|e| Failure::input(anyhow!(e)))?
            .to_string(),
    };
    out!("{text}");
    Ok(())
}

fn cmd_init(file: &Path, from: &str) -> Result<(), Failure> {
    use std::io::Write;
    let shown = file.display().to_string();
    // Line breaks shown as `\n`: an error stays one line.
    let one_line = dynimp::params::clip_text(&shown, 200);
    // The file's stem becomes the scenario's name, and its name is written
    // into the file's first comment: both must survive being read back.
    let stem = file.file_stem().unwrap_or_default().to_string_lossy();
    names::check_name("name", &stem).map_err(|e| {
        Failure::input(anyhow!(
            "{one_line}: not a scenario file name: its stem is the scenario's name, and {e}"
        ))
    })?;
    if shown.chars().any(char::is_control) {
        return Err(Failure::input(anyhow!(
            "{one_line}: a file name with a control character (a line break) would not parse"
        )));
    }
    let text = builtins::init_text(&shown, from)
        .map_err(|e| Failure::input(anyhow!("--from {from}: {e}")))?;
    Scenario::from_text(&text, stem.into_owned(), file).map_err(|e| {
        Failure::input(anyhow!(
            "{shown}: the file `init` would write does not parse: {e}"
        ))
    })?;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(file)
        .map_err(|e| {
            let why = if e.kind() == std::io::ErrorKind::AlreadyExists {
                "exists; refusing to overwrite it".to_string()
            } else {
                e.to_string()
            };
            Failure::input(anyhow!("{}: {why}", file.display()))
        })?;
    f.write_all(text.as_bytes())
        .with_context(|| format!("writing {}", file.display()))
        .map_err(Failure::run)?;
    outln!(
        "{}: from the built-in '{from}'; run it with `dynimp run {}`",
        file.display(),
        file.display()
    );
    Ok(())
}

fn cmd_completions(target: CompletionTarget) -> Result<(), Failure> {
    use clap_complete::Shell;
    let mut command = Cli::command();
    // Written into memory first: the generators panic on a failed write.
    let mut out = Vec::new();
    let shell = match target {
        CompletionTarget::Bash => Shell::Bash,
        CompletionTarget::Zsh => Shell::Zsh,
        CompletionTarget::Fish => Shell::Fish,
        CompletionTarget::Elvish => Shell::Elvish,
        CompletionTarget::Powershell => Shell::PowerShell,
        CompletionTarget::Man => {
            clap_mangen::Man::new(command)
                .render(&mut out)
                .context("writing the man page")
                .map_err(Failure::run)?;
            out!("{}", String::from_utf8_lossy(&out));
            return Ok(());
        }
    };
    clap_complete::generate(shell, &mut command, "dynimp", &mut out);
    out!("{}", String::from_utf8_lossy(&out));
    Ok(())
}
