//! No input makes dynimp panic (exit 101) or abort (exit 134): huge
//! surface sizes, positions and motions are refused by name (exit 2); a
//! closed stdout ends the output quietly and a full one is an error line;
//! a deeply nested URDF is refused before parsing; `dynamics --random`,
//! `sweep --jobs` and non-finite dynamics are bounded; a `--set` value
//! holding a line break is refused.
//!
//! A panicking sweep run becomes a failed row: that is tested in the
//! library (`sweep::tests`), with a run function that panics, since no
//! input makes a shipped run panic any more.

use std::path::Path;
use std::process::{Command, Output, Stdio};

use dynimp::model::xml_depth::MAX_URDF_DEPTH;

use crate::support::{self, dynimp_in as dynimp, stderr};

/// Longest error line (characters) for a huge value: the value in
/// exponent form keeps it short (200 digits would not).
const MAX_ERROR_LINE_CHARS: usize = 300;

/// The binary in `dir` with `args`, stdout and stderr captured.
/// The write end of a pipe whose reader has already exited: the stdin of
/// `true`, waited for.
fn closed_pipe() -> Stdio {
    let mut reader = Command::new("true").stdin(Stdio::piped()).spawn().unwrap();
    let writer = reader.stdin.take().unwrap();
    reader.wait().unwrap();
    Stdio::from(writer)
}

/// The binary with `args`, its stdout a pipe whose reader is already
/// closed (`| head -c0` before anything is written).
fn with_closed_stdout(dir: &Path, args: &[&str]) -> Output {
    support::dynimp()
        .current_dir(dir)
        .args(args)
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// Exit 2 with one short line on stderr holding every needle.
fn assert_refused(out: &Output, needles: &[&str]) {
    let e = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "not one line: {e}");
    assert!(e.len() < MAX_ERROR_LINE_CHARS, "too long: {e}");
    for needle in needles {
        assert!(e.contains(needle), "'{needle}' missing from: {e}");
    }
}

/// `run SCENARIO --set ...` is refused naming every needle, and leaves no
/// output folder.
fn assert_run_refused(scenario: &str, sets: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["run", scenario, "--out", "out", "--quiet"];
    for set in sets {
        args.extend(["--set", set]);
    }
    assert_refused(&dynimp(dir.path(), &args), needles);
    assert!(
        !dir.path().join("out").exists(),
        "{sets:?}: a folder was left"
    );
}

#[test]
fn huge_surface_sizes_are_refused_by_key_and_value() {
    let cases: [(&str, &[&str], &[&str]); 6] = [
        (
            "surfaces/cylinder_convex",
            &["surface[0].half_height_m=1e200"],
            &["surface[0].half_height_m = 1e200", "100 m"],
        ),
        (
            "surfaces/cylinder_convex",
            &["surface[0].radius_m=1e200"],
            &["surface[0].radius_m = 1e200"],
        ),
        (
            "surfaces/obstacle_in_the_way",
            &["surface[0].half_extents_m=[1e300,0.05,0.05]"],
            &["surface[0].half_extents_m[0] = 1e300"],
        ),
        (
            "surfaces/cylinder_convex",
            &["surface[0].shape=capsule", "surface[0].radius_m=1e200"],
            &["surface[0].radius_m = 1e200"],
        ),
        (
            "surfaces/cylinder_convex",
            &["surface[0].shape=capsule", "surface[0].half_height_m=101"],
            &["surface[0].half_height_m = 101"],
        ),
        (
            "surfaces/sphere",
            &["surface[0].radius_m=1e200"],
            &["surface[0].radius_m = 1e200"],
        ),
    ];
    for (scenario, sets, needles) in cases {
        assert_run_refused(scenario, sets, needles);
    }
}

#[test]
fn surface_positions_and_motions_are_bounded() {
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "surfaces/sphere",
            "surface[0].position_m=[0,1e200,0]",
            &["surface[0].position_m", "1e200"],
        ),
        (
            "surfaces/cylinder_convex",
            "surface[0].motion.amplitude_m=1e200",
            &["surface[0].motion.amplitude_m = 1e200"],
        ),
        (
            "surfaces/cylinder_convex",
            "surface[0].motion.frequency_hz=1e300",
            &["surface[0].motion.frequency_hz = 1e300"],
        ),
        (
            "wipe_dynamic",
            "wall.offset_m=1e200",
            &["wall.offset_m = 1e200"],
        ),
        (
            "vibrating_wall",
            "wall.motion.amplitude_m=2",
            &["wall.motion.amplitude_m = 2"],
        ),
        (
            "wipe_dynamic",
            "wall.motion.frequency_hz=1e300",
            &["wall.motion.frequency_hz = 1e300"],
        ),
        (
            "wipe_dynamic",
            "task.start_m=[1e200,0.37,0.6]",
            &["task.start_m", "1e200"],
        ),
    ];
    for (scenario, set, needles) in cases {
        assert_run_refused(scenario, &[set], needles);
    }
    // A waypoint of a followed path (not a `--set` key: written in a file).
    let dir = tempfile::tempdir().unwrap();
    let sphere = dynimp::builtins::scenario_text("surfaces/sphere").unwrap();
    let waypoints = "path_m = [[-0.08, 0.37, 0.58], [0.08, 0.37, 0.62]]";
    assert!(sphere.contains(waypoints));
    let far = sphere.replace(
        waypoints,
        "path_m = [[-0.08, 0.37, 0.58], [1e200, 0.37, 0.62]]",
    );
    std::fs::write(dir.path().join("far.toml"), far).unwrap();
    let out = dynimp(dir.path(), &["run", "far.toml", "--out", "out", "--quiet"]);
    assert_refused(&out, &["far.toml", "task.path_m[1]", "1e200"]);
}

#[test]
fn a_closed_stdout_ends_the_output_quietly() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["scenarios"][..],
        &["scenarios", "show", "wipe_dynamic"],
        &["dynamics", "--random", "100000"],
        &["dynamics", "--q", "0,0,0,0,0,0"],
        &["completions", "bash"],
        &["completions", "man"],
    ] {
        let out = with_closed_stdout(dir.path(), args);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
        assert_eq!(stderr(&out), "", "{args:?}");
    }
}

#[test]
fn a_reader_that_stops_early_ends_a_long_listing() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let mut child = support::dynimp()
        .current_dir(dir.path())
        .args(["dynamics", "--random", "100000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lines = std::io::BufReader::new(child.stdout.take().unwrap());
    assert_eq!(lines.lines().take(10).count(), 10);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
}

#[test]
fn a_run_with_a_closed_stdout_keeps_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = with_closed_stdout(
        dir.path(),
        &[
            "run",
            "wipe_dynamic",
            "--out",
            "D",
            "--no-plots",
            "--no-replay",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    let folder = dir.path().join("D");
    let summary = std::fs::read_to_string(folder.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert!(summary["steps"].as_u64().unwrap() > 0, "{summary}");
    assert!(folder.join(".dynimp-output").is_file() && folder.join("trace.csv").is_file());
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["D"], "staging left behind");
}

#[test]
fn a_full_stdout_is_an_error_line() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("skipped: no /dev/full on this system");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["scenarios"][..],
        &["dynamics", "--random", "10"],
        &["completions", "man"],
    ] {
        let out = support::dynimp()
            .current_dir(dir.path())
            .args(args)
            .stdout(std::fs::File::create(full).unwrap())
            .output()
            .unwrap();
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains("writing to stdout"), "{args:?}: {e}");
    }
}

/// `<robot>` holding `depth` elements nested one in another.
fn nested_urdf(depth: usize) -> String {
    format!(
        "<robot name=\"deep\">\n{}{}</robot>\n",
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    )
}

#[test]
fn a_deeply_nested_urdf_is_refused_before_parsing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deep.urdf"), nested_urdf(20_000)).unwrap();
    let q = ["--q", "0,0,0,0,0,0"];
    let out = dynimp(
        dir.path(),
        &[&["dynamics", "--urdf", "deep.urdf"][..], &q].concat(),
    );
    assert_refused(&out, &["--urdf deep.urdf", "nested deeper than 100"]);
    std::fs::write(dir.path().join("d.toml"), "urdf = \"deep.urdf\"\n").unwrap();
    let out = dynimp(dir.path(), &["run", "d.toml", "--out", "out", "--quiet"]);
    assert_refused(
        &out,
        &["d.toml", "urdf = deep.urdf", "nested deeper than 100"],
    );

    // The built-in arm with an extension block nested to the bound is read;
    // one level more is refused.
    let arm = dynimp::builtins::ARM_URDF;
    let close = arm.rfind("</robot>").unwrap();
    let with_block = |depth: usize| {
        let block = format!(
            "<gazebo>{}{}</gazebo>\n",
            "<a>".repeat(depth),
            "</a>".repeat(depth)
        );
        format!("{}{block}{}", &arm[..close], &arm[close..])
    };
    // `<robot>` and `<gazebo>` are two of the levels.
    std::fs::write(dir.path().join("ok.urdf"), with_block(MAX_URDF_DEPTH - 2)).unwrap();
    let out = dynimp(
        dir.path(),
        &[&["dynamics", "--urdf", "ok.urdf"][..], &q].concat(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    std::fs::write(
        dir.path().join("deep2.urdf"),
        with_block(MAX_URDF_DEPTH - 1),
    )
    .unwrap();
    let out = dynimp(
        dir.path(),
        &[&["dynamics", "--urdf", "deep2.urdf"][..], &q].concat(),
    );
    assert_refused(&out, &["--urdf deep2.urdf", "nested deeper than 100"]);
}

#[test]
fn random_states_and_jobs_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let out = support::dynimp()
        .current_dir(dir.path())
        .args(["dynamics", "--random", "1000001"])
        .stdout(Stdio::null())
        .output()
        .unwrap();
    assert_refused(&out, &["--random 1000001", "1000000"]);

    let sweep = "base = \"wipe_dynamic\"\n[grid]\n\"task.duration_s\" = [0.02]\n";
    std::fs::write(dir.path().join("s.toml"), sweep).unwrap();
    for jobs in ["257", "1000000000"] {
        let out = dynimp(dir.path(), &["sweep", "s.toml", "--jobs", jobs, "--quiet"]);
        assert_refused(&out, &[&format!("--jobs {jobs}"), "256"]);
    }
    assert!(!dir.path().join("runs").exists(), "a sweep folder was made");
}

#[test]
fn non_finite_dynamics_are_exit_1_naming_the_quantity() {
    let dir = tempfile::tempdir().unwrap();
    let huge = "1e200,1e200,1e200,1e200,1e200,1e200";
    let beyond = "1e308,1e308,1e308,1e308,1e308,1e308";
    let q = "0.1,0.2,-0.3,0.4,0.5,0.6";
    for (args, quantity) in [
        (["--q", q, "--v", huge], "bias"),
        (["--q", q, "--a", beyond], "tau"),
        (["--q", q, "--gravity", "1e308"], "bias"),
    ] {
        let out = dynimp(dir.path(), &[&["dynamics"][..], &args].concat());
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains(&format!("{quantity} is not finite")), "{e}");
        assert!(out.stdout.is_empty(), "nulls printed");
    }
}

#[test]
fn a_set_value_holding_a_line_break_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (command, set, key) in [
        (
            &["run", "wipe_dynamic", "--out", "out"][..],
            "task.duration_s=0.8\nname=\"x\"",
            "task.duration_s",
        ),
        (
            &["run", "wipe_dynamic", "--out", "out"],
            "description=a\rb",
            "description",
        ),
        (
            &["compare", "wipe_dynamic", "wipe_fixed", "--out", "out"],
            "description=\"a\"\nwall.offset_m = 1",
            "description",
        ),
    ] {
        let out = dynimp(dir.path(), &[command, &["--set", set, "--quiet"]].concat());
        assert_refused(&out, &[&format!("--set {key}="), "line break"]);
        assert!(!dir.path().join("out").exists());
    }
}

/// Huge and tiny values are echoed in exponent form, whichever check
/// refuses them (before, `physics.dt = -1e300` printed 301 digits cut to
/// 80 with an ellipsis).
#[test]
fn huge_values_are_echoed_in_exponent_form() {
    for (set, shown) in [
        ("physics.dt=-1e300", "-1e300"),
        ("wall.stiffness_n_per_m=-1e250", "-1e250"),
        ("wall.offset_m=1e300", "1e300"),
        ("task.duration_s=1e-300", "1e-300"),
    ] {
        assert_run_refused("wipe_dynamic", &[set], &[shown]);
        let dir = tempfile::tempdir().unwrap();
        let out = dynimp(
            dir.path(),
            &["run", "wipe_dynamic", "--quiet", "--set", set],
        );
        assert!(
            !stderr(&out).contains("0000000000"),
            "{set}: {}",
            stderr(&out)
        );
    }
}

/// An error inside a `[[surface]]` entry of a file names `surface[I].KEY`,
/// as `--set` does (before: `task.shape`, the last plain table above it).
#[test]
fn an_error_inside_a_surface_entry_names_the_entry() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = dynimp::builtins::scenario_text("surfaces/sphere").unwrap();
    for (from, to, needle) in [
        (
            "shape = \"sphere\"",
            "shape = \"cone\"",
            "surface[0].shape (line",
        ),
        (
            "radius_m = 0.3",
            "radius_m = \"big\"",
            "surface[0].radius_m (line",
        ),
    ] {
        assert!(sphere.contains(from));
        std::fs::write(dir.path().join("s.toml"), sphere.replace(from, to)).unwrap();
        let out = dynimp(dir.path(), &["run", "s.toml", "--out", "out", "--quiet"]);
        assert_refused(&out, &[needle]);
    }
}
