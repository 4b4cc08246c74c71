//! Impedance on the force- and moment-controlled axes (paper Section 4).
//!
//! Per task axis i (x, y, z, roll, pitch, yaw in the task frame), the force
//! or moment error `F_err,i` drives a displacement `x_e,i` through
//!
//! `M_i x_e'' + C_i x_e' + K_i x_e = F_err,i`,
//!
//! and `x_e` is added to the virtual target of that axis (m or rad). Three
//! modes:
//! - `none`: `x_e = 0`.
//! - `fixed`: constant `K_i, C_i, M_i`; the default is the paper's Table 5,
//!   K = (0, 1e4, 0, 1e4, 0, 1e4), C = (0, 1, 0, 1, 0, 1), M = (0, 10, 0, 1, 0, 1).
//! - `dynamic` (Sections 4.2-4.3): `K_i = K s_i`, `M_i = K_i / w_n^2`,
//!   `C_i = 2 zeta K_i / w_n`, where `s = D J^T a` is computed by the
//!   controller from the estimated joint accelerations. The literal formula
//!   lets `s_i` cross zero (the paper's Figures 16-18 show K_i, C_i, M_i going
//!   negative), which makes `M_i` vanish and the filter divide by ~0. This
//!   project's regularisation: `s_i` is replaced by `max(|s_i|, s_floor)`
//!   (a floor on the magnitude, sign dropped), with `s_floor` a scenario
//!   parameter; the fraction of steps where the floor is active is reported.
//!
//! The filter is integrated with semi-implicit Euler at the control period.

use serde::{Deserialize, Serialize};

use crate::params::{ParamError, check_nonneg, check_positive};

/// Number of task axes (x, y, z, roll, pitch, yaw).
pub const TASK_AXES: usize = 6;

/// Names of the task axes, in order.
pub const TASK_AXIS_NAMES: [&str; TASK_AXES] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// Impedance mode and its constants: the scenario's `[impedance]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "lowercase", deny_unknown_fields)]
pub enum ImpedanceParams {
    /// No impedance correction.
    None,
    /// Constant impedance (paper Table 5 by default).
    Fixed {
        /// K_i per axis (N/m for x, y, z; N m/rad for roll, pitch, yaw).
        #[serde(default = "table5_stiffness")]
        stiffness: [f64; TASK_AXES],
        /// C_i per axis (N s/m; N m s/rad).
        #[serde(default = "table5_damping")]
        damping: [f64; TASK_AXES],
        /// M_i per axis (kg; kg m^2).
        #[serde(default = "table5_inertia")]
        inertia: [f64; TASK_AXES],
    },
    /// Dynamic impedance, Sections 4.2-4.3.
    Dynamic(ScheduleParams),
    /// A fixed impedance matched to the dynamic one (the impedance ablation):
    /// the dynamic mode's zeta and omega_n, with K_i the mean |K_i| that a
    /// dynamic run of the same scenario (its twin, run first) takes over
    /// [`MATCHED_WINDOW_S`]. It answers whether the scheduling adds anything
    /// beyond good damping.
    Matched(ScheduleParams),
}

/// The dynamic schedule's constants: the `[impedance]` keys of the modes
/// `dynamic` and `matched`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleParams {
    /// Design constant K in `K_i = K s_i` (1/m with the default schedule; default 1e5).
    #[serde(default = "default_design_gain")]
    pub design_gain: f64,
    /// Damping ratio zeta of the impedance poles (default 0.7).
    #[serde(default = "default_zeta")]
    pub zeta: f64,
    /// Natural frequency w_n of the impedance poles (rad/s, default 60).
    #[serde(default = "default_omega_n")]
    pub omega_n: f64,
    /// Floor on |s_i| (units of s: N or N m for `inverse_transpose`,
    /// N m rad/s^2-like for `literal`; see the controller docs; default
    /// 0.01), so that K_i >= K s_floor > 0.
    #[serde(default = "default_s_floor")]
    pub s_floor: f64,
    /// The joint quantity the schedule reads: `velocity` (default; the
    /// ramp of the paper's final-value derivation, Section 4.2) or
    /// `acceleration` (the word beside it, read literally).
    #[serde(default)]
    pub s_source: ScheduleSource,
    /// How the joint quantity maps to task axes: `inverse_transpose`
    /// (default; s = J^-T D u, the joint viscous torque seen at the tool,
    /// per axis of the tool frame) or `literal` (component i of D J^T u
    /// drives task axis i).
    #[serde(default)]
    pub s_map: ScheduleMap,
}

impl Default for ScheduleParams {
    fn default() -> Self {
        Self {
            design_gain: DEFAULT_DESIGN_GAIN,
            zeta: DEFAULT_ZETA,
            omega_n: DEFAULT_OMEGA_N,
            s_floor: DEFAULT_S_FLOOR,
            s_source: ScheduleSource::default(),
            s_map: ScheduleMap::default(),
        }
    }
}

/// The window over which a `matched` run averages its dynamic twin's |K_i|
/// (s): from the end of the paper's transient to the end of its wipe.
pub const MATCHED_WINDOW_S: [f64; 2] = [0.05, 0.8];

/// The joint quantity `u` the dynamic schedule reads (`impedance.s_source`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScheduleSource {
    /// Measured joint rates q' (rad/s).
    #[default]
    Velocity,
    /// Low-passed estimated joint accelerations (rad/s^2).
    Acceleration,
}

/// How `u` maps to task axes (`impedance.s_map`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScheduleMap {
    /// s = J^-T D u in world axes, then expressed in tool axes (force rows
    /// N, moment rows N m for u = q').
    #[default]
    InverseTranspose,
    /// s_i = (D ⊙ (J^T u))_i, component i driving task axis i.
    Literal,
}

fn table5_stiffness() -> [f64; TASK_AXES] {
    [0.0, 1e4, 0.0, 1e4, 0.0, 1e4]
}
fn table5_damping() -> [f64; TASK_AXES] {
    [0.0, 1.0, 0.0, 1.0, 0.0, 1.0]
}
fn table5_inertia() -> [f64; TASK_AXES] {
    [0.0, 10.0, 0.0, 1.0, 0.0, 1.0]
}
fn default_design_gain() -> f64 {
    DEFAULT_DESIGN_GAIN
}
fn default_zeta() -> f64 {
    DEFAULT_ZETA
}
fn default_omega_n() -> f64 {
    DEFAULT_OMEGA_N
}
fn default_s_floor() -> f64 {
    DEFAULT_S_FLOOR
}

/// Default design constant K (1/m with the default schedule): the inverse
/// of the designed steady-state offset (docs/paper-config.md).
pub const DEFAULT_DESIGN_GAIN: f64 = 1e5;
/// Default damping ratio of the impedance poles (docs/paper-config.md).
pub const DEFAULT_ZETA: f64 = 0.7;
/// Default natural frequency of the impedance poles (rad/s; docs/paper-config.md).
pub const DEFAULT_OMEGA_N: f64 = 60.0;
/// Default floor on |s_i| (docs/paper-config.md).
pub const DEFAULT_S_FLOOR: f64 = 0.01;

impl Default for ImpedanceParams {
    fn default() -> Self {
        ImpedanceParams::Fixed {
            stiffness: table5_stiffness(),
            damping: table5_damping(),
            inertia: table5_inertia(),
        }
    }
}

impl ImpedanceParams {
    /// The table of `mode` with every constant at its documented default:
    /// Table 5 for `fixed`, the schedule's defaults for `dynamic` and
    /// `matched` (what `[impedance] mode = "..."` alone gives).
    pub fn defaults_of(mode: ImpedanceMode) -> Self {
        match mode {
            ImpedanceMode::None => ImpedanceParams::None,
            ImpedanceMode::Fixed => ImpedanceParams::default(),
            ImpedanceMode::Dynamic => ImpedanceParams::Dynamic(ScheduleParams::default()),
            ImpedanceMode::Matched => ImpedanceParams::Matched(ScheduleParams::default()),
        }
    }

    /// The mode's name as written in scenario files.
    pub fn mode_name(&self) -> &'static str {
        self.mode().as_str()
    }

    /// The schedule's constants (modes `dynamic` and `matched`).
    pub fn schedule(&self) -> Option<&ScheduleParams> {
        match self {
            ImpedanceParams::Dynamic(p) | ImpedanceParams::Matched(p) => Some(p),
            ImpedanceParams::None | ImpedanceParams::Fixed { .. } => None,
        }
    }

    /// Checks every constant: finite and non-negative; the dynamic
    /// constants positive. Keys are dotted scenario keys (`impedance.zeta`).
    pub fn validate(&self) -> Result<(), ParamError> {
        let check = |key: String, v: f64, positive: bool| {
            if positive {
                check_positive(&key, v).map(|_| ())
            } else {
                check_nonneg(&key, v).map(|_| ())
            }
        };
        match self {
            ImpedanceParams::None => Ok(()),
            ImpedanceParams::Fixed {
                stiffness,
                damping,
                inertia,
            } => {
                for (name, values) in [
                    ("stiffness", stiffness),
                    ("damping", damping),
                    ("inertia", inertia),
                ] {
                    for (i, &v) in values.iter().enumerate() {
                        check(format!("impedance.{name}[{i}]"), v, false)?;
                    }
                }
                Ok(())
            }
            ImpedanceParams::Dynamic(p) | ImpedanceParams::Matched(p) => {
                check("impedance.design_gain".into(), p.design_gain, true)?;
                check("impedance.zeta".into(), p.zeta, true)?;
                check("impedance.omega_n".into(), p.omega_n, true)?;
                check("impedance.s_floor".into(), p.s_floor, true)
            }
        }
    }
}

/// Running statistics of the impedance over a run, reported in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceStats {
    /// The mode.
    pub mode: String,
    /// Control updates made.
    pub updates: u64,
    /// Per axis: fraction of updates where the dynamic floor on |s_i| was
    /// active (0 for other modes).
    pub floor_active_fraction: [f64; TASK_AXES],
    /// Per axis: smallest and largest K_i seen.
    pub stiffness_range: [[f64; 2]; TASK_AXES],
    /// Per axis: smallest and largest C_i seen.
    pub damping_range: [[f64; 2]; TASK_AXES],
    /// Per axis: smallest and largest M_i seen.
    pub inertia_range: [[f64; 2]; TASK_AXES],
    /// Per axis: smallest and largest raw s_i = (D J^T a)_i before regularisation.
    pub s_raw_range: [[f64; 2]; TASK_AXES],
    /// Mode `matched`: the twin's mean |K_i| per axis over
    /// [`MATCHED_WINDOW_S`], the constant K_i this run used (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub matched_stiffness: Option<[f64; TASK_AXES]>,
}

/// The impedance filter's state.
#[derive(Debug, Clone)]
pub struct Impedance {
    params: ImpedanceParams,
    /// Axes the filter acts on (force- and moment-controlled).
    active: [bool; TASK_AXES],
    x: [f64; TASK_AXES],
    xd: [f64; TASK_AXES],
    k: [f64; TASK_AXES],
    c: [f64; TASK_AXES],
    m: [f64; TASK_AXES],
    updates: u64,
    floor_active: [u64; TASK_AXES],
    ranges: [[[f64; 2]; TASK_AXES]; 4],
    matched_stiffness: Option<[f64; TASK_AXES]>,
}

fn widen(range: &mut [f64; 2], v: f64) {
    range[0] = range[0].min(v);
    range[1] = range[1].max(v);
}

/// C_i and M_i of a stiffness K_i with the poles (zeta, omega_n):
/// `M_i = K_i / omega_n^2`, `C_i = 2 zeta K_i / omega_n`.
fn with_poles(k: f64, p: &ScheduleParams) -> (f64, f64) {
    (2.0 * p.zeta * k / p.omega_n, k / (p.omega_n * p.omega_n))
}

impl Impedance {
    /// A filter at rest acting on the `active` axes. In mode `matched`,
    /// `matched_stiffness` is the twin's mean |K_i| (see [`MATCHED_WINDOW_S`];
    /// `sim::build` measures it); the other modes ignore it.
    pub fn new(
        params: ImpedanceParams,
        active: [bool; TASK_AXES],
        matched_stiffness: Option<[f64; TASK_AXES]>,
    ) -> Self {
        let zero = [0.0; TASK_AXES];
        let matched_stiffness =
            matched_stiffness.filter(|_| matches!(params, ImpedanceParams::Matched(_)));
        let (k, c, m) = match (&params, matched_stiffness) {
            (
                ImpedanceParams::Fixed {
                    stiffness,
                    damping,
                    inertia,
                },
                _,
            ) => (*stiffness, *damping, *inertia),
            (ImpedanceParams::Matched(p), Some(k)) => {
                let poles = k.map(|k| with_poles(k, p));
                (k, poles.map(|(c, _)| c), poles.map(|(_, m)| m))
            }
            _ => (zero, zero, zero),
        };
        Self {
            params,
            active,
            x: [0.0; TASK_AXES],
            xd: [0.0; TASK_AXES],
            k,
            c,
            m,
            updates: 0,
            floor_active: [0; TASK_AXES],
            ranges: [[[f64::INFINITY, f64::NEG_INFINITY]; TASK_AXES]; 4],
            matched_stiffness,
        }
    }

    /// Whether the mode needs `s` each update.
    pub fn is_dynamic(&self) -> bool {
        matches!(self.params, ImpedanceParams::Dynamic(_))
    }

    /// The schedule's source and map (dynamic mode only).
    pub fn schedule(&self) -> Option<(ScheduleSource, ScheduleMap)> {
        match &self.params {
            ImpedanceParams::Dynamic(p) => Some((p.s_source, p.s_map)),
            _ => None,
        }
    }

    /// Current K_i, C_i, M_i per axis (0 on inactive axes and in mode `none`).
    pub fn coefficients(&self) -> ([f64; TASK_AXES], [f64; TASK_AXES], [f64; TASK_AXES]) {
        let mask =
            |v: [f64; TASK_AXES]| std::array::from_fn(|i| if self.active[i] { v[i] } else { 0.0 });
        (mask(self.k), mask(self.c), mask(self.m))
    }

    /// Advances the filter by `dt` (s) with the error `f_err` (N or N m per
    /// task axis) and, in dynamic mode, the raw `s_raw = D J^T a`. Returns the
    /// displacement `x_e` (m or rad per task axis; 0 on inactive axes).
    // Several per-axis arrays are indexed together: a range loop reads best.
    #[allow(clippy::needless_range_loop)]
    pub fn update(
        &mut self,
        f_err: &[f64; TASK_AXES],
        s_raw: &[f64; TASK_AXES],
        dt: f64,
    ) -> [f64; TASK_AXES] {
        self.updates += 1;
        if let ImpedanceParams::Dynamic(p) = &self.params {
            for i in 0..TASK_AXES {
                let s = if s_raw[i].abs() < p.s_floor {
                    if self.active[i] {
                        self.floor_active[i] += 1;
                    }
                    p.s_floor
                } else {
                    s_raw[i].abs()
                };
                self.k[i] = p.design_gain * s;
                (self.c[i], self.m[i]) = with_poles(self.k[i], p);
                widen(&mut self.ranges[3][i], s_raw[i]);
            }
        }
        if matches!(self.params, ImpedanceParams::None) {
            return [0.0; TASK_AXES];
        }
        for i in 0..TASK_AXES {
            if !self.active[i] {
                continue;
            }
            let (k, c, m) = (self.k[i], self.c[i], self.m[i]);
            widen(&mut self.ranges[0][i], k);
            widen(&mut self.ranges[1][i], c);
            widen(&mut self.ranges[2][i], m);
            if m > 0.0 {
                let acc = (f_err[i] - c * self.xd[i] - k * self.x[i]) / m;
                self.xd[i] += acc * dt;
                self.x[i] += self.xd[i] * dt;
            } else if c > 0.0 {
                self.xd[i] = (f_err[i] - k * self.x[i]) / c;
                self.x[i] += self.xd[i] * dt;
            } else if k > 0.0 {
                self.x[i] = f_err[i] / k;
                self.xd[i] = 0.0;
            }
        }
        self.x
    }

    /// Statistics so far.
    pub fn stats(&self) -> ImpedanceStats {
        let n = self.updates.max(1) as f64;
        let range = |r: &[[f64; 2]; TASK_AXES]| {
            std::array::from_fn(|i| if r[i][0] <= r[i][1] { r[i] } else { [0.0, 0.0] })
        };
        ImpedanceStats {
            mode: self.params.mode_name().to_string(),
            updates: self.updates,
            floor_active_fraction: std::array::from_fn(|i| self.floor_active[i] as f64 / n),
            stiffness_range: range(&self.ranges[0]),
            damping_range: range(&self.ranges[1]),
            inertia_range: range(&self.ranges[2]),
            s_raw_range: range(&self.ranges[3]),
            matched_stiffness: self.matched_stiffness,
        }
    }
}

/// An impedance mode without its constants: the `mode` key of the
/// scenario's `[impedance]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ImpedanceMode {
    /// No impedance correction.
    None,
    /// Constant impedance.
    Fixed,
    /// Dynamic impedance (paper Sections 4.2-4.3).
    Dynamic,
    /// Fixed impedance matched to a dynamic twin run (the ablation).
    Matched,
}

impl ImpedanceMode {
    /// Every mode, in the order none, fixed, dynamic, matched.
    pub const ALL: [ImpedanceMode; 4] = [
        ImpedanceMode::None,
        ImpedanceMode::Fixed,
        ImpedanceMode::Dynamic,
        ImpedanceMode::Matched,
    ];

    /// The mode as the scenario file spells it (`none`, `fixed`, `dynamic`,
    /// `matched`).
    pub fn as_str(self) -> &'static str {
        match self {
            ImpedanceMode::None => "none",
            ImpedanceMode::Fixed => "fixed",
            ImpedanceMode::Dynamic => "dynamic",
            ImpedanceMode::Matched => "matched",
        }
    }
}

impl std::fmt::Display for ImpedanceMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl ImpedanceParams {
    /// The mode of these parameters.
    pub fn mode(&self) -> ImpedanceMode {
        match self {
            ImpedanceParams::None => ImpedanceMode::None,
            ImpedanceParams::Fixed { .. } => ImpedanceMode::Fixed,
            ImpedanceParams::Dynamic(_) => ImpedanceMode::Dynamic,
            ImpedanceParams::Matched(_) => ImpedanceMode::Matched,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Agreement between the filter and its closed-form solution, relative to
    /// the final displacement: semi-implicit Euler is first order, and
    /// w_n dt = 5e-4 here.
    const STEP_RESPONSE_REL_TOL: f64 = 2e-3;
    /// Settled displacement against F / K after 2 s (m).
    const SETTLED_TOL_M: f64 = 1e-9;
    /// K_i, C_i, M_i against their formulas (relative).
    const COEFFICIENT_REL_TOL: f64 = 1e-14;

    #[test]
    fn fixed_filter_settles_at_force_over_stiffness() {
        let params = ImpedanceParams::Fixed {
            stiffness: [0.0, 1e4, 0.0, 0.0, 0.0, 0.0],
            damping: [0.0, 200.0, 0.0, 0.0, 0.0, 0.0],
            inertia: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        };
        let mut imp = Impedance::new(params, [false, true, false, false, false, false], None);
        let f = [0.0, 10.0, 0.0, 0.0, 0.0, 0.0];
        let mut x = [0.0; TASK_AXES];
        for _ in 0..20000 {
            x = imp.update(&f, &[0.0; TASK_AXES], 1e-4);
        }
        assert!((x[1] - 10.0 / 1e4).abs() < SETTLED_TOL_M);
        assert_eq!(x[0], 0.0);
    }

    #[test]
    fn dynamic_filter_matches_second_order_step_response() {
        // With constant s the filter is x'' + 2 zeta wn x' + wn^2 x = wn^2 F / (K s):
        // a second-order step response with the poles (zeta, wn).
        let (kd, zeta, wn) = (4e5, 0.5, 50.0);
        let s = 0.05;
        let params = ImpedanceParams::Dynamic(ScheduleParams {
            design_gain: kd,
            zeta,
            omega_n: wn,
            s_floor: 1e-3,
            s_source: ScheduleSource::Velocity,
            s_map: ScheduleMap::InverseTranspose,
        });
        let mut imp = Impedance::new(params, [false, true, false, false, false, false], None);
        let f = 10.0;
        let x_inf = f / (kd * s);
        let dt = 1e-5;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        for k in 1..=40000 {
            let x = imp.update(
                &[0.0, f, 0.0, 0.0, 0.0, 0.0],
                &[0.0, s, 0.0, 0.0, 0.0, 0.0],
                dt,
            )[1];
            let t = k as f64 * dt;
            let exact = x_inf
                * (1.0
                    - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin()));
            assert!(
                (x - exact).abs() < STEP_RESPONSE_REL_TOL * x_inf,
                "t = {t}: {x} vs {exact}"
            );
        }
        let (k, c, m) = imp.coefficients();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(k[1], kd * s) < COEFFICIENT_REL_TOL);
        assert!(rel(m[1], kd * s / (wn * wn)) < COEFFICIENT_REL_TOL);
        assert!(rel(c[1], 2.0 * zeta * kd * s / wn) < COEFFICIENT_REL_TOL);
    }

    #[test]
    fn dynamic_floor_is_counted() {
        let params = ImpedanceParams::Dynamic(ScheduleParams {
            design_gain: 1e5,
            zeta: 0.7,
            omega_n: 50.0,
            s_floor: 0.01,
            s_source: ScheduleSource::Velocity,
            s_map: ScheduleMap::InverseTranspose,
        });
        let mut imp = Impedance::new(params, [false, true, false, false, false, false], None);
        imp.update(&[0.0; TASK_AXES], &[0.0, 0.001, 0.0, 0.0, 0.0, 0.0], 1e-4);
        imp.update(&[0.0; TASK_AXES], &[0.0, -0.02, 0.0, 0.0, 0.0, 0.0], 1e-4);
        let stats = imp.stats();
        assert_eq!(stats.floor_active_fraction[1], 0.5);
        assert_eq!(stats.stiffness_range[1], [1e5 * 0.01, 1e5 * 0.02]);
        assert_eq!(stats.s_raw_range[1], [-0.02, 0.001]);
    }
}
