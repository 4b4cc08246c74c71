//! Rotations and small linear-algebra helpers shared by every layer.
//!
//! The project's own math is nalgebra with fixed-size types. Rotations are
//! `Matrix3<f64>` (proper orthonormal); rotation vectors are `Vector3<f64>` in
//! radians (axis times angle). RPY follows the URDF convention
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`.

use nalgebra::{Matrix3, Vector3};

/// 3-vector of `f64` (unit given by the caller's name or doc).
pub type Vec3 = Vector3<f64>;
/// 3x3 matrix of `f64` (rotations, inertia tensors).
pub type Mat3 = Matrix3<f64>;

/// A rigid transform `X_AB`: maps coordinates in frame B to frame A,
/// `p_A = rotation * p_B + translation` (translation in m, in A's axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// `R_AB`: columns are B's axes expressed in A.
    pub rotation: Mat3,
    /// `p_AB`: B's origin in A (m).
    pub translation: Vec3,
}

impl Pose {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rotation: Mat3::identity(),
            translation: Vec3::zeros(),
        }
    }

    /// A transform from its rotation and translation (m).
    #[inline]
    pub fn new(rotation: Mat3, translation: Vec3) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// `X_AC = X_AB * X_BC`.
    #[inline]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// `X_BA`, the inverse transform.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// A point given in B, expressed in A (m).
    #[inline]
    pub fn transform_point(&self, p_b: &Vec3) -> Vec3 {
        self.rotation * p_b + self.translation
    }
}

/// A force and a moment acting together. The holder names the point the
/// moment is taken about and the axes both vectors are expressed in (for
/// example "the pad on the wall, about the tool origin, tool axes").
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force (N).
    pub force: Vec3,
    /// Moment about the holder's reference point (N m).
    pub moment: Vec3,
}

impl Wrench {
    /// No force, no moment.
    pub fn zero() -> Self {
        Self::default()
    }

    /// The same wrench (same reference point) with both vectors expressed in
    /// other axes: `rotation` is `R_AB` and `self` is in B's axes.
    pub fn rotated(&self, rotation: &Mat3) -> Wrench {
        Wrench {
            force: rotation * self.force,
            moment: rotation * self.moment,
        }
    }
}

/// Rotation angle (rad) below which exp/log switch to their Taylor series.
const SMALL_ANGLE_RAD: f64 = 1e-6;

/// Skew-symmetric cross-product matrix: `skew(a) * b == a x b`.
#[inline]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation about world/body x by `angle` (rad).
pub fn rot_x(angle: f64) -> Mat3 {
    rot_axis(0, angle.sin_cos())
}

/// Rotation about y by `angle` (rad).
pub fn rot_y(angle: f64) -> Mat3 {
    rot_axis(1, angle.sin_cos())
}

/// Rotation about z by `angle` (rad).
pub fn rot_z(angle: f64) -> Mat3 {
    rot_axis(2, angle.sin_cos())
}

/// Rotation about coordinate axis `axis` (0 = x, 1 = y, 2 = z) whose angle
/// has sine and cosine `(s, c)`.
fn rot_axis(axis: usize, (s, c): (f64, f64)) -> Mat3 {
    match axis {
        0 => Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        1 => Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// Rodrigues' formula: the rotation `exp([w]x)` for a rotation vector `w` (rad).
///
/// `exp(w) = I + sin t [u]x + (1 - cos t) [u]x^2`, `t = |w|`, `u = w / t`
/// (paper Section 2.2; docs/paper-readings.md, 'Inverse kinematics'; the same
/// as `(1 - cos t) u u^T + cos t I + sin t [u]x`).
pub fn exp_so3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    if t2 < SMALL_ANGLE_RAD * SMALL_ANGLE_RAD {
        let k = skew(w);
        return Mat3::identity() + k * (1.0 - t2 / 6.0) + k * k * (0.5 - t2 / 24.0);
    }
    let t = t2.sqrt();
    rotation_about_axis(&(w / t), t)
}

/// Rotation by `angle` (rad, any sign) about a unit `axis`: Rodrigues'
/// formula `I + sin(angle) [u]x + (1 - cos(angle)) [u]x^2` without the
/// normalisation of [`exp_so3`] (the revolute joints' rotation, on the hot
/// path of kinematics and dynamics).
#[inline]
pub fn rotation_about_axis(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Mat3::identity() + k * s + k * k * (1.0 - c)
}

/// A rotation whose +z axis is the unit vector `z` (world axes): the
/// shortest rotation from +z to `z`; a half turn about x when `z` is -z.
pub fn rotation_from_z(z: &Vec3) -> Mat3 {
    let e_z = Vec3::z();
    let axis = e_z.cross(z);
    let (s, c) = (axis.norm(), e_z.dot(z));
    if s < 1e-12 {
        return if c > 0.0 {
            Mat3::identity()
        } else {
            rot_x(std::f64::consts::PI)
        };
    }
    rotation_about_axis(&(axis / s), s.atan2(c))
}

/// Rotation vector `w` (rad, |w| in [0, pi]) with `exp_so3(w) == r`.
///
/// Robust over the whole range: near 0 it uses the series of `t / sin t`,
/// near pi it recovers the axis from the symmetric part `(R + R^T) / 2`
/// instead of the vanishing skew part (the paper's `asin` form of Section 2.2
/// (docs/paper-readings.md, 'Inverse kinematics') is only valid below pi/2).
pub fn log_so3(r: &Mat3) -> Vec3 {
    let d = Vec3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let cos_t = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin_t = 0.5 * d.norm();
    let t = sin_t.atan2(cos_t);
    if t < SMALL_ANGLE_RAD {
        // t / (2 sin t) ~ 1/2 + t^2 / 12.
        return d * (0.5 + t * t / 12.0);
    }
    if t < std::f64::consts::PI - 1e-3 {
        return d * (t / (2.0 * sin_t));
    }
    // Near pi: R ~ 2 u u^T - I (+ small skew part). Take the column of
    // B = (R + I) / 2 ~ u u^T with the largest diagonal, then fix the sign
    // of u with the skew part.
    let b = (r + r.transpose()) * 0.5 + Mat3::identity() * (-cos_t);
    let b = b / (1.0 - cos_t);
    let mut i = 0;
    for k in 1..3 {
        if b[(k, k)] > b[(i, i)] {
            i = k;
        }
    }
    let mut u = b.column(i).into_owned() / b[(i, i)].max(0.0).sqrt();
    u.normalize_mut();
    if u.dot(&d) < 0.0 {
        u = -u;
    }
    u * t
}

/// Rotation from URDF roll-pitch-yaw (rad): `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_rot(rpy: &Vec3) -> Mat3 {
    rot_z(rpy.z) * rot_y(rpy.y) * rot_x(rpy.x)
}

/// `(sin, cos)` of an angle in degrees, exact (0, +-1) at multiples of
/// 90 deg, where `to_radians().sin_cos()` leaves ~6e-17 residues.
pub fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    if r % 90.0 == 0.0 {
        match (r / 90.0) as u8 {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        deg.to_radians().sin_cos()
    }
}

/// [`rpy_to_rot`] of angles in degrees, exact at multiples of 90 deg
/// ([`sin_cos_deg`]).
pub fn rpy_deg_to_rot(rpy_deg: &Vec3) -> Mat3 {
    rot_axis(2, sin_cos_deg(rpy_deg.z))
        * rot_axis(1, sin_cos_deg(rpy_deg.y))
        * rot_axis(0, sin_cos_deg(rpy_deg.x))
}

/// Roll-pitch-yaw (rad) of a rotation, inverse of [`rpy_to_rot`], with
/// pitch in [-pi/2, pi/2]. At pitch = +-pi/2 (gimbal lock) roll is set to 0.
pub fn rot_to_rpy(r: &Mat3) -> Vec3 {
    let sp = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let pitch = sp.asin();
    if sp.abs() > 1.0 - 1e-12 {
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        return Vec3::new(0.0, pitch, yaw);
    }
    Vec3::new(
        r[(2, 1)].atan2(r[(2, 2)]),
        pitch,
        r[(1, 0)].atan2(r[(0, 0)]),
    )
}

/// Wraps an angle (rad) to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    // Fast path: most angles are already in range (IK calls this in its loop).
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

/// A small deterministic pseudo-random generator (SplitMix64) for test
/// states and sensor noise: same seed, same sequence, on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal sample (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-trip tolerance of exp/log and RPY (rad).
    const ROUND_TRIP_TOL_RAD: f64 = 1e-12;
    /// log(exp(w)) against w, including within 1e-9 rad of pi (rad).
    const LOG_TOL_RAD: f64 = 1e-10;

    #[test]
    fn exp_log_round_trip_including_near_pi() {
        let mut rng = SplitMix64::new(7);
        for k in 0..2000 {
            let u = Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            let t = match k % 4 {
                0 => rng.range(0.0, 1e-7),
                1 => rng.range(0.0, std::f64::consts::PI),
                2 => std::f64::consts::PI - rng.range(0.0, 1e-4),
                _ => std::f64::consts::PI - rng.range(0.0, 1e-9),
            };
            let w = u * t;
            let r = exp_so3(&w);
            assert!((r.transpose() * r - Mat3::identity()).norm() < ROUND_TRIP_TOL_RAD);
            let w2 = log_so3(&r);
            // Near pi, w and -w are the same rotation: compare rotations.
            assert!(
                (exp_so3(&w2) - r).norm() < LOG_TOL_RAD,
                "t = {t}, w = {w:?}, w2 = {w2:?}"
            );
            if t < 3.0 {
                assert!((w2 - w).norm() < LOG_TOL_RAD, "t = {t}");
            }
        }
    }

    #[test]
    fn exp_matches_elementary_rotations() {
        let a = 0.7;
        assert!((exp_so3(&(Vec3::x() * a)) - rot_x(a)).norm() < ROUND_TRIP_TOL_RAD);
        assert!((exp_so3(&(Vec3::y() * a)) - rot_y(a)).norm() < ROUND_TRIP_TOL_RAD);
        assert!((exp_so3(&(Vec3::z() * a)) - rot_z(a)).norm() < ROUND_TRIP_TOL_RAD);
    }

    #[test]
    fn rpy_round_trip_and_convention() {
        let rpy = Vec3::new(0.3, -0.4, 1.1);
        let r = rpy_to_rot(&rpy);
        assert!((rot_to_rpy(&r) - rpy).norm() < ROUND_TRIP_TOL_RAD);
        // URDF: fixed-axis roll about x first, then pitch about y, then yaw about z.
        let expected = rot_z(1.1) * rot_y(-0.4) * rot_x(0.3);
        assert!((r - expected).norm() < ROUND_TRIP_TOL_RAD);
    }

    #[test]
    fn wrap_angle_range() {
        assert!(
            (wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs()
                < ROUND_TRIP_TOL_RAD
        );
        assert_eq!(wrap_angle(-0.5), -0.5);
    }
}
