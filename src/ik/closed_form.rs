//! The closed forms (module docs of [`super`]): Process 1, the arm joints
//! q1..q3 for a tool position with the wrist frozen (up to 4 branches, paper
//! Table 1), and Process 2, the wrist joints q4..q6 for a tool orientation
//! with the arm frozen (2 branches, paper Table 2).

use std::f64::consts::PI;

use crate::kinematics::ChainPoses;
use crate::math::{Mat3, Vec3, rot_x, rot_z, wrap_angle};
use crate::model::{Arm, JointVec};

use super::IkError;
use super::chain::{
    Geometry, PLANAR_ZERO_M, SinCos, chain_poses, diff_sin_cos, geometry, sum_sin_cos,
};
use super::driver::into_limits;

/// Below this value of `cos q5` (dimensionless) Process 2 treats the wrist as
/// singular (joints 4 and 6 aligned) and keeps q4.
const WRIST_SINGULAR_COS: f64 = 1e-12;

/// Up to `K` closed-form branches of three joint angles (rad), on the stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branches<const K: usize> {
    solutions: [[f64; 3]; K],
    len: usize,
}

impl<const K: usize> Branches<K> {
    fn new() -> Self {
        Self {
            solutions: [[0.0; 3]; K],
            len: 0,
        }
    }

    fn push(&mut self, s: [f64; 3]) {
        self.solutions[self.len] = s;
        self.len += 1;
    }

    /// The branches found, each `[q_a, q_b, q_c]` (rad).
    pub fn as_slice(&self) -> &[[f64; 3]] {
        &self.solutions[..self.len]
    }
}

/// `(sin, cos)` of `acos(x)` (`sin >= 0`), or `None` for `|x| > 1` unless
/// `clamp`, which takes the nearest of -1, 1 and sets `clamped`.
fn acos_sin_cos(x: f64, clamp: bool, clamped: &mut bool) -> Option<SinCos> {
    if x.abs() > 1.0 {
        if !clamp {
            return None;
        }
        *clamped = true;
    }
    let c = x.clamp(-1.0, 1.0);
    Some(((1.0 - c * c).sqrt(), c))
}

/// Process 1's problem for one target (module docs), before any branch is
/// chosen: the shoulder angles are `phi ± alpha`, the elbow angles
/// `beta ± gamma` with gamma per shoulder branch. Angles are kept as
/// `(sin, cos)` so that a branch costs no trigonometry until its angles are
/// wanted.
struct ArmProblem {
    /// `u = p_WT - d1` (m, world).
    u: Vec3,
    phi: SinCos,
    alpha: SinCos,
    /// Link `A = (d3.y, d3.z)` and the wrist offset `B = (w.y, w.z)` (m).
    a: (f64, f64),
    b: (f64, f64),
    /// `|A|^2`, `|B|^2` (m^2).
    la2: f64,
    lb2: f64,
    /// `angle(A) - angle(B)`.
    beta: SinCos,
    /// `(d2.y, d2.z)` (m).
    d2: (f64, f64),
}

impl ArmProblem {
    /// The problem for wrist offset `w` (m, frame B3) and tool point `p_wt`
    /// (m, world); `None` when the shoulder equation has no root (never
    /// with `clamp`) or the wrist offset has no length in the (y, z) plane.
    fn new(g: &Geometry, w: &Vec3, p_wt: &Vec3, clamp: bool, clamped: &mut bool) -> Option<Self> {
        let u = p_wt - g.d[0];
        let c = g.d[1].x + g.d[2].x + w.x;
        let r = (u.x * u.x + u.y * u.y).sqrt();
        // On the z axis with no offset (r = c = 0) every q1 works; phi = 0
        // then gives q1 = +-pi/2.
        let ratio = if r > PLANAR_ZERO_M {
            c / r
        } else if c.abs() < PLANAR_ZERO_M {
            0.0
        } else {
            c.signum() * f64::INFINITY
        };
        let phi = if r > 0.0 {
            (u.y / r, u.x / r)
        } else {
            (0.0, 1.0)
        };
        let alpha = acos_sin_cos(ratio, clamp, clamped)?;
        let a = (g.d[2].y, g.d[2].z);
        let b = (w.y, w.z);
        let la2 = a.0 * a.0 + a.1 * a.1;
        let lb2 = b.0 * b.0 + b.1 * b.1;
        if lb2.sqrt() < PLANAR_ZERO_M {
            return None;
        }
        let norm = (la2 * lb2).sqrt();
        let beta = (
            (a.1 * b.0 - a.0 * b.1) / norm,
            (a.0 * b.0 + a.1 * b.1) / norm,
        );
        Some(Self {
            u,
            phi,
            alpha,
            a,
            b,
            la2,
            lb2,
            beta,
            d2: (g.d[1].y, g.d[1].z),
        })
    }

    /// The shoulder branches `q1 = phi + alpha, phi - alpha` as `(sin, cos)`;
    /// one when the root is double.
    fn shoulders(&self) -> ([SinCos; 2], usize) {
        let plus = sum_sin_cos(self.phi, self.alpha);
        let minus = diff_sin_cos(self.phi, self.alpha);
        ([plus, minus], if self.alpha.0 == 0.0 { 1 } else { 2 })
    }

    /// The target `T` (m) of the planar two-link problem in frame B1 for
    /// shoulder `q1`, and `cos` of the elbow's law-of-cosines angle gamma
    /// (unclamped).
    fn planar_target(&self, (s1, c1): SinCos) -> ((f64, f64), f64) {
        let ty = -s1 * self.u.x + c1 * self.u.y - self.d2.0;
        let tz = self.u.z - self.d2.1;
        let cos_gamma =
            (ty * ty + tz * tz - self.la2 - self.lb2) / (2.0 * (self.la2 * self.lb2).sqrt());
        ((ty, tz), cos_gamma)
    }

    /// The elbow branches `q3 = beta + gamma, beta - gamma` as `(sin, cos)`;
    /// one when the root is double.
    fn elbows(&self, gamma: SinCos) -> ([SinCos; 2], usize) {
        let plus = sum_sin_cos(self.beta, gamma);
        let minus = diff_sin_cos(self.beta, gamma);
        ([plus, minus], if gamma.0 == 0.0 { 1 } else { 2 })
    }

    /// `(y, x)` of q2, the angle turning `E = A + Rot(q3) B` onto `T`.
    fn shoulder_pitch(&self, (s3, c3): SinCos, (ty, tz): (f64, f64)) -> (f64, f64) {
        let ey = self.a.0 + c3 * self.b.0 - s3 * self.b.1;
        let ez = self.a.1 + s3 * self.b.0 + c3 * self.b.1;
        (ey * tz - ez * ty, ey * ty + ez * tz)
    }
}

/// Process 1 core: the (q1, q2, q3) branches (rad, in (-pi, pi]) placing the tool at `p_wt` (m,
/// world) for the wrist offset `w` (m, frame B3). With `clamp`, an out-of-reach
/// target gives the nearest configuration instead of no branch, and the
/// returned flag says whether clamping happened.
pub(super) fn arm_branches(
    g: &Geometry,
    w: &Vec3,
    p_wt: &Vec3,
    clamp: bool,
) -> (Branches<4>, bool) {
    let mut out = Branches::new();
    let mut clamped = false;
    let Some(problem) = ArmProblem::new(g, w, p_wt, clamp, &mut clamped) else {
        return (out, clamped);
    };
    let (shoulders, n_shoulders) = problem.shoulders();
    for &shoulder in &shoulders[..n_shoulders] {
        let (t, cos_gamma) = problem.planar_target(shoulder);
        let Some(gamma) = acos_sin_cos(cos_gamma, clamp, &mut clamped) else {
            continue;
        };
        let q1 = shoulder.0.atan2(shoulder.1);
        let (elbows, n_elbows) = problem.elbows(gamma);
        for &elbow in &elbows[..n_elbows] {
            let (y, x) = problem.shoulder_pitch(elbow, t);
            out.push([q1, y.atan2(x), elbow.0.atan2(elbow.1)].map(wrap_angle));
        }
    }
    (out, clamped)
}

/// Process 1's branch nearest `q` in the search (the one [`take_nearest`]
/// would take from [`arm_branches`] with `clamp`), computing the angles of
/// that branch only: the shoulder and elbow candidates are ranked by the
/// cosine of their difference from the current angles (`sc`, their
/// `(sin, cos)`), and the choice is kept only where it is provably the
/// nearest: every other branch differs in one angle by more than the chosen
/// branch's distance `sqrt(D)` (tested as `cos < 1 - D / 2`, which implies
/// it). Returns the legal angles (rad), whether Process 1 clamped and the
/// `(sin, cos)` of q1 and of q2 + q3; `None` where the full path must
/// decide (a close second branch, a degenerate problem, or limits).
pub(super) fn nearest_arm_branch(
    g: &Geometry,
    w: &Vec3,
    p_wt: &Vec3,
    q: &JointVec<6>,
    sc: &[SinCos; 6],
    limits: (&JointVec<6>, &JointVec<6>),
) -> Option<([f64; 3], bool, SinCos, SinCos)> {
    let mut clamped = false;
    let problem = ArmProblem::new(g, w, p_wt, true, &mut clamped)?;
    let cos_from = |x: SinCos, now: SinCos| diff_sin_cos(x, now).1;
    let (shoulders, n_shoulders) = problem.shoulders();
    let mut planar = [((0.0, 0.0), 0.0); 2];
    for k in 0..n_shoulders {
        planar[k] = problem.planar_target(shoulders[k]);
        clamped |= planar[k].1.abs() > 1.0;
    }
    // The nearer shoulder, then the nearer elbow for it (the first on ties).
    let k = usize::from(
        n_shoulders == 2 && cos_from(shoulders[1], sc[0]) > cos_from(shoulders[0], sc[0]),
    );
    let (shoulder, (t, cos_gamma)) = (shoulders[k], planar[k]);
    let gamma = acos_sin_cos(cos_gamma, true, &mut clamped)?;
    let (elbows, n_elbows) = problem.elbows(gamma);
    let m = usize::from(n_elbows == 2 && cos_from(elbows[1], sc[2]) > cos_from(elbows[0], sc[2]));
    let elbow = elbows[m];
    let (y, x) = problem.shoulder_pitch(elbow, t);
    let h = (y * y + x * x).sqrt();
    if h == 0.0 {
        return None;
    }
    let angles = [
        shoulder.0.atan2(shoulder.1),
        y.atan2(x),
        elbow.0.atan2(elbow.1),
    ];
    let (lower, upper) = limits;
    let mut legal = [0.0; 3];
    let mut dist2 = 0.0;
    for i in 0..3 {
        let diff = wrap_angle(angles[i] - q[i]);
        legal[i] = into_limits(q[i] + diff, lower[i], upper[i])?;
        dist2 += diff * diff;
    }
    // Every other branch is farther: its shoulder or its elbow angle alone.
    let bound = 1.0 - 0.5 * dist2;
    let other_shoulder_far = n_shoulders == 1 || cos_from(shoulders[1 - k], sc[0]) < bound;
    let other_elbow_far = n_elbows == 1 || cos_from(elbows[1 - m], sc[2]) < bound;
    if !(other_shoulder_far && other_elbow_far) {
        return None;
    }
    let pitch = (y / h, x / h);
    Some((legal, clamped, shoulder, sum_sin_cos(pitch, elbow)))
}

/// Process 2 core: the two (q4, q5, q6) branches of `Rz(q4) Rx(q5) Ry(q6) = m`.
/// At the wrist singularity q4 keeps `q4_now` (rad).
pub(super) fn wrist_branches(m: &Mat3, q4_now: f64) -> [[f64; 3]; 2] {
    let cos_b = (m[(0, 1)] * m[(0, 1)] + m[(1, 1)] * m[(1, 1)]).sqrt();
    let b = m[(2, 1)].atan2(cos_b);
    let (a, (sa, ca)) = if cos_b > WRIST_SINGULAR_COS {
        let (sa, ca) = (-m[(0, 1)] / cos_b, m[(1, 1)] / cos_b);
        (sa.atan2(ca), (sa, ca))
    } else {
        (q4_now, q4_now.sin_cos())
    };
    // q6 from the first row of Rz(a)^T m = Rx(b) Ry(c), (cos c, 0, sin c):
    // consistent with a even where a is ill-conditioned (cos q5 ~ 0).
    let c = (ca * m[(0, 2)] + sa * m[(1, 2)]).atan2(ca * m[(0, 0)] + sa * m[(1, 0)]);
    [
        [wrap_angle(a), wrap_angle(b), wrap_angle(c)],
        [wrap_angle(a + PI), wrap_angle(PI - b), wrap_angle(c + PI)],
    ]
}

pub(super) fn check_finite(name: &'static str, values: &[f64]) -> Result<(), IkError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(IkError::InvalidInput { name, value }),
        None => Ok(()),
    }
}

/// The wrist offset `w = R_W3^T (p_WT - p_W3)` (m, frame B3).
pub(super) fn wrist_offset(poses: &ChainPoses<6>) -> Vec3 {
    let b3 = &poses.bodies[2];
    b3.rotation.transpose() * (poses.tool.translation - b3.translation)
}

/// Process 1 of the paper's search (Section 2.2, Table 1): every (q1, q2, q3)
/// (rad, wrapped to (-pi, pi]) that puts the tool origin at `p_wt` (m, world)
/// with q4..q6 frozen at `q`'s values (`q[0..3]` is ignored). Up to 4
/// branches (shoulder left/right x elbow up/down); none when the point is out
/// of reach for this wrist. Joint limits are not applied.
pub fn process1(model: &Arm, p_wt: &Vec3, q: &JointVec<6>) -> Result<Branches<4>, IkError> {
    let g = geometry(model)?;
    check_finite("target translation", p_wt.as_slice())?;
    check_finite("joint angles", q.as_slice())?;
    let w = wrist_offset(&chain_poses(&g, q));
    Ok(arm_branches(&g, &w, p_wt, false).0)
}

/// Process 2 of the paper's search (Section 2.2, Table 2): the two (q4, q5,
/// q6) (rad, wrapped to (-pi, pi]) giving the tool the world orientation
/// `r_wt` with q1..q3 frozen at `q`'s values; at the wrist singularity
/// (q5 = ±pi/2) q4 keeps `q[3]`. Joint limits are not applied.
pub fn process2(model: &Arm, r_wt: &Mat3, q: &JointVec<6>) -> Result<[[f64; 3]; 2], IkError> {
    let g = geometry(model)?;
    check_finite("target rotation", r_wt.as_slice())?;
    check_finite("joint angles", q.as_slice())?;
    let r_w3 = rot_z(q[0]) * rot_x(q[1] + q[2]);
    Ok(wrist_branches(
        &(r_w3.transpose() * r_wt * g.tool.rotation.transpose()),
        q[3],
    ))
}
