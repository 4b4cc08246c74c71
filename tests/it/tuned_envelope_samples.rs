//! Samples the robustness envelope with the tuned
//! configuration's one gain set (`scenarios/tuned/wipe_dynamic.toml`), each
//! factor varied alone from the nominal case: wall stiffness 1e4 and 1e6
//! N/m; tilt 45 degrees about x and about z; the wall vibrating at the
//! envelope's corners (f = 1 Hz, A = 5 cm: 2 pi f A = 0.31 m/s,
//! (2 pi f)^2 A = 1.97 m/s^2; and f = 2 Hz, A = 1.25 cm: 0.16 m/s,
//! 1.97 m/s^2), both phases; force references 5 and 30 N; the touching
//! start. The requirement: contact held (no contact loss after first
//! contact) and |Fy - Fy_ref| <= 1 % of the reference from 0.05 s after
//! first contact to the end.
//!
//! Every point is measured and printed (`-- --nocapture`); a point that
//! misses the requirement is printed NOT MET. The assertion covers the
//! points listed in [`HELD`], those the design is claimed to hold
//! (docs/paper-config.md, "Robustness envelope"); the others are where the
//! envelope ends today, reported there, not hidden by shrinking it. Every
//! point must at least run to its end.

use dynimp::scenario::{Override, Scenario};
use dynimp::sim::{RunOptions, run};

use crate::support;

/// The requirement on the Fy error (% of the reference).
const FY_BOUND_PCT: f64 = 1.0;
/// The window starts this long after first contact (s).
const AFTER_CONTACT_S: f64 = 0.05;

/// (name, overrides) of each sampled point.
const POINTS: [(&str, &[&str]); 11] = [
    ("stiffness 1e4 N/m", &["wall.stiffness_n_per_m=1e4"]),
    ("stiffness 1e6 N/m", &["wall.stiffness_n_per_m=1e6"]),
    (
        "tilt 45 deg about x",
        &["wall.tilt_deg=45.0", "wall.tilt_axis=[1.0,0.0,0.0]"],
    ),
    (
        "tilt 45 deg about z",
        &["wall.tilt_deg=45.0", "wall.tilt_axis=[0.0,0.0,1.0]"],
    ),
    (
        "vibration 1 Hz 5 cm sine",
        &[
            "wall.motion.frequency_hz=1.0",
            "wall.motion.amplitude_m=0.05",
            "wall.motion.phase_rad=0.0",
        ],
    ),
    (
        "vibration 1 Hz 5 cm cosine",
        &[
            "wall.motion.frequency_hz=1.0",
            "wall.motion.amplitude_m=0.05",
            "wall.motion.phase_rad=1.5707963267948966",
        ],
    ),
    (
        "vibration 2 Hz 1.25 cm sine",
        &[
            "wall.motion.frequency_hz=2.0",
            "wall.motion.amplitude_m=0.0125",
            "wall.motion.phase_rad=0.0",
        ],
    ),
    (
        "vibration 2 Hz 1.25 cm cosine",
        &[
            "wall.motion.frequency_hz=2.0",
            "wall.motion.amplitude_m=0.0125",
            "wall.motion.phase_rad=1.5707963267948966",
        ],
    ),
    ("force 5 N", &["task.force_n=[0.0,5.0,0.0]"]),
    ("force 30 N", &["task.force_n=[0.0,30.0,0.0]"]),
    ("touching start", &["task.start=\"touching\""]),
];

/// The points the design is claimed to hold (see the module docs).
const HELD: &[&str] = &[
    "stiffness 1e4 N/m",
    "stiffness 1e6 N/m",
    "vibration 1 Hz 5 cm sine",
    "vibration 1 Hz 5 cm cosine",
    "vibration 2 Hz 1.25 cm sine",
    "vibration 2 Hz 1.25 cm cosine",
    "force 5 N",
    "force 30 N",
    "touching start",
];

#[test]
fn tuned_configuration_holds_the_sampled_envelope() {
    let path = support::repo().join("scenarios/tuned/wipe_dynamic.toml");
    let base = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut failures = Vec::new();
    let mut worst = (0.0_f64, "");
    for (name, sets) in POINTS {
        let overrides: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
        let scenario = base
            .with_overrides(&overrides)
            .unwrap_or_else(|e| panic!("{e}"));
        let out = run(&scenario, &RunOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let t0 = out
            .summary
            .first_contact_s
            .unwrap_or_else(|| panic!("{name}: the pad never touched"));
        let loss = out.summary.contact_loss_fraction.unwrap_or(1.0);
        let t = out.trace.column("t").unwrap();
        let fy = out.trace.column("Fy").unwrap();
        let fy_ref = out.trace.column("Fy_ref").unwrap();
        let err_pct = t
            .iter()
            .zip(fy.iter().zip(&fy_ref))
            .filter(|(t, _)| **t >= t0 + AFTER_CONTACT_S)
            .map(|(_, (f, r))| 100.0 * (f - r).abs() / r.abs())
            .fold(0.0_f64, f64::max);
        let met = loss == 0.0 && err_pct <= FY_BOUND_PCT;
        println!(
            "{name}: Fy max error {err_pct:.3} % from {:.3} s, contact loss {loss:.3}: {}",
            t0 + AFTER_CONTACT_S,
            if met { "met" } else { "NOT MET" }
        );
        if err_pct > worst.0 {
            worst = (err_pct, name);
        }
        if HELD.contains(&name) && !met {
            failures.push(format!("{name}: {err_pct:.3} %, contact loss {loss:.3}"));
        }
    }
    println!("worst point: {} ({:.3} %)", worst.1, worst.0);
    assert!(failures.is_empty(), "{failures:?}");
}
