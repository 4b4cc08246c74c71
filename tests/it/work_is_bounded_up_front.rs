//! Work is bounded before a run starts: the step, the step count, the
//! solver iterations, the file sizes and the `crosscheck` arguments are
//! checked up front (exit 2, one line naming the key and the value, no
//! output left), and the per-step buffers do not reserve memory for a huge
//! request.

use dynimp::builtins;
use dynimp::metrics::MetricsParams;
use dynimp::sim::{self, MetricsRecorder, TraceRecorder};

use crate::support;

/// What a bounded check may take (s): it happens before any stepping.
const UP_FRONT_S: f64 = 10.0;

const NOMINAL: &str = "tuned/wipe_dynamic";

/// `dynimp ARGS` in a fresh folder; (exit code, stderr, seconds, whether `out` exists).
fn dynimp(args: &[&str], files: &[(&str, String)]) -> (i32, String, f64, bool) {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let started = std::time::Instant::now();
    let out = support::dynimp()
        .current_dir(dir.path())
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        started.elapsed().as_secs_f64(),
        dir.path().join("out").exists(),
    )
}

/// The nominal scenario with `extra` TOML appended under `section`.
fn edited(section: &str, extra: &str) -> String {
    let text = builtins::scenario_text(NOMINAL).unwrap();
    if text.contains(&format!("[{section}]\n")) {
        text.replacen(
            &format!("[{section}]\n"),
            &format!("[{section}]\n{extra}\n"),
            1,
        )
    } else {
        format!("{text}\n[{section}]\n{extra}\n")
    }
}

fn assert_refused(text: String, needles: &[&str]) {
    let (code, stderr, secs, exists) = dynimp(
        &["run", "s.toml", "--out", "out", "--quiet"],
        &[("s.toml", text)],
    );
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "'{stderr}' should name {n}");
    }
    assert!(
        secs < UP_FRONT_S && !exists,
        "{secs} s, out exists: {exists}"
    );
}

#[test]
fn the_step_must_lie_between_1e_7_and_1e_2_s() {
    // The control period equal to the step, so only the step's size is wrong.
    assert_refused(
        edited("physics", "dt = 5e-324").replace("control_dt_s = 1e-4", "control_dt_s = 5e-324"),
        &["physics.dt", "5e-324"],
    );
    assert_refused(edited("physics", "dt = 1e-8"), &["physics.dt", "1e-8"]);
    assert_refused(edited("physics", "dt = 0.02"), &["physics.dt", "0.02"]);
}

#[test]
fn the_step_count_must_be_finite_and_at_most_1e8() {
    let text = builtins::scenario_text(NOMINAL).unwrap();
    assert_refused(
        text.replace("duration_s = 0.8", "duration_s = 1e308"),
        &["task.duration_s", "1e308"],
    );
    assert_refused(
        text.replace("duration_s = 0.8", "duration_s = 100000"),
        &["task.duration_s", "100000"],
    );
}

#[test]
fn solver_iterations_are_at_most_64() {
    assert_refused(
        edited("physics", "solver_iterations = 1000000000"),
        &["physics.solver_iterations", "1000000000"],
    );
    assert_refused(
        edited("physics", "solver_iterations = 65"),
        &["physics.solver_iterations", "65"],
    );
}

#[test]
fn a_device_or_a_huge_file_is_not_read() {
    let text = builtins::scenario_text(NOMINAL).unwrap();
    assert_refused(
        format!("urdf = \"/dev/zero\"\n{text}"),
        &["urdf", "/dev/zero", "not a regular file"],
    );
    let huge = format!("{text}\n# {}\n", "x".repeat(17 * 1024 * 1024));
    assert_refused(huge, &["s.toml", "16 MB"]);
}

#[test]
fn crosscheck_arguments_are_bounded() {
    for args in [
        ["crosscheck", "--dt", "1"],
        ["crosscheck", "--dt", "1e-9"],
        ["crosscheck", "--duration", "1e4"],
        ["crosscheck", "--duration", "NaN"],
    ] {
        let (code, stderr, secs, _) = dynimp(&args, &[]);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(args[1]) && secs < UP_FRONT_S, "{stderr}");
    }
}

#[test]
fn buffers_do_not_reserve_memory_for_a_huge_request() {
    // Without the cap these reserve ~u64::MAX samples and abort.
    let _metrics = MetricsRecorder::new(u64::MAX, &MetricsParams::default());
    let scenario = dynimp::scenario::load_builtin(NOMINAL).unwrap();
    let sim = sim::build(&scenario).unwrap();
    let _trace = TraceRecorder::new(sim.controller(), 1, u64::MAX);
}
