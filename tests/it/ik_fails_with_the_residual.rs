//! IK never returns a silent best effort: an unreachable pose, a model the
//! closed forms do not fit, and bad inputs each give their documented
//! `IkError`, and iteration failures carry the final residual.

use dynimp::ik::{IkError, IkMethod, IkOptions, solve};
use dynimp::kinematics::tool_pose;
use dynimp::math::{Mat3, Pose, Vec3};
use dynimp::model::{Arm, JointVec};

use crate::support::{self, arm};

/// The arm reaches at most L2 + .. + L6 = 0.729 m from the shoulder, so at
/// most 0.904 m from the base; a target 2 m away misses by at least this (m).
const MIN_MISS_M: f64 = 2.0 - 0.904;

fn urdf() -> String {
    std::fs::read_to_string(support::repo().join("assets/rpy6.urdf")).unwrap()
}

/// Agreement of reported distances with their hand values (m).
const LENGTH_TOL_M: f64 = 1e-12;

#[test]
fn a_pose_two_metres_away_is_unreachable_with_its_residual() {
    let model = arm();
    let target = Pose::new(Mat3::identity(), Vec3::new(2.0, 0.0, 0.5));
    for method in [IkMethod::Search, IkMethod::Dls] {
        let err = solve(
            &model,
            &target,
            &JointVec::zeros(),
            method,
            &IkOptions::default(),
        )
        .unwrap_err();
        let IkError::Unreachable {
            distance_m,
            reach_bound_m,
            residual,
        } = &err
        else {
            panic!("{method}: expected Unreachable, got {err}");
        };
        assert!((distance_m - 2.0f64.hypot(0.5)).abs() < LENGTH_TOL_M);
        assert!((reach_bound_m - 0.904).abs() < LENGTH_TOL_M);
        assert!(residual.position_error_m >= MIN_MISS_M, "{err}");
        assert!(residual.iterations > 0);
        assert_eq!(err.residual(), Some(residual));
        assert!(err.to_string().contains("unreachable"), "{err}");
    }
}

#[test]
fn an_iteration_budget_too_small_gives_not_converged_with_the_residual() {
    let model = arm();
    let target = tool_pose(&model, &JointVec::<6>::new(0.3, -0.5, 0.8, 0.2, -0.4, 0.6));
    let options = IkOptions {
        max_iterations: 1,
        restarts: false,
        fallback_to_dls: false,
        ..IkOptions::default()
    };
    for method in [IkMethod::Search, IkMethod::Dls] {
        let err = solve(&model, &target, &JointVec::zeros(), method, &options).unwrap_err();
        let IkError::NotConverged { residual } = &err else {
            panic!("{method}: expected NotConverged, got {err}");
        };
        assert_eq!(residual.iterations, 1);
        assert_eq!(residual.method, method);
        assert!(residual.position_error_m > options.position_tolerance_m);
    }
}

/// The arm with joint 1 limited to [-0.1, 0.1] rad, and a target at +90 deg
/// about the base, which needs q1 near +-pi/2 (either shoulder branch).
fn limited_arm_and_target() -> (Arm, Pose) {
    let text = urdf().replacen(
        r#"lower="-3.141592653589793" upper="3.141592653589793""#,
        r#"lower="-0.1" upper="0.1""#,
        1,
    );
    let model = Arm::from_urdf_str(&text).unwrap();
    assert_eq!(model.joints[0].upper, 0.1);
    let target = tool_pose(
        &arm(),
        &JointVec::<6>::new(std::f64::consts::FRAC_PI_2, -0.5, 0.8, 0.2, -0.4, 0.6),
    );
    (model, target)
}

#[test]
fn a_target_needing_a_joint_beyond_its_limits_is_refused() {
    // Either error is honest here: the local methods end in a local minimum
    // of the residual (NotConverged) or held on the limit (OutsideJointLimits).
    let (model, target) = limited_arm_and_target();
    for method in [IkMethod::Search, IkMethod::Dls] {
        let err = solve(
            &model,
            &target,
            &JointVec::zeros(),
            method,
            &IkOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                IkError::NotConverged { .. } | IkError::OutsideJointLimits { .. }
            ),
            "{method}: {err}"
        );
        let residual = err
            .residual()
            .expect("an iteration failure carries its residual");
        assert!(residual.position_error_m > 1e-3, "{err}");
    }
}

#[test]
fn the_plain_alternation_names_the_joint_no_branch_can_bring_within_limits() {
    // Process 1's q1 branches are all near +-pi/2, outside [-0.1, 0.1].
    let (model, target) = limited_arm_and_target();
    let plain = IkOptions {
        search_newton: false,
        search_dls_steps: false,
        restarts: false,
        fallback_to_dls: false,
        ..IkOptions::default()
    };
    let err = solve(
        &model,
        &target,
        &JointVec::zeros(),
        IkMethod::Search,
        &plain,
    )
    .unwrap_err();
    let IkError::OutsideJointLimits {
        joint,
        angle_rad,
        upper_rad,
        residual,
        ..
    } = &err
    else {
        panic!("expected OutsideJointLimits, got {err}");
    };
    assert_eq!(*joint, 0, "{err}");
    assert!(angle_rad.abs() > *upper_rad, "{err}");
    assert_eq!(residual.iterations, 1);
    assert!(err.to_string().contains("joint 0"), "{err}");
}

#[test]
fn a_model_without_the_assumed_axes_is_rejected() {
    // Joint 5 about y instead of x.
    let text = urdf().replacen(
        r#"<axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20""#,
        r#"<axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20""#,
        1,
    );
    let model = Arm::from_urdf_str(&text).unwrap();
    let target = Pose::new(Mat3::identity(), Vec3::new(0.1, 0.37, 0.6));
    let err = solve(
        &model,
        &target,
        &JointVec::zeros(),
        IkMethod::Search,
        &IkOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, IkError::UnsupportedModel(_)), "{err}");
    assert!(err.to_string().contains("joint5"), "{err}");
}

#[test]
fn bad_inputs_are_named() {
    let model = arm();
    let good = Pose::new(Mat3::identity(), Vec3::new(0.1, 0.37, 0.6));
    let options = IkOptions::default();
    let name_of = |target: &Pose, seed: &JointVec<6>, options: &IkOptions| match solve(
        &model,
        target,
        seed,
        IkMethod::Search,
        options,
    )
    .unwrap_err()
    {
        IkError::InvalidInput { name, .. } => name,
        other => panic!("expected InvalidInput, got {other}"),
    };
    let nan_target = Pose::new(Mat3::identity(), Vec3::new(f64::NAN, 0.37, 0.6));
    assert_eq!(
        name_of(&nan_target, &JointVec::zeros(), &options),
        "target translation"
    );
    let skewed = Pose::new(Mat3::identity() * 2.0, good.translation);
    assert!(name_of(&skewed, &JointVec::zeros(), &options).starts_with("target rotation"));
    let nan_seed = JointVec::<6>::new(0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0);
    assert_eq!(name_of(&good, &nan_seed, &options), "seed");
    let bad_weight = IkOptions {
        search_weight: 1.5,
        ..options
    };
    assert_eq!(
        name_of(&good, &JointVec::zeros(), &bad_weight),
        "search_weight"
    );
}

#[test]
fn method_names_parse_and_print() {
    for (name, method) in [("search", IkMethod::Search), ("dls", IkMethod::Dls)] {
        assert_eq!(name.parse::<IkMethod>().unwrap(), method);
        assert_eq!(method.to_string(), name);
    }
    assert!("newton".parse::<IkMethod>().is_err());
}
