//! `dynimp keys` lists every scenario key, and `docs/scenario-keys.md` is
//! what `dynimp keys --markdown` prints (regenerate it with
//! `dynimp keys --markdown > docs/scenario-keys.md`).

use std::process::Output;

use crate::support;

fn dynimp(args: &[&str]) -> Output {
    support::dynimp().args(args).output().unwrap()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn the_committed_key_reference_is_what_the_binary_prints() {
    let printed = stdout(&dynimp(&["keys", "--markdown"]));
    let path = support::repo().join("docs/scenario-keys.md");
    let committed = std::fs::read_to_string(&path).unwrap();
    assert!(
        committed == printed,
        "docs/scenario-keys.md differs from `dynimp keys --markdown`: regenerate it with \
         `dynimp keys --markdown > docs/scenario-keys.md`"
    );
}

/// The line of `key` in `dynimp keys`, split into its cells.
fn line<'a>(text: &'a str, key: &str) -> Vec<&'a str> {
    let line = text
        .lines()
        .find(|l| l.split(" | ").next().map(str::trim) == Some(key))
        .unwrap_or_else(|| panic!("{key} is not listed:\n{text}"));
    line.split(" | ").map(str::trim).collect()
}

#[test]
fn keys_of_every_mode_and_shape_are_listed_with_their_owner() {
    let text = stdout(&dynimp(&["keys"]));
    // key, unit, default, range, for.
    let omega = line(&text, "impedance.omega_n");
    assert_eq!(omega[1..3], ["rad/s", "60.0"]);
    assert_eq!(omega[4], "dynamic, matched");
    assert_eq!(line(&text, "impedance.stiffness")[4], "fixed");
    assert_eq!(line(&text, "impedance.mode")[2], "\"fixed\"");
    let radius = line(&text, "surface[I].radius_m");
    assert_eq!(radius[2], "required");
    assert_eq!(radius[4], "sphere, cylinder, capsule");
    assert_eq!(line(&text, "surface[I].file")[4], "mesh");
    for key in [
        "name",
        "description",
        "urdf",
        "task.surface",
        "task.path_m",
        "wall.motion.frequency_hz",
        "contact.sensor.seed",
        "controller.control_dt_s",
        "metrics.late_window_s",
        "health.tracking_error_floor_m",
        "physics.dt",
    ] {
        let cells = line(&text, key);
        assert_eq!(cells.len(), 6, "{key}: {cells:?}");
        assert!(cells.iter().all(|c| !c.is_empty()), "{key}: {cells:?}");
    }
}
