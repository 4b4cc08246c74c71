//! Inverse kinematics of the tool frame: the paper's iterative search
//! (Hosoyama & Huang 2026, paper Section 2.2, Tables 1-2; `docs/paper-readings.md`
//! has the reading of it under its inverse-kinematics heading) and a
//! damped-least-squares solver as the second method and as fallback.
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
//! The paper's alternation (paper Section 2.2): from `q_k` with tool pose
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
//! enough (measured in `tests/it/ik_round_trips_random_poses.rs`: about 60 % of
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
//! Jacobian ([`crate::kinematics::tool_jacobian_from`]) and `e = (p_ref - p, log(R_ref R^T))`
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

mod chain;
mod closed_form;
mod dls;
mod driver;
mod search;

use std::fmt;
use std::str::FromStr;

use crate::math::{Mat3, Pose};
use crate::model::{Arm, JointVec};

use chain::geometry;
use closed_form::check_finite;
use dls::run_dls;
use search::{branch_seeds, run_search};

pub use closed_form::{Branches, process1, process2};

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
    /// Every method, in the order `dynimp ik --method` lists them.
    pub const ALL: [IkMethod; 2] = [IkMethod::Search, IkMethod::Dls];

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

/// A name that is none of [`IkMethod::ALL`]'s; the message lists them.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "'{}' is not one of {}",
    .name,
    IkMethod::ALL.map(IkMethod::as_str).join(", ")
)]
pub struct ParseIkMethodError {
    /// The name given.
    pub name: String,
}

impl FromStr for IkMethod {
    type Err = ParseIkMethodError;

    /// The method [`IkMethod::as_str`] names.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        IkMethod::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| ParseIkMethodError {
                name: s.to_string(),
            })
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
