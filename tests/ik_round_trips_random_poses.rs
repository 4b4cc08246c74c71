//! Round trips random joints -> FK -> IK -> FK on 1000 random poses within the
//! joint limits, for both methods, warm-started within 0.05 rad of the true
//! joints and cold from the zero pose. Every returned solution is checked
//! independently (FK of the result against the target, joints within limits);
//! a cold start may land on another branch, which counts as a success.
//!
//! Exclusion criterion, stated once: a sample whose Yoshikawa manipulability
//! at the true joints is below `SINGULAR_MANIPULABILITY` (m^3/rad^3) is too
//! close to a singularity for a 1e-9 round trip to be meaningful and is
//! excluded; the count is printed (run with `--nocapture`).
//!
//! The statistics (success rates, iteration counts) print with
//! `cargo test --release --test ik_round_trips_random_poses -- --nocapture`.

use dynimp::ik::{IkMethod, IkOptions, IkSolution, solve};
use dynimp::kinematics::{manipulability, tool_jacobian, tool_pose};
use dynimp::math::{Pose, SplitMix64, log_so3};
use dynimp::model::{Arm, JointVec};

/// Random poses.
const SAMPLES: usize = 1000;
/// Round-trip position tolerance (m).
const POSITION_TOL_M: f64 = 1e-9;
/// Round-trip orientation tolerance (rad).
const ORIENTATION_TOL_RAD: f64 = 1e-9;
/// Warm seeds lie within this of the true joints, per joint (rad).
const WARM_OFFSET_RAD: f64 = 0.05;
/// Samples below this manipulability (m^3/rad^3; the arm's median is about
/// 3e-3) are excluded as near-singular.
const SINGULAR_MANIPULABILITY: f64 = 1e-6;
/// Required success rates of the paper's method.
const SEARCH_WARM_RATE: f64 = 1.0;
const SEARCH_COLD_RATE: f64 = 0.99;

fn arm() -> Arm {
    Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap()
}

#[derive(Default)]
struct Tally {
    success: usize,
    iterations: Vec<usize>,
    fallbacks: usize,
}

impl Tally {
    fn record(
        &mut self,
        model: &Arm,
        target: &Pose,
        result: Result<IkSolution, String>,
        method: IkMethod,
    ) {
        let Ok(s) = result else { return };
        // Independent check of the returned solution.
        let x = tool_pose(model, &s.q);
        let e_p = (x.translation - target.translation).norm();
        let e_r = log_so3(&(x.rotation.transpose() * target.rotation)).norm();
        assert!(
            e_p < POSITION_TOL_M && e_r < ORIENTATION_TOL_RAD,
            "solution {:?} misses the target: {e_p:e} m, {e_r:e} rad",
            s.q.as_slice()
        );
        assert!(
            model.within_limits(&s.q),
            "solution {:?} outside limits",
            s.q.as_slice()
        );
        assert!(
            (s.position_error_m - e_p).abs() < POSITION_TOL_M
                && (s.orientation_error_rad - e_r).abs() < ORIENTATION_TOL_RAD,
            "reported residual differs from the recomputed one"
        );
        self.success += 1;
        self.iterations.push(s.iterations);
        self.fallbacks += usize::from(s.method != method);
    }

    fn report(&self, label: &str, n: usize) -> f64 {
        let rate = self.success as f64 / n as f64;
        let mean =
            self.iterations.iter().sum::<usize>() as f64 / self.iterations.len().max(1) as f64;
        let max = self.iterations.iter().max().copied().unwrap_or(0);
        println!(
            "{label}: {}/{n} = {:.1} %, iterations mean {mean:.1} max {max}, {} via DLS fallback",
            self.success,
            100.0 * rate,
            self.fallbacks
        );
        rate
    }
}

#[test]
fn random_poses_round_trip_warm_and_cold_for_both_methods() {
    let model = arm();
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut rng = SplitMix64::new(2026);
    let options = IkOptions::default();
    let methods = [IkMethod::Search, IkMethod::Dls];
    let mut warm: [Tally; 2] = Default::default();
    let mut cold: [Tally; 2] = Default::default();
    let mut excluded = 0;
    let mut kept = 0;
    for _ in 0..SAMPLES {
        let q = JointVec::<6>::from_fn(|i, _| rng.range(lower[i], upper[i]));
        let seed = JointVec::<6>::from_fn(|i, _| {
            (q[i] + rng.range(-WARM_OFFSET_RAD, WARM_OFFSET_RAD)).clamp(lower[i], upper[i])
        });
        if manipulability(&tool_jacobian(&model, &q)) < SINGULAR_MANIPULABILITY {
            excluded += 1;
            continue;
        }
        kept += 1;
        let target = tool_pose(&model, &q);
        for (k, &method) in methods.iter().enumerate() {
            let run = |from: &JointVec<6>| {
                solve(&model, &target, from, method, &options).map_err(|e| e.to_string())
            };
            warm[k].record(&model, &target, run(&seed), method);
            cold[k].record(&model, &target, run(&JointVec::zeros()), method);
        }
    }
    println!(
        "{SAMPLES} samples, {excluded} excluded (manipulability < {SINGULAR_MANIPULABILITY:e}), {kept} kept"
    );
    let search_warm = warm[0].report("search warm", kept);
    let search_cold = cold[0].report("search cold", kept);
    warm[1].report("dls warm", kept);
    cold[1].report("dls cold", kept);
    assert!(
        search_warm >= SEARCH_WARM_RATE,
        "search warm success {search_warm}"
    );
    assert!(
        search_cold >= SEARCH_COLD_RATE,
        "search cold success {search_cold}"
    );
}

#[test]
fn the_papers_plain_alternation_is_reported_alongside() {
    // The literal alternation of paper Section 2.2 (docs/paper-readings.md,
    // 'Inverse kinematics'; no Newton correction, no
    // DLS steps, no restarts, no fallback): printed for the record, and any
    // solution it returns must still be exact.
    let model = arm();
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut rng = SplitMix64::new(2027);
    let plain = IkOptions {
        search_newton: false,
        search_dls_steps: false,
        restarts: false,
        fallback_to_dls: false,
        ..IkOptions::default()
    };
    let samples = SAMPLES / 4;
    for weight in [1.0, 0.5] {
        let options = IkOptions {
            search_weight: weight,
            ..plain
        };
        let mut warm = Tally::default();
        for _ in 0..samples {
            let q = JointVec::<6>::from_fn(|i, _| rng.range(lower[i], upper[i]));
            let seed = q.map(|v| v + rng.range(-WARM_OFFSET_RAD, WARM_OFFSET_RAD));
            let seed = JointVec::<6>::from_fn(|i, _| seed[i].clamp(lower[i], upper[i]));
            let target = tool_pose(&model, &q);
            let result = solve(&model, &target, &seed, IkMethod::Search, &options)
                .map_err(|e| e.to_string());
            warm.record(&model, &target, result, IkMethod::Search);
        }
        warm.report(&format!("plain alternation W_p = {weight}, warm"), samples);
    }
}
