//! Process 1 (q1..q3 for a position, q4..q6 frozen) and Process 2 (q4..q6 for
//! an orientation, q1..q3 frozen) on their own: every branch they return is
//! checked by forward kinematics, the branch the pose came from is among
//! them, and the branches are distinct.

use std::f64::consts::{FRAC_PI_2, PI};

use dynimp::ik::{process1, process2};
use dynimp::kinematics::tool_pose;
use dynimp::math::{SplitMix64, Vec3, log_so3, wrap_angle};
use dynimp::model::JointVec;

use crate::support::arm;

/// FK of a branch against its target (m for Process 1, rad for Process 2).
const BRANCH_TOL: f64 = 1e-12;
/// Two branches closer than this in every joint (rad) count as the same.
const SAME_BRANCH_RAD: f64 = 1e-9;
/// Random poses per test.
const SAMPLES: usize = 2000;

fn random_q(rng: &mut SplitMix64) -> JointVec<6> {
    JointVec::from_fn(|_, _| rng.range(-PI, PI))
}

fn same(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| wrap_angle(x - y).abs() < SAME_BRANCH_RAD)
}

fn with(q: &JointVec<6>, offset: usize, angles: &[f64; 3]) -> JointVec<6> {
    let mut out = *q;
    out.fixed_rows_mut::<3>(offset)
        .copy_from_slice(angles.as_slice());
    out
}

#[test]
fn process1_branches_all_reach_the_position_and_include_the_original() {
    let model = arm();
    let mut rng = SplitMix64::new(21);
    let mut four = 0;
    for _ in 0..SAMPLES {
        let q = random_q(&mut rng);
        let p = tool_pose(&model, &q).translation;
        let branches = process1(&model, &p, &q).unwrap();
        let b = branches.as_slice();
        assert!(!b.is_empty() && b.len() <= 4);
        for (i, s) in b.iter().enumerate() {
            let err = (tool_pose(&model, &with(&q, 0, s)).translation - p).norm();
            assert!(err < BRANCH_TOL, "branch {s:?}: position error {err:e} m");
            for t in &b[..i] {
                assert!(!same(s, t), "duplicate branches {s:?}, {t:?}");
            }
        }
        assert!(
            b.iter().any(|s| same(s, &q.as_slice()[..3])),
            "original q1..q3 {:?} not among {b:?}",
            &q.as_slice()[..3]
        );
        four += usize::from(b.len() == 4);
    }
    // Fewer than 4 only on the measure-zero boundaries (tangent shoulder,
    // straight elbow): every random sample has all four.
    assert_eq!(four, SAMPLES);
}

#[test]
fn process1_finds_the_four_shoulder_and_elbow_combinations_of_a_hand_built_pose() {
    // Wrist straight (q4..q6 = 0): w = (0, 0, L3 + .. + L6) = (0, 0, 0.529) m in
    // frame 3, no x offset, so q1 = phi +- pi/2 and the planar two-link arm
    // (0.2 m, 0.529 m) reaches the target in the rotated plane elbow up / down.
    let model = arm();
    let q = JointVec::<6>::new(0.4, -0.7, 1.1, 0.0, 0.0, 0.0);
    let p = tool_pose(&model, &q).translation;
    let b = process1(&model, &p, &q).unwrap();
    assert_eq!(b.as_slice().len(), 4);
    let phi = p.y.atan2(p.x);
    for s in b.as_slice() {
        let d = wrap_angle(s[0] - phi).abs();
        assert!((d - FRAC_PI_2).abs() < SAME_BRANCH_RAD, "q1 = {}", s[0]);
    }
    // Elbow pairs: the same q1 with q3 of both signs about the straight line.
    let q3: Vec<f64> = b.as_slice().iter().map(|s| s[2]).collect();
    assert!(q3.iter().any(|&a| (a - 1.1).abs() < SAME_BRANCH_RAD));
    assert!(q3.iter().any(|&a| (a + 1.1).abs() < SAME_BRANCH_RAD));
}

#[test]
fn process1_returns_no_branch_beyond_reach() {
    let model = arm();
    let b = process1(&model, &Vec3::new(2.0, 0.0, 0.5), &JointVec::zeros()).unwrap();
    assert!(b.as_slice().is_empty());
}

#[test]
fn process2_branches_both_reach_the_orientation_and_are_related_as_in_table2() {
    let model = arm();
    let mut rng = SplitMix64::new(22);
    for k in 0..SAMPLES {
        let mut q = random_q(&mut rng);
        if k % 10 == 0 {
            // Near and at the wrist singularity (joints 4 and 6 aligned).
            q[4] =
                FRAC_PI_2.copysign(rng.range(-1.0, 1.0)) + rng.range(-1e-4, 1e-4) * (k % 20) as f64;
        }
        let r = tool_pose(&model, &q).rotation;
        let [a, b] = process2(&model, &r, &q).unwrap();
        for s in [&a, &b] {
            let got = tool_pose(&model, &with(&q, 3, s)).rotation;
            let err = log_so3(&(got.transpose() * r)).norm();
            assert!(
                err < BRANCH_TOL,
                "branch {s:?}: orientation error {err:e} rad"
            );
        }
        // Table 2: (a, b, c) and (a + pi, pi - b, c + pi).
        assert!(same(&b, &[a[0] + PI, PI - a[1], a[2] + PI]));
        if q[4].cos().abs() > 1e-6 {
            assert!(
                same(&a, &q.as_slice()[3..]) || same(&b, &q.as_slice()[3..]),
                "original q4..q6 {:?} not among {a:?}, {b:?}",
                &q.as_slice()[3..]
            );
        }
    }
}
