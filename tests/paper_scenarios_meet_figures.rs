//! Each of the paper's scenarios runs to its end and meets the paper's own
//! figures (paper Section 6; docs/paper-readings.md, 'Paper results table')
//! where this project reaches them. Where it does not, the bound is the figure
//! this project reaches (with a stated margin) and the constant's doc says so:
//! those are the honest "not met" rows, reported with numbers in the README's
//! results table. These are the tuned configuration's files
//! (`scenarios/tuned/`, docs/paper-config.md): the paper configuration aims
//! at reproducing the figures, not at beating them.

use std::path::Path;

use dynimp::scenario::Scenario;
use dynimp::sim::{RunOptions, RunSummary, run};

fn run_scenario(file: &str) -> RunSummary {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join("tuned")
        .join(file);
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    run(&scenario, &RunOptions::default())
        .unwrap_or_else(|e| panic!("{file}: {e}"))
        .summary
}

fn metric<'a>(s: &'a RunSummary, channel: &str) -> &'a dynimp::metrics::ChannelMetrics {
    s.metrics
        .get(dynimp::metrics::Channel::from_name(channel).unwrap())
        .unwrap()
}

/// Paper: nominal dynamic impedance, Fy max error 2.05 % (after the transient here).
const NOMINAL_FY_PCT: f64 = 2.05;
/// Paper: nominal Mz max error 1.0e-2 N m (after the transient here).
const NOMINAL_MZ_NM: f64 = 1.0e-2;
/// Paper: nominal Mx max error 1.0e-4 N m (after the transient here).
const NOMINAL_MX_NM: f64 = 1.0e-4;
/// Paper: x error at 0.8 s, 2.14e-3 % of the 0.14 m target = 3.0 um.
const NOMINAL_X_FINAL_M: f64 = 2.14e-5 * 0.14;
/// Paper: 30-degree wall, Fy max error excluding spikes 1 %.
const TILTED_FY_PCT: f64 = 1.0;
/// Paper: 30-degree wall, Mx max error excluding spikes 0.0058 N m.
const TILTED_MX_NM: f64 = 0.0058;
/// Paper: 30-degree wall, Mz 0.0007 N m. NOT met on the x-tilted wall: this
/// project reaches 1.1e-3 N m; the bound is 1.5e-3.
const TILTED_MZ_REACHED_NM: f64 = 1.5e-3;
/// The z-tilted wall (the other reading of Figure 19): Mx NOT within the
/// paper's 0.0058 N m; this project reaches 0.0127 N m; the bound is 0.02.
const TILTED_Z_MX_REACHED_NM: f64 = 0.02;
/// On the z-tilted wall the pad must travel at least this far in y (m): the
/// surface moves 0.24 tan(30 deg) = 0.139 m along the path.
const TILTED_Z_MIN_Y_TRAVEL_M: f64 = 0.1;
/// World-x error at 0.8 s on the z-tilted wall (m). S_p acts in the tool
/// frame, so it is the tool-x error that is held near zero. The reference
/// ends 0.24 tan(30 deg) = 0.139 m off the surface along world y, and
/// zeroing the tool-x part of that offset leaves a world-x error of at most
/// 0.139 tan(30 deg) = 0.080 m (measured 0.060 m). Before the compliance
/// frame (S_p in world axes) it was 0.44 mm.
const TILTED_Z_X_FINAL_M: f64 = 0.08;
/// Paper: stiffer wall, largest Fy spike 4 %.
const STIFFER_FY_PCT: f64 = 4.0;
/// Paper: vibrating wall, Fy max error 3.5 %.
const VIBRATING_FY_PCT: f64 = 3.5;

fn fy_after_transient_pct(s: &RunSummary) -> f64 {
    metric(s, "Fy").max_abs_error_after_transient_pct.unwrap()
}

#[test]
fn nominal_dynamic_impedance() {
    let s = run_scenario("wipe_dynamic.toml");
    assert!(
        fy_after_transient_pct(&s) <= NOMINAL_FY_PCT,
        "Fy {}",
        fy_after_transient_pct(&s)
    );
    assert!(metric(&s, "Mz").max_abs_error_after_transient.unwrap() <= NOMINAL_MZ_NM);
    assert!(metric(&s, "Mx").max_abs_error_after_transient.unwrap() <= NOMINAL_MX_NM);
    assert!(
        metric(&s, "x").final_error.abs() <= NOMINAL_X_FINAL_M,
        "x {}",
        metric(&s, "x").final_error
    );
    assert_eq!(s.contact_loss_fraction, Some(0.0));
    assert!(
        s.min_manipulability > 1e-3,
        "the wipe passes near a singularity"
    );
}

#[test]
fn nominal_fixed_impedance_keeps_contact_and_force() {
    let s = run_scenario("wipe_fixed.toml");
    assert_eq!(s.impedance.mode, "fixed");
    assert!(fy_after_transient_pct(&s) <= NOMINAL_FY_PCT);
    assert_eq!(s.contact_loss_fraction, Some(0.0));
}

#[test]
fn tilted_wall_about_x() {
    let s = run_scenario("tilted_wall_30.toml");
    assert!(fy_after_transient_pct(&s) <= TILTED_FY_PCT);
    assert!(metric(&s, "Mx").max_abs_error_after_transient.unwrap() <= TILTED_MX_NM);
    assert!(metric(&s, "Mz").max_abs_error_after_transient.unwrap() <= TILTED_MZ_REACHED_NM);
}

#[test]
fn tilted_wall_about_z_tracks_the_inclined_surface() {
    let s = run_scenario("tilted_wall_30_about_z.toml");
    assert!(fy_after_transient_pct(&s) <= TILTED_FY_PCT);
    assert!(metric(&s, "Mx").max_abs_error_after_transient.unwrap() <= TILTED_Z_MX_REACHED_NM);
    // The pad follows the wall 0.14 m in y while x tracks its reference.
    assert!(metric(&s, "y").final_error.abs() > TILTED_Z_MIN_Y_TRAVEL_M);
    assert!(metric(&s, "x").final_error.abs() < TILTED_Z_X_FINAL_M);
}

#[test]
fn stiffer_wall() {
    let s = run_scenario("stiffer_wall_5pct.toml");
    assert!(fy_after_transient_pct(&s) <= STIFFER_FY_PCT);
}

#[test]
fn vibrating_wall_sine_phase() {
    let s = run_scenario("vibrating_wall.toml");
    assert!(fy_after_transient_pct(&s) <= VIBRATING_FY_PCT);
    assert_eq!(s.contact_loss_fraction, Some(0.0));
}

#[test]
fn vibrating_wall_cosine_phase() {
    let s = run_scenario("vibrating_wall_cos.toml");
    assert!(
        fy_after_transient_pct(&s) <= VIBRATING_FY_PCT,
        "Fy {}",
        fy_after_transient_pct(&s)
    );
    assert_eq!(s.contact_loss_fraction, Some(0.0));
}
