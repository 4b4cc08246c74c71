//! `dynimp dynamics`, `dynimp ik` and `dynimp crosscheck`: the model's
//! quantities, one inverse-kinematics solve, and the physics against the
//! analytic dynamics, printed as JSON or a table.

use crate::*;

/// Parses `n` comma-separated finite numbers given to `--name`.
pub(crate) fn parse_list(name: &str, text: &str, n: usize) -> Result<Vec<f64>, Failure> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            let v: f64 = s
                .parse()
                .map_err(|_| anyhow!("--{name}: '{s}' is not a number"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(anyhow!("--{name}: {s} is not finite"))
            }
        })
        .collect::<Result<_, _>>()
        .map_err(Failure::input)?;
    if values.len() != n {
        return Err(Failure::input(anyhow!(
            "--{name}: expected {n} comma-separated numbers, got {} ('{text}')",
            values.len()
        )));
    }
    Ok(values)
}

pub(crate) fn parse_joints(name: &str, text: Option<&str>) -> Result<JointVec<6>, Failure> {
    match text {
        None => Ok(JointVec::zeros()),
        Some(t) => Ok(JointVec::from_column_slice(&parse_list(name, t, 6)?)),
    }
}

/// The arm of `--urdf`, or the built-in arm.
pub(crate) fn load_arm(path: Option<&Path>) -> Result<Arm, Failure> {
    match path {
        Some(path) => Arm::from_urdf_file(path)
            .with_context(|| format!("--urdf {}", path.display()))
            .map_err(Failure::input),
        None => builtins::arm()
            .context("the built-in arm")
            .map_err(Failure::run),
    }
}

pub(crate) fn rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Value {
    json!(
        (0..R)
            .map(|i| (0..C).map(|j| m[(i, j)]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

pub(crate) fn vec_json(v: &[f64]) -> Value {
    json!(v)
}

/// The `dynamics` JSON object of one state.
pub(crate) fn dynamics_json(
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
pub(crate) fn non_finite_quantity(object: &Value) -> Option<&str> {
    fn has_null(v: &Value) -> bool {
        v.is_null() || v.as_array().is_some_and(|a| a.iter().any(has_null))
    }
    let map = object.as_object()?;
    map.iter()
        .find(|(_, v)| has_null(v))
        .map(|(k, _)| k.as_str())
}

/// [`dynamics_json`], or exit 1 naming the first quantity that is not finite.
pub(crate) fn finite_dynamics(object: Value) -> Result<Value, Failure> {
    match non_finite_quantity(&object) {
        Some(name) => Err(Failure::run(anyhow!(
            "dynamics: {name} is not finite at this state (its magnitudes overflow f64)"
        ))),
        None => Ok(object),
    }
}

pub(crate) fn cmd_dynamics(
    urdf: Option<&Path>,
    q: Option<&str>,
    v: Option<&str>,
    a: Option<&str>,
    gravity: f64,
    random: Option<usize>,
    seed: u64,
) -> Result<(), Failure> {
    if !gravity.is_finite() {
        return Err(Failure::input(anyhow!(
            "--gravity: {gravity} is not finite"
        )));
    }
    if let Some(n) = random.filter(|&n| n > DYNAMICS_MAX_RANDOM) {
        return Err(Failure::input(anyhow!(
            "--random {n}: at most {DYNAMICS_MAX_RANDOM} states (use several --seed values)"
        )));
    }
    let arm = load_arm(urdf)?;
    if let Some(n) = random {
        let mut rng = SplitMix64::new(seed);
        for _ in 0..n {
            let mut sample = |lo: f64, hi: f64| JointVec::<6>::from_fn(|_, _| rng.range(lo, hi));
            let pi = std::f64::consts::PI;
            let (q, v, a) = (sample(-pi, pi), sample(-2.0, 2.0), sample(-5.0, 5.0));
            outln!(
                "{}",
                finite_dynamics(dynamics_json(&arm, &q, &v, &a, gravity))?
            );
            if console::stdout_closed() {
                break;
            }
        }
        return Ok(());
    }
    let Some(q) = q else {
        return Err(Failure::input(anyhow!(
            "--q: required unless --random is given"
        )));
    };
    let q = parse_joints("q", Some(q))?;
    let v = parse_joints("v", v)?;
    let a = parse_joints("a", a)?;
    outln!(
        "{}",
        serde_json::to_string_pretty(&finite_dynamics(dynamics_json(&arm, &q, &v, &a, gravity))?)
            .expect("JSON of numbers")
    );
    Ok(())
}

pub(crate) fn cmd_ik(
    urdf: Option<&Path>,
    position: &str,
    rpy: &str,
    seed: Option<&str>,
    method: &str,
) -> Result<(), Failure> {
    let arm = load_arm(urdf)?;
    let p = parse_list("position", position, 3)?;
    let r = parse_list("rpy", rpy, 3)?;
    let seed = parse_joints("seed", seed)?;
    let method: IkMethod = method
        .parse()
        .map_err(|_| Failure::input(anyhow!("--method: '{method}' is not one of search, dls")))?;
    let target = Pose::new(
        rpy_to_rot(&Vec3::new(r[0], r[1], r[2])),
        Vec3::new(p[0], p[1], p[2]),
    );
    let sol = ik::solve(&arm, &target, &seed, method, &IkOptions::default())
        .map_err(|e| Failure::input(anyhow!("--position/--rpy: {e}")))?;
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

pub(crate) fn cmd_crosscheck(urdf: Option<&Path>, dt: f64, duration: f64) -> Result<(), Failure> {
    for (name, v, [lo, hi]) in [
        ("dt", dt, CROSSCHECK_DT_S),
        ("duration", duration, CROSSCHECK_DURATION_S),
    ] {
        if !(lo..=hi).contains(&v) {
            return Err(Failure::input(anyhow!(
                "--{name}: {v} must be between {lo:e} and {hi:e} s"
            )));
        }
    }
    if duration < dt {
        return Err(Failure::input(anyhow!(
            "--duration: {duration} must be at least --dt {dt}"
        )));
    }
    let arm = load_arm(urdf)?;
    let params = CrosscheckParams {
        dt,
        duration_s: duration,
        ..CrosscheckParams::default()
    };
    let rows = crosscheck::run(&arm, &params).map_err(|e| Failure::run(e.into()))?;
    outln!("{}", crosscheck::format_table(&rows));
    let failed = rows.iter().filter(|r| !r.pass).count();
    if failed == 0 {
        Ok(())
    } else {
        Err(Failure::run(anyhow!(
            "{failed} of {} checks failed",
            rows.len()
        )))
    }
}
