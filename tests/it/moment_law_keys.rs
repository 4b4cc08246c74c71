//! The moment law's table `[controller.moment]`: the flat `moment_*` keys
//! of `[controller]` are refused naming their new place, in a file and by
//! `--set`; a key of `rate = "aligned"` is refused under `fixed`; a gate
//! exists only inside an admittance; the shipped bases read as today's
//! laws (the paper's a gated fixed-rate admittance, the tuned one an
//! ungated aligned one, both with fractions [0.1, 0.3]); and
//! `--set controller.moment.admittance.rate=fixed` switches like a mode, and
//! so does `rate = "fixed"` in a file extending the tuned base.

use dynimp::control::hybrid::moment_law::{Admittance, EdgeWeight, MomentLaw, RateBound};
use dynimp::scenario::{Override, Scenario};

use crate::support;

/// Loads `text` as a scenario file in its own temporary folder.
fn load_text(name: &str, text: &str) -> Result<Scenario, dynimp::scenario::ScenarioError> {
    let dir = support::temp_path(&format!("moment-keys-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.toml");
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path)
}

/// A shipped scenario by its path under scenarios/.
fn shipped(path: &str) -> Scenario {
    Scenario::load(&support::repo().join("scenarios").join(path)).unwrap_or_else(|e| panic!("{e}"))
}

/// Every flat key and the new place its message must name.
const MOVED: [(&str, &str); 10] = [
    ("moment_kp = 1.0", "controller.moment.kp"),
    ("moment_ki = 1.0", "controller.moment.ki"),
    (
        "moment_integral_limit_n_m = 1.0",
        "controller.moment.integral_limit_n_m",
    ),
    (
        "moment_admittance_rad_per_n_m_s = [1.0, 0.0, 1.0]",
        "controller.moment.admittance.gain_rad_per_n_m_s",
    ),
    (
        "moment_rate_limit_rad_s = 1.0",
        "controller.moment.admittance.rate_limit_rad_s",
    ),
    (
        "moment_rate_filter_hz = 1.0",
        "controller.moment.admittance.filter_hz",
    ),
    (
        "moment_admittance_cop_gate = true",
        "controller.moment.admittance.gate",
    ),
    (
        "moment_admittance_cop_fraction = [0.1, 0.3]",
        "controller.moment.admittance.gate.cop_fraction",
    ),
    (
        "moment_rate_alignment_gain_per_s = 1.0",
        "controller.moment.admittance.gain_per_s",
    ),
    (
        "moment_rate_floor_rad_s = 1.0",
        "controller.moment.admittance.floor_rad_s",
    ),
];

#[test]
fn the_flat_keys_are_refused_naming_their_new_place() {
    for (i, (line, to)) in MOVED.iter().enumerate() {
        let old = line.split(' ').next().unwrap();
        let e = load_text(&format!("flat{i}"), &format!("[controller]\n{line}\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("`controller.{old}` moved to `{to}")),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
        let value = line.split(" = ").nth(1).unwrap();
        let o: Override = format!("controller.{old}={value}").parse().unwrap();
        let e = shipped("wipe_dynamic.toml")
            .with_overrides(&[o])
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("moved to `{to}")), "{e}");
    }
}

#[test]
fn a_key_of_the_aligned_rate_is_refused_under_fixed() {
    let e = load_text(
        "aligned-under-fixed",
        "[controller.moment.admittance]\nrate = \"fixed\"\n\
         gain_rad_per_n_m_s = [1.0, 0.0, 1.0]\nrate_limit_rad_s = 1.6\nfloor_rad_s = 0.05\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown field `floor_rad_s`"), "{e}");
    assert!(
        e.contains("controller.moment.admittance.floor_rad_s"),
        "{e}"
    );
    // By --set on the paper's fixed-rate admittance.
    let o: Override = "controller.moment.admittance.gain_per_s=8.0"
        .parse()
        .unwrap();
    let e = shipped("tilted_wall_30.toml")
        .with_overrides(&[o])
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `gain_per_s`"), "{e}");
}

#[test]
fn a_gate_exists_only_inside_an_admittance() {
    let e = load_text(
        "gate-alone",
        "[controller.moment.gate]\ncop_fraction = [0.1, 0.3]\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown field `gate`"), "{e}");
    // Inside an admittance table that names no rate: the rate is missing.
    let e = load_text(
        "gate-no-rate",
        "[controller.moment.admittance.gate]\ncop_fraction = [0.1, 0.3]\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("rate"), "{e}");
}

/// The edge weight at the shipped bases' fractions.
const SHIPPED_EDGE: EdgeWeight = EdgeWeight {
    cop_fraction: [0.1, 0.3],
};

#[test]
fn the_bases_read_as_todays_laws() {
    // The paper base's flat keys were: A = (1.667, 0, 15), b = 1.6,
    // f_c = 10, the gate on at [0.1, 0.3], no alignment gain.
    let paper = shipped("tilted_wall_30.toml");
    let m = &paper.controller().moment;
    assert_eq!((m.kp, m.ki, m.integral_limit_n_m), (160.0, 4000.0, 10.0));
    assert_eq!(
        m.law(),
        MomentLaw::Admittance(Admittance {
            gain_rad_per_n_m_s: [1.667, 0.0, 15.0],
            rate_limit_rad_s: 1.6,
            filter_hz: 10.0,
            gate: Some(SHIPPED_EDGE),
            rate: RateBound::Fixed,
        })
    );
    // The tuned base's: A = (5.333, 0, 16), b = 1.6, f_c = 10, no gate,
    // the alignment gain 8 /s, floor 0.05 rad/s, fractions [0.1, 0.3].
    let tuned = shipped("tuned/tilted_wall_30.toml");
    let m = &tuned.controller().moment;
    assert_eq!((m.kp, m.ki, m.integral_limit_n_m), (0.0, 4000.0, 10.0));
    let aligned = Admittance {
        gain_rad_per_n_m_s: [5.333, 0.0, 16.0],
        rate_limit_rad_s: 1.6,
        filter_hz: 10.0,
        gate: None,
        rate: RateBound::Aligned {
            gain_per_s: 8.0,
            floor_rad_s: 0.05,
            edge: SHIPPED_EDGE,
        },
    };
    assert_eq!(m.law(), MomentLaw::Admittance(aligned));
    // The rate switched to fixed drops the aligned keys and keeps the rest.
    let o: Override = "controller.moment.admittance.rate=fixed".parse().unwrap();
    let fixed = tuned.with_overrides(&[o]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        fixed.controller().moment.law(),
        MomentLaw::Admittance(Admittance {
            rate: RateBound::Fixed,
            ..aligned
        })
    );
    // A file extending the tuned base that writes rate = "fixed": the same.
    let extending = load_text(
        "extends-fixed",
        "extends = \"base/tuned\"\n[controller.moment.admittance]\nrate = \"fixed\"\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        extending.controller().moment.law(),
        fixed.controller().moment.law()
    );
}
