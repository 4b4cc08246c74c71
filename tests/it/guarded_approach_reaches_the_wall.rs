//! Starting with a gap, the force-controlled axis approaches the wall under
//! damping and then holds the 10 N reference; with no force reference and
//! no contact the free axis does not run away.

use dynimp::control::impedance::{ImpedanceParams, ScheduleParams};
use dynimp::metrics::Channel;
use dynimp::scenario::{Scenario, ScenarioFile};
use dynimp::sim::{RunOptions, RunSummary, run};

use crate::support;

/// Force agreement in the late window (% of 10 N).
const LATE_FORCE_TOL_PCT: f64 = 1.0;
/// Largest drift of the tool along the free force axis in free space (m).
const FREE_DRIFT_TOL_M: f64 = 0.01;

/// The default scenario with the proposed dynamic impedance. (Table 5's
/// fixed impedance, with damping ratio 0.0016, does not settle after such an
/// approach: its late Fy error stays near 8 N.)
fn dynamic() -> ScenarioFile {
    ScenarioFile {
        impedance: ImpedanceParams::Dynamic(ScheduleParams {
            design_gain: 4e5,
            zeta: 0.7,
            omega_n: 60.0,
            s_floor: 0.01,
            s_source: dynimp::control::impedance::ScheduleSource::Acceleration,
            s_map: dynimp::control::impedance::ScheduleMap::Literal,
        }),
        ..ScenarioFile::default()
    }
}

fn run_file(file: ScenarioFile) -> RunSummary {
    let path = support::repo().join("approach.toml");
    let scenario = Scenario::from_file(file, "approach".into(), &path).unwrap();
    run(&scenario, &RunOptions::default()).unwrap().summary
}

#[test]
fn a_two_centimetre_gap_is_closed_and_the_force_held() {
    let mut file = dynamic();
    file.wall.get_or_insert_with(Default::default).offset_m = 0.02;
    let s = run_file(file);
    let first = s.first_contact_s.expect("the pad reaches the wall");
    assert!(first > 0.0);
    let fy = s.metrics.get(Channel::Fy).unwrap();
    assert!(
        fy.max_abs_error_late_pct.unwrap() < LATE_FORCE_TOL_PCT,
        "{:?}",
        fy.max_abs_error_late_pct
    );
    assert_eq!(s.contact_loss_fraction, Some(0.0));
}

#[test]
fn no_force_reference_in_free_space_stays_put() {
    let mut file = dynamic();
    file.wall.get_or_insert_with(Default::default).offset_m = 0.02;
    file.task.force_n = [0.0; 3];
    let s = run_file(file);
    assert_eq!(s.first_contact_s, None);
    assert_eq!(s.contact_loss_fraction, None);
    assert!(s.metrics.get(Channel::Y).unwrap().max_abs_error < FREE_DRIFT_TOL_M);
}
