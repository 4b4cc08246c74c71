//! Inverse kinematics of the tool frame: the paper's iterative search
//! (Hosoyama & Huang 2026, Section 2.2, Tables 1-2; docs/paper-readings.md,
//! 'Inverse kinematics') and a damped-least-squares solver as the second method
//! and as fallback.
//!
//! # The closed forms (derived here from the model; the paper's are garbled)
//!
//! The closed forms need the chain structure of the `rpy6` arm, checked by
//! [`solve`], [`process1`] and [`process2`] before use: six revolute joints
//! with axes z, x, x, z, x, y in their joint frames and joint origins without
//! rotation (`X_{B(i-1),Ji}` a pure translation `d_i`). The translations and
//! the tool pose `X_B6T` are read from the model and may be arbitrary, so
//! with `R_W3 = Rz(q1) Rx(q2 + q3)`:
//!
//! ```text
//! p_WT = d1 + Rz(q1) [ d2 + Rx(q2) ( d3 + Rx(q3) w ) ],   w = R_W3^T (p_WT - p_W3)
//! R_WT = Rz(q1) Rx(q2 + q3) Rz(q4) Rx(q5) Ry(q6) R_6T
//! ```
//!
//! where `w` (m, frame B3) depends on q4..q6 only.
//!
//! **Process 1** (position, q4..q6 frozen, so `w` fixed). `Rx` leaves the x
//! component alone, so the x component of `Rz(q1)^T (p - d1)` must equal
//! `c = d2.x + d3.x + w.x`: with `u = p - d1`, `r = |u_xy|`, `phi = atan2(u_y, u_x)`,
//! `q1 = phi ± acos(c / r)` (shoulder left / right). In the (y, z) plane of
//! frame B1 the remaining problem is a planar two-link arm: links
//! `A = (d3.y, d3.z)` turned by q2 and `B = (w.y, w.z)` turned by q2 + q3 must
//! reach `T = (Rz(q1)^T u - d2)_{yz}`. By the law of cosines
//! `q3 = angle(A) - angle(B) ± acos((|T|^2 - |A|^2 - |B|^2) / (2 |A| |B|))`
//! (elbow up / down), then `q2 = angle(T) - angle(A + Rot(q3) B)`.
//! Up to 4 branches (Table 1).
//!
//! **Process 2** (orientation, q1..q3 frozen). `Rz(q4) Rx(q5) Ry(q6) = M` with
//! `M = R_W3^T R_WT R_6T^T`, a Z-X-Y Euler decomposition: `m21 = sin q5`,
//! `(m01, m11) = cos q5 (-sin q4, cos q4)`, so `q5 = atan2(m21, hypot(m01, m11))`,
//! `q4 = atan2(-m01, m11)`, and q6 from the first row of `Rz(q4)^T M = Rx(q5) Ry(q6)`, `(cos q6, 0, sin q6)`
//! (consistent with q4 even where q4 is ill-conditioned), and the second
//! branch `(q4 + pi, pi - q5, q6 + pi)` (Table 2). At `cos q5 = 0` (joints 4
//! and 6 aligned) q4 keeps its current value and q6 takes the rest.
//!
//! # The iterative search (method [`IkMethod::Search`])
//!
//! The paper's alternation (paper Section 2.2; docs/paper-readings.md,
//! 'Inverse kinematics'): from `q_k` with tool pose
//! `(p_k, R_k)`, Process 1 on the intermediate target
//! `p_{k+1} = p_k + W_p (p_ref - p_k)`, then Process 2 on
//! `R_{k+1} = R_k exp(W_p log(R_k^T R_ref))` with `R_k` updated for the new
//! q1..q3; each time the branch nearest the current joints is taken (angle
//! differences wrapped to (-pi, pi]), until the residuals `|p_ref - p|` (m)
//! and `|log(R^T R_ref)|` (rad) are both below tolerance. When an
//! intermediate position is out of reach of the frozen wrist, Process 1 takes
//! the nearest reachable configuration (the `acos` arguments clamped).
//!
//! Project choices, because the literal alternation does not converge often
//! enough (measured in `tests/ik_round_trips_random_poses.rs`: about 60 % of
//! random poses even when warm-started 0.05 rad away, mean 34 iterations,
//! W_p = 0.5 worse): with W_p = 1 the alternation is a fixed-point map of the
//! wrist angles, `y -> Phi(y)`, whose linearisation is
//! `G = O_y^-1 O_x P_x^-1 P_y` (blocks of the tool Jacobian) and whose
//! spectral radius often exceeds 1.
//! - `search_newton` (default on): the wrist update of each alternation,
//!   `f = Phi(y) - y`, is replaced by the Newton step `(I - G)^-1 f`, and the
//!   arm follows to first order (`dq_arm = -P_x^-1 P_y dq_wrist`), so the
//!   iteration converges quadratically (2-4 iterations warm).
//! - `search_dls_steps` (default on): where Process 1 has no exact branch (the
//!   frozen-wrist target is out of reach: near its own singularities, a
//!   tangent shoulder or a straight elbow, which are not singularities of the
//!   arm) or the Newton step is singular or longer than `max_step_rad`, that
//!   iteration takes one DLS step instead.
//! - `restarts` (default on): a failed attempt restarts from the up to 8
//!   combinations of Process 1 and Process 2 branches at the seed.
//! - `fallback_to_dls` (default on): a failed search is retried with DLS
//!   (from the seed and the same restart seeds); the solution reports
//!   `method = Dls` then.
//!
//! With all four off and W_p given, the search is the paper's plain
//! alternation.
//!
//! # Damped least squares (method [`IkMethod::Dls`])
//!
//! `dq = J^T (J J^T + lambda^2 min(1, |e|) I)^-1 e` with `J` the 6x6 tool
//! Jacobian ([`tool_jacobian_from`]) and `e = (p_ref - p, log(R_ref R^T))`
//! (world; m and rad mixed in `|e|`), the step norm capped at
//! [`IkOptions::max_step_rad`]; the damping fades near the solution so the
//! last steps are Newton steps.
//!
//! # Joint limits and failure
//!
//! Every angle is brought into `[lower, upper]` by a 2 pi shift where that
//! makes it legal; a branch that cannot be made legal is not taken, and the
//! DLS iterate is clamped to the limits. A solve either returns a solution
//! within the limits whose residuals are below tolerance, or an [`IkError`]
//! carrying the final residual and iteration count: never a best effort.
//! Nothing here allocates. The iterations run on `chain_poses`, a forward
//! kinematics specialised to the checked structure (unit-tested against
//! [`crate::kinematics::forward_kinematics`]). Inside the iteration Process 1
//! computes the angles of the nearest branch only, where a cheap bound
//! proves it nearest (`nearest_arm_branch`; all branches otherwise), and
//! angles are carried as `(sin, cos)` where the next step needs no angle.

use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

use nalgebra::SMatrix;

use crate::kinematics::{ChainPoses, Jacobian, tool_jacobian_from};
use crate::math::{Mat3, Pose, Vec3, exp_so3, log_so3, rot_x, rot_z, wrap_angle};
use crate::model::{Arm, JointVec};

/// Tolerance (dimensionless, on unit axes and rotation-matrix entries) of the
/// structure check of the closed forms.
const STRUCTURE_TOL: f64 = 1e-12;

/// Below this value of `cos q5` (dimensionless) Process 2 treats the wrist as
/// singular (joints 4 and 6 aligned) and keeps q4.
const WRIST_SINGULAR_COS: f64 = 1e-12;

/// Below this length (m) a planar quantity of Process 1 counts as zero.
const PLANAR_ZERO_M: f64 = 1e-12;

/// Which solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IkMethod {
    /// The paper's iterative search alternating Process 1 and Process 2 (`"search"`).
    Search,
    /// Damped least squares on the tool Jacobian (`"dls"`).
    Dls,
}

impl IkMethod {
    /// The method's name as written in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            IkMethod::Search => "search",
            IkMethod::Dls => "dls",
        }
    }
}

impl fmt::Display for IkMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An IK method name that is neither `search` nor `dls`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown IK method '{0}' (expected 'search' or 'dls')")]
pub struct ParseIkMethodError(pub String);

impl FromStr for IkMethod {
    type Err = ParseIkMethodError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "search" => Ok(IkMethod::Search),
            "dls" => Ok(IkMethod::Dls),
            other => Err(ParseIkMethodError(other.to_string())),
        }
    }
}

/// Solver settings. The defaults are documented on each field.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IkOptions {
    /// Iteration budget of each method (default 100). One search iteration
    /// is one Process 1 plus one Process 2; one DLS iteration one step.
    pub max_iterations: usize,
    /// Success when `|p_ref - p_WT|` is below this (m; default 1e-10).
    pub position_tolerance_m: f64,
    /// Success when `|log(R_WT^T R_ref)|` is below this (rad; default 1e-10).
    pub orientation_tolerance_rad: f64,
    /// The paper's weight `W_p` in (0, 1] on the intermediate targets of the
    /// search (default 1: each process aims at the final target).
    pub search_weight: f64,
    /// Whether the search's wrist update gets the Newton correction of the
    /// alternation's fixed point (default true; false = the paper's plain
    /// alternation). A project choice: see the module docs.
    pub search_newton: bool,
    /// Whether the search takes a DLS step in the iterations where the
    /// alternation is ill-posed (Process 1 out of reach for the frozen wrist,
    /// or a singular Newton correction) (default true; false with
    /// `search_newton` false = the paper's plain alternation).
    pub search_dls_steps: bool,
    /// Whether a failed method restarts from the (up to 8) combinations of
    /// Process 1 and Process 2 branches computed at the seed (default true).
    /// The reported iterations then add up over the attempts.
    pub restarts: bool,
    /// DLS damping `lambda` (mixed units, m ~ rad; default 1e-2), applied as
    /// `lambda^2 min(1, |e|)` so that it fades near the solution.
    pub dls_damping: f64,
    /// Cap on the norm of one DLS step and of one Newton correction of the
    /// search (rad; default 0.5).
    pub max_step_rad: f64,
    /// Whether a failed search is retried with DLS from the same seed
    /// (default true). Not done when the target is beyond the reach bound.
    pub fallback_to_dls: bool,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            position_tolerance_m: 1e-10,
            orientation_tolerance_rad: 1e-10,
            search_weight: 1.0,
            search_newton: true,
            search_dls_steps: true,
            restarts: true,
            dls_damping: 1e-2,
            max_step_rad: 0.5,
            fallback_to_dls: true,
        }
    }
}

/// A converged IK solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint angles (rad), within the model's limits.
    pub q: JointVec<6>,
    /// Iterations used in all, summed over every attempt (the first run,
    /// the branch restarts and a DLS fallback).
    pub iterations: usize,
    /// `|p_ref - p_WT(q)|` (m).
    pub position_error_m: f64,
    /// `|log(R_WT(q)^T R_ref)|` (rad).
    pub orientation_error_rad: f64,
    /// The method that produced `q` (`Dls` after a fallback).
    pub method: IkMethod,
}

/// The residual of a failed solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkResidual {
    /// `|p_ref - p_WT|` at the last iterate (m).
    pub position_error_m: f64,
    /// `|log(R_WT^T R_ref)|` at the last iterate (rad).
    pub orientation_error_rad: f64,
    /// Iterations performed.
    pub iterations: usize,
    /// The method that ran last.
    pub method: IkMethod,
}

impl fmt::Display for IkResidual {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "residual {:.3e} m, {:.3e} rad after {} {} iterations",
            self.position_error_m, self.orientation_error_rad, self.iterations, self.method
        )
    }
}

/// Why an IK solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The model lacks the structure the closed forms assume.
    #[error("the model does not have the structure the closed-form IK assumes: {0}")]
    UnsupportedModel(String),
    /// A non-finite target, seed or option, or an option out of range.
    #[error("invalid IK input: {name} = {value}")]
    InvalidInput {
        /// Which input (e.g. `target translation`, `seed`, `search_weight`).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The pose is out of reach: the target is farther from joint 1 than the
    /// chain's length, or the search's last Process 1 had to clamp.
    #[error(
        "pose unreachable: target {distance_m:.4} m from joint 1 (reach bound {reach_bound_m:.4} m); {residual}"
    )]
    Unreachable {
        /// Distance of the target from joint 1's origin (m).
        distance_m: f64,
        /// Sum of the chain's link lengths from joint 2 to the tool (m).
        reach_bound_m: f64,
        /// The final residual.
        residual: IkResidual,
    },
    /// The iteration budget ran out.
    #[error("IK did not converge: {residual}")]
    NotConverged {
        /// The final residual.
        residual: IkResidual,
    },
    /// No branch could be brought within a joint's limits, or the iteration
    /// ended held against one.
    #[error(
        "IK needs joint {joint} at {angle_rad:.6} rad, outside its limits [{lower_rad}, {upper_rad}] rad; {residual}"
    )]
    OutsideJointLimits {
        /// Joint index (0-based).
        joint: usize,
        /// The angle needed (rad).
        angle_rad: f64,
        /// Lower limit (rad).
        lower_rad: f64,
        /// Upper limit (rad).
        upper_rad: f64,
        /// The residual when it happened.
        residual: IkResidual,
    },
}

impl IkError {
    /// The residual carried by a failure of the iteration (`None` for bad
    /// models and inputs).
    pub fn residual(&self) -> Option<&IkResidual> {
        match self {
            IkError::Unreachable { residual, .. }
            | IkError::NotConverged { residual }
            | IkError::OutsideJointLimits { residual, .. } => Some(residual),
            IkError::UnsupportedModel(_) | IkError::InvalidInput { .. } => None,
        }
    }
}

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

/// The geometry the closed forms read from the model.
#[derive(Debug, Clone, Copy)]
struct Geometry {
    /// Joint origins `d_i` (m): joint 1's in world, joint i's in body i-1.
    d: [Vec3; 6],
    /// `X_B6T`: the tool frame in body 6.
    tool: Pose,
    /// Sum of the translation lengths from joint 2 to the tool (m): no
    /// reachable tool point is farther than this from joint 1's origin.
    reach_bound_m: f64,
}

/// Checks the structure of the closed forms (module docs) and reads the
/// geometry.
fn geometry(model: &Arm) -> Result<Geometry, IkError> {
    const AXES: [(Vec3, &str); 6] = [
        (Vec3::new(0.0, 0.0, 1.0), "z"),
        (Vec3::new(1.0, 0.0, 0.0), "x"),
        (Vec3::new(1.0, 0.0, 0.0), "x"),
        (Vec3::new(0.0, 0.0, 1.0), "z"),
        (Vec3::new(1.0, 0.0, 0.0), "x"),
        (Vec3::new(0.0, 1.0, 0.0), "y"),
    ];
    for (joint, (axis, name)) in model.joints.iter().zip(AXES) {
        if (joint.axis - axis).norm_squared() > STRUCTURE_TOL * STRUCTURE_TOL {
            return Err(IkError::UnsupportedModel(format!(
                "joint '{}' has axis {:?}, the closed forms need +{name}",
                joint.name,
                joint.axis.as_slice()
            )));
        }
        if (joint.origin.rotation - Mat3::identity()).norm_squared() > STRUCTURE_TOL * STRUCTURE_TOL
        {
            return Err(IkError::UnsupportedModel(format!(
                "joint '{}' has a rotated origin, the closed forms need a pure translation",
                joint.name
            )));
        }
    }
    let d3 = model.joints[2].origin.translation;
    if d3.y.hypot(d3.z) < PLANAR_ZERO_M {
        return Err(IkError::UnsupportedModel(format!(
            "link 2 has no length in its y-z plane (joint 3 origin {:?} m)",
            d3.as_slice()
        )));
    }
    let reach_bound_m = model.joints[1..]
        .iter()
        .map(|j| j.origin.translation.norm())
        .sum::<f64>()
        + model.tool.translation.norm();
    Ok(Geometry {
        d: std::array::from_fn(|i| model.joints[i].origin.translation),
        tool: model.tool,
        reach_bound_m,
    })
}

/// Sine and cosine of an angle, `(sin, cos)`.
type SinCos = (f64, f64);

/// `(sin, cos)` of each joint angle.
fn joint_sin_cos(q: &JointVec<6>) -> [SinCos; 6] {
    std::array::from_fn(|i| q[i].sin_cos())
}

/// `(sin, cos)` of `a + b` from those of `a` and `b`.
fn sum_sin_cos((sa, ca): SinCos, (sb, cb): SinCos) -> SinCos {
    (sa * cb + ca * sb, ca * cb - sa * sb)
}

/// `(sin, cos)` of `a - b` from those of `a` and `b`.
fn diff_sin_cos((sa, ca): SinCos, (sb, cb): SinCos) -> SinCos {
    (sa * cb - ca * sb, ca * cb + sa * sb)
}

/// `R * R_axis(angle)` for a coordinate axis (0 = x, 1 = y, 2 = z), the
/// angle given by its `(sin, cos)`: only two columns of `R` change.
fn rotate_columns<const AXIS: usize>(r: &Mat3, (s, c): SinCos) -> Mat3 {
    // Columns (i, j) turn as (c ci + s cj, -s ci + c cj) with (i, j) cyclic after the axis.
    let (i, j) = ((AXIS + 1) % 3, (AXIS + 2) % 3);
    let mut out = *r;
    for k in 0..3 {
        let (a, b) = (r[(k, i)], r[(k, j)]);
        out[(k, i)] = c * a + s * b;
        out[(k, j)] = c * b - s * a;
    }
    out
}

/// `R_W3 = Rz(q1) Rx(q2 + q3)` from `(sin, cos)` of q1 and of q2 + q3.
fn arm_rotation((s1, c1): SinCos, (s23, c23): SinCos) -> Mat3 {
    Mat3::new(
        c1,
        -s1 * c23,
        s1 * s23,
        s1,
        c1 * c23,
        -c1 * s23,
        0.0,
        s23,
        c23,
    )
}

/// Joint axis of each joint as a coordinate-axis index (z, x, x, z, x, y).
const AXIS_INDEX: [usize; 6] = [2, 0, 0, 2, 0, 1];

/// Forward kinematics for the structure [`geometry`] has checked (joint
/// origins pure translations, coordinate joint axes): the same
/// [`ChainPoses`] as [`crate::kinematics::forward_kinematics`] for a fraction of its cost, each
/// joint rotation applied to two columns. The search and DLS iterate on it.
fn chain_poses(g: &Geometry, q: &JointVec<6>) -> ChainPoses<6> {
    chain_poses_from(g, &joint_sin_cos(q))
}

/// [`chain_poses`] from the `(sin, cos)` of the joint angles, each joint
/// written out so that its axis is a constant.
fn chain_poses_from(g: &Geometry, sc: &[SinCos; 6]) -> ChainPoses<6> {
    // Body i: joint i's translation from body i-1, then its rotation.
    fn body<const AXIS: usize>(parent: &Pose, d: &Vec3, sc: SinCos) -> Pose {
        Pose::new(
            rotate_columns::<AXIS>(&parent.rotation, sc),
            parent.transform_point(d),
        )
    }
    let b0 = body::<{ AXIS_INDEX[0] }>(&Pose::identity(), &g.d[0], sc[0]);
    let b1 = body::<{ AXIS_INDEX[1] }>(&b0, &g.d[1], sc[1]);
    let b2 = body::<{ AXIS_INDEX[2] }>(&b1, &g.d[2], sc[2]);
    let b3 = body::<{ AXIS_INDEX[3] }>(&b2, &g.d[3], sc[3]);
    let b4 = body::<{ AXIS_INDEX[4] }>(&b3, &g.d[4], sc[4]);
    let b5 = body::<{ AXIS_INDEX[5] }>(&b4, &g.d[5], sc[5]);
    let bodies = [b0, b1, b2, b3, b4, b5];
    ChainPoses {
        axes_w: std::array::from_fn(|i| bodies[i].rotation.column(AXIS_INDEX[i]).into_owned()),
        tool: b5.compose(&g.tool),
        bodies,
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
fn arm_branches(g: &Geometry, w: &Vec3, p_wt: &Vec3, clamp: bool) -> (Branches<4>, bool) {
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
fn nearest_arm_branch(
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
fn wrist_branches(m: &Mat3, q4_now: f64) -> [[f64; 3]; 2] {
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

fn check_finite(name: &'static str, values: &[f64]) -> Result<(), IkError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(IkError::InvalidInput { name, value }),
        None => Ok(()),
    }
}

/// The wrist offset `w = R_W3^T (p_WT - p_W3)` (m, frame B3).
fn wrist_offset(poses: &ChainPoses<6>) -> Vec3 {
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

/// `angle` shifted by a multiple of 2 pi into `[lower, upper]` (rad), if possible.
fn into_limits(angle: f64, lower: f64, upper: f64) -> Option<f64> {
    if (lower..=upper).contains(&angle) {
        return Some(angle);
    }
    let shifted = angle + ((lower - angle) / TAU).ceil() * TAU;
    (shifted <= upper).then_some(shifted)
}

/// Writes into `q[offset..offset + 3]` the branch nearest the current values
/// (wrapped differences), each angle brought within the limits. Returns the
/// first offending joint and angle when no branch can be made legal.
fn take_nearest(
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

/// Position (m) and orientation (rad) residuals of `tool` against the target.
fn residual(tool: &Pose, target: &Pose) -> (f64, f64) {
    (
        (target.translation - tool.translation).norm(),
        log_so3(&(tool.rotation.transpose() * target.rotation)).norm(),
    )
}

/// Both [`residual`]s (m, rad) if they are below tolerance, the
/// orientation's logarithm taken only when the cheaper bounds leave it open:
/// the angle `t` of `R_WT^T R_ref` is at least `sin t = |R - R^T| / (2 sqrt 2)`
/// (Frobenius norm of the skew part, `|d| / 2` below).
fn within_tolerance(tool: &Pose, target: &Pose, o: &IkOptions) -> Option<(f64, f64)> {
    let e_p = (target.translation - tool.translation).norm();
    if e_p >= o.position_tolerance_m {
        return None;
    }
    let r = tool.rotation.transpose() * target.rotation;
    let d = Vec3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let tol_r = o.orientation_tolerance_rad;
    if 0.25 * d.norm_squared() >= tol_r * tol_r {
        return None;
    }
    let e_r = log_so3(&r).norm();
    (e_r < tol_r).then_some((e_p, e_r))
}

/// The outcome of one method's iteration.
struct Run {
    q: JointVec<6>,
    iterations: usize,
    position_error_m: f64,
    orientation_error_rad: f64,
    converged: bool,
    /// The search's last Process 1 had to clamp (target out of reach).
    clamped: bool,
    /// A branch could not be brought within the limits, or the last step was
    /// clamped to one: (joint, angle wanted).
    limit_violation: Option<(usize, f64)>,
}

/// What one iteration of a method decided.
enum Step {
    /// Move to these joints (rad; brought within the limits by the driver).
    To(JointVec<6>),
    /// No step is possible (a singular linear system).
    Stuck,
    /// No branch within the limits: (joint, angle).
    Limit((usize, f64)),
}

/// The iteration driver shared by both methods: FK, residual test, the
/// method's step, the limits, until convergence or the budget runs out.
fn iterate(
    model: &Arm,
    g: &Geometry,
    target: &Pose,
    seed: &JointVec<6>,
    o: &IkOptions,
    mut step: impl FnMut(&ChainPoses<6>, &[SinCos; 6], &JointVec<6>) -> Step,
) -> Run {
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut q = *seed;
    let mut iterations = 0;
    // The last joint a step clamped to a limit (and the angle it wanted).
    let mut clamped_joint: Option<(usize, f64)> = None;
    loop {
        let sc = joint_sin_cos(&q);
        let poses = chain_poses_from(g, &sc);
        let within = within_tolerance(&poses.tool, target, o);
        let converged = within.is_some();
        // The run as it stands, returned when the iteration stops here.
        let run = |iterations| {
            let (e_p, e_r) = within.unwrap_or_else(|| residual(&poses.tool, target));
            Run {
                q,
                iterations,
                position_error_m: e_p,
                orientation_error_rad: e_r,
                converged,
                clamped: false,
                // Reported if that joint still sits on its limit.
                limit_violation: clamped_joint
                    .filter(|&(i, _)| !converged && (q[i] == lower[i] || q[i] == upper[i])),
            }
        };
        if converged || iterations == o.max_iterations {
            return run(iterations);
        }
        match step(&poses, &sc, &q) {
            Step::To(next) => {
                if let Some(i) =
                    (0..6).find(|&i| into_limits(next[i], lower[i], upper[i]).is_none())
                {
                    clamped_joint = Some((i, next[i]));
                }
                iterations += 1;
                q = bring_within_limits(&next, &lower, &upper);
            }
            Step::Stuck => return run(iterations),
            Step::Limit(violation) => {
                return Run {
                    limit_violation: Some(violation),
                    ..run(iterations + 1)
                };
            }
        }
    }
}

/// Each angle (rad) shifted by 2 pi into its limits where that is possible,
/// clamped to them otherwise.
fn bring_within_limits(q: &JointVec<6>, lower: &JointVec<6>, upper: &JointVec<6>) -> JointVec<6> {
    JointVec::from_fn(|i, _| {
        into_limits(q[i], lower[i], upper[i]).unwrap_or(q[i].clamp(lower[i], upper[i]))
    })
}

/// Restart seeds: every combination of a Process 1 branch for the target
/// position (the seed's wrist frozen, clamped if out of reach) with a
/// Process 2 branch for the target orientation, the seed's joints otherwise.
fn branch_seeds(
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

/// `dq` scaled down to the norm `max_norm` (rad) if longer.
fn capped<const D: usize>(
    dq: nalgebra::SVector<f64, D>,
    max_norm: f64,
) -> nalgebra::SVector<f64, D> {
    let norm = dq.norm();
    if norm > max_norm {
        dq * (max_norm / norm)
    } else {
        dq
    }
}

/// One damped-least-squares step (module docs) from the chain poses, capped
/// at `max_step_rad`; `None` if the damped system is singular.
fn dls_step(poses: &ChainPoses<6>, target: &Pose, o: &IkOptions) -> Option<JointVec<6>> {
    let tool = &poses.tool;
    let j = tool_jacobian_from(poses);
    let mut e = JointVec::<6>::zeros();
    e.fixed_rows_mut::<3>(0)
        .copy_from(&(target.translation - tool.translation));
    e.fixed_rows_mut::<3>(3)
        .copy_from(&log_so3(&(target.rotation * tool.rotation.transpose())));
    // lambda^2 fades with the error below 1 (m ~ rad) so that the last steps
    // are Newton steps (quadratic convergence).
    let lambda2 = o.dls_damping * o.dls_damping * e.norm().min(1.0);
    let damping2 = SMatrix::<f64, 6, 6>::identity() * lambda2;
    let chol = (j * j.transpose() + damping2).cholesky()?;
    Some(capped(j.transpose() * chol.solve(&e), o.max_step_rad))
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
fn run_search(model: &Arm, g: &Geometry, target: &Pose, seed: &JointVec<6>, o: &IkOptions) -> Run {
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

/// Damped least squares (module docs).
fn run_dls(model: &Arm, g: &Geometry, target: &Pose, seed: &JointVec<6>, o: &IkOptions) -> Run {
    iterate(model, g, target, seed, o, |poses, _, q| {
        dls_step(poses, target, o).map_or(Step::Stuck, |dq| Step::To(q + dq))
    })
}

fn validate(target: &Pose, seed: &JointVec<6>, o: &IkOptions) -> Result<(), IkError> {
    check_finite("target translation", target.translation.as_slice())?;
    check_finite("target rotation", target.rotation.as_slice())?;
    check_finite("seed", seed.as_slice())?;
    let positive = [
        ("position_tolerance_m", o.position_tolerance_m),
        ("orientation_tolerance_rad", o.orientation_tolerance_rad),
        ("max_step_rad", o.max_step_rad),
    ];
    for (name, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(IkError::InvalidInput { name, value });
        }
    }
    if !(o.search_weight > 0.0 && o.search_weight <= 1.0) {
        return Err(IkError::InvalidInput {
            name: "search_weight",
            value: o.search_weight,
        });
    }
    if !(o.dls_damping.is_finite() && o.dls_damping >= 0.0) {
        return Err(IkError::InvalidInput {
            name: "dls_damping",
            value: o.dls_damping,
        });
    }
    let r = &target.rotation;
    let orthonormality = (r.transpose() * r - Mat3::identity()).norm();
    if orthonormality > 1e-9 || r.determinant() < 0.0 {
        return Err(IkError::InvalidInput {
            name: "target rotation |R^T R - I|",
            value: orthonormality,
        });
    }
    Ok(())
}

/// Inverse kinematics of the tool frame: joint angles `q` (rad, within the
/// model's limits) with `X_WT(q) = target` to the tolerances of `options`,
/// starting from `seed` (rad; the previous solution for a warm start).
///
/// `Search` runs the paper's alternating search (Section 2.2) and, if it
/// fails and `options.fallback_to_dls`, DLS from the same seed; `Dls` runs
/// DLS alone. The solution says which method produced it. Errors carry the
/// final residual (see [`IkError`]).
pub fn solve(
    model: &Arm,
    target: &Pose,
    seed: &JointVec<6>,
    method: IkMethod,
    options: &IkOptions,
) -> Result<IkSolution, IkError> {
    let g = geometry(model)?;
    validate(target, seed, options)?;
    let distance_m = (target.translation - g.d[0]).norm();
    let beyond_reach = distance_m > g.reach_bound_m;

    // The method from the seed, then from the branch seeds, then the fallback.
    let attempt = |method, from: &JointVec<6>| match method {
        IkMethod::Search => run_search(model, &g, target, from, options),
        IkMethod::Dls => run_dls(model, &g, target, from, options),
    };
    let mut used = method;
    let mut run = attempt(method, seed);
    let mut total_iterations = run.iterations;
    if !run.converged && !beyond_reach {
        let (seeds, n_seeds) = branch_seeds(model, &g, target, seed);
        let restarts = if options.restarts { n_seeds } else { 0 };
        let fallback = method == IkMethod::Search && options.fallback_to_dls;
        let fallback_plan = std::iter::once(seed)
            .chain(&seeds[..restarts])
            .map(|from| (IkMethod::Dls, from))
            .take(if fallback { restarts + 1 } else { 0 });
        let plan = seeds[..restarts]
            .iter()
            .map(|from| (method, from))
            .chain(fallback_plan);
        for (m, from) in plan {
            if run.converged {
                break;
            }
            run = attempt(m, from);
            used = m;
            total_iterations += run.iterations;
        }
    }
    run.iterations = total_iterations;

    let residual = IkResidual {
        position_error_m: run.position_error_m,
        orientation_error_rad: run.orientation_error_rad,
        iterations: run.iterations,
        method: used,
    };
    if run.converged {
        return Ok(IkSolution {
            q: run.q,
            iterations: run.iterations,
            position_error_m: run.position_error_m,
            orientation_error_rad: run.orientation_error_rad,
            method: used,
        });
    }
    if beyond_reach || run.clamped {
        return Err(IkError::Unreachable {
            distance_m,
            reach_bound_m: g.reach_bound_m,
            residual,
        });
    }
    if let Some((joint, angle_rad)) = run.limit_violation {
        return Err(IkError::OutsideJointLimits {
            joint,
            angle_rad,
            lower_rad: model.joints[joint].lower,
            upper_rad: model.joints[joint].upper,
            residual,
        });
    }
    Err(IkError::NotConverged { residual })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward_kinematics;
    use crate::math::SplitMix64;

    /// Agreement of the fast chain poses with the generic FK (m, and
    /// rotation-matrix entries).
    const SAME_FK_TOL: f64 = 1e-14;

    #[test]
    fn chain_poses_equal_the_generic_forward_kinematics() {
        let model =
            Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap();
        let g = geometry(&model).unwrap();
        let mut rng = SplitMix64::new(5);
        for _ in 0..1000 {
            let q = JointVec::<6>::from_fn(|_, _| rng.range(-PI, PI));
            let (a, b) = (chain_poses(&g, &q), forward_kinematics(&model, &q));
            for i in 0..6 {
                assert!((a.bodies[i].rotation - b.bodies[i].rotation).norm() < SAME_FK_TOL);
                assert!((a.bodies[i].translation - b.bodies[i].translation).norm() < SAME_FK_TOL);
                assert!((a.axes_w[i] - b.axes_w[i]).norm() < SAME_FK_TOL);
            }
            assert!((a.tool.rotation - b.tool.rotation).norm() < SAME_FK_TOL);
            assert!((a.tool.translation - b.tool.translation).norm() < SAME_FK_TOL);
        }
    }
}
