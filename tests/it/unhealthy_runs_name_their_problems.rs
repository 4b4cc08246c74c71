//! Runs that fail physically say so: each health kind is triggered by a
//! scenario edited in code, the shipped nominal wipe is healthy, and
//! `run --strict` exits 3 on an unhealthy run with one warning per problem.

use std::path::Path;

use dynimp::health_limits::HealthParams;
use dynimp::scenario::{Scenario, ScenarioFile};
use dynimp::sim::health::{Health, HealthInputs, ProblemKind};
use dynimp::sim::{self, RunOptions};

use crate::support;

/// The exit code of `run --strict` on an unhealthy run.
const EXIT_UNHEALTHY: i32 = 3;

fn nominal() -> Scenario {
    dynimp::scenario::load_builtin("tuned/wipe_dynamic").unwrap()
}

/// The kinds of the run of the nominal wipe edited by `edit`.
fn kinds_of(edit: impl FnOnce(&mut ScenarioFile)) -> (Vec<ProblemKind>, Health) {
    let base = nominal();
    let mut file = base.file().clone();
    edit(&mut file);
    let scenario = Scenario::from_file(file, "edited".into(), &base.origin).unwrap();
    let out = sim::run(&scenario, &RunOptions::default()).unwrap();
    let h = out.summary.health;
    (h.problems.iter().map(|p| p.kind).collect(), h)
}

#[test]
fn the_nominal_wipe_is_healthy() {
    let (kinds, h) = kinds_of(|_| {});
    assert!(h.ok && kinds.is_empty(), "{h:?}");
}

#[test]
fn a_stiff_wall_loses_contact() {
    // 1e8 N/m, a thousand times the default and a hundred times the tuned
    // configuration's envelope (it holds 1e6; with the force
    // derivative it still keeps contact on 1e7, unhealthy for its torque and
    // force error): the pad bounces off.
    let (kinds, h) = kinds_of(|f| {
        f.wall
            .get_or_insert_with(Default::default)
            .stiffness_n_per_m = 1e8
    });
    assert!(!h.ok);
    assert!(kinds.contains(&ProblemKind::ContactLost), "{h:?}");
    let p = &h.problems[0];
    assert!(p.t_s.is_some() && p.message.contains('%'), "{p:?}");
}

#[test]
fn a_huge_natural_frequency_makes_ik_fail() {
    let (kinds, h) = kinds_of(|f| {
        f.impedance = toml::from_str("mode = \"dynamic\"\nomega_n = 1e5").unwrap();
        // From the zero-force start the arm never moves (IK fails on every
        // update); pressed, the preloaded hold drives it through the wall.
        f.task.start = dynimp::scenario::StartMode::Touching;
    });
    assert!(kinds.contains(&ProblemKind::IkFailing), "{h:?}");
}

#[test]
fn a_coarse_step_saturates_the_torque() {
    let (kinds, h) = kinds_of(|f| {
        f.physics.dt = 2e-4;
        f.controller.control_dt_s = 2e-4;
    });
    assert!(kinds.contains(&ProblemKind::TorqueSaturated), "{h:?}");
}

#[test]
fn no_force_gains_give_a_force_error() {
    let (kinds, h) = kinds_of(|f| {
        f.controller.force_kp = 0.0;
        f.controller.force_ki = 0.0;
        f.impedance = toml::from_str("mode = \"none\"").unwrap();
        // From the pressed start the preloaded joint integral alone holds the
        // press; from touching nothing pushes the pad.
        f.task.start = dynimp::scenario::StartMode::Touching;
    });
    // Without any force regulation the pad never presses (contact_lost may
    // come too); the force error must be named.
    assert!(kinds.contains(&ProblemKind::ForceError), "{h:?}");
}

#[test]
fn a_non_finite_command_is_a_problem_and_kinds_serialise_snake_case() {
    let h = Health::assess(
        &HealthInputs {
            first_non_finite_s: Some(0.25),
            ..HealthInputs::default()
        },
        &HealthParams::default(),
    );
    assert!(!h.ok);
    assert_eq!(h.problems[0].kind, ProblemKind::NonFinite);
    assert_eq!(h.problems[0].t_s, Some(0.25));
    let names: Vec<String> = ProblemKind::ALL
        .iter()
        .map(|k| serde_json::to_string(k).unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "\"run_failed\"",
            "\"contact_lost\"",
            "\"torque_saturated\"",
            "\"ik_failing\"",
            "\"force_error\"",
            "\"tracking_error\"",
            "\"link_in_surface\"",
            "\"non_finite\""
        ]
    );
    assert!(Health::assess(&HealthInputs::default(), &HealthParams::default()).ok);
}

fn run_cli(scenario: &Path, out: &Path, strict: bool) -> std::process::Output {
    let mut cmd = support::dynimp();
    cmd.arg("run")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--no-plots"]);
    if strict {
        cmd.arg("--strict");
    }
    cmd.output().unwrap()
}

#[test]
fn strict_exits_3_and_every_summary_carries_health() {
    let dir = tempfile::tempdir().unwrap();
    let mut file = nominal().file().clone();
    // Named by its file stem (`coarse`), not the nominal's resolved name.
    file.name = None;
    file.physics.dt = 2e-4;
    file.controller.control_dt_s = 2e-4;
    file.task.duration_s = 0.2;
    let path = dir.path().join("coarse.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();

    let out = dir.path().join("lax");
    let lax = run_cli(&path, &out, false);
    assert_eq!(lax.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&lax.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("warning: coarse: torque_saturated")),
        "{stderr}"
    );
    assert!(lines.last().unwrap().contains("UNHEALTHY"), "{stderr}");
    let summary: serde_json::Value = support::summary(&out);
    assert_eq!(summary["health"]["ok"], false);
    assert_eq!(summary["health"]["problems"][0]["kind"], "torque_saturated");
    assert!(summary["steps"].is_u64() && summary["controller"]["ik_failures"].is_u64());

    let strict = run_cli(&path, &dir.path().join("strict"), true);
    assert_eq!(strict.status.code(), Some(EXIT_UNHEALTHY));
}
