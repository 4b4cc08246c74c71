//! The crosscheck (checks a-g) as tests: Rapier's arm and
//! contact against the analytic dynamics and the hand formulas. The same
//! rows the `dynimp crosscheck` table prints.

use dynimp::crosscheck::{self, CheckRow, CrosscheckParams};

use crate::support::arm as model;

fn assert_rows(rows: Result<Vec<CheckRow>, crosscheck::CrosscheckError>) {
    let rows = rows.unwrap();
    assert!(!rows.is_empty());
    print!("{}", crosscheck::format_table(&rows));
    for r in &rows {
        assert!(
            r.pass,
            "{}: measured {} expected {} +- {}",
            r.check, r.measured, r.expected, r.tolerance
        );
    }
}

#[test]
fn a_one_step_accelerations() {
    assert_rows(crosscheck::accelerations(
        &model(),
        &CrosscheckParams::default(),
    ));
}

#[test]
fn b_trajectory_converges_first_order() {
    assert_rows(crosscheck::trajectory(
        &model(),
        &CrosscheckParams::default(),
    ));
}

#[test]
fn c_energy_drift_is_first_order() {
    assert_rows(crosscheck::energy(&model(), &CrosscheckParams::default()));
}

#[test]
fn d_static_press_reads_10_n() {
    assert_rows(crosscheck::static_contact(
        &model(),
        &CrosscheckParams::default(),
    ));
}

#[test]
fn e_static_press_on_a_30_degree_wall_reads_10_n() {
    assert_rows(crosscheck::tilted_wall_contact(
        &model(),
        &CrosscheckParams::default(),
    ));
}

#[test]
fn f_sliding_friction_is_mu_n() {
    assert_rows(crosscheck::sliding_friction(
        &model(),
        &CrosscheckParams::default(),
    ));
}

#[test]
fn g_tilted_pad_moment_is_the_point_sum() {
    assert_rows(crosscheck::tilted_pad_moment(
        &model(),
        &CrosscheckParams::default(),
    ));
}
