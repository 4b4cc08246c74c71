//! The run's health verdict (`summary.json` key `health`): problems read off
//! the run's own statistics, so that a run that failed physically (the pad
//! bounced off, IK never converged, the torques sat at their limits) says so
//! instead of exiting 0 with nothing said.

use serde::{Deserialize, Serialize};

use crate::health_limits::HealthParams;

/// What went wrong. The thresholds are the scenario's `[health]` table
/// ([`HealthParams`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProblemKind {
    /// The run stopped at a run-time error before its end (its message).
    RunFailed,
    /// Contact lost after first contact on more than
    /// [`HealthParams::contact_loss_max_fraction`] of the steps.
    ContactLost,
    /// Torque clipped on more than
    /// [`HealthParams::torque_saturation_max_fraction`] of the steps.
    TorqueSaturated,
    /// IK failed on more than [`HealthParams::ik_failure_max_fraction`] of the updates.
    IkFailing,
    /// A controlled force's error after the transient above
    /// [`HealthParams::force_error_fraction`] of its reference for
    /// [`HealthParams::force_error_time_s`] or more in total.
    ForceError,
    /// The position error along the position-controlled tool axes above the
    /// tracking bound ([`HealthParams::tracking_bound_m`]) on more than
    /// [`HealthParams::tracking_error_max_fraction`] of the steps after the
    /// transient.
    TrackingError,
    /// A link's collision shape inside a surface at any step
    /// ([`crate::physics::links`]); links feel no force from it.
    LinkInSurface,
    /// A non-finite controller output.
    NonFinite,
}

impl ProblemKind {
    /// Every kind, in a fixed order.
    pub const ALL: [ProblemKind; 8] = [
        ProblemKind::RunFailed,
        ProblemKind::ContactLost,
        ProblemKind::TorqueSaturated,
        ProblemKind::IkFailing,
        ProblemKind::ForceError,
        ProblemKind::TrackingError,
        ProblemKind::LinkInSurface,
        ProblemKind::NonFinite,
    ];

    /// The kind's name as `summary.json` writes it.
    pub fn name(self) -> &'static str {
        match self {
            ProblemKind::RunFailed => "run_failed",
            ProblemKind::ContactLost => "contact_lost",
            ProblemKind::TorqueSaturated => "torque_saturated",
            ProblemKind::IkFailing => "ik_failing",
            ProblemKind::ForceError => "force_error",
            ProblemKind::TrackingError => "tracking_error",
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
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
    /// The force-controlled channels' errors after the transient.
    pub force_errors: Vec<ForceErrorStats>,
    /// The position tracking after the transient.
    pub tracking: TrackingStats,
    /// First step with a non-finite torque command (s), and the value.
    pub first_non_finite_s: Option<f64>,
    /// Every (link, surface) pair found inside each other, in the order first found.
    pub links_in_surfaces: Vec<LinkInSurface>,
}

/// One force-controlled channel's error after the transient.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceErrorStats {
    /// The channel's name (`Fy`).
    pub name: String,
    /// max |error| after the transient (% of the reference; None without
    /// samples or reference).
    pub max_pct: Option<f64>,
    /// Total time after the transient with |error| above
    /// [`HealthParams::force_error_fraction`] of the reference, or NaN (s).
    pub time_above_s: f64,
    /// The first such time (s).
    pub first_above_s: Option<f64>,
}

/// The position tracking after the transient (`summary.json` key
/// `tracking`): the error is the tool position minus its reference, in the
/// compliance frame (the measured tool axes, where the controller selects
/// its axes), on the position-controlled axes only (the force axes are
/// excluded: there the position yields to the force).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingStats {
    /// The bound (m): [`HealthParams::tracking_bound_m`] of the task's path length.
    pub bound_m: f64,
    /// The task's path length (m).
    pub path_length_m: f64,
    /// Physics steps after the transient.
    pub steps: u64,
    /// Those whose error exceeded the bound (or was NaN).
    pub steps_above: u64,
    /// Largest error after the transient (m); null without steps.
    pub max_error_m: Option<f64>,
    /// First time the error exceeded the bound (s).
    pub first_above_s: Option<f64>,
}

impl TrackingStats {
    /// Fraction of the steps after the transient above the bound (0 without steps).
    pub fn fraction_above(&self) -> f64 {
        self.steps_above as f64 / self.steps.max(1) as f64
    }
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
    /// The verdict of a run with these statistics against the thresholds `limits`.
    pub fn assess(h: &HealthInputs, limits: &HealthParams) -> Self {
        let mut problems = Vec::new();
        if let Some(f) = h.contact_loss_fraction
            && f > limits.contact_loss_max_fraction
        {
            problems.push(Problem {
                kind: ProblemKind::ContactLost,
                message: format!(
                    "contact lost on {:.2} % of the steps after first contact (limit {} %)",
                    f * 100.0,
                    limits.contact_loss_max_fraction * 100.0
                ),
                t_s: h.first_contact_loss_s,
            });
        }
        if h.torque_saturation_fraction > limits.torque_saturation_max_fraction {
            problems.push(Problem {
                kind: ProblemKind::TorqueSaturated,
                message: format!(
                    "torque clipped to the effort limits on {:.2} % of the steps (limit {} %)",
                    h.torque_saturation_fraction * 100.0,
                    limits.torque_saturation_max_fraction * 100.0
                ),
                t_s: h.first_saturation_s,
            });
        }
        let ik = h.ik_failures as f64 / h.updates.max(1) as f64;
        if ik > limits.ik_failure_max_fraction {
            problems.push(Problem {
                kind: ProblemKind::IkFailing,
                message: format!(
                    "IK failed on {} of {} updates ({:.2} %, limit {} %)",
                    h.ik_failures,
                    h.updates,
                    ik * 100.0,
                    limits.ik_failure_max_fraction * 100.0
                ),
                t_s: None,
            });
        }
        for f in &h.force_errors {
            if f.time_above_s >= limits.force_error_time_s && f.first_above_s.is_some() {
                let max = f
                    .max_pct
                    .map_or(String::new(), |p| format!(", {p:.1} % at most"));
                problems.push(Problem {
                    kind: ProblemKind::ForceError,
                    message: format!(
                        "{} error after the transient above {} % of the reference for {:.1} ms in total{max} (limit {} ms)",
                        f.name,
                        limits.force_error_fraction * 100.0,
                        f.time_above_s * 1e3,
                        limits.force_error_time_s * 1e3
                    ),
                    t_s: f.first_above_s,
                });
            }
        }
        let tr = &h.tracking;
        if tr.fraction_above() > limits.tracking_error_max_fraction {
            let max = tr
                .max_error_m
                .map_or(String::new(), |m| format!(", {:.1} mm at most", m * 1e3));
            problems.push(Problem {
                kind: ProblemKind::TrackingError,
                message: format!(
                    "position error on the position-controlled axes above {:.1} mm ({} % of the {:.3} m path, at least {} mm) on {:.2} % of the steps after the transient{max} (limit {} %)",
                    tr.bound_m * 1e3,
                    limits.tracking_error_path_fraction * 100.0,
                    tr.path_length_m,
                    limits.tracking_error_floor_m * 1e3,
                    tr.fraction_above() * 100.0,
                    limits.tracking_error_max_fraction * 100.0
                ),
                t_s: tr.first_above_s,
            });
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

    /// Marks the verdict of a run that stopped at the run-time error
    /// `message` at `t_s` (s): not ok, with a [`ProblemKind::RunFailed`]
    /// problem first.
    pub fn fail(&mut self, message: String, t_s: Option<f64>) {
        self.problems.insert(
            0,
            Problem {
                kind: ProblemKind::RunFailed,
                message,
                t_s,
            },
        );
        self.ok = false;
    }

    /// The verdict of a run that failed before it could start (its
    /// simulation could not be built): only the failure.
    pub fn failed(message: String) -> Self {
        let mut h = Health::default();
        h.fail(message, None);
        h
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

#[cfg(test)]
mod tests {
    use super::*;

    fn force(time_above_s: f64) -> HealthInputs {
        HealthInputs {
            force_errors: vec![ForceErrorStats {
                name: "Fy".into(),
                max_pct: Some(40.0),
                time_above_s,
                first_above_s: Some(0.1),
            }],
            ..HealthInputs::default()
        }
    }

    fn tracking(steps_above: u64) -> HealthInputs {
        HealthInputs {
            tracking: TrackingStats {
                bound_m: 0.024,
                path_length_m: 0.24,
                steps: 1000,
                steps_above,
                max_error_m: Some(0.03),
                first_above_s: Some(0.2),
            },
            ..HealthInputs::default()
        }
    }

    fn kinds(h: &HealthInputs) -> Vec<ProblemKind> {
        Health::assess(h, &HealthParams::default())
            .problems
            .iter()
            .map(|p| p.kind)
            .collect()
    }

    #[test]
    fn the_force_rule_is_the_time_above_the_fraction() {
        assert!(kinds(&force(0.049)).is_empty());
        assert_eq!(kinds(&force(0.05)), [ProblemKind::ForceError]);
        let limits = HealthParams {
            force_error_time_s: 0.2,
            ..HealthParams::default()
        };
        assert!(Health::assess(&force(0.1), &limits).ok);
    }

    #[test]
    fn the_tracking_rule_is_the_fraction_of_steps_above_the_bound() {
        // 10 of 1000 steps is the 1 % allowed; 11 is more.
        assert!(kinds(&tracking(10)).is_empty());
        assert_eq!(kinds(&tracking(11)), [ProblemKind::TrackingError]);
        assert!(kinds(&HealthInputs::default()).is_empty());
    }

    #[test]
    fn a_failed_run_is_never_ok() {
        let mut h = Health::assess(&HealthInputs::default(), &HealthParams::default());
        assert!(h.ok);
        h.fail("diverged".into(), Some(0.3));
        assert!(!h.ok);
        assert_eq!(h.problems[0].kind, ProblemKind::RunFailed);
        assert_eq!(h.verdict(), "run_failed");
        let f = Health::failed("no twin".into());
        assert!(!f.ok && f.problems[0].message == "no twin");
    }
}
