//! Every key the resolved scenario lists can be set by `--set` and swept,
//! whatever the table's mode: a key of the current `[impedance]` mode is
//! set; `impedance.mode=MODE` switches the table to MODE's defaults (so
//! `wipe_dynamic --set impedance.mode=fixed` is `wipe_fixed` bit for bit)
//! and later `--set`s apply on top; a key of another mode is refused
//! naming the mode it belongs to.

use std::path::Path;
use std::process::Output;

use crate::support::{dynimp_in as dynimp, stderr};

/// `dynimp run` of `args` into `dir/out`, a 30 ms wipe without figures.
fn run(dir: &Path, out: &str, args: &[&str]) -> Output {
    let mut all = vec!["run"];
    all.extend(args);
    all.extend([
        "--set",
        "task.duration_s=0.03",
        "--quiet",
        "--no-plots",
        "--no-replay",
        "--out",
        out,
    ]);
    dynimp(dir, &all)
}

fn resolved(dir: &Path, out: &str) -> toml::Table {
    std::fs::read_to_string(dir.join(out).join("scenario.resolved.toml"))
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn a_key_of_the_current_mode_is_set() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (key, value) in [
        ("omega_n", "40.0"),
        ("design_gain", "200000.0"),
        ("zeta", "0.9"),
        ("s_floor", "0.02"),
        ("s_source", "\"acceleration\""),
        ("s_map", "\"literal\""),
    ] {
        let set = format!("impedance.{key}={value}");
        let o = run(d, key, &["wipe_dynamic", "--set", &set]);
        assert!(o.status.success(), "{set}: {}", stderr(&o));
        let got = resolved(d, key)["impedance"][key].to_string();
        assert_eq!(got.parse::<toml::Value>().ok(), value.parse().ok(), "{set}");
    }
}

#[test]
fn a_mode_switch_gives_that_modes_defaults_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run(
        d,
        "switched",
        &["wipe_dynamic", "--set", "impedance.mode=fixed"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(d, "fixed", &["wipe_fixed"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let trace = |out: &str| std::fs::read(d.join(out).join("trace.csv")).unwrap();
    assert!(trace("switched") == trace("fixed"), "the traces differ");
    assert_eq!(
        resolved(d, "switched")["impedance"],
        resolved(d, "fixed")["impedance"]
    );
    // Later keys apply on top of the new mode's defaults.
    let o = run(
        d,
        "on_top",
        &[
            "wipe_fixed",
            "--set",
            "impedance.mode=dynamic",
            "--set",
            "impedance.omega_n=40",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let imp = resolved(d, "on_top")["impedance"].clone();
    assert_eq!(imp["mode"].as_str(), Some("dynamic"));
    assert_eq!(imp["omega_n"].as_float(), Some(40.0));
    assert_eq!(imp["zeta"].as_float(), Some(0.7), "the dynamic default");
}

#[test]
fn a_key_of_another_mode_is_refused_naming_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Before: "unknown key ([impedance] has: damping, inertia, mode, stiffness)".
    let o = run(d, "x", &["wipe_fixed", "--set", "impedance.omega_n=40"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("impedance.omega_n"), "{e}");
    assert!(e.contains("mode dynamic and matched"), "{e}");
    assert!(e.contains("mode is fixed"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    // In the order given: the key before the switch is still refused.
    let o = run(
        d,
        "x",
        &[
            "wipe_fixed",
            "--set",
            "impedance.omega_n=40",
            "--set",
            "impedance.mode=dynamic",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = run(
        d,
        "x",
        &["wipe_dynamic", "--set", "impedance.stiffness=[1,1,1,1,1,1]"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mode fixed"), "{}", stderr(&o));
    let o = run(d, "x", &["wipe_dynamic", "--set", "impedance.mode=stiff"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("none, fixed, dynamic, matched"),
        "{}",
        stderr(&o)
    );
    let o = run(d, "x", &["wipe_dynamic", "--set", "impedance.omega=40"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("unknown key"), "{}", stderr(&o));
}

#[test]
fn the_papers_constants_and_the_surface_task_can_be_swept() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("s.toml"),
        r#"
base = "wipe_dynamic"
[grid]
"task.duration_s" = [0.03]
"impedance.omega_n" = [40.0, 60.0]
"impedance.design_gain" = [1e5, 2e5]
"#,
    )
    .unwrap();
    let o = dynimp(
        d,
        &["sweep", "s.toml", "--out", "sw", "--quiet", "--jobs", "1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("sw/results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4, "{csv}");
    // The surface scenarios' task keys, by `--set`.
    let o = run(
        d,
        "ball",
        &[
            "surfaces/sphere",
            "--set",
            "task.path_m=[[-0.06,0.37,0.585],[0.06,0.37,0.615]]",
            "--set",
            "task.surface=\"ball\"",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let task = resolved(d, "ball")["task"].clone();
    assert_eq!(task["path_m"][0][0].as_float(), Some(-0.06));
}
