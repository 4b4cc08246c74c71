//! The thresholds of the health verdict: the scenario's optional `[health]`
//! table. The verdict itself ([`crate::sim::health`]) reads a run's
//! statistics against them; they change no trace, only what is called
//! healthy.

use serde::{Deserialize, Serialize};

use crate::params::{ParamError, check_positive};

/// The health thresholds: `[health]`. Every default is the rule docs/outputs.md
/// states; each bound says why it has its value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HealthParams {
    /// Largest fraction of physics steps after first contact with no pad
    /// point in contact (default 0.01): the paper's wipes keep contact
    /// throughout; brief lift-offs at the first touch stay well below it.
    pub contact_loss_max_fraction: f64,
    /// Largest fraction of physics steps with a torque command clipped to
    /// the effort limits (default 0.01).
    pub torque_saturation_max_fraction: f64,
    /// Largest fraction of control updates whose IK failed (default 0.01).
    pub ik_failure_max_fraction: f64,
    /// A controlled force's error is out of bounds above this fraction of
    /// |reference| (default 0.25): a quarter of the force lost or added is
    /// no longer the force asked for, while the paper's wipes stay within
    /// a few % once their start is over.
    pub force_error_fraction: f64,
    /// Total time after the transient that a controlled force may spend
    /// out of bounds ([`Self::force_error_fraction`]) before the run is
    /// unhealthy (s, default 0.05): the start's spikes last a few ms each,
    /// a sag that stays lasts for the rest of the wipe.
    pub force_error_time_s: f64,
    /// The tracking bound as a fraction of the task's path length (default
    /// 0.1): a tool a tenth of its path behind or beside the reference has
    /// not done the path ([`Self::tracking_bound_m`]).
    pub tracking_error_path_fraction: f64,
    /// The tracking bound's floor (m, default 0.005): below a few mm the
    /// bound would judge the contact's own compliance on a short path.
    pub tracking_error_floor_m: f64,
    /// Largest fraction of the steps after the transient whose position
    /// error along the position-controlled axes exceeds the tracking bound
    /// (default 0.01).
    pub tracking_error_max_fraction: f64,
}

impl Default for HealthParams {
    fn default() -> Self {
        Self {
            contact_loss_max_fraction: 0.01,
            torque_saturation_max_fraction: 0.01,
            ik_failure_max_fraction: 0.01,
            force_error_fraction: 0.25,
            force_error_time_s: 0.05,
            tracking_error_path_fraction: 0.1,
            tracking_error_floor_m: 0.005,
            tracking_error_max_fraction: 0.01,
        }
    }
}

impl HealthParams {
    /// The tracking bound (m) of a task whose path is `path_length_m` long:
    /// `max(tracking_error_path_fraction * path_length_m, tracking_error_floor_m)`.
    pub fn tracking_bound_m(&self, path_length_m: f64) -> f64 {
        (self.tracking_error_path_fraction * path_length_m).max(self.tracking_error_floor_m)
    }

    /// Checks every threshold: fractions finite and in [0, 1] (the force
    /// fraction finite and > 0), the time finite and >= 0, the floor
    /// finite and > 0. Errors name `health.KEY`.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (key, v) in [
            ("contact_loss_max_fraction", self.contact_loss_max_fraction),
            (
                "torque_saturation_max_fraction",
                self.torque_saturation_max_fraction,
            ),
            ("ik_failure_max_fraction", self.ik_failure_max_fraction),
            (
                "tracking_error_path_fraction",
                self.tracking_error_path_fraction,
            ),
            (
                "tracking_error_max_fraction",
                self.tracking_error_max_fraction,
            ),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(ParamError::new(
                    format!("health.{key}"),
                    format!("{v:?}"),
                    "a fraction between 0 and 1",
                ));
            }
        }
        check_positive("health.force_error_fraction", self.force_error_fraction)?;
        let t = self.force_error_time_s;
        if !(t.is_finite() && t >= 0.0) {
            return Err(ParamError::new(
                "health.force_error_time_s",
                format!("{t:?}"),
                "finite and >= 0 s",
            ));
        }
        check_positive("health.tracking_error_floor_m", self.tracking_error_floor_m)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_the_bound_has_its_floor() {
        let h = HealthParams::default();
        assert_eq!(h.validate(), Ok(()));
        assert_eq!(h.tracking_bound_m(0.24), 0.1 * 0.24);
        assert_eq!(h.tracking_bound_m(0.01), h.tracking_error_floor_m);
    }

    #[test]
    fn bad_thresholds_name_their_key() {
        let bad = |h: HealthParams| h.validate().map_err(|e| e.key);
        let d = HealthParams::default;
        assert_eq!(
            bad(HealthParams {
                contact_loss_max_fraction: 1.5,
                ..d()
            }),
            Err("health.contact_loss_max_fraction".into())
        );
        assert_eq!(
            bad(HealthParams {
                force_error_fraction: 0.0,
                ..d()
            }),
            Err("health.force_error_fraction".into())
        );
        assert_eq!(
            bad(HealthParams {
                force_error_time_s: f64::NAN,
                ..d()
            }),
            Err("health.force_error_time_s".into())
        );
        assert_eq!(
            bad(HealthParams {
                tracking_error_floor_m: -1.0,
                ..d()
            }),
            Err("health.tracking_error_floor_m".into())
        );
    }
}
