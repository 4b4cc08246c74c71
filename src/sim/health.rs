//! The run's health verdict (`summary.json` key `health`): problems read off
//! the run's own statistics, so that a run that failed physically (the pad
//! bounced off, IK never converged, the torques sat at their limits) says so
//! instead of exiting 0 with nothing said.

use serde::{Deserialize, Serialize};

/// Largest fraction of physics steps after first contact with no point in
/// contact (1 %): the paper's wipes keep contact throughout; brief lift-offs
/// at the first touch stay well below this.
pub const MAX_CONTACT_LOSS_FRACTION: f64 = 0.01;
/// Largest fraction of physics steps with a clipped torque command (1 %).
pub const MAX_TORQUE_SATURATION_FRACTION: f64 = 0.01;
/// Largest fraction of control updates whose IK failed (1 %).
pub const MAX_IK_FAILURE_FRACTION: f64 = 0.01;
/// Largest force error after the transient, in % of the force reference
/// (50 %): beyond it the force is not being controlled at all.
pub const MAX_FORCE_ERROR_PCT: f64 = 50.0;

/// What went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProblemKind {
    /// Contact lost after first contact on more than
    /// [`MAX_CONTACT_LOSS_FRACTION`] of the steps.
    ContactLost,
    /// Torque clipped on more than [`MAX_TORQUE_SATURATION_FRACTION`] of the steps.
    TorqueSaturated,
    /// IK failed on more than [`MAX_IK_FAILURE_FRACTION`] of the updates.
    IkFailing,
    /// A force error after the transient above [`MAX_FORCE_ERROR_PCT`] of its reference.
    ForceError,
    /// A link's collision shape inside a surface at any step
    /// ([`crate::physics::links`]); links feel no force from it.
    LinkInSurface,
    /// A non-finite controller output.
    NonFinite,
}

impl ProblemKind {
    /// Every kind, in a fixed order.
    pub const ALL: [ProblemKind; 6] = [
        ProblemKind::ContactLost,
        ProblemKind::TorqueSaturated,
        ProblemKind::IkFailing,
        ProblemKind::ForceError,
        ProblemKind::LinkInSurface,
        ProblemKind::NonFinite,
    ];

    /// The kind's name as `summary.json` writes it.
    pub fn name(self) -> &'static str {
        match self {
            ProblemKind::ContactLost => "contact_lost",
            ProblemKind::TorqueSaturated => "torque_saturated",
            ProblemKind::IkFailing => "ik_failing",
            ProblemKind::ForceError => "force_error",
            ProblemKind::LinkInSurface => "link_in_surface",
            ProblemKind::NonFinite => "non_finite",
        }
    }
}

impl std::fmt::Display for ProblemKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One problem of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    /// What went wrong.
    pub kind: ProblemKind,
    /// With the numbers.
    pub message: String,
    /// When it first happened (s), where known.
    pub t_s: Option<f64>,
}

/// The verdict: `ok` when there are no problems.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Health {
    /// No problems.
    pub ok: bool,
    /// The problems found.
    pub problems: Vec<Problem>,
}

/// What the verdict is read from: the run's own statistics.
#[derive(Debug, Clone, Default)]
pub struct HealthInputs {
    /// Fraction of steps after first contact with no contact (None: never touched).
    pub contact_loss_fraction: Option<f64>,
    /// First step without contact after first contact (s).
    pub first_contact_loss_s: Option<f64>,
    /// Fraction of steps with a clipped torque.
    pub torque_saturation_fraction: f64,
    /// First step with a clipped torque (s).
    pub first_saturation_s: Option<f64>,
    /// Control updates.
    pub updates: u64,
    /// Updates whose IK failed.
    pub ik_failures: u64,
    /// Force-controlled channels: name, max |error| after the transient (%
    /// of the reference) and the first time it exceeded the limit (s).
    pub force_errors: Vec<(String, Option<f64>, Option<f64>)>,
    /// First step with a non-finite torque command (s), and the value.
    pub first_non_finite_s: Option<f64>,
    /// Every (link, surface) pair found inside each other, in the order first found.
    pub links_in_surfaces: Vec<LinkInSurface>,
}

/// A link found inside a surface over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkInSurface {
    /// URDF link name.
    pub link: String,
    /// Surface name.
    pub surface: String,
    /// First time it was inside (s).
    pub first_s: f64,
    /// Deepest (m).
    pub max_depth_m: f64,
    /// Physics steps it was inside on.
    pub steps: u64,
}

impl Health {
    /// The verdict of a run with these statistics.
    pub fn assess(h: &HealthInputs) -> Self {
        let mut problems = Vec::new();
        if let Some(f) = h.contact_loss_fraction
            && f > MAX_CONTACT_LOSS_FRACTION
        {
            problems.push(Problem {
                kind: ProblemKind::ContactLost,
                message: format!(
                    "contact lost on {:.2} % of the steps after first contact (limit {} %)",
                    f * 100.0,
                    MAX_CONTACT_LOSS_FRACTION * 100.0
                ),
                t_s: h.first_contact_loss_s,
            });
        }
        if h.torque_saturation_fraction > MAX_TORQUE_SATURATION_FRACTION {
            problems.push(Problem {
                kind: ProblemKind::TorqueSaturated,
                message: format!(
                    "torque clipped to the effort limits on {:.2} % of the steps (limit {} %)",
                    h.torque_saturation_fraction * 100.0,
                    MAX_TORQUE_SATURATION_FRACTION * 100.0
                ),
                t_s: h.first_saturation_s,
            });
        }
        let ik = h.ik_failures as f64 / h.updates.max(1) as f64;
        if ik > MAX_IK_FAILURE_FRACTION {
            problems.push(Problem {
                kind: ProblemKind::IkFailing,
                message: format!(
                    "IK failed on {} of {} updates ({:.2} %, limit {} %)",
                    h.ik_failures,
                    h.updates,
                    ik * 100.0,
                    MAX_IK_FAILURE_FRACTION * 100.0
                ),
                t_s: None,
            });
        }
        for (name, pct, t) in &h.force_errors {
            if let Some(p) = pct
                && (p.is_nan() || *p > MAX_FORCE_ERROR_PCT)
            {
                problems.push(Problem {
                    kind: ProblemKind::ForceError,
                    message: format!(
                        "{name} error after the transient reaches {p:.3} % of the reference (limit {MAX_FORCE_ERROR_PCT} %)"
                    ),
                    t_s: *t,
                });
            }
        }
        for l in &h.links_in_surfaces {
            problems.push(Problem {
                kind: ProblemKind::LinkInSurface,
                message: format!(
                    "link '{}' is inside surface '{}' from t = {:.4} s on {} steps, {:.2} mm deep at most (links feel no contact force)",
                    l.link,
                    l.surface,
                    l.first_s,
                    l.steps,
                    l.max_depth_m * 1e3
                ),
                t_s: Some(l.first_s),
            });
        }
        if let Some(t) = h.first_non_finite_s {
            problems.push(Problem {
                kind: ProblemKind::NonFinite,
                message: "the controller commanded a non-finite torque".into(),
                t_s: Some(t),
            });
        }
        Health {
            ok: problems.is_empty(),
            problems,
        }
    }

    /// One line per problem, `warning: NAME: KIND at t = T s: MESSAGE`.
    pub fn warning_lines(&self, name: &str) -> Vec<String> {
        self.problems
            .iter()
            .map(|p| {
                let at = p.t_s.map_or(String::new(), |t| format!(" at t = {t:.4} s"));
                format!("warning: {name}: {}{at}: {}", p.kind, p.message)
            })
            .collect()
    }

    /// The one-word verdict for tables: `ok`, or the kinds joined by `+`.
    pub fn verdict(&self) -> String {
        if self.ok {
            "ok".into()
        } else {
            let mut kinds: Vec<&str> = self.problems.iter().map(|p| p.kind.name()).collect();
            kinds.dedup();
            kinds.join("+")
        }
    }

    /// The one-line verdict a finished run ends with.
    pub fn verdict_line(&self, name: &str) -> String {
        if self.ok {
            format!("{name}: health ok")
        } else {
            format!(
                "{name}: UNHEALTHY ({} problem{}: {})",
                self.problems.len(),
                if self.problems.len() == 1 { "" } else { "s" },
                self.verdict()
            )
        }
    }
}
