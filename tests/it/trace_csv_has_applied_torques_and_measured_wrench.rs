//! trace.csv is written with the `csv` crate: the header is the column
//! table, no negative zero is written, `tau_applied` is the clipped command
//! minus friction, `*_meas` is the sensor's reading, and
//! trace.columns.json describes every column.

use dynimp::report::trace_csv::{columns_json, number_text, write_trace};
use dynimp::scenario::{Scenario, ScenarioFile};
use dynimp::sim::{self, RunOptions, Trace};

use crate::support;

fn short(edit: impl FnOnce(&mut ScenarioFile)) -> Scenario {
    let path = support::repo().join("scenarios/wipe_dynamic.toml");
    let mut file: ScenarioFile = Scenario::load(&path).unwrap().file().clone();
    // The first 20 ms of the wipe, at the wipe's speed.
    let s = 0.02 / file.task.duration_s;
    let (a, b) = (file.task.start_m, file.task.end_m);
    file.task.end_m = std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s);
    file.task.duration_s = 0.02;
    edit(&mut file);
    Scenario::from_file(file, "short".into(), &path).unwrap_or_else(|e| panic!("{e}"))
}

fn col(trace: &Trace, name: &str) -> Vec<f64> {
    trace
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn negative_zero_is_written_as_zero() {
    assert_eq!(number_text(-0.0), "0");
    assert_eq!(number_text(0.0), "0");
    assert_eq!(number_text(-1.5), "-1.5");
    assert_eq!(number_text(1e-5), "0.00001");
}

#[test]
fn the_csv_round_trips_and_names_the_new_columns() {
    let out = sim::run(&short(|_| {}), &RunOptions::default()).unwrap();
    let mut bytes = Vec::new();
    write_trace(&out.trace, &mut bytes).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, out.trace.names());
    for name in [
        "tau_applied1",
        "tau_applied6",
        "Fx_meas",
        "Mz_meas",
        "Fy",
        "tau1",
    ] {
        assert!(header.iter().any(|h| h == name), "{name} missing");
    }
    let mut rows = 0;
    for (record, row) in reader.records().zip(out.trace.rows()) {
        let record = record.unwrap();
        for (field, v) in record.iter().zip(row) {
            assert_ne!(field, "-0");
            assert_eq!(field.parse::<f64>().unwrap(), *v + 0.0);
        }
        rows += 1;
    }
    assert_eq!(rows, out.trace.rows().count());
    // The columns document lists every column with its unit and frame.
    let doc: serde_json::Value = serde_json::from_str(&columns_json(&out.trace)).unwrap();
    let cols = doc["columns"].as_array().unwrap();
    assert_eq!(cols.len(), header.len());
    for (c, h) in cols.iter().zip(&header) {
        assert_eq!(c["name"], h.as_str());
        assert!(!c["unit"].as_str().unwrap().is_empty());
        assert!(!c["frame"].as_str().unwrap().is_empty());
    }
    let note = doc["posture_note"].as_str().unwrap();
    assert!(note.contains("rotation vector") && note.contains("NOT roll-pitch-yaw"));
}

#[test]
fn applied_torque_is_the_clipped_command_minus_friction() {
    let scenario = short(|_| {});
    let out = sim::run(&scenario, &RunOptions::default()).unwrap();
    for (i, joint) in scenario.arm.joints.iter().enumerate() {
        let cmd = col(&out.trace, &format!("tau{}", i + 1));
        let applied = col(&out.trace, &format!("tau_applied{}", i + 1));
        let qd = col(&out.trace, &format!("qd{}", i + 1));
        for k in 0..cmd.len() {
            let v = nalgebra::SVector::<f64, 6>::from_fn(|j, _| if j == i { qd[k] } else { 0.0 });
            let friction = scenario.arm.friction_torque(&v)[i];
            let want = cmd[k].clamp(-joint.effort_limit, joint.effort_limit) - friction;
            assert!(
                (applied[k] - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "joint {i} step {k}"
            );
        }
    }
}

#[test]
fn the_measured_wrench_is_the_true_one_for_an_ideal_sensor_and_noisy_otherwise() {
    let ideal = sim::run(&short(|_| {}), &RunOptions::default()).unwrap();
    for ch in ["Fx", "Fy", "Fz", "Mx", "My", "Mz"] {
        assert_eq!(
            col(&ideal.trace, ch),
            col(&ideal.trace, &format!("{ch}_meas"))
        );
    }
    let noisy_scenario = || {
        short(|f| {
            f.contact.sensor.noise_force_std_n = 0.5;
            f.contact.sensor.seed = 42;
        })
    };
    let noisy = sim::run(&noisy_scenario(), &RunOptions::default()).unwrap();
    let fy = col(&noisy.trace, "Fy");
    let fy_meas = col(&noisy.trace, "Fy_meas");
    let diff: Vec<f64> = fy.iter().zip(&fy_meas).map(|(a, b)| b - a).collect();
    let rms = (diff.iter().map(|d| d * d).sum::<f64>() / diff.len() as f64).sqrt();
    assert!((0.3..0.7).contains(&rms), "noise rms {rms} for std 0.5");
    // The same seed gives the same noise.
    let again = sim::run(&noisy_scenario(), &RunOptions::default()).unwrap();
    assert_eq!(col(&again.trace, "Fy_meas"), fy_meas);
}
