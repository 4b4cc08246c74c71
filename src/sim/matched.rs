//! The `matched` impedance mode's twin measurement (the impedance ablation).
//!
//! A `matched` run is a fixed impedance with the dynamic mode's zeta and
//! omega_n and K_i equal to the mean |K_i| that the dynamic impedance takes
//! on the same scenario over [`MATCHED_WINDOW_S`]. [`StiffnessMean`] is the
//! recorder that measures it on the dynamic twin run: it averages |K_i| per
//! task axis over the physics steps in the window (K_i is held between
//! control updates, so this is the time average). The study layer runs the
//! twin (or reuses a dynamic run it made anyway) and hands the mean to the
//! matched run ([`super::RunOptions::matched_stiffness`]); the run's summary
//! records it as `controller.impedance.matched_stiffness`.

use crate::control::impedance::{
    ImpedanceParams, MATCHED_WINDOW_S, ScheduleParams, TASK_AXES, TASK_AXIS_NAMES,
};
use crate::scenario::Scenario;

use super::{Recorder, StepView};

/// Averages |K_i| of the controller's `K_<axis>` trace columns over a window.
pub struct StiffnessMean {
    /// Window (s).
    window: [f64; 2],
    /// Position of `K_x` .. `K_yaw` in the controller's trace values.
    columns: Option<[usize; TASK_AXES]>,
    sum: [f64; TASK_AXES],
    samples: u64,
    values: Vec<f64>,
}

impl Recorder for StiffnessMean {
    fn record(&mut self, view: &StepView) {
        if view.t < self.window[0] || view.t > self.window[1] {
            return;
        }
        let columns = *self.columns.get_or_insert_with(|| {
            let names: Vec<String> = view
                .controller
                .trace_columns()
                .iter()
                .flat_map(|g| g.names.clone())
                .collect();
            TASK_AXIS_NAMES.map(|a| {
                names
                    .iter()
                    .position(|n| *n == format!("K_{a}"))
                    .expect("the hybrid controller traces K_i per task axis")
            })
        });
        self.values.clear();
        view.controller.trace_values(&mut self.values);
        for (sum, &c) in self.sum.iter_mut().zip(&columns) {
            *sum += self.values[c].abs();
        }
        self.samples += 1;
    }
}

/// The window a scenario's twin averages over (s): [`MATCHED_WINDOW_S`]
/// cut to the run's end, or the whole run when it ends before the window
/// starts.
fn window(duration_s: f64) -> [f64; 2] {
    if duration_s > MATCHED_WINDOW_S[0] {
        [MATCHED_WINDOW_S[0], MATCHED_WINDOW_S[1].min(duration_s)]
    } else {
        [0.0, duration_s]
    }
}

impl StiffnessMean {
    /// A mean over the window of a run of `duration_s` (s).
    pub fn new(duration_s: f64) -> Self {
        Self {
            window: window(duration_s),
            columns: None,
            sum: [0.0; TASK_AXES],
            samples: 0,
            values: Vec::new(),
        }
    }

    /// The mean |K_i| per task axis of the steps seen (N/m on the
    /// translational task axes, N m/rad on the rotational ones; 0 on axes
    /// the impedance does not act on, and without steps).
    pub fn mean(&self) -> [f64; TASK_AXES] {
        let n = self.samples.max(1) as f64;
        self.sum.map(|s| s / n)
    }
}

/// The dynamic twin of a `matched` scenario: the same scenario with
/// `mode = "dynamic"` and the same constants `schedule`; `None` for a
/// scenario of another mode.
pub fn twin(scenario: &Scenario) -> Option<Scenario> {
    let schedule: ScheduleParams = match scenario.impedance() {
        ImpedanceParams::Matched(schedule) => *schedule,
        _ => return None,
    };
    let mut twin = scenario.clone();
    twin.set_impedance(ImpedanceParams::Dynamic(schedule));
    Some(twin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_is_cut_to_the_run() {
        assert_eq!(window(0.8), MATCHED_WINDOW_S);
        assert_eq!(window(2.0), MATCHED_WINDOW_S);
        assert_eq!(window(0.3), [MATCHED_WINDOW_S[0], 0.3]);
        assert_eq!(window(0.01), [0.0, 0.01]);
    }
}
