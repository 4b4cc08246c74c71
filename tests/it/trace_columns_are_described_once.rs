//! The trace's columns are described once: the CSV header, the rows and the
//! table in docs/outputs.md all come from the same column table.

use dynimp::columns::markdown_table;
use dynimp::scenario::{Scenario, ScenarioFile};
use dynimp::sim::{self, RunOptions, trace};

use crate::support;

fn nominal(duration_s: f64) -> Scenario {
    let path = support::repo().join("scenarios/wipe_dynamic.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut file: ScenarioFile = Scenario::from_text(&text, "n".into(), &path)
        .unwrap()
        .file()
        .clone();
    file.task.duration_s = duration_s;
    Scenario::from_file(file, "short".into(), &path).unwrap_or_else(|e| panic!("{e}"))
}

/// The document that lists the trace's columns, from the crate's root.
const OUTPUTS_DOC: &str = "docs/outputs.md";

#[test]
fn the_outputs_doc_lists_exactly_the_trace_columns() {
    let scenario = nominal(0.8);
    let sim = sim::build(&scenario).unwrap();
    let table = markdown_table(&trace::column_groups(sim.controller()));
    let doc = std::fs::read_to_string(support::repo().join(OUTPUTS_DOC))
        .unwrap_or_else(|e| panic!("{OUTPUTS_DOC}: {e}"));
    assert!(
        doc.contains(&table),
        "{OUTPUTS_DOC} must contain the trace table exactly as the code describes it:\n{table}"
    );
}

#[test]
fn every_row_has_one_value_per_named_column() {
    let scenario = nominal(0.01);
    let out = sim::run(&scenario, &RunOptions::default()).unwrap();
    let n = out.trace.columns.len();
    let groups = trace::column_groups(sim::build(&scenario).unwrap().controller());
    assert_eq!(n, groups.iter().map(|g| g.names.len()).sum::<usize>());
    assert_eq!(out.trace.values.len() % n, 0);
    assert_eq!(out.trace.rows().count() as u64, out.summary.steps + 1);
    // The time column is the step's time: the fill order matches the names.
    let t = out.trace.column("t").unwrap();
    let dt = scenario.dt();
    for (k, tk) in t.iter().enumerate() {
        assert_eq!(*tk, k as f64 * dt);
    }
    let n_contact = out.trace.column("n_contact").unwrap();
    assert!(
        n_contact
            .iter()
            .all(|&c| (0.0..=35.0).contains(&c) && c.fract() == 0.0)
    );
}

/// `trace.columns.json` gives every column its own unit and frame: a
/// position in m (world), a rotation in deg, a force in N and a moment in
/// N m (tool axes), never a group's "m, deg".
#[test]
fn each_column_has_its_own_unit_and_frame() {
    let scenario = nominal(0.01);
    let out = sim::run(&scenario, &RunOptions::default()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&dynimp::report::trace_csv::columns_json(&out.trace)).unwrap();
    let column = |name: &str| {
        json["columns"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no column {name}"))
            .clone()
    };
    for (names, unit, frame) in [
        (["x", "y", "z"], "m", "world"),
        (["x_ref", "y_ref", "z_ref"], "m", "world"),
        (["roll", "pitch", "yaw"], "deg", "tool axes"),
        (["roll_ref", "pitch_ref", "yaw_ref"], "deg", "tool axes"),
        (["Fx", "Fy", "Fz"], "N", "tool axes"),
        (["Fx_ref", "Fy_ref", "Fz_ref"], "N", "tool axes"),
        (["Fx_meas", "Fy_meas", "Fz_meas"], "N", "tool axes"),
        (["Mx", "My", "Mz"], "N m", "tool axes"),
        (["Mx_ref", "My_ref", "Mz_ref"], "N m", "tool axes"),
        (["Mx_meas", "My_meas", "Mz_meas"], "N m", "tool axes"),
    ] {
        for name in names {
            let c = column(name);
            assert_eq!(c["unit"], unit, "{name}");
            assert_eq!(c["frame"], frame, "{name}");
        }
    }
    for c in json["columns"].as_array().unwrap() {
        let unit = c["unit"].as_str().unwrap();
        assert!(!unit.contains(','), "{}: a group's unit {unit}", c["name"]);
    }
}
