//! Errors inside the tagged `[impedance]` table name the dotted key that is
//! wrong (not the table, not a neighbour) and its value, on one line.

use std::path::Path;

use dynimp::scenario::Scenario;

/// `[impedance]` with `body` as its keys.
fn error_of(body: &str) -> String {
    let text = format!("description = \"t\"\n\n[impedance]\n{body}\n");
    let e = Scenario::from_text(&text, "t".into(), Path::new("t.toml"))
        .expect_err("the scenario must be refused");
    e.to_string()
}

#[test]
fn every_bad_impedance_value_is_named_by_its_key() {
    for (body, key, value) in [
        (
            "mode = \"dynamic\"\nzeta = 0.7\nomega_n = \"fast\"",
            "impedance.omega_n",
            "\"fast\"",
        ),
        ("mode = \"dynamic\"\nzeta = true", "impedance.zeta", "true"),
        (
            "mode = \"dynamic\"\ndesign_gain = [1.0]\nzeta = 0.7",
            "impedance.design_gain",
            "[1.0]",
        ),
        (
            "mode = \"dynamic\"\ns_source = \"jerk\"",
            "impedance.s_source",
            "\"jerk\"",
        ),
        (
            "mode = \"fixed\"\nstiffness = [1.0, 2.0]",
            "impedance.stiffness",
            "[1.0, 2.0]",
        ),
        (
            "mode = \"fixed\"\nomega_n = 60.0",
            "impedance.omega_n",
            "60.0",
        ),
        ("mode = \"wild\"\nzeta = 0.7", "impedance.mode", "\"wild\""),
    ] {
        let e = error_of(body);
        assert!(!e.contains('\n'), "{body}: {e}");
        assert!(e.starts_with("t.toml: "), "{body}: {e}");
        assert!(e.contains(&format!("{key} ")), "{body}: names {key}? {e}");
        assert!(e.contains(value), "{body}: shows {value}? {e}");
    }
}

#[test]
fn a_huge_impedance_value_is_cut() {
    let long = "x".repeat(10_000);
    let e = error_of(&format!("mode = \"dynamic\"\nomega_n = \"{long}\""));
    assert!(e.contains("impedance.omega_n"), "{e}");
    // The value is cut to about 80 characters; serde's own message quotes
    // the value too, so the line is bounded by twice that plus the text.
    assert!(e.len() < 10_000, "{} bytes", e.len());
}

/// Found by the `scenario` fuzz target (cargo-afl): a multi-line TOML string
/// as the bad value used to break the error over several lines.
#[test]
fn a_multi_line_bad_value_stays_on_one_line() {
    let e = error_of("mode = \"dynamic\"\ns_map = \"\"\"\ninverqb\"\"\"");
    assert!(!e.contains('\n'), "{e}");
    assert!(e.contains("impedance.s_map"), "{e}");
}
