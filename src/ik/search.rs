//! The paper's iterative search (paper Section 2.2; module docs of
//! [`super`]): alternations of Process 1 and Process 2 on weighted
//! intermediate targets, Newton-corrected, with DLS steps where the
//! alternation has no step, and the restart seeds from the closed-form
//! branches.

use crate::kinematics::{ChainPoses, Jacobian, tool_jacobian_from};
use crate::math::{Mat3, Pose, Vec3, exp_so3, log_so3, rot_x, rot_z, wrap_angle};
use crate::model::{Arm, JointVec};

use super::IkOptions;
use super::chain::{Geometry, SinCos, arm_rotation, chain_poses};
use super::closed_form::{arm_branches, nearest_arm_branch, wrist_branches, wrist_offset};
use super::dls::dls_step;
use super::driver::{Run, Step, bring_within_limits, into_limits, iterate};

/// Writes into `q[offset..offset + 3]` the branch nearest the current values
/// (wrapped differences), each angle brought within the limits. Returns the
/// first offending joint and angle when no branch can be made legal.
pub(super) fn take_nearest(
    branches: &[[f64; 3]],
    q: &mut JointVec<6>,
    offset: usize,
    lower: &JointVec<6>,
    upper: &JointVec<6>,
) -> Result<(), (usize, f64)> {
    let mut best: Option<([f64; 3], f64)> = None;
    let mut offending = (offset, f64::NAN);
    'branches: for b in branches {
        let mut legal = [0.0; 3];
        let mut dist2 = 0.0;
        for k in 0..3 {
            let i = offset + k;
            let diff = wrap_angle(b[k] - q[i]);
            let near = q[i] + diff;
            let Some(v) = into_limits(near, lower[i], upper[i]) else {
                offending = (i, near);
                continue 'branches;
            };
            legal[k] = v;
            dist2 += diff * diff;
        }
        if best.is_none_or(|(_, d)| dist2 < d) {
            best = Some((legal, dist2));
        }
    }
    let (legal, _) = best.ok_or(offending)?;
    for k in 0..3 {
        q[offset + k] = legal[k];
    }
    Ok(())
}

/// Restart seeds: every combination of a Process 1 branch for the target
/// position (the seed's wrist frozen, clamped if out of reach) with a
/// Process 2 branch for the target orientation, the seed's joints otherwise.
pub(super) fn branch_seeds(
    model: &Arm,
    g: &Geometry,
    target: &Pose,
    seed: &JointVec<6>,
) -> ([JointVec<6>; 8], usize) {
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut seeds = [*seed; 8];
    let mut len = 0;
    let w = wrist_offset(&chain_poses(g, seed));
    let (arm, _) = arm_branches(g, &w, &target.translation, true);
    for a in arm.as_slice() {
        let r_w3 = rot_z(a[0]) * rot_x(a[1] + a[2]);
        let m = r_w3.transpose() * target.rotation * g.tool.rotation.transpose();
        for b in wrist_branches(&m, seed[3]) {
            let q = JointVec::<6>::new(a[0], a[1], a[2], b[0], b[1], b[2]);
            seeds[len] = bring_within_limits(&q, &lower, &upper);
            len += 1;
        }
    }
    (seeds, len)
}

/// One round of the paper's alternation from `q` (its chain poses given):
/// Process 1 then Process 2 on the weighted intermediate targets, nearest
/// branches. Returns the new joints and whether Process 1 clamped, or the
/// first joint (and angle) no branch could bring within its limits. The
/// nearest Process 1 branch comes from [`nearest_arm_branch`] where that
/// decides, from all branches otherwise; `sc` is `(sin, cos)` of `q`.
/// `target` comes with its body-6 orientation `R_WT R_6T^T`.
fn alternation(
    g: &Geometry,
    poses: &ChainPoses<6>,
    sc: &[SinCos; 6],
    (target, r_w6_ref): (&Pose, &Mat3),
    w_p: f64,
    q: &JointVec<6>,
    limits: (&JointVec<6>, &JointVec<6>),
) -> Result<(JointVec<6>, bool), (usize, f64)> {
    let (lower, upper) = limits;
    let mut q = *q;
    // Process 1: position, q4..q6 frozen.
    let p_k = poses.tool.translation;
    let p_next = p_k + (target.translation - p_k) * w_p;
    let w = wrist_offset(poses);
    let (r_w3, clamped) = match nearest_arm_branch(g, &w, &p_next, &q, sc, limits) {
        Some((angles, clamped, shoulder, pitch)) => {
            q.fixed_rows_mut::<3>(0).copy_from_slice(&angles);
            (arm_rotation(shoulder, pitch), clamped)
        }
        None => {
            let (arm, clamped) = arm_branches(g, &w, &p_next, true);
            take_nearest(arm.as_slice(), &mut q, 0, lower, upper)?;
            (
                arm_rotation(q[0].sin_cos(), (q[1] + q[2]).sin_cos()),
                clamped,
            )
        }
    };

    // Process 2: orientation, q1..q3 frozen, on the body-6 orientation
    // R_W6 = R_WT R_6T^T wanted.
    let r_w6 = if w_p == 1.0 {
        *r_w6_ref
    } else {
        // R_3T is unchanged by Process 1.
        let r_3t = poses.bodies[2].rotation.transpose() * poses.tool.rotation;
        let r_k = r_w3 * r_3t;
        let r_next = r_k * exp_so3(&(log_so3(&(r_k.transpose() * target.rotation)) * w_p));
        r_next * g.tool.rotation.transpose()
    };
    let m = r_w3.transpose() * r_w6;
    take_nearest(&wrist_branches(&m, q[3]), &mut q, 3, lower, upper)?;
    Ok((q, clamped))
}

/// The Newton correction of the alternation's wrist update (module docs):
/// `dq_w = S^-1 O_y f` with `S = O_y - O_x P_x^-1 P_y`, the blocks of the tool
/// Jacobian `J = [P_x P_y; O_x O_y]` (rows position / orientation, columns
/// q1..q3 / q4..q6). Also returns `H = P_x^-1 P_y`, with which Process 1's
/// arm follows the corrected wrist to first order: `dq_a = -H dq_w`.
/// `None` where `P_x` or `S` is singular.
fn newton_wrist_step(j: &Jacobian<6>, f: &Vec3) -> Option<(Vec3, Mat3)> {
    let p_x: Mat3 = j.fixed_view::<3, 3>(0, 0).into_owned();
    let p_y: Mat3 = j.fixed_view::<3, 3>(0, 3).into_owned();
    let o_x: Mat3 = j.fixed_view::<3, 3>(3, 0).into_owned();
    let o_y: Mat3 = j.fixed_view::<3, 3>(3, 3).into_owned();
    let h = p_x.try_inverse()? * p_y;
    let schur = o_y - o_x * h;
    let step = schur.try_inverse()? * (o_y * f);
    step.iter().all(|v| v.is_finite()).then_some((step, h))
}

/// The paper's alternating search (module docs): one alternation per
/// iteration, its wrist update Newton-corrected when `search_newton`; where
/// Process 1 has no exact branch or the correction is singular or longer
/// than `max_step_rad`, the iteration takes a DLS step instead.
pub(super) fn run_search(
    model: &Arm,
    g: &Geometry,
    target: &Pose,
    seed: &JointVec<6>,
    o: &IkOptions,
) -> Run {
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut clamped = false;
    let r_w6_ref = target.rotation * g.tool.rotation.transpose();
    let mut run = iterate(model, g, target, seed, o, |poses, sc, q| {
        let dls =
            |q: &JointVec<6>| dls_step(poses, target, o).map_or(Step::Stuck, |dq| Step::To(q + dq));
        let limits = (&lower, &upper);
        let mut next = match alternation(
            g,
            poses,
            sc,
            (target, &r_w6_ref),
            o.search_weight,
            q,
            limits,
        ) {
            Ok((next, was_clamped)) => {
                clamped = was_clamped;
                if clamped && o.search_dls_steps {
                    return dls(q);
                }
                next
            }
            Err(violation) => return Step::Limit(violation),
        };
        if o.search_newton {
            let f = Vec3::from_fn(|i, _| wrap_angle(next[3 + i] - q[3 + i]));
            match newton_wrist_step(&tool_jacobian_from(poses), &f) {
                Some((step, h)) if step.norm() <= o.max_step_rad => {
                    // Process 1 solved for the old wrist: the arm follows
                    // the wrist's change to first order.
                    let arm_follow = -(h * step);
                    for i in 0..3 {
                        next[3 + i] = q[3 + i] + step[i];
                        next[i] += arm_follow[i];
                    }
                }
                _ if o.search_dls_steps => return dls(q),
                _ => {}
            }
        }
        Step::To(next)
    });
    run.clamped = clamped;
    run
}
