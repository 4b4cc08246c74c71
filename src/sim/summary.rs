//! The run's summary (`summary.json` less the provenance keys): contact and
//! saturation statistics, manipulability, the controller's diagnostics and
//! the error metrics of every channel, gathered by [`MetricsRecorder`].

use serde::{Deserialize, Serialize};

use super::health::{ForceErrorStats, Health, HealthInputs, LinkInSurface, TrackingStats};
use super::{Recorder, Simulation, StepView};
use crate::control::ControllerStats;
use crate::control::impedance::ImpedanceStats;
use crate::health_limits::HealthParams;
use crate::kinematics::{manipulability, tool_jacobian_from};
use crate::math::{Mat3, Vec3};
use crate::metrics::{Channel, ChannelMetrics, ChannelRecorder, MetricsParams};
use crate::scenario::Scenario;

/// What a run reports besides its trace (`summary.json` without the
/// provenance keys the CLI adds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSummary {
    /// Physics steps.
    pub steps: u64,
    /// Physics step (s).
    pub dt: f64,
    /// Control period (s).
    pub control_dt: f64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall-clock time of the simulation loop alone (s).
    pub wall_time_s: f64,
    /// Time of first contact (s), if any.
    pub first_contact_s: Option<f64>,
    /// Fraction of physics steps after first contact with no point in
    /// contact; null when the pad never touched a surface.
    pub contact_loss_fraction: Option<f64>,
    /// Fraction of physics steps whose commanded torque was clipped to the effort limits.
    pub torque_saturation_fraction: f64,
    /// Smallest `sqrt(det(J J^T))` of the tool Jacobian over the run.
    pub min_manipulability: f64,
    /// Impedance statistics (mode, K/C/M ranges, regulariser activity).
    pub impedance: ImpedanceStats,
    /// Controller diagnostics (IK).
    pub controller: ControllerStats,
    /// Error metrics per channel, in the order of [`Channel::ALL`].
    pub metrics: ChannelTable,
    /// The position tracking after the transient, against the health's bound.
    pub tracking: TrackingStats,
    /// The health verdict read off the numbers above ([`Health::assess`]).
    pub health: Health,
}

/// The metrics of every channel, serialised as a JSON object keyed by
/// channel name in the order of [`Channel::ALL`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelTable(pub Vec<(Channel, ChannelMetrics)>);

impl ChannelTable {
    /// The metrics of one channel.
    pub fn get(&self, channel: Channel) -> Option<&ChannelMetrics> {
        self.0.iter().find(|(c, _)| *c == channel).map(|(_, m)| m)
    }
}

impl Serialize for ChannelTable {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (channel, m) in &self.0 {
            map.serialize_entry(channel.name(), m)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for ChannelTable {
    /// The channels by name, put back in the order of [`Channel::ALL`]; an
    /// unknown channel name is refused.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let named = std::collections::BTreeMap::<String, ChannelMetrics>::deserialize(d)?;
        let mut table = named
            .into_iter()
            .map(|(name, m)| {
                Channel::from_name(&name).map(|c| (c, m)).ok_or_else(|| {
                    serde::de::Error::custom(format!("metrics.{name}: not a channel"))
                })
            })
            .collect::<Result<Vec<_>, D::Error>>()?;
        table.sort_by_key(|(c, _)| c.index());
        Ok(ChannelTable(table))
    }
}

/// Gathers the summary's statistics at every physics step, in memory
/// bounded by the run's length (see [`ChannelRecorder`]).
pub struct MetricsRecorder {
    channels: Vec<ChannelRecorder>,
    transient_s: f64,
    first_contact: Option<f64>,
    after_contact_steps: u64,
    lost_steps: u64,
    min_manipulability: f64,
    first_loss: Option<f64>,
    first_saturation: Option<f64>,
    first_non_finite: Option<f64>,
    /// Links found inside surfaces: (shape index, surface index, record).
    links: Vec<(usize, usize, LinkInSurface)>,
    /// The position-controlled tool axes (x, y, z).
    position_axes: [bool; 3],
    tracking: TrackingStats,
}

impl MetricsRecorder {
    /// A recorder for a run of `steps` physics steps with the metric windows
    /// `metrics`, the default health thresholds and no path to track (a
    /// tracking bound of the floor, every axis position-controlled).
    pub fn new(steps: u64, metrics: &MetricsParams) -> Self {
        Self::with_limits(steps, metrics, &HealthParams::default(), 0.0, [true; 3])
    }

    /// The recorder of a run of `scenario` of `steps` physics steps: its
    /// metric windows, its health thresholds, its path and its axes.
    pub fn for_scenario(steps: u64, scenario: &Scenario) -> Self {
        Self::with_limits(
            steps,
            scenario.metrics(),
            scenario.health(),
            scenario.task().path_length_m(),
            scenario.axes.force.map(|f| !f),
        )
    }

    fn with_limits(
        steps: u64,
        metrics: &MetricsParams,
        health: &HealthParams,
        path_length_m: f64,
        position_axes: [bool; 3],
    ) -> Self {
        // One sample per step plus the initial state.
        let max_samples = usize::try_from(steps.saturating_add(1)).unwrap_or(usize::MAX);
        Self {
            channels: Channel::ALL
                .iter()
                .map(|_| {
                    ChannelRecorder::new(
                        max_samples,
                        metrics.late_window_s,
                        health.force_error_fraction * 100.0,
                    )
                })
                .collect(),
            transient_s: metrics.transient_s,
            first_contact: None,
            after_contact_steps: 0,
            lost_steps: 0,
            min_manipulability: f64::INFINITY,
            first_loss: None,
            first_saturation: None,
            first_non_finite: None,
            links: Vec::new(),
            position_axes,
            tracking: TrackingStats {
                bound_m: health.tracking_bound_m(path_length_m),
                path_length_m,
                ..TrackingStats::default()
            },
        }
    }

    /// Counts one after-transient step's tracking: `e_w` is the position
    /// error (m, world) and `r` the compliance frame, the measured tool axes
    /// in world, where the controller selects its position axes.
    fn track(&mut self, t: f64, e_w: Vec3, r: &Mat3) {
        let e_tool = r.transpose() * e_w;
        let e = (0..3)
            .filter(|&i| self.position_axes[i])
            .map(|i| e_tool[i] * e_tool[i])
            .sum::<f64>()
            .sqrt();
        let tr = &mut self.tracking;
        tr.steps += 1;
        // `f64::max` skips NaN; a NaN error counts as above the bound.
        tr.max_error_m = Some(tr.max_error_m.map_or(e, |m| m.max(e)));
        if e.is_nan() || e > tr.bound_m {
            tr.steps_above += 1;
            tr.first_above_s.get_or_insert(t);
        }
    }

    /// The first time (s) counted as after the transient: first contact
    /// plus `transient_s`, or `transient_s` from t = 0 while (and if) the pad
    /// has not touched.
    fn transient_end(&self) -> f64 {
        self.first_contact.unwrap_or(0.0) + self.transient_s
    }

    /// Time of first contact (s), if any so far.
    pub fn first_contact_s(&self) -> Option<f64> {
        self.first_contact
    }

    /// The summary of the finished `sim` of `scenario`; `wall_time_s` is the
    /// loop's wall-clock time (s).
    pub fn finish(&self, sim: &Simulation, scenario: &Scenario, wall_time_s: f64) -> RunSummary {
        let dt = scenario.dt();
        let steps = sim.world().step_count();
        let axes = scenario.axes;
        let controlled = |c: Channel| {
            let i = c.index();
            match i {
                0..3 => !axes.force[i],
                3..6 => !axes.moment[i - 3],
                6..9 => axes.force[i - 6],
                _ => axes.moment[i - 9],
            }
        };
        let metrics = ChannelTable(
            Channel::ALL
                .iter()
                .zip(&self.channels)
                .map(|(&c, rec)| (c, rec.finish(controlled(c), c.unit(), c.is_wrench())))
                .collect(),
        );
        let diagnostics = sim.controller().diagnostics();
        let force_errors = metrics
            .0
            .iter()
            .enumerate()
            .filter(|(i, (c, m))| (6..9).contains(i) && m.controlled && c.is_wrench())
            .map(|(i, (c, m))| ForceErrorStats {
                name: c.name().to_string(),
                max_pct: m.max_abs_error_after_transient_pct,
                time_above_s: self.channels[i].samples_above_alarm() as f64 * dt,
                first_above_s: self.channels[i].first_time_above_alarm(),
            })
            .collect();
        let contact_loss_fraction = self
            .first_contact
            .map(|_| self.lost_steps as f64 / self.after_contact_steps.max(1) as f64);
        let torque_saturation_fraction = sim.world().clipped_steps() as f64 / steps.max(1) as f64;
        let health = Health::assess(
            &HealthInputs {
                contact_loss_fraction,
                first_contact_loss_s: self.first_loss,
                torque_saturation_fraction,
                first_saturation_s: self.first_saturation,
                updates: diagnostics.stats.updates,
                ik_failures: diagnostics.stats.ik_failures,
                force_errors,
                tracking: self.tracking.clone(),
                first_non_finite_s: self.first_non_finite,
                links_in_surfaces: self.links.iter().map(|(_, _, l)| l.clone()).collect(),
            },
            scenario.health(),
        );
        RunSummary {
            steps,
            dt,
            control_dt: scenario.control_dt_s(),
            sim_time_s: steps as f64 * dt,
            wall_time_s,
            first_contact_s: self.first_contact,
            contact_loss_fraction,
            torque_saturation_fraction,
            min_manipulability: self.min_manipulability,
            impedance: diagnostics.impedance,
            controller: diagnostics.stats,
            metrics,
            tracking: self.tracking.clone(),
            health,
        }
    }
}

impl Recorder for MetricsRecorder {
    fn record(&mut self, view: &StepView) {
        let n_contact = view.world.contact().n_contact;
        if n_contact > 0 && self.first_contact.is_none() {
            self.first_contact = Some(view.t);
            // The window now starts transient_s after this contact: what was
            // counted from t = 0 (a run that never touches) no longer is.
            self.channels
                .iter_mut()
                .for_each(ChannelRecorder::restart_after);
            self.tracking = TrackingStats {
                bound_m: self.tracking.bound_m,
                path_length_m: self.tracking.path_length_m,
                ..TrackingStats::default()
            };
        }
        if self.first_contact.is_some() {
            self.after_contact_steps += 1;
            if n_contact == 0 {
                self.lost_steps += 1;
                self.first_loss.get_or_insert(view.t);
            }
        }
        if self.first_non_finite.is_none() && view.tau_cmd.iter().any(|x| !x.is_finite()) {
            self.first_non_finite = Some(view.t);
        }
        if self.first_saturation.is_none() && view.world.clip_torque(view.tau_cmd) != *view.tau_cmd
        {
            self.first_saturation = Some(view.t);
        }
        for hit in view.world.link_hits() {
            match self
                .links
                .iter_mut()
                .find(|(k, j, _)| (*k, *j) == (hit.link, hit.surface))
            {
                Some((_, _, l)) => {
                    l.max_depth_m = l.max_depth_m.max(hit.depth_m);
                    l.steps += 1;
                }
                None => self.links.push((
                    hit.link,
                    hit.surface,
                    LinkInSurface {
                        link: view.world.link_check().link_name(hit.link).to_string(),
                        surface: view.world.surfaces()[hit.surface].name().to_string(),
                        first_s: view.t,
                        max_depth_m: hit.depth_m,
                        steps: 1,
                    },
                )),
            }
        }
        self.min_manipulability = self
            .min_manipulability
            .min(manipulability(&tool_jacobian_from(view.world.poses())));
        let o = view.observation;
        let after_transient = view.t >= self.transient_end();
        for (i, rec) in self.channels.iter_mut().enumerate() {
            rec.push(view.t, o.error[i], o.reference[i], after_transient);
        }
        if after_transient {
            let e_w = Vec3::new(o.error[0], o.error[1], o.error[2]);
            self.track(view.t, e_w, &view.world.poses().tool.rotation);
        }
    }
}
