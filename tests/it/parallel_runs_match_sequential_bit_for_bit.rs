//! The reproduction's runs in parallel (rayon) give bit-for-bit the results
//! of running them one after another: every trace value and every summary
//! number except the measured wall-clock time.

use dynimp::report::reproduce;
use dynimp::study::ReproduceOptions;
use serde_json::Value;

use crate::support;

/// A short horizon: the check is on identity, not on the physics.
const HORIZON_S: f64 = 0.08;

/// A run's summary as JSON without its wall-clock time.
fn summary_without_timing(r: &reproduce::RunRecord) -> Value {
    let mut v = serde_json::to_value(r.summary().unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

#[test]
fn parallel_and_sequential_runs_are_identical() {
    let cases = reproduce::load_cases(&support::repo().join("scenarios")).unwrap();
    let run = |sequential| {
        dynimp::study::reproduce(
            &cases,
            &ReproduceOptions {
                horizon_s: Some(HORIZON_S),
                sequential,
                progress: None,
                stop: None,
            },
        )
        .unwrap()
    };
    let (par, seq) = (run(false), run(true));
    assert_eq!(par.runs.len(), seq.runs.len());
    for (p, s) in par.runs.iter().zip(&seq.runs) {
        assert_eq!(
            (&p.case, &p.mode, p.half_step),
            (&s.case, &s.mode, s.half_step)
        );
        let (tp, ts) = (
            &p.outcome.completed().unwrap().trace.values,
            &s.outcome.completed().unwrap().trace.values,
        );
        assert!(!tp.is_empty());
        assert_eq!(tp.len(), ts.len());
        assert!(
            tp.iter().zip(ts).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{} {}: traces differ",
            p.case,
            p.mode
        );
        assert_eq!(summary_without_timing(p), summary_without_timing(s));
    }
    assert_eq!(par.report.rows, seq.report.rows);
    assert_eq!(par.report.convergence, seq.report.convergence);
}
