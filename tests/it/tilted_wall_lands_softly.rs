//! The moment admittance's alignment bound (`controller.moment.admittance.rate = "aligned"`,
//! `src/control/hybrid/alignment.rs`; docs/paper-config.md, "Landing"): on the tuned
//! x-tilted wall the far edge lands softly with it and hard without it, and
//! on a flush contact it changes nothing, bit for bit.

use dynimp::scenario::{Override, Scenario};
use dynimp::sim::{RunOptions, RunOutput, run};

use crate::support;

/// The paper's start spike on the 30 degree wall, about 11 N against the
/// 10 N reference (paper Figure 20): the bound a landing must stay under (N).
const PAPER_TILTED_SPIKE_N: f64 = 1.0;

/// Runs `scenarios/<folder>/<file>` with the overrides `sets`.
fn run_file(folder: &str, file: &str, sets: &[&str]) -> RunOutput {
    let path = support::repo().join("scenarios").join(folder).join(file);
    let overrides: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    let scenario = Scenario::load(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .with_overrides(&overrides)
        .unwrap_or_else(|e| panic!("{e}"));
    run(&scenario, &RunOptions::default()).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// The same file with the alignment bound off.
const OFF: &[&str] = &["controller.moment.admittance.rate=fixed"];

/// The largest Fy above the reference over the whole run (N), and when (s).
fn fy_peak(out: &RunOutput) -> (f64, f64) {
    let t = out.trace.column("t").unwrap();
    let fy = out.trace.column("Fy").unwrap();
    let fy_ref = out.trace.column("Fy_ref").unwrap();
    t.iter()
        .zip(fy.iter().zip(&fy_ref))
        .map(|(t, (f, r))| (f - r, *t))
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

#[test]
fn the_far_edge_lands_softly_only_with_the_alignment_bound() {
    let with = run_file("tuned", "tilted_wall_30.toml", &[]);
    let without = run_file("tuned", "tilted_wall_30.toml", OFF);
    let (peak_with, t_with) = fy_peak(&with);
    let (peak_without, t_without) = fy_peak(&without);
    println!(
        "Fy peak - ref: {peak_with:.3} N at {t_with:.4} s with the bound, {peak_without:.3} N at {t_without:.4} s without"
    );
    assert!(
        peak_without > PAPER_TILTED_SPIKE_N,
        "without the bound the landing should spike: {peak_without} N"
    );
    assert!(
        peak_with <= PAPER_TILTED_SPIKE_N,
        "with the bound: {peak_with} N at {t_with} s"
    );
    assert!(with.summary.health.ok, "{:?}", with.summary.health);
}

/// Every shipped file whose contact stays flush (the tuned flat walls and
/// the curved and meshed surfaces) gives the same trace with the bound off.
#[test]
fn a_flush_contact_never_sees_the_alignment_bound() {
    let flat = [
        "wipe_dynamic.toml",
        "wipe_fixed.toml",
        "stiffer_wall_5pct.toml",
        "vibrating_wall.toml",
        "vibrating_wall_cos.toml",
    ];
    let surfaces = [
        "cylinder_concave.toml",
        "cylinder_convex.toml",
        "mesh_panel.toml",
        "obstacle_in_the_way.toml",
        "plane_as_mesh.toml",
        "sphere.toml",
    ];
    let files = flat
        .iter()
        .map(|f| ("tuned", *f))
        .chain(surfaces.iter().map(|f| ("surfaces", *f)));
    for (folder, file) in files {
        let with = run_file(folder, file, &[]);
        let without = run_file(folder, file, OFF);
        assert!(
            with.trace == without.trace,
            "{folder}/{file}: the trace changed"
        );
    }
}
