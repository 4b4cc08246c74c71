//! `dynimp dynamics`, `dynimp ik` and `dynimp crosscheck`: the model's
//! quantities, one inverse-kinematics solve, and the physics against the
//! analytic dynamics, printed as JSON or a table.

use clap::Args;
use serde_json::{Value, json};

use dynimp::crosscheck::{self, CrosscheckParams};
use dynimp::dynamics::{bias, gravity_torque, mass_matrix, rnea};
use dynimp::ik::{self, IkMethod, IkOptions};
use dynimp::kinematics::{forward_kinematics, tool_jacobian_from};
use dynimp::math::{Pose, SplitMix64, Vec3, rpy_to_rot};
use dynimp::model::{Arm, JointVec};

use super::error::{CliError, FlagError};
use super::flags::Urdf;

/// `dynimp crosscheck`.
#[derive(Args)]
pub(crate) struct CrosscheckArgs {
    #[command(flatten)]
    urdf: Urdf,
    /// Physics step (s).
    #[arg(long, default_value_t = 1e-4)]
    dt: f64,
    /// Duration of the trajectory and energy checks (s).
    #[arg(long, default_value_t = 0.5)]
    duration: f64,
}

/// `dynimp dynamics`.
#[derive(Args)]
pub(crate) struct DynamicsArgs {
    #[command(flatten)]
    urdf: Urdf,
    /// Joint angles q1..q6 (rad), comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Joint rates (rad/s); default zero.
    #[arg(long, allow_hyphen_values = true)]
    v: Option<String>,
    /// Joint accelerations (rad/s^2); default zero.
    #[arg(long, allow_hyphen_values = true)]
    a: Option<String>,
    /// Gravity magnitude (m/s^2), acting along -z.
    #[arg(long, default_value_t = 9.81, allow_hyphen_values = true)]
    gravity: f64,
    /// Print N random states instead (one JSON object per line; N at most 1,000,000).
    #[arg(long)]
    random: Option<usize>,
    /// Seed of the random states.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// `dynimp ik`.
#[derive(Args)]
pub(crate) struct IkArgs {
    #[command(flatten)]
    urdf: Urdf,
    /// Tool position x,y,z (m, world).
    #[arg(long, allow_hyphen_values = true)]
    position: String,
    /// Tool roll,pitch,yaw (rad, URDF convention R = Rz Ry Rx).
    #[arg(long, allow_hyphen_values = true)]
    rpy: String,
    /// Seed joints q1..q6 (rad); default the zero pose.
    #[arg(long, allow_hyphen_values = true)]
    seed: Option<String>,
    /// Method: `search` (the paper's) or `dls`.
    #[arg(long, default_value = "search")]
    method: IkMethod,
}

/// Parses `n` comma-separated finite numbers given to `--flag`.
fn parse_list(flag: &'static str, text: &str, n: usize) -> Result<Vec<f64>, FlagError> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            let v: f64 = s.parse().map_err(|_| FlagError::NotANumber {
                flag,
                text: s.to_string(),
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(FlagError::NotFinite {
                    flag,
                    text: s.to_string(),
                })
            }
        })
        .collect::<Result<_, _>>()?;
    if values.len() != n {
        return Err(FlagError::Count {
            flag,
            expected: n,
            got: values.len(),
            text: text.to_string(),
        });
    }
    Ok(values)
}

/// The six joint values of `--flag`, or zeros when it is not given.
fn parse_joints(flag: &'static str, text: Option<&str>) -> Result<JointVec<6>, FlagError> {
    match text {
        None => Ok(JointVec::zeros()),
        Some(t) => Ok(JointVec::from_column_slice(&parse_list(flag, t, 6)?)),
    }
}

fn rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Value {
    json!(
        (0..R)
            .map(|i| (0..C).map(|j| m[(i, j)]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

fn vec_json(v: &[f64]) -> Value {
    json!(v)
}

/// The `dynamics` JSON object of one state.
fn dynamics_json(
    arm: &Arm,
    q: &JointVec<6>,
    v: &JointVec<6>,
    a: &JointVec<6>,
    gravity: f64,
) -> Value {
    let g_w = Vec3::new(0.0, 0.0, -gravity);
    let poses = forward_kinematics(arm, q);
    let h = bias(arm, q, v, &g_w);
    json!({
        "q": vec_json(q.as_slice()),
        "v": vec_json(v.as_slice()),
        "a": vec_json(a.as_slice()),
        "mass_matrix": rows(&mass_matrix(arm, q)),
        "gravity": vec_json(gravity_torque(arm, q, &g_w).as_slice()),
        "bias": vec_json(h.as_slice()),
        "tau": vec_json(rnea(arm, q, v, a, &g_w).as_slice()),
        "friction": vec_json(arm.friction_torque(v).as_slice()),
        "tool_position": vec_json(poses.tool.translation.as_slice()),
        "tool_rotation": rows(&poses.tool.rotation),
        "jacobian": rows(&tool_jacobian_from(&poses)),
    })
}

/// Most states `dynamics --random` prints: a million take about 25 s and
/// 2.6 GB of JSON lines (measured: 100,000 in 2.3 s, 260 MB); more is a
/// mistake (several seeds split a larger study).
const DYNAMICS_MAX_RANDOM: usize = 1_000_000;

/// The first quantity of a `dynamics` object that is not finite (JSON
/// writes a non-finite number as `null`), e.g. `bias` at `--v 1e200,...`.
fn non_finite_quantity(object: &Value) -> Option<&str> {
    fn has_null(v: &Value) -> bool {
        v.is_null() || v.as_array().is_some_and(|a| a.iter().any(has_null))
    }
    let map = object.as_object()?;
    map.iter()
        .find(|(_, v)| has_null(v))
        .map(|(k, _)| k.as_str())
}

/// [`dynamics_json`], or [`CliError::NonFinite`] naming the first quantity
/// that is not finite.
fn finite_dynamics(object: Value) -> Result<Value, CliError> {
    match non_finite_quantity(&object) {
        Some(name) => Err(CliError::NonFinite(name.to_string())),
        None => Ok(object),
    }
}

/// `dynimp dynamics`: one state's quantities as a JSON object, or
/// `--random N` states, one per line.
pub(crate) fn dynamics(args: DynamicsArgs) -> Result<(), CliError> {
    let gravity = args.gravity;
    if !gravity.is_finite() {
        return Err(FlagError::NotFinite {
            flag: "gravity",
            text: gravity.to_string(),
        }
        .into());
    }
    if let Some(n) = args.random.filter(|&n| n > DYNAMICS_MAX_RANDOM) {
        return Err(FlagError::TooManyStates {
            n,
            max: DYNAMICS_MAX_RANDOM,
        }
        .into());
    }
    let arm = args.urdf.arm()?;
    if let Some(n) = args.random {
        let mut rng = SplitMix64::new(args.seed);
        for _ in 0..n {
            let mut sample = |lo: f64, hi: f64| JointVec::<6>::from_fn(|_, _| rng.range(lo, hi));
            let pi = std::f64::consts::PI;
            let (q, v, a) = (sample(-pi, pi), sample(-2.0, 2.0), sample(-5.0, 5.0));
            outln!(
                "{}",
                finite_dynamics(dynamics_json(&arm, &q, &v, &a, gravity))?
            );
            if dynimp::console::stdout_closed() {
                break;
            }
        }
        return Ok(());
    }
    let Some(q) = args.q.as_deref() else {
        return Err(FlagError::NoState.into());
    };
    let q = parse_joints("q", Some(q))?;
    let v = parse_joints("v", args.v.as_deref())?;
    let a = parse_joints("a", args.a.as_deref())?;
    outln!(
        "{}",
        serde_json::to_string_pretty(&finite_dynamics(dynamics_json(&arm, &q, &v, &a, gravity))?)
            .expect("JSON of numbers")
    );
    Ok(())
}

/// `dynimp ik`: one solve as a JSON object.
pub(crate) fn ik(args: IkArgs) -> Result<(), CliError> {
    let arm = args.urdf.arm()?;
    let p = parse_list("position", &args.position, 3)?;
    let r = parse_list("rpy", &args.rpy, 3)?;
    let seed = parse_joints("seed", args.seed.as_deref())?;
    let target = Pose::new(
        rpy_to_rot(&Vec3::new(r[0], r[1], r[2])),
        Vec3::new(p[0], p[1], p[2]),
    );
    let sol = ik::solve(&arm, &target, &seed, args.method, &IkOptions::default())
        .map_err(CliError::Unreachable)?;
    let out = json!({
        "q": vec_json(sol.q.as_slice()),
        "iterations": sol.iterations,
        "position_error": sol.position_error_m,
        "orientation_error": sol.orientation_error_rad,
        "method": sol.method.to_string(),
    });
    outln!(
        "{}",
        serde_json::to_string_pretty(&out).expect("JSON of numbers")
    );
    Ok(())
}

/// `crosscheck --dt` bounds (s): its convergence rows step down to dt/1000
/// and are calibrated around the default 1e-4 s.
const CROSSCHECK_DT_S: [f64; 2] = [1e-6, 1e-3];

/// `crosscheck --duration` bounds (s): the trajectory and energy checks run
/// at dt and finer, so their work grows with the duration.
const CROSSCHECK_DURATION_S: [f64; 2] = [1e-3, 10.0];

/// `dynimp crosscheck`: the table of checks, a failure when any fails.
pub(crate) fn crosscheck(args: CrosscheckArgs) -> Result<(), CliError> {
    let CrosscheckArgs { urdf, dt, duration } = args;
    for (flag, value, [lo, hi]) in [
        ("dt", dt, CROSSCHECK_DT_S),
        ("duration", duration, CROSSCHECK_DURATION_S),
    ] {
        if !(lo..=hi).contains(&value) {
            return Err(FlagError::OutOfRange {
                flag,
                value,
                lo,
                hi,
            }
            .into());
        }
    }
    if duration < dt {
        return Err(FlagError::DurationBelowDt { duration, dt }.into());
    }
    let arm = urdf.arm()?;
    let params = CrosscheckParams {
        dt,
        duration_s: duration,
        ..CrosscheckParams::default()
    };
    let rows = crosscheck::run(&arm, &params)?;
    outln!("{}", crosscheck::format_table(&rows));
    match rows.iter().filter(|r| !r.pass).count() {
        0 => Ok(()),
        failed => Err(CliError::ChecksFailed {
            failed,
            total: rows.len(),
        }),
    }
}
