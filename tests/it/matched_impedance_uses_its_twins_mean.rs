//! Mode `matched` (the impedance ablation): a fixed impedance whose K_i is the
//! mean |K_i| its dynamic twin takes over 0.05-0.8 s, with the dynamic
//! mode's poles. Checked against the dynamic run's own trace: the mean of
//! its `K_<axis>` columns over the window, computed here from the CSV rows,
//! and C_i, M_i from the pole formulas.

use dynimp::control::impedance::{ImpedanceParams, MATCHED_WINDOW_S, TASK_AXIS_NAMES};
use dynimp::scenario::load_builtin;
use dynimp::sim::RunOptions;
use dynimp::study::run;

/// The twin's mean against the trace's: both sum the same f64 samples in
/// the same order, so only the division can differ (relative).
const MEAN_REL_TOL: f64 = 1e-12;
/// C_i, M_i against 2 zeta K_i / w_n and K_i / w_n^2 (relative).
const POLE_REL_TOL: f64 = 1e-12;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn matched_stiffness_is_the_dynamic_twins_window_mean() {
    let dynamic = load_builtin("wipe_dynamic").unwrap();
    let schedule = *dynamic.impedance().schedule().expect("a dynamic file");
    let mut matched = dynamic.clone();
    matched.set_impedance(ImpedanceParams::Matched(schedule));

    let d = run(&dynamic, &RunOptions::default(), &mut []);
    let d = d.completed().unwrap();
    let m = run(&matched, &RunOptions::default(), &mut []);
    let m = m.completed().unwrap();
    let k = m
        .summary
        .impedance
        .matched_stiffness
        .expect("a matched run records its stiffness");
    assert_eq!(m.summary.impedance.mode, "matched");

    let t = d.trace.column("t").unwrap();
    for (i, axis) in TASK_AXIS_NAMES.iter().enumerate() {
        let col = d.trace.column(&format!("K_{axis}")).unwrap();
        let window: Vec<f64> = t
            .iter()
            .zip(&col)
            .filter(|(t, _)| **t >= MATCHED_WINDOW_S[0] && **t <= MATCHED_WINDOW_S[1])
            .map(|(_, k)| k.abs())
            .collect();
        let mean = window.iter().sum::<f64>() / window.len() as f64;
        if mean == 0.0 {
            assert_eq!(k[i], 0.0, "{axis}: inactive axes stay at 0");
            continue;
        }
        assert!(rel(k[i], mean) < MEAN_REL_TOL, "{axis}: {} vs {mean}", k[i]);
        // The matched run holds K_i, and C_i, M_i follow the dynamic poles.
        let (km, cm, mm) = (
            m.trace.column(&format!("K_{axis}")).unwrap(),
            m.trace.column(&format!("C_{axis}")).unwrap(),
            m.trace.column(&format!("M_{axis}")).unwrap(),
        );
        assert!(km.iter().all(|&v| v == k[i]), "{axis}: K_i constant");
        let (zeta, wn) = (schedule.zeta, schedule.omega_n);
        assert!(
            rel(cm[0], 2.0 * zeta * k[i] / wn) < POLE_REL_TOL,
            "{axis}: C_i"
        );
        assert!(rel(mm[0], k[i] / (wn * wn)) < POLE_REL_TOL, "{axis}: M_i");
    }
    // The y axis is force-controlled in the nominal case: matched is a real,
    // non-zero impedance there, and a different run from the dynamic one.
    assert!(k[1] > 0.0);
    assert_ne!(d.trace.column("Fy"), m.trace.column("Fy"));
}
