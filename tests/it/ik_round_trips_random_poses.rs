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
//! The success rates of both methods are asserted (each bound's reason at
//! its constant); the statistics (rates, iteration counts) print with
//! `cargo test --release --test it ik_round_trips_random_poses -- --nocapture`.

use dynimp::ik::{IkMethod, IkOptions, IkSolution, solve};
use dynimp::kinematics::{manipulability, tool_jacobian, tool_pose};
use dynimp::math::{Pose, SplitMix64, log_so3};
use dynimp::model::{Arm, JointVec};

use crate::support::arm;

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
/// Required warm success rate of DLS: every sample. Damped least squares is
/// a damped Gauss-Newton iteration, which converges locally wherever the
/// Jacobian is regular at the solution (the excluded samples are the
/// near-singular ones); a start 0.05 rad per joint away is taken to lie in
/// that basin. The basin's radius is not derived here, so the rate rests
/// on that (loosely justified) assumption, the same as SEARCH_WARM_RATE's.
const DLS_WARM_RATE: f64 = 1.0;
/// Required cold success rate of DLS (from the zero pose). A local method
/// has no first-principles success rate from a far seed; this is a
/// requirement, not a derivation: DLS is the fallback of the paper's
/// method (`fallback_to_dls`), so it must reach what that method must reach
/// cold, SEARCH_COLD_RATE.
const DLS_COLD_RATE: f64 = SEARCH_COLD_RATE;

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
    let dls_warm = warm[1].report("dls warm", kept);
    let dls_cold = cold[1].report("dls cold", kept);
    assert!(dls_warm >= DLS_WARM_RATE, "dls warm success {dls_warm}");
    assert!(dls_cold >= DLS_COLD_RATE, "dls cold success {dls_cold}");
    assert!(
        search_warm >= SEARCH_WARM_RATE,
        "search warm success {search_warm}"
    );
    assert!(
        search_cold >= SEARCH_COLD_RATE,
        "search cold success {search_cold}"
    );
}

/// Spectral radius of the plain alternation's linearisation at the true
/// joints `q`: `G = O_y^-1 O_x P_x^-1 P_y`, with `J = [P_x P_y; O_x O_y]`
/// the tool Jacobian (rows position / orientation, columns q1..q3 /
/// q4..q6). Derived here, not taken from the solver: a wrist error `dy`
/// makes Process 1 move the arm by `dx = -P_x^-1 P_y dy` (position held),
/// then Process 2 moves the wrist to `dy' = -O_y^-1 O_x dx` (orientation
/// held), so one W_p = 1 alternation maps `dy` to `G dy`. `None` where a
/// block is singular.
fn alternation_spectral_radius(model: &Arm, q: &JointVec<6>) -> Option<f64> {
    let j = tool_jacobian(model, q);
    let p_x = j.fixed_view::<3, 3>(0, 0).into_owned();
    let p_y = j.fixed_view::<3, 3>(0, 3).into_owned();
    let o_x = j.fixed_view::<3, 3>(3, 0).into_owned();
    let o_y = j.fixed_view::<3, 3>(3, 3).into_owned();
    let g = o_y.try_inverse()? * o_x * p_x.try_inverse()? * p_y;
    g.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .reduce(f64::max)
}

/// A fixed-point iteration contracts near its fixed point when the spectral
/// radius of its linearisation is below 1 (Ostrowski's theorem); samples
/// with a radius below this (well inside 1, so that the 0.05 rad warm start
/// lies in the linear regime) must converge.
const CONTRACTING_RADIUS: f64 = 0.5;
/// Above 1 the true joints are a repelling fixed point: a warm start near
/// them is pushed away, so the alternation does not return them. Samples
/// with a radius above this (well outside 1) must not come back to within
/// SAME_JOINTS_RAD of the true joints.
const REPELLING_RADIUS: f64 = 2.0;
/// Two joint vectors closer than this (rad, per joint) are the same solution.
const SAME_JOINTS_RAD: f64 = 1e-6;

#[test]
fn the_papers_plain_alternation_converges_exactly_where_it_contracts() {
    // The literal alternation of paper Section 2.2 (docs/paper-readings.md,
    // 'Inverse kinematics'; no Newton correction, no DLS steps, no restarts,
    // no fallback). The docs explain its failures by the spectral radius of
    // G: where it is well below 1 the warm-started alternation must
    // converge, where it is well above 1 it must not return the true joints.
    // Any solution it returns must be exact (`Tally::record`). W_p = 0.5 is
    // printed alongside for the record (its map is not G).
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
        let (mut contracting, mut contracting_ok) = (0usize, 0usize);
        let (mut repelling, mut repelling_back) = (0usize, 0usize);
        for _ in 0..samples {
            let q = JointVec::<6>::from_fn(|i, _| rng.range(lower[i], upper[i]));
            let seed = q.map(|v| v + rng.range(-WARM_OFFSET_RAD, WARM_OFFSET_RAD));
            let seed = JointVec::<6>::from_fn(|i, _| seed[i].clamp(lower[i], upper[i]));
            let target = tool_pose(&model, &q);
            let result = solve(&model, &target, &seed, IkMethod::Search, &options)
                .map_err(|e| e.to_string());
            let back = result
                .as_ref()
                .is_ok_and(|s| (s.q - q).amax() < SAME_JOINTS_RAD);
            let converged = result.is_ok();
            warm.record(&model, &target, result, IkMethod::Search);
            let Some(rho) = alternation_spectral_radius(&model, &q) else {
                continue;
            };
            if rho < CONTRACTING_RADIUS {
                contracting += 1;
                contracting_ok += usize::from(converged);
            } else if rho > REPELLING_RADIUS {
                repelling += 1;
                repelling_back += usize::from(back);
            }
        }
        warm.report(&format!("plain alternation W_p = {weight}, warm"), samples);
        println!(
            "  radius < {CONTRACTING_RADIUS}: {contracting_ok}/{contracting} converge; radius > {REPELLING_RADIUS}: {repelling_back}/{repelling} return the true joints"
        );
        if weight == 1.0 {
            assert!(contracting > 0 && repelling > 0, "both regimes sampled");
            assert_eq!(
                contracting_ok, contracting,
                "the alternation failed where it contracts"
            );
            assert_eq!(
                repelling_back, 0,
                "the alternation returned a repelling fixed point"
            );
        }
    }
}
