//! A pad held still against a static wall converges to the 10 N reference,
//! flush, with all 35 points in contact.

use dynimp::scenario::{Scenario, ScenarioFile};
use dynimp::sim::{RunOptions, run};

use crate::support;

/// Force agreement at the end of the hold (N).
const FORCE_TOL_N: f64 = 1e-3;

#[test]
fn pressing_in_place_settles_at_ten_newtons() {
    let mut file = ScenarioFile::default();
    file.task.end_m = file.task.start_m;
    file.task.duration_s = 0.5;
    let path = support::repo().join("hold.toml");
    let scenario = Scenario::from_file(file, "hold".into(), &path).unwrap();
    let out = run(&scenario, &RunOptions::default()).unwrap();
    let fy = out.trace.column("Fy").unwrap();
    let n = out.trace.column("n_contact").unwrap();
    assert!(
        (fy.last().unwrap() - 10.0).abs() < FORCE_TOL_N,
        "Fy = {}",
        fy.last().unwrap()
    );
    assert_eq!(*n.last().unwrap(), 35.0);
    // Settled: the last 0.1 s stays within the tolerance.
    let last = &fy[fy.len() - 1000..];
    assert!(last.iter().all(|f| (f - 10.0).abs() < FORCE_TOL_N));
}
