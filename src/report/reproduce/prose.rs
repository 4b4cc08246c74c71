//! The report's prose, generated from the runs' numbers: a paragraph per
//! case and the readings the project adopted for the paper's ambiguous
//! points.

use crate::control::impedance::{
    ImpedanceMode, ImpedanceParams, ScheduleMap, ScheduleParams, ScheduleSource, TASK_AXIS_NAMES,
};

use super::super::fmt_number;
use super::cases::{Case, MODES, PAPER_CASES, TILTS, VIBRATIONS};
use super::document::Reading;
use super::measure::{RULE, Row, Statistic, find, peak_above_reference, stat};
use super::{RunRecord, with_mode};
/// A number for the prose: four significant digits.
fn num(v: f64) -> String {
    fmt_number(Some(v))
}

/// The paragraph of one case, from its runs' numbers and its rows.
pub(super) fn case_paragraph(case: &Case, runs: &[RunRecord], rows: &[Row]) -> String {
    let mut p = Vec::new();
    let key = case.key();
    let by_mode: Vec<(ImpedanceMode, Option<&RunRecord>)> = MODES
        .iter()
        .map(|&m| (m, find(runs, &key, m, false)))
        .collect();
    for (mode, r) in &by_mode {
        if let Some(e) = r.and_then(RunRecord::failure) {
            p.push(format!("The {mode}-impedance run failed: {e}."));
        }
    }
    let fy = |mode: ImpedanceMode, key: Statistic| {
        by_mode
            .iter()
            .find(|(m, _)| *m == mode)
            .and_then(|(_, r)| r.and_then(RunRecord::summary))
            .and_then(|s| stat(s, "Fy", key))
    };
    if let Some((out, scenario)) = find(runs, &key, ImpedanceMode::Dynamic, false)
        .and_then(|r| Some((r.outcome.completed()?, &r.scenario)))
    {
        let s = &out.summary;
        let target = scenario.task().force_n[1];
        let mut text = format!(
            "With dynamic impedance the pad touches the wall at t = {} s",
            num(s.first_contact_s.unwrap_or(f64::NAN))
        );
        if let Some((t, e)) = peak_above_reference(out, "Fy") {
            text += &format!(
                "; Fy peaks {} N above its reference at t = {} s",
                num(e),
                num(t)
            );
        }
        if let (Some(max), Some(p99)) = (
            stat(s, "Fy", Statistic::MaxAfterTransientPct),
            stat(s, "Fy", Statistic::P99AfterTransientPct),
        ) {
            text += &format!(
                "; after the {} s transient Fy stays within {} % of the {} N target (99 % of the samples within {} %)",
                num(scenario.metrics().transient_s),
                num(max),
                num(target),
                num(p99)
            );
        }
        if let (Some(mx), Some(mz)) = (
            stat(s, "Mx", Statistic::MaxAfterTransient),
            stat(s, "Mz", Statistic::MaxAfterTransient),
        ) {
            text += &format!(", and Mx, Mz within {} N m and {} N m", num(mx), num(mz));
        }
        text += ".";
        p.push(text);
        p.push(match s.contact_loss_fraction {
            None => "The pad never touches the wall.".to_string(),
            Some(lost) if lost > 0.0 => format!(
                "Contact is lost on {} % of the steps after first contact.",
                num(100.0 * lost)
            ),
            Some(_) => "Contact is never lost after first contact.".to_string(),
        });
        // What the dynamic impedance did, so that it cannot pass for fixed.
        let imp = &s.impedance;
        let axes: Vec<usize> = (0..TASK_AXIS_NAMES.len())
            .filter(|&i| imp.stiffness_range[i] != [0.0, 0.0])
            .collect();
        if !axes.is_empty() {
            let parts: Vec<String> = axes
                .iter()
                .map(|&i| {
                    format!(
                        "K_{} {} .. {} (floor active on {} % of updates)",
                        TASK_AXIS_NAMES[i],
                        num(imp.stiffness_range[i][0]),
                        num(imp.stiffness_range[i][1]),
                        num(100.0 * imp.floor_active_fraction[i])
                    )
                })
                .collect();
            p.push(format!(
                "The dynamic stiffness ranged over {}.",
                parts.join(", ")
            ));
        }
    }
    // The modes against each other, on the claims' basis.
    let late = Statistic::MaxLatePct;
    let values: Vec<(ImpedanceMode, f64)> = MODES
        .iter()
        .filter_map(|&m| fy(m, late).map(|v| (m, v)))
        .collect();
    if values.len() > 1 {
        let best = values
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("two values");
        let list: Vec<String> = values
            .iter()
            .map(|(m, v)| format!("{m} {} %", num(*v)))
            .collect();
        p.push(format!(
            "Fy max error over the late window by impedance mode: {}; the lowest is {}.",
            list.join(", "),
            best.0
        ));
    }
    // Against the paper.
    let mine: Vec<&Row> = rows
        .iter()
        .filter(|r| r.case == case.spec.stem && r.config == case.config)
        .collect();
    if !mine.is_empty() {
        let met = mine.iter().filter(|r| r.verdict.reaches()).count();
        let misses: Vec<String> = mine
            .iter()
            .filter(|r| !r.verdict.reaches())
            .map(|r| match (r.ours, &r.reason) {
                (Some(v), _) => format!(
                    "{} ({}) is {} {} against the paper's {}",
                    r.quantity,
                    r.channel,
                    num(v),
                    r.unit,
                    r.paper_text
                ),
                (None, Some(why)) => format!("{} ({}): {why}", r.quantity, r.channel),
                (None, None) => format!("{} ({})", r.quantity, r.channel),
            })
            .collect();
        let mut text = format!(
            "Against the paper: {met} of {} figures reproduced or better",
            mine.len()
        );
        if !misses.is_empty() {
            text += &format!("; worse or failed: {}", misses.join("; "));
        }
        text += ".";
        p.push(text);
    }
    p.join(" ")
}

/// The readings of the ambiguous points, with the values used.
pub(super) fn readings(cases: &[Case], runs: &[RunRecord]) -> Vec<Reading> {
    let file_of = |stem: &str| {
        cases
            .iter()
            .find(|c| c.spec.stem == stem)
            .map(|c| &c.scenario)
    };
    let mut out = Vec::new();
    if let Some(nominal) = cases.first().map(|c| &c.scenario) {
        let d: Vec<String> = nominal.arm.joints.iter().map(|j| num(j.damping)).collect();
        let schedule = with_mode(nominal.file(), ImpedanceMode::Dynamic)
            .impedance
            .schedule()
            .copied()
            .unwrap_or_default();
        let source = match schedule.s_source {
            ScheduleSource::Velocity => {
                "the measured joint rates q' (the ramp of the final-value derivation)"
            }
            ScheduleSource::Acceleration => {
                "the joint accelerations estimated by a backward difference of the measured rates, low-passed at controller.accel_filter_hz"
            }
        };
        let map = match schedule.s_map {
            ScheduleMap::InverseTranspose => {
                "s = J^-T D u, the joint viscous torque seen at the tool, one component per axis of the tool frame"
            }
            ScheduleMap::Literal => "s = D J^T u read literally, component i driving task axis i",
        };
        out.push(Reading {
            point: "The schedule variable, D J^T a in Section 4.2, mapped to task axes".into(),
            reading: format!(
                "In the nominal case (impedance.s_source = {:?}, impedance.s_map = {:?}): u is {source}, and {map}. \
                 D = diag({}) N m s/rad is the URDF's viscous joint damping and J the tool Jacobian (docs/paper-config.md, \
                 docs/paper-readings.md 'Dynamic impedance').",
                schedule.s_source,
                schedule.s_map,
                d.join(", ")
            ),
        });
        out.push(Reading {
            point: "The start (Section 6, Figures 14 and 20)".into(),
            reading: format!(
                "task.start = {:?}: pressed is at rest with the reference force along the pad's normal and the joint integral \
                 holding it, as the paper's figures imply (docs/paper-readings.md 'Paper results table').",
                nominal.task().start
            ),
        });
        let imp = with_mode(nominal.file(), ImpedanceMode::Dynamic).impedance;
        if let ImpedanceParams::Dynamic(ScheduleParams {
            design_gain,
            zeta,
            omega_n,
            s_floor,
            ..
        }) = imp
        {
            let floor = find(runs, PAPER_CASES[0].stem, ImpedanceMode::Dynamic, false)
                .and_then(RunRecord::summary)
                .map(|s| {
                    let parts: Vec<String> = (0..TASK_AXIS_NAMES.len())
                        .filter(|&i| s.impedance.stiffness_range[i] != [0.0, 0.0])
                        .map(|i| {
                            format!(
                                "{} {} %",
                                TASK_AXIS_NAMES[i],
                                num(100.0 * s.impedance.floor_active_fraction[i])
                            )
                        })
                        .collect();
                    format!(
                        " In the nominal dynamic run the floor was active on {} of the updates.",
                        parts.join(", ")
                    )
                })
                .unwrap_or_default();
            out.push(Reading {
                point: "Regularisation of K_i = K (D J^T a) (Sections 4.2-4.3)".into(),
                reading: format!(
                    "s_i is replaced by max(|s_i|, s_floor): a floor on the magnitude, the sign dropped, so K_i >= K s_floor = {} > 0 \
                     and M_i, C_i never vanish. K = impedance.design_gain = {}, zeta = {}, w_n = {} rad/s, s_floor = {}; \
                     M_i = K_i / w_n^2, C_i = 2 zeta K_i / w_n.{floor}",
                    num(design_gain * s_floor),
                    num(design_gain),
                    num(zeta),
                    num(omega_n),
                    num(s_floor)
                ),
            });
        }
    }
    let tilts: Vec<String> = TILTS
        .iter()
        .filter_map(|stem| {
            file_of(stem).map(|s| {
                format!(
                    "{stem}: {} deg about {:?}",
                    num(s.wall_file().tilt_deg),
                    s.wall_file().tilt_axis
                )
            })
        })
        .collect();
    let turned = TILTS
        .iter()
        .any(|stem| file_of(stem).is_some_and(|s| s.task().rpy_ref_follows_wall));
    let posture = if turned {
        "the posture reference is turned with the tilted wall (task.rpy_ref_follows_wall)"
    } else {
        "the posture reference stays Table 4's (task.rpy_ref_deg): the pad meets the wall edge-first and moment control \
         turns it flush"
    };
    out.push(Reading {
        point: "Tilt axis of the 30-degree wall (Figure 19)".into(),
        reading: format!(
            "The paper does not name it; both readings run: {}. The tilt pivots about an axis through the path's start; the \
             position references do not tilt; {posture}.",
            tilts.join("; ")
        ),
    });
    let phases: Vec<String> = VIBRATIONS
        .iter()
        .filter_map(|stem| {
            file_of(stem).map(|s| {
                let m = s.wall_file().motion;
                format!(
                    "{stem}: A = {} m, f = {} Hz, phi = {} rad",
                    num(m.amplitude_m),
                    num(m.frequency_hz),
                    num(m.phase_rad)
                )
            })
        })
        .collect();
    out.push(Reading {
        point: "Phase of the wall vibration (Section 6.2)".into(),
        reading: format!(
            "The wall moves along its outward normal by w(t) = A (sin(2 pi f t + phi) - sin phi); both phases run: {}. \
             phi = 0 moves first toward the pad at full speed from t = 0; phi = pi/2 is A (cos(2 pi f t) - 1): it starts at rest \
             and first moves away.",
            phases.join("; ")
        ),
    });
    if let ImpedanceParams::Fixed { inertia, .. } = ImpedanceParams::default() {
        out.push(Reading {
            point: "Table 5's flattened inertia row \"0100101\"".into(),
            reading: format!(
                "Read as M_i = {inertia:?} (x, y, z, roll, pitch, yaw); mode fixed in this report uses Table 5."
            ),
        });
    }
    out.push(Reading {
        point: "Which of our statistics answers the paper's figures".into(),
        reading: RULE.into(),
    });
    out
}
