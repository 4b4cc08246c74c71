//! The health verdict tells the truth: a failed run is never ok, a pad that
//! does not follow its path is `tracking_error`, a force that sags for the
//! rest of the wipe is `force_error` while the paper's short start and
//! landing spikes are not, the thresholds are the scenario's `[health]`
//! table; and the inputs around it are refused by the key the user wrote: a
//! run too short to control, arrays of the wrong length at any depth, a
//! start that cannot hold, a surface without stiffness. A sweep's run id
//! follows the bytes of the meshes it reads.

use std::path::Path;
use std::process::Output;

use dynimp::builtins;
use dynimp::sim::health::ProblemKind;
use dynimp::sim::{self, RunOptions};

use crate::support::{self, stderr};

/// Exit code of invalid input.
const EXIT_INVALID: i32 = 2;
/// Exit code of `run --strict` on a completed, unhealthy run.
const EXIT_UNHEALTHY: i32 = 3;
/// Exit code of a run that failed at run time.
const EXIT_FAILED: i32 = 1;
/// The nominal path's length against its 0.24 m (m): only rounding of the
/// start and end coordinates.
const PATH_TOL_M: f64 = 1e-12;
/// Zero joint gains: the position loop is off.
const ZERO6: &str = "[0,0,0,0,0,0]";

fn dynimp(args: &[&str], cwd: &Path) -> Output {
    support::dynimp_in(cwd, args)
}

/// `dynimp run SCENARIO --out DIR/out [--strict] SETS...` without figures;
/// returns the output and the summary, if one was written.
fn run(
    dir: &Path,
    scenario: &str,
    sets: &[&str],
    strict: bool,
) -> (Output, Option<serde_json::Value>) {
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let mut args = vec![
        "run",
        scenario,
        "--out",
        out_s,
        "--no-plots",
        "--no-replay",
        "--quiet",
    ];
    if strict {
        args.push("--strict");
    }
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = dynimp(&args, dir);
    let summary = std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .map(|t| serde_json::from_str(&t).unwrap());
    (o, summary)
}

/// The problem kinds of a summary.
fn kinds(summary: &serde_json::Value) -> Vec<String> {
    summary["health"]["problems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["kind"].as_str().unwrap().to_string())
        .collect()
}

/// Asserts exit 2 with one line on stderr holding every needle.
fn assert_refused(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(EXIT_INVALID), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "not one line: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in: {e}");
    }
    assert!(!e.contains("{path"), "a placeholder leaked: {e}");
}

// ---- a failed run is never ok ----

#[test]
fn a_run_failing_at_run_time_is_unhealthy_with_its_message() {
    let dir = tempfile::tempdir().unwrap();
    // 10 N on the 1e5 N/m wall is 1e-4 m at t = 0; the wipe's start pushes
    // past 1.05e-4 m within a few ms: a run-time failure.
    let (o, s) = run(
        dir.path(),
        "wipe_dynamic",
        &["task.duration_s=0.1", "contact.max_penetration_m=1.05e-4"],
        false,
    );
    assert_eq!(o.status.code(), Some(EXIT_FAILED), "{}", stderr(&o));
    let s = s.expect("a failed run writes its summary");
    assert_eq!(s["status"], "failed");
    assert_eq!(s["health"]["ok"], false, "{s}");
    let first = &s["health"]["problems"][0];
    assert_eq!(first["kind"], "run_failed", "{s}");
    let message = first["message"].as_str().unwrap();
    assert!(s["error"].as_str().unwrap().ends_with(message), "{s}");
    assert!(first["t_s"].as_f64().unwrap() > 0.0, "{s}");
}

#[test]
fn a_failed_sweep_row_reads_unhealthy_with_run_failed() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "base = \"wipe_dynamic\"\n[grid]\n\"contact.max_penetration_m\" = [1.05e-4, 0.01]\n",
    )
    .unwrap();
    let o = dynimp(&["sweep", "s.toml", "--out", "sw", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let mut rd = csv::Reader::from_path(dir.path().join("sw/results.csv")).unwrap();
    let h = rd.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let failed = &r[col("status")] == "failed";
        assert_eq!(
            &r[col("health")],
            if failed { "unhealthy" } else { "ok" },
            "{r:?}"
        );
        assert_eq!(
            r[col("health.problems")].contains("run_failed"),
            failed,
            "{r:?}"
        );
    }
    assert_eq!(
        rows.iter()
            .filter(|r| &r[col("status")] == "failed")
            .count(),
        1
    );
}

// ---- tracking_error ----

#[test]
fn a_pad_that_never_moves_is_a_tracking_error_and_strict_exits_3() {
    for base in ["wipe_dynamic", "tuned/wipe_dynamic"] {
        let dir = tempfile::tempdir().unwrap();
        let kp = format!("controller.kp={ZERO6}");
        let ki = format!("controller.ki={ZERO6}");
        let kd = format!("controller.kd={ZERO6}");
        let sets = [kp.as_str(), ki.as_str(), kd.as_str()];
        let (o, s) = run(dir.path(), base, &sets, true);
        assert_eq!(
            o.status.code(),
            Some(EXIT_UNHEALTHY),
            "{base}: {}",
            stderr(&o)
        );
        let s = s.unwrap();
        assert!(kinds(&s).contains(&"tracking_error".to_string()), "{s}");
        assert!(stderr(&o).contains("warning: ") && stderr(&o).contains("tracking_error"));
        // The pad stays at the start: the error reaches the whole 0.24 m path.
        let t = &s["tracking"];
        assert!(t["max_error_m"].as_f64().unwrap() > 0.2, "{t}");
        assert!(
            (t["path_length_m"].as_f64().unwrap() - 0.24).abs() < PATH_TOL_M,
            "{t}"
        );
    }
}

#[test]
fn one_control_update_is_refused_as_too_short() {
    let dir = tempfile::tempdir().unwrap();
    let (o, _) = run(
        dir.path(),
        "wipe_dynamic",
        &["controller.control_dt_s=0.8"],
        true,
    );
    assert_refused(&o, &["task.duration_s", "10 control periods"]);
}

/// Scenarios the tracking bound was not chosen on, beside the shipped ones:
/// the robustness envelope's softest and stiffest walls, a 45 degree tilt
/// about x, a vibrating wall, the paper's start ramp off.
const UNSEEN: [(&str, &str); 5] = [
    ("tuned/wipe_dynamic", "wall.stiffness_n_per_m=1e4"),
    ("tuned/wipe_dynamic", "wall.stiffness_n_per_m=1e6"),
    ("tuned/tilted_wall_30", "wall.tilt_deg=45"),
    ("vibrating_wall", "wall.motion.frequency_hz=2"),
    ("wipe_dynamic", "task.ramp_s=0"),
];

#[test]
fn every_shipped_scenario_and_unseen_variants_track_within_the_bound() {
    let mut cases: Vec<(String, Option<&str>)> = builtins::SCENARIOS
        .iter()
        .map(|(n, _)| (n.to_string(), None))
        .collect();
    cases.extend(UNSEEN.iter().map(|(n, s)| (n.to_string(), Some(*s))));
    for (name, set) in cases {
        let mut scenario = dynimp::scenario::load_builtin(&name).unwrap();
        if let Some(s) = set {
            scenario = scenario.with_overrides(&[s.parse().unwrap()]).unwrap();
        }
        let out = sim::run(&scenario, &RunOptions::default()).unwrap();
        let t = &out.summary.tracking;
        assert!(
            !out.summary
                .health
                .problems
                .iter()
                .any(|p| p.kind == ProblemKind::TrackingError),
            "{name} {set:?}: {t:?} {:?}",
            out.summary.health
        );
        assert!(t.steps > 0 && t.max_error_m.is_some(), "{name}: {t:?}");
    }
}

// ---- force_error and the [health] table ----

#[test]
fn a_sagging_force_is_a_force_error_and_a_short_landing_spike_is_not() {
    let dir = tempfile::tempdir().unwrap();
    // A flatter ball: the force sags from 10 N to 5.7 N for over 100 ms.
    let (o, s) = run(
        dir.path(),
        "surfaces/sphere",
        &["surface[0].radius_m=0.4"],
        true,
    );
    assert_eq!(o.status.code(), Some(EXIT_UNHEALTHY), "{}", stderr(&o));
    let s = s.unwrap();
    assert_eq!(kinds(&s), ["force_error"], "{s}");
    let m = s["health"]["problems"][0]["message"].as_str().unwrap();
    assert!(
        m.contains("Fy") && m.contains("25 %") && m.contains("ms"),
        "{m}"
    );

    // The paper's x-tilted wall lands with Fy 47 % above its reference,
    // for well under 50 ms in total: healthy by the rule.
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run(dir.path(), "tilted_wall_30", &[], true);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = s.unwrap();
    assert!(
        s["metrics"]["Fy"]["max_abs_error_after_transient_pct"]
            .as_f64()
            .unwrap()
            > 25.0,
        "the spike this test is about is gone: {s}"
    );
    assert_eq!(s["health"]["ok"], true, "{s}");
}

#[test]
fn the_health_table_sets_the_thresholds_and_changes_no_trace() {
    // The sag of the flatter ball passes when 0.2 s above 25 % are allowed.
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run(
        dir.path(),
        "surfaces/sphere",
        &["surface[0].radius_m=0.4", "health.force_error_time_s=0.2"],
        true,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(s.unwrap()["health"]["ok"], true);
    // The x-tilted wall's landing fails with a 1 ms allowance.
    let (o, s) = run(
        dir.path(),
        "tilted_wall_30",
        &["health.force_error_time_s=0.001"],
        false,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(kinds(&s.unwrap()), ["force_error"]);

    // Thresholds change the verdict, never the trace; the resolved file
    // lists the table with the values used.
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let short = "task.duration_s=0.2";
    assert!(
        run(a.path(), "wipe_dynamic", &[short], false)
            .0
            .status
            .success()
    );
    let tight = [
        short,
        "health.tracking_error_floor_m=1e-9",
        "health.tracking_error_path_fraction=0",
    ];
    let (o, s) = run(b.path(), "wipe_dynamic", &tight, false);
    assert!(o.status.success());
    assert_eq!(kinds(&s.unwrap()), ["tracking_error"]);
    let trace = |d: &Path| std::fs::read(d.join("out/trace.csv")).unwrap();
    assert!(
        trace(a.path()) == trace(b.path()),
        "the thresholds changed the trace"
    );
    let health = |d: &Path| -> toml::Table {
        let text = std::fs::read_to_string(d.join("out/scenario.resolved.toml")).unwrap();
        let mut t: toml::Table = toml::from_str(&text).unwrap();
        t.remove("health").unwrap().try_into().unwrap()
    };
    assert_eq!(
        health(a.path())["force_error_fraction"].as_float(),
        Some(0.25)
    );
    assert_eq!(
        health(a.path())["force_error_time_s"].as_float(),
        Some(0.05)
    );
    assert_eq!(
        health(b.path())["tracking_error_floor_m"].as_float(),
        Some(1e-9)
    );
}

#[test]
fn bad_health_thresholds_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (set, key) in [
        (
            "health.force_error_fraction=0",
            "health.force_error_fraction",
        ),
        (
            "health.contact_loss_max_fraction=1.5",
            "health.contact_loss_max_fraction",
        ),
        ("health.force_error_time_s=-1", "health.force_error_time_s"),
        (
            "health.tracking_error_floor_m=nan",
            "health.tracking_error_floor_m",
        ),
        ("health.bogus=1", "health.bogus"),
    ] {
        let (o, _) = run(dir.path(), "wipe_dynamic", &[set], false);
        assert_refused(&o, &[key]);
        // A known key is refused for its value, not as unknown.
        let known = !key.ends_with("bogus");
        assert_eq!(stderr(&o).contains("unknown key"), !known, "{}", stderr(&o));
    }
    std::fs::write(
        dir.path().join("h.toml"),
        "[health]\ntracking_error_max_fraction = 2.0\n",
    )
    .unwrap();
    let (o, _) = run(dir.path(), "h.toml", &[], false);
    assert_refused(&o, &["h.toml", "health.tracking_error_max_fraction", "2"]);
}

// ---- a run too short to control ----

#[test]
fn a_run_shorter_than_ten_control_periods_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for d in ["1e-300", "9e-4"] {
        let set = format!("task.duration_s={d}");
        let (o, _) = run(dir.path(), "wipe_dynamic", &[&set], false);
        assert_refused(&o, &["task.duration_s", "10 control periods"]);
        assert!(!dir.path().join("out").exists());
    }
    // Ten periods of 1e-4 s are enough.
    let (o, _) = run(dir.path(), "wipe_dynamic", &["task.duration_s=1e-3"], false);
    assert!(o.status.success(), "{}", stderr(&o));
}

// ---- arrays at every depth ----

/// The sphere scenario with its `path_m` line replaced by `path`.
fn sphere_with_path(dir: &Path, path: &str) -> String {
    let text = builtins::scenario_text("surfaces/sphere").unwrap();
    let edited: String = text
        .lines()
        .map(|l| {
            if l.starts_with("path_m") {
                format!("path_m = {path}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    assert_ne!(edited, text);
    std::fs::write(dir.join("s.toml"), edited).unwrap();
    "s.toml".into()
}

#[test]
fn nested_arrays_of_the_wrong_length_are_refused_in_files_and_in_set() {
    let dir = tempfile::tempdir().unwrap();
    let f = sphere_with_path(
        dir.path(),
        r#"[[-0.08,0.37,0.58,999],[0.08,0.37,0.62,"junk",true]]"#,
    );
    let (o, _) = run(dir.path(), &f, &[], false);
    assert_refused(&o, &["s.toml", "task.path_m[0]", "length 4", "length 3"]);
    let f = sphere_with_path(
        dir.path(),
        r#"[[-0.08,0.37,0.58],[0.08,0.37,0.62,"junk",true]]"#,
    );
    let (o, _) = run(dir.path(), &f, &[], false);
    assert_refused(&o, &["task.path_m[1]", "length 5"]);
    // In an array of tables, too.
    let f = sphere_with_path(dir.path(), "[[-0.08,0.37,0.58],[0.08,0.37,0.62]]");
    let text = std::fs::read_to_string(dir.path().join(&f)).unwrap();
    let text = text.replace(
        "position_m = [0.0, 0.67, 0.6]",
        "position_m = [0.0, 0.67, 0.6, 7]",
    );
    std::fs::write(dir.path().join(&f), text).unwrap();
    let (o, _) = run(dir.path(), &f, &[], false);
    assert_refused(&o, &["surface[0].position_m", "length 4"]);

    // `--set` reaches `task.path_m` and checks it the same way.
    let bad = r#"task.path_m=[[-0.08,0.37,0.58,999],[0.08,0.37,0.62,"junk",true]]"#;
    let (o, _) = run(dir.path(), "surfaces/sphere", &[bad], false);
    assert_refused(&o, &["task.path_m", "length 4"]);
    let good = "task.path_m=[[-0.08,0.37,0.58],[0.08,0.37,0.6]]";
    let (o, s) = run(
        dir.path(),
        "surfaces/sphere",
        &[good, "task.duration_s=0.1"],
        false,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(s.is_some());
}

// ---- the run id follows the mesh bytes ----

#[test]
fn a_changed_mesh_file_gives_a_new_run_id_and_resume_reruns_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let root = support::repo();
    let mesh = root.join("assets/meshes/plane.stl");
    std::fs::copy(&mesh, d.join("plane.stl")).unwrap();
    let text = std::fs::read_to_string(root.join("scenarios/surfaces/plane_as_mesh.toml"))
        .unwrap()
        .replace("../../assets/meshes/plane.stl", "plane.stl");
    std::fs::write(d.join("base.toml"), text).unwrap();
    std::fs::write(
        d.join("s.toml"),
        "base = \"base.toml\"\n[grid]\n\"task.duration_s\" = [0.05]\n\"task.end_m\" = [[0.085, 0.37, 0.6]]\n",
    )
    .unwrap();
    let ids = || -> Vec<String> {
        let o = dynimp(&["sweep", "s.toml", "--out", "sw", "--quiet"], d);
        assert!(o.status.success(), "{}", stderr(&o));
        let mut rd = csv::Reader::from_path(d.join("sw/results.csv")).unwrap();
        rd.records().map(|r| r.unwrap()[0].to_string()).collect()
    };
    let first = ids();
    assert_eq!(ids(), first, "an unchanged sweep keeps its ids");
    // A binary STL's 80-byte header is not geometry: the same surface, other bytes.
    let mut bytes = std::fs::read(d.join("plane.stl")).unwrap();
    bytes[..8].copy_from_slice(b"edited!!");
    std::fs::write(d.join("plane.stl"), bytes).unwrap();
    let second = ids();
    assert_eq!(second.len(), 1);
    assert_ne!(second, first, "the mesh's bytes changed, the id did not");
    assert!(
        d.join("sw/runs")
            .join(&second[0])
            .join("summary.json")
            .is_file()
    );
}

// ---- the small ones ----

#[test]
fn a_start_that_cannot_hold_is_invalid_input_naming_the_bound() {
    let dir = tempfile::tempdir().unwrap();
    for set in ["wall.tilt_deg=89", "wall.stiffness_n_per_m=1e2"] {
        let (o, _) = run(dir.path(), "wipe_dynamic", &[set], false);
        assert_refused(&o, &["contact.max_penetration_m", "cannot hold"]);
        assert!(!dir.path().join("out").exists());
    }
    let (o, _) = run(
        dir.path(),
        "wipe_dynamic",
        &["contact.max_penetration_m=0"],
        false,
    );
    assert_refused(&o, &["contact.max_penetration_m = 0", "> 0"]);
}

#[test]
fn zero_stiffness_is_refused_for_every_surface_by_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let (o, _) = run(
        dir.path(),
        "wipe_dynamic",
        &["wall.stiffness_n_per_m=0"],
        false,
    );
    assert_refused(&o, &["wall.stiffness_n_per_m = 0", "> 0"]);
    assert!(!stderr(&o).contains("point_m"), "{}", stderr(&o));
    let (o, _) = run(
        dir.path(),
        "surfaces/sphere",
        &["surface[0].stiffness_n_per_m=0"],
        false,
    );
    assert_refused(&o, &["surface[0].stiffness_n_per_m = 0", "> 0"]);
}

#[test]
fn messages_name_the_key_and_value_the_user_wrote() {
    let dir = tempfile::tempdir().unwrap();
    // An end out of reach: the value shown is the user's, not a point on the way.
    let (o, _) = run(
        dir.path(),
        "wipe_dynamic",
        &["task.end_m=[3,0.37,0.6]"],
        false,
    );
    assert_refused(&o, &["task.end_m = [3.0, 0.37, 0.6]", "unreachable"]);
    // A wall point that would overflow is named by a key the user wrote
    // (the positions' workspace bound refuses the first one checked).
    let (o, _) = run(
        dir.path(),
        "wipe_dynamic",
        &["task.start_m=[0.1,1.7e308,0.6]", "wall.offset_m=1.7e308"],
        false,
    );
    assert_refused(&o, &["task.start_m = [0.1, 1.7e308, 0.6]"]);
    let (o, _) = run(
        dir.path(),
        "wipe_dynamic",
        &["wall.offset_m=1.7e308"],
        false,
    );
    assert_refused(&o, &["wall.offset_m = 1.7e308"]);
    assert!(!stderr(&o).contains("point_m"), "{}", stderr(&o));
    // A mesh of no known type: our message, not mesh-loader's placeholder.
    let text = builtins::scenario_text("surfaces/plane_as_mesh")
        .unwrap()
        .replace("../../assets/meshes/plane.stl", "plane.ply");
    std::fs::write(dir.path().join("m.toml"), text).unwrap();
    std::fs::write(
        dir.path().join("plane.ply"),
        "ply\nformat ascii 1.0\nend_header\n",
    )
    .unwrap();
    let (o, _) = run(dir.path(), "m.toml", &[], false);
    assert_refused(&o, &["surface[0]", "plane.ply", "not an STL or OBJ file"]);
}
