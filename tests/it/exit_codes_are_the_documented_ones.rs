//! Every exit code docs/cli.md ("Exit codes") documents is produced by the
//! cases it names, each with one line on stderr; the lines of the cases
//! whose text is fixed are checked word for word.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use dynimp::builtins;

use crate::support;

/// Exit code of success.
const EXIT_OK: i32 = 0;
/// Exit code of a failure during a run.
const EXIT_FAILED: i32 = 1;
/// Exit code of invalid input or usage.
const EXIT_INPUT: i32 = 2;
/// Exit code of a completed, unhealthy run under `run --strict`.
const EXIT_UNHEALTHY: i32 = 3;
/// Exit code of a run stopped by SIGINT or SIGTERM.
const EXIT_INTERRUPTED: i32 = 130;
/// Longest wait (s) for a run to start staging, and for it to end once
/// signalled.
const WAIT_S: f64 = 60.0;
/// Zero joint gains: the position loop is off, the pad never moves.
const ZERO6: &str = "[0,0,0,0,0,0]";

/// `dynimp ARGS` in `dir`, no Slurm variables, stdin closed.
fn dynimp(dir: &Path, args: &[&str]) -> Output {
    command(dir, args).output().unwrap()
}

fn command(dir: &Path, args: &[&str]) -> Command {
    let mut c = support::dynimp();
    c.current_dir(dir).args(args).stdin(Stdio::null());
    c
}

/// The exit code and stderr of `out`; asserts stderr is at most one line.
fn code_and_line(out: &Output) -> (i32, String) {
    let e = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(e.trim().lines().count() <= 1, "not one line: {e}");
    (out.status.code().unwrap_or(-1), e.trim().to_string())
}

/// The built-in wipe cut to 0.05 s, written as `name` in `dir`, with
/// `extra` TOML appended.
fn short_scenario(dir: &Path, name: &str, extra: &str) {
    let text = builtins::scenario_text("wipe_dynamic")
        .unwrap()
        .replace("duration_s = 0.8", "duration_s = 0.05");
    std::fs::write(dir.join(name), format!("{text}\n{extra}")).unwrap();
}

/// A pad limit the wipe's start pushes past within a few ms: 10 N on the
/// 1e5 N/m wall is 1e-4 m at t = 0.
const FAILING: &str = "[contact]\nmax_penetration_m = 1.05e-4\n";

#[test]
fn exit_0_is_success_and_a_sweep_with_failed_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dynimp(dir.path(), &["scenarios"]);
    assert_eq!(code_and_line(&out), (EXIT_OK, String::new()));
    // A sweep whose every run fails at run time is still a study: exit 0.
    short_scenario(dir.path(), "bad.toml", FAILING);
    std::fs::write(
        dir.path().join("s.toml"),
        "base = \"bad.toml\"\n[grid]\n\"task.duration_s\" = [0.05, 0.06]\n",
    )
    .unwrap();
    let out = dynimp(dir.path(), &["sweep", "s.toml", "--out", "sw", "--quiet"]);
    let (code, line) = code_and_line(&out);
    assert_eq!(code, EXIT_OK, "{line}");
    let table = std::fs::read_to_string(dir.path().join("sw/results.csv")).unwrap();
    assert_eq!(table.matches(",failed,").count(), 2, "{table}");
}

#[test]
fn exit_1_is_a_failure_during_a_run() {
    let dir = tempfile::tempdir().unwrap();
    short_scenario(dir.path(), "bad.toml", FAILING);
    short_scenario(dir.path(), "good.toml", "");
    let run = dynimp(
        dir.path(),
        &[
            "run",
            "bad.toml",
            "--out",
            "o",
            "--quiet",
            "--no-plots",
            "--no-replay",
        ],
    );
    let (code, line) = code_and_line(&run);
    assert_eq!(code, EXIT_FAILED, "{line}");
    assert!(
        line.starts_with("error: bad: the run failed: the pad penetrates"),
        "{line}"
    );
    assert!(
        line.ends_with("(trace and summary up to it in o)"),
        "{line}"
    );
    let compare = dynimp(
        dir.path(),
        &["compare", "good.toml", "bad.toml", "--out", "c", "--quiet"],
    );
    let (code, line) = code_and_line(&compare);
    assert_eq!(code, EXIT_FAILED, "{line}");
    assert!(line.ends_with("(recorded in c)"), "{line}");
    // A quantity that overflows at the state.
    let huge = "1e200,1e200,1e200,1e200,1e200,1e200";
    let q = "0.1,0.2,-0.3,0.4,0.5,0.6";
    let out = dynimp(dir.path(), &["dynamics", "--q", q, "--v", huge]);
    assert_eq!(
        code_and_line(&out),
        (
            EXIT_FAILED,
            "error: dynamics: bias is not finite at this state (its magnitudes overflow f64)"
                .to_string()
        )
    );
}

#[test]
fn exit_1_is_a_stdout_that_cannot_be_written() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("skipped: no /dev/full on this system");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = command(dir.path(), &["keys"])
        .stdout(std::fs::File::create(full).unwrap())
        .output()
        .unwrap();
    let (code, line) = code_and_line(&out);
    assert_eq!(code, EXIT_FAILED, "{line}");
    assert!(line.starts_with("error: writing to stdout: "), "{line}");
}

#[test]
fn exit_2_is_invalid_input_or_usage() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    short_scenario(d, "short.toml", "");
    std::fs::create_dir(d.join("theirs")).unwrap();
    std::fs::write(d.join("theirs/photo.jpg"), "").unwrap();
    let cases: [(&[&str], &str); 12] = [
        (
            &["run", "short.toml", "--trace-every", "0"],
            "error: --trace-every: must be at least 1",
        ),
        (
            &["run", "short.toml", "--set", "nokey"],
            "error: --set nokey=: expected KEY=VALUE",
        ),
        (
            &["run", "short.toml", "--out", "theirs"],
            "error: --out theirs: exists and was not written by dynimp (no .dynimp-output in it); refusing to replace it",
        ),
        (
            &["sweep", "robustness_envelope", "--shard", "x"],
            "error: --shard 'x' is not I/N (two integers, e.g. 2/8)",
        ),
        (
            &["sweep", "robustness_envelope", "--shard", "3/2"],
            "error: --shard '3/2': needs 1 <= I <= N, got I = 3, N = 2",
        ),
        (
            &["sweep", "robustness_envelope", "--jobs", "0"],
            "error: --jobs 0: must be between 1 and 256",
        ),
        (
            &["sweeps", "show", "nope"],
            "error: no built-in sweep named 'nope' (built-ins: impedance_ablation, robustness_envelope)",
        ),
        (
            &[
                "ik",
                "--position",
                "0.3,0,0.3",
                "--rpy",
                "0,0,0",
                "--method",
                "foo",
            ],
            "error: --method: 'foo' is not one of search, dls",
        ),
        (
            &["dynamics", "--q", "1,2"],
            "error: --q: expected 6 comma-separated numbers, got 2 ('1,2')",
        ),
        (
            &["crosscheck", "--dt", "1"],
            "error: --dt: 1 must be between 1e-6 and 1e-3 s",
        ),
        (
            &["init", "short.toml"],
            "error: short.toml: exists; refusing to overwrite it",
        ),
        (
            &["crosscheck", "--urdf", "nosuch.urdf"],
            "error: --urdf nosuch.urdf: cannot read URDF file 'nosuch.urdf': No such file or directory (os error 2)",
        ),
    ];
    for (args, want) in cases {
        let out = dynimp(d, args);
        assert_eq!(
            code_and_line(&out),
            (EXIT_INPUT, want.to_string()),
            "{args:?}"
        );
    }
    // A missing file, a bad key, an unreachable pose: the line names them.
    for (args, needle) in [
        (&["run", "nosuch.toml"][..], "nosuch.toml: (file) = "),
        (
            &["run", "short.toml", "--set", "nope.key=1"],
            "error: --set: nope.key = 1: unknown key `nope.key`",
        ),
        (
            &["ik", "--position", "30,0,0.3", "--rpy", "0,0,0"],
            "error: --position/--rpy: pose unreachable",
        ),
    ] {
        let (code, line) = code_and_line(&dynimp(d, args));
        assert_eq!(code, EXIT_INPUT, "{args:?}: {line}");
        assert!(line.contains(needle), "{args:?}: {line}");
    }
    // A Slurm array task off its grid.
    let out = command(d, &["sweep", "robustness_envelope", "--out", "sl"])
        .env("SLURM_ARRAY_TASK_ID", "4")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_STEP", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "4")
        .output()
        .unwrap();
    assert_eq!(
        code_and_line(&out),
        (
            EXIT_INPUT,
            "error: SLURM_ARRAY_TASK_ID=4 is not on the array's grid SLURM_ARRAY_TASK_MIN=1 + k * SLURM_ARRAY_TASK_STEP=2"
                .to_string()
        )
    );
}

#[test]
fn exit_3_is_an_unhealthy_run_under_strict() {
    let dir = tempfile::tempdir().unwrap();
    short_scenario(dir.path(), "short.toml", "");
    let kp = format!("controller.kp={ZERO6}");
    let ki = format!("controller.ki={ZERO6}");
    let kd = format!("controller.kd={ZERO6}");
    let mut args = vec!["run", "short.toml", "--out", "o", "--quiet", "--no-plots"];
    args.extend(["--no-replay", "--set", &kp, "--set", &ki, "--set", &kd]);
    // Without --strict the same run is a success with its warnings.
    let out = dynimp(dir.path(), &args);
    assert_eq!(out.status.code(), Some(EXIT_OK));
    args.push("--strict");
    let out = dynimp(dir.path(), &args);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(EXIT_UNHEALTHY), "{e}");
    let last = e.trim().lines().last().unwrap();
    assert!(last.starts_with("error: short: "), "{e}");
    assert!(last.ends_with(" (--strict)"), "{e}");
}

#[test]
fn exit_130_is_a_run_stopped_by_sigint() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = command(
        dir.path(),
        &[
            "run",
            "wipe_dynamic",
            "--out",
            "o",
            "--quiet",
            "--no-plots",
            "--no-replay",
        ],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let start = Instant::now();
    let staging = || {
        std::fs::read_dir(dir.path())
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp-"))
    };
    while !staging() {
        assert!(child.try_wait().unwrap().is_none(), "exited before staging");
        assert!(start.elapsed().as_secs_f64() < WAIT_S, "no staging");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let (code, line) = code_and_line(&out);
    assert_eq!(code, EXIT_INTERRUPTED, "{line}");
    assert!(line.starts_with("error: wipe_dynamic: "), "{line}");
    assert!(line.ends_with("; nothing written"), "{line}");
    assert!(!dir.path().join("o").exists());
}
