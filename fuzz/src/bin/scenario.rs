//! Fuzz target: scenario TOML parsing and validation.
//!
//! Any input must either give a validated [`Scenario`] or a
//! [`ScenarioError`] whose text is one line; never a panic.
//!
//! [`Scenario`]: dynimp::scenario::Scenario
//! [`ScenarioError`]: dynimp::scenario::ScenarioError

use std::path::Path;

use dynimp::scenario::Scenario;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        if let Err(e) = Scenario::from_text(text, "fuzz".into(), Path::new("fuzz.toml")) {
            let line = e.to_string();
            assert!(!line.contains('\n'), "a multi-line error: {line}");
        }
    });
}
