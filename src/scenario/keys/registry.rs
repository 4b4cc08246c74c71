//! The documentation of every scenario key: unit, allowed values or range
//! (the range the loader validates), one-line meaning, and for a key
//! written only when set what leaving it out means. Taken from the doc
//! comments of the file types ([`crate::scenario::file`] and the tables it
//! embeds) and their `validate` functions; bounds that are constants are
//! formatted from them. One entry per key: [`super::keys`] matches them to
//! the keys of the serialised defaults, and a unit test fails on a key
//! without an entry or an entry without a key.

use crate::control::impedance::ImpedanceMode;
use crate::names::NAME_RULE;
use crate::physics::MAX_SOLVER_ITERATIONS;
use crate::physics::bounds::{MAX_AMPLITUDE_M, MAX_FREQUENCY_HZ, MAX_POSITION_M, MAX_SIZE_M};
use crate::scenario::{MAX_DT_S, MAX_STEPS, MAX_TILT_DEG, MIN_CONTROL_PERIODS, MIN_DT_S};

/// The documentation of one key.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct KeyDoc {
    /// The dotted key (`surface[I].KEY` for a `[[surface]]` entry's).
    pub key: String,
    /// Unit and frame (`-` for none).
    pub unit: &'static str,
    /// Allowed values or range, as validated.
    pub range: String,
    /// What the key is, in one line.
    pub meaning: &'static str,
    /// For a key written only when set: what leaving it out means.
    pub omitted: Option<&'static str>,
}

/// An entry with no `omitted` text.
fn doc(key: &str, unit: &'static str, range: impl Into<String>, meaning: &'static str) -> KeyDoc {
    KeyDoc {
        key: key.to_string(),
        unit,
        range: range.into(),
        meaning,
        omitted: None,
    }
}

impl KeyDoc {
    /// This entry for a key written only when set, `omitted` saying what
    /// leaving it out means.
    fn omitted(self, omitted: &'static str) -> KeyDoc {
        KeyDoc {
            omitted: Some(omitted),
            ..self
        }
    }
}

const NONNEG: &str = "finite, >= 0";
const POSITIVE: &str = "finite, > 0";
const FINITE: &str = "finite";
const BOOL: &str = "true or false";
const FRACTION: &str = "a fraction between 0 and 1";

/// "finite, each coordinate within MAX_POSITION_M of the origin".
fn position() -> String {
    format!("finite, each coordinate within {MAX_POSITION_M} m of the origin")
}

/// A size's range ([`crate::physics::bounds::check_size`]).
fn size() -> String {
    format!("finite, > 0, at most {MAX_SIZE_M} m")
}

/// The motion law's keys under `prefix` (`wall.motion`, `surface[I].motion`).
fn motion(prefix: &str) -> Vec<KeyDoc> {
    vec![
        doc(
            &format!("{prefix}.amplitude_m"),
            "m",
            format!("finite, between -{MAX_AMPLITUDE_M} and {MAX_AMPLITUDE_M} m"),
            "Signed amplitude A of the motion A (sin(2 pi f t + phi) - sin phi) (0: static)",
        ),
        doc(
            &format!("{prefix}.frequency_hz"),
            "Hz",
            format!("finite, >= 0, at most {MAX_FREQUENCY_HZ:e} Hz"),
            "Frequency f of the motion",
        ),
        doc(
            &format!("{prefix}.phase_rad"),
            "rad",
            FINITE,
            "Phase phi of the motion",
        ),
    ]
}

/// The contact material's keys of a surface table `prefix` (`wall`,
/// `surface[I]`): stiffness, damping and the friction curve (paper Section 5.2).
fn material(prefix: &str) -> Vec<KeyDoc> {
    let f = |k: &str| format!("{prefix}.friction.{k}");
    vec![
        doc(
            &format!("{prefix}.stiffness_n_per_m"),
            "N/m",
            POSITIVE,
            "Total normal stiffness of the whole pad pressed flat (each of the 35 pad points gets 1/35)",
        ),
        doc(
            &format!("{prefix}.damping_n_s_per_m"),
            "N s/m",
            NONNEG,
            "Total normal damping of the whole pad (the default is half critical for the pad link)",
        ),
        doc(
            &f("mu_static"),
            "-",
            NONNEG,
            "Static friction coefficient mu1 (paper Section 5.2: 0.4), reached at the sliding speed v_dry_m_per_s",
        ),
        doc(
            &f("mu_kinetic"),
            "-",
            "finite, >= 0, at most mu_static",
            "Kinetic friction coefficient mu2 (paper: 0.3), the high-speed limit of the dry part",
        ),
        doc(
            &f("mu_viscous_s_per_m"),
            "s/m",
            NONNEG,
            "Viscous friction coefficient mu3 (paper: 0.2)",
        ),
        doc(
            &f("v_dry_m_per_s"),
            "m/s",
            POSITIVE,
            "Sliding speed below which the dry coefficient ramps linearly from 0 (not given by the paper)",
        ),
        doc(
            &f("stribeck_decay_s_per_m"),
            "s/m",
            NONNEG,
            "Decay rate of the Stribeck term (paper: 40)",
        ),
    ]
}

/// The names of `values` as the file spells them, `a`, `b` or `c`.
fn one_of(values: &[&str]) -> String {
    match values.split_last() {
        Some((last, [])) => format!("`{last}`"),
        Some((last, rest)) => format!(
            "{} or `{last}`",
            rest.iter()
                .map(|v| format!("`{v}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        None => String::new(),
    }
}

/// Every key's documentation.
pub(super) fn registry() -> Vec<KeyDoc> {
    let modes = ImpedanceMode::ALL.map(ImpedanceMode::as_str);
    let shapes = crate::shape::Shape::every(()).map(|s| s.name());
    let mut docs = vec![
        // Top level.
        doc("extends", "-",
            "a path relative to the scenario file's folder, or a built-in scenario or base by name (base/paper, base/tuned); a chain of at most 8, no cycle",
            "The base this file extends: tables merge key by key, arrays and scalars replace; an [impedance] naming another mode starts from that mode's defaults")
            .omitted("no base"),
        doc("name", "-", NAME_RULE,
            "The scenario's name: the run folder runs/<name>/ and `scenario` in summary.json")
            .omitted("the file's stem (a built-in's name)"),
        doc("description", "-", "any text", "Free text describing the case"),
        doc("urdf", "-", "a readable URDF file, relative to the scenario file's folder (then to the working directory)",
            "URDF of the arm")
            .omitted("the built-in arm (assets/rpy6.urdf, embedded in the binary)"),
        // [task]
        doc("task.start_m", "m, world", position(),
            "Path start: the tool origin at t = 0; the wall's surface passes through it"),
        doc("task.end_m", "m, world", position(), "Path end of the straight wipe, reached at duration_s"),
        doc("task.duration_s", "s",
            format!("finite, > 0; at least {MIN_CONTROL_PERIODS} control periods and at most {MAX_STEPS:e} physics steps"),
            "Duration of the wipe and of the run"),
        doc("task.force_n", "N, tool axes", "finite; >= 0 on a force-controlled axis",
            "Force reference: the force the pad exerts on the surface"),
        doc("task.moment_n_m", "N m, tool axes", FINITE, "Moment reference about the tool origin"),
        doc("task.force_ramp_s", "s", NONNEG,
            "Time over which the force reference ramps linearly from 0 (0: a step at t = 0, the paper's case)"),
        doc("task.ramp_s", "s", NONNEG,
            "Time over which the wipe's speed ramps up from rest as a raised cosine, the path still ending at duration_s (0: the paper's velocity step at t = 0)"),
        doc("task.force_axes", "tool x, y, z", "3 booleans", "Diagonal of S_f: the force-controlled tool axes"),
        doc("task.moment_axes", "tool x, y, z", "3 booleans",
            "Diagonal of S_m: the moment-controlled tool rotation axes"),
        doc("task.start_seed_rad", "rad, joints 1-6", "6 finite numbers",
            "IK seed of the start configuration: picks the arm's branch"),
        doc("task.rpy_ref_deg", "deg, about world x, y, z", FINITE,
            "Reference posture: roll, pitch, yaw applied to the untilted flush posture (paper Table 4); it never follows a wall's tilt"),
        doc("task.rpy_ref_follows_wall", "-", BOOL,
            "Turn the reference posture with the wall's tilt (a departure kept for comparison; no shipped file sets it)"),
        doc("task.surface", "-", "the name of a `[[surface]]` entry or `wall`",
            "The surface to follow: the reference follows path_m projected onto it, its y axis the inward normal")
            .omitted("the straight wipe from start_m to end_m"),
        doc("task.path_m", "m, world",
            format!("at least 2 waypoints, consecutive ones distinct, each {}; only with task.surface", position()),
            "Waypoints of the followed path, traversed at constant speed over duration_s")
            .omitted("no waypoints (required with task.surface)"),
        doc("task.start", "-", one_of(&["pressed", "touching"]),
            "How the run starts: pressed = at rest pressing the reference force along the normal of the surface task.surface names, else of the [wall], else of the nearest (a [wall] is moved to the pad; the tool is moved into any other surface, and moves with a moving one), the controller holding it; touching = the deepest pad point just touching, zero force"),
        // [wall]
        doc("wall.offset_m", "m", format!("finite, >= 0, at most {MAX_POSITION_M} m"),
            "Distance from the path's start to the wall's surface along the inward normal (0: the pad just touches at t = 0)"),
        doc("wall.normal", "world", "finite, non-zero (normalised)",
            "Outward normal of the wall before the tilt (the default faces the arm)"),
        doc("wall.tilt_deg", "deg", format!("finite, between -{MAX_TILT_DEG} and {MAX_TILT_DEG} deg"),
            "Tilt angle of the wall about tilt_axis"),
        doc("wall.tilt_axis", "world", "finite; non-zero when tilt_deg is not 0",
            "Tilt axis, through the path's start"),
        // [[surface]]
        doc("surface[I].name", "-", "non-empty, unique among the surfaces (`[wall]` is named `wall`)",
            "The surface's name (messages, task.surface, the link check)")
            .omitted("required"),
        doc("surface[I].shape", "-", one_of(&shapes), "The surface's shape").omitted("required"),
        doc("surface[I].half_extents_m", "m, surface frame", format!("3 sizes, each {}", size()),
            "Half extents of the box along the frame's axes")
            .omitted("required"),
        doc("surface[I].radius_m", "m", size(), "Radius of the ball, or of the cylinder or capsule about the frame's z")
            .omitted("required"),
        doc("surface[I].half_height_m", "m", size(),
            "Half height along the frame's z (of a capsule: of its segment)")
            .omitted("required"),
        doc("surface[I].file", "-",
            "an STL or OBJ file, relative to the scenario file's folder (then to the working directory)",
            "The triangle mesh, vertices in the surface frame")
            .omitted("required"),
        doc("surface[I].normals", "-", one_of(&["facets", "smooth"]),
            "The normal a mesh reports: facets = the triangles' own (the mesh is the surface); smooth = interpolated vertex normals, for a mesh standing for a smooth surface")
            .omitted("\"facets\""),
        doc("surface[I].position_m", "m, world", position(), "Origin of the surface frame S"),
        doc("surface[I].rpy_deg", "deg", FINITE,
            "Orientation of S: URDF roll, pitch, yaw about world x, y, z (Rz(yaw) Ry(pitch) Rx(roll)); multiples of 90 deg are exact; a plane's outward normal is S's +z"),
        doc("surface[I].side", "-", format!("{} (a plane: `outside` only)", one_of(&["outside", "inside"])),
            "The side the pad touches: outside (a ball, a post) or inside (a pipe, a bowl)"),
        doc("surface[I].motion.direction", "world", "finite, non-zero when the amplitude is not 0 (normalised)",
            "Direction of the surface's motion")
            .omitted("the surface frame's +z after rpy_deg (a plane's outward normal)"),
        // [physics]
        doc("physics.dt", "s", format!("between {MIN_DT_S:e} and {MAX_DT_S:e} s"), "Physics time step"),
        doc("physics.gravity", "m/s^2, along world -z", NONNEG, "Gravitational acceleration"),
        doc("physics.solver_iterations", "-", format!("a whole number from 1 to {MAX_SOLVER_ITERATIONS}"),
            "Rapier's solver iterations per step (1 is exact for this arm: docs/rapier-facts.md)"),
        // [contact]
        doc("contact.max_penetration_m", "m", "finite, > 0; at least the pressed start's depth",
            "Penetration of any pad point beyond which the run stops"),
        doc("contact.sensor.noise_force_std_n", "N", NONNEG,
            "Standard deviation of the F/T sensor's Gaussian noise on each force component"),
        doc("contact.sensor.noise_moment_std_n_m", "N m", NONNEG,
            "Standard deviation of the sensor's noise on each moment component"),
        doc("contact.sensor.bias_force_n", "N, tool axes", FINITE, "Constant force bias of the sensor"),
        doc("contact.sensor.bias_moment_n_m", "N m, tool axes", FINITE, "Constant moment bias of the sensor"),
        doc("contact.sensor.lowpass_cutoff_hz", "Hz", "finite, >= 0 (0: no filter)",
            "Cut-off of the first-order low-pass on the sensor's reading"),
        doc("contact.sensor.seed", "-", "a whole number >= 0",
            "Seed of the sensor's noise (the same seed gives the same readings)"),
        // [controller]
        doc("controller.kp", "N m/rad, per joint", "6 numbers, each finite, >= 0", "Joint PID proportional gains"),
        doc("controller.ki", "N m/(rad s), per joint", "6 numbers, each finite, >= 0", "Joint PID integral gains"),
        doc("controller.kd", "N m s/rad, per joint", "6 numbers, each finite, >= 0", "Joint PID derivative gains"),
        doc("controller.force_kp", "N per N", NONNEG, "Force proportional gain Kfp"),
        doc("controller.force_ki", "N per N s", NONNEG, "Force integral gain Kfi"),
        doc("controller.force_kd_s", "s", "finite, >= 0 (0: off)",
            "Force derivative gain Kfd on the low-passed derivative of the force error along the force axes"),
        doc("controller.force_rate_filter_hz", "Hz", POSITIVE,
            "Cut-off of the low-pass on the force error's derivative (force_kd_s)"),
        doc("controller.force_integral_limit_n", "N", NONNEG,
            "Anti-windup: bound on each component of Kfi int(f_err) (a project addition)"),
        doc("controller.contact_force_threshold_n", "N", NONNEG,
            "Force along the force axes above which the sensor counts as touching; below it the approach is guarded and the force integral held (a project addition)"),
        doc("controller.gravity_compensation", "-", BOOL, "Add the nominal gravity torque g(q) (a project addition)"),
        doc("controller.accel_filter_hz", "Hz", POSITIVE, "Cut-off of the low-pass on the joint-acceleration estimate"),
        doc("controller.ik_method", "-", one_of(&["search", "dls"]),
            "IK of the virtual target: search = the paper's iterative search, dls = damped least squares"),
        doc("controller.control_dt_s", "s", "finite, > 0, a whole multiple of physics.dt",
            "Control period; torques are held in between (zero-order hold)"),
        // [controller.moment]: the moment law (src/control/hybrid/moment_params.rs)
        doc("controller.moment.kp", "N m per N m", NONNEG, "Moment proportional gain Kmp"),
        doc("controller.moment.ki", "N m per N m s", NONNEG, "Moment integral gain Kmi"),
        doc("controller.moment.integral_limit_n_m", "N m", NONNEG,
            "Anti-windup: bound on each component of Kmi int(m_err)"),
        doc("controller.moment.admittance.rate", "-", one_of(&["fixed", "aligned"]),
            "The moment admittance (its table written: the PI with it), by its rate bound: fixed = rate_limit_rad_s on every axis; aligned = slowed as an edge contact nears flush (docs/paper-config.md, \"Landing\"). Setting it to fixed drops the aligned keys")
            .omitted("no admittance: the moment PI alone"),
        doc("controller.moment.admittance.gain_rad_per_n_m_s", "rad/s per N m, tool rotation axes",
            "3 numbers, each finite, >= 0",
            "Moment admittance A_i: in contact, the moment error drives a rotation-rate reference A_i m_err,i, clamped to rate_limit_rad_s (docs/paper-config.md, \"Tilted walls\")")
            .omitted("required with an admittance"),
        doc("controller.moment.admittance.rate_limit_rad_s", "rad/s", NONNEG,
            "Bound b on each component of the moment admittance's rate")
            .omitted("required with an admittance"),
        doc("controller.moment.admittance.filter_hz", "Hz", POSITIVE,
            "Cut-off of the low-pass on the moment admittance's rate reference")
            .omitted("10.0"),
        doc("controller.moment.admittance.gain_per_s", "1/s", "finite, > 0; only with rate = \"aligned\"",
            "Alignment gain k: the rate bound becomes b - w (b - clamp(k |e_i|, floor_rad_s, b)), e_i the misalignment of the pad's normal and the contact force, w the weight of cop_fraction")
            .omitted("required with rate = \"aligned\""),
        doc("controller.moment.admittance.floor_rad_s", "rad/s", "finite, >= 0; only with rate = \"aligned\"",
            "Floor b_0 of the aligned rate bound")
            .omitted("0.0"),
        doc("controller.moment.admittance.cop_fraction", "fractions of the pad's half-extent",
            "[f0, f1] with 0 <= f0 < f1 <= 1; only with rate = \"aligned\"",
            "The centre-of-pressure weight's [f0, f1] that blends the aligned bound in: 0 at |cop| / a <= f0 (flush), 1 at >= f1 (an edge)")
            .omitted("[0.5, 0.8]"),
        doc("controller.moment.admittance.gate.cop_fraction", "fractions of the pad's half-extent",
            "[f0, f1] with 0 <= f0 < f1 <= 1",
            "The centre-of-pressure gate (its table written: gated): the admittance's rate is weighted by w, the PI's proportional term by 1 - w, its integral held while w > 0; w is 0 at |cop| / a <= f0 (flush), 1 at >= f1 (an edge)")
            .omitted("no gate (with the [gate] table written: [0.5, 0.8])"),
        // [impedance]
        doc("impedance.mode", "-", one_of(&modes),
            "Impedance: none = no correction; fixed = constant K, C, M; dynamic = the schedule of Sections 4.2-4.3; matched = fixed at the mean |K_i| of its dynamic twin run. Setting it resets the table to the mode's defaults"),
        doc("impedance.stiffness", "N/m (x, y, z); N m/rad (roll, pitch, yaw)", "6 numbers, each finite, >= 0",
            "K_i per task axis (the default is paper Table 5)"),
        doc("impedance.damping", "N s/m; N m s/rad", "6 numbers, each finite, >= 0",
            "C_i per task axis (Table 5)"),
        doc("impedance.inertia", "kg; kg m^2", "6 numbers, each finite, >= 0", "M_i per task axis (Table 5)"),
        doc("impedance.design_gain", "1/m with the default schedule",
            "finite, > 0; K = design_gain s_floor, C and M finite and > 0",
            "Design constant K in K_i = K s_i"),
        doc("impedance.zeta", "-", POSITIVE, "Damping ratio of the impedance poles: C_i = 2 zeta K_i / omega_n"),
        doc("impedance.omega_n", "rad/s", POSITIVE, "Natural frequency of the impedance poles: M_i = K_i / omega_n^2"),
        doc("impedance.s_floor", "units of s (N or N m with inverse_transpose)", POSITIVE,
            "Floor on |s_i|, so that K_i >= K s_floor > 0 (this project's regularisation)"),
        doc("impedance.s_source", "-", one_of(&["velocity", "acceleration"]),
            "The joint quantity u the schedule reads: velocity = joint rates (the ramp of the paper's final-value derivation, Section 4.2); acceleration = low-passed estimated joint accelerations (the word beside it, read literally)"),
        doc("impedance.s_map", "-", one_of(&["inverse_transpose", "literal"]),
            "How u maps to task axes: inverse_transpose = s = J^-T D u in tool axes; literal = component i of D J^T u drives task axis i"),
        // [metrics]
        doc("metrics.transient_s", "s", NONNEG,
            "Transient window after first contact that the _after_transient statistics leave out"),
        doc("metrics.late_window_s", "s", "[start, end], each finite, >= 0, start <= end",
            "The late window of max_abs_error_late"),
        // [health]
        doc("health.contact_loss_max_fraction", "-", FRACTION,
            "Largest fraction of physics steps after first contact with no pad point in contact"),
        doc("health.torque_saturation_max_fraction", "-", FRACTION,
            "Largest fraction of physics steps with a torque command clipped to the effort limits"),
        doc("health.ik_failure_max_fraction", "-", FRACTION, "Largest fraction of control updates whose IK failed"),
        doc("health.force_error_fraction", "-", POSITIVE,
            "A controlled force's error is out of bounds above this fraction of |reference|"),
        doc("health.force_error_time_s", "s", NONNEG,
            "Total time after the transient that a controlled force may spend out of bounds"),
        doc("health.tracking_error_path_fraction", "-", FRACTION,
            "The tracking bound as a fraction of the task's path length"),
        doc("health.tracking_error_floor_m", "m", POSITIVE, "Floor of the tracking bound"),
        doc("health.tracking_error_max_fraction", "-", FRACTION,
            "Largest fraction of the steps after the transient whose position error along the position-controlled axes exceeds the tracking bound"),
    ];
    for prefix in ["wall", "surface[I]"] {
        docs.extend(material(prefix));
        docs.extend(motion(&format!("{prefix}.motion")));
    }
    docs
}
