//! Where on the pad the contact presses: the centre of pressure from the
//! sensor's wrench, and the edge weight the moment law gates by (1 on an
//! edge contact, 0 on a flush one).

use crate::math::{Vec3, Wrench};
use crate::physics::pad::{PAD_LENGTH_M, PAD_WIDTH_M};

/// The pad's half-extent (m) across each tool rotation axis: the lever an
/// edge contact's moment about that axis has. About x the pad's length
/// (tool z), about z its width (tool x); about the normal y none (0).
const PAD_HALF_EXTENT_M: [f64; 3] = [PAD_LENGTH_M / 2.0, 0.0, PAD_WIDTH_M / 2.0];

/// The centre of pressure's lever (m) per tool rotation axis from the
/// sensor's `wrench` (tool axes, moment about the tool origin at the pad
/// face's centre, tool y the pad normal): for normal point forces f_k at
/// (x_k, 0, z_k), `Mx = -sum z_k f_k` and `Mz = sum x_k f_k`, so about x it
/// is `cop_z = -Mx / Fy` and about z `cop_x = Mz / Fy`; about y 0.
/// Only meaningful while `Fy > 0` (the caller checks).
pub fn cop_lever(wrench: &Wrench) -> Vec3 {
    let fy = wrench.force.y;
    Vec3::new(-wrench.moment.x / fy, 0.0, wrench.moment.z / fy)
}

/// The admittance's weight per tool rotation axis, in [0, 1], from the
/// sensor's `wrench`, the gate `[f0, f1]`
/// (`controller.moment.admittance.gate.cop_fraction`, or `cop_fraction` under `rate = "aligned"`) and the contact threshold
/// `threshold_n` (N): `w_i = clamp((|cop_i| / a_i - f0) / (f1 - f0), 0, 1)`
/// with `cop` from [`cop_lever`] and `a_i` the pad's half-extent across
/// axis i; 0 about the normal y and while `Fy <= threshold_n`.
pub fn cop_weight(wrench: &Wrench, [f0, f1]: [f64; 2], threshold_n: f64) -> Vec3 {
    if wrench.force.y <= threshold_n {
        return Vec3::zeros();
    }
    let cop = cop_lever(wrench);
    Vec3::from_fn(|i, _| {
        let a = PAD_HALF_EXTENT_M[i];
        if a > 0.0 {
            ((cop[i].abs() / a - f0) / (f1 - f0)).clamp(0.0, 1.0)
        } else {
            0.0
        }
    })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// Normal point forces `fy_k` (N, pad on surface, tool +y) at pad points
    /// `(x_k, 0, z_k)`: their wrench about the tool origin by `r x f`.
    pub(in crate::control::hybrid) fn point_forces(points: &[(f64, f64, f64)]) -> Wrench {
        let mut w = Wrench {
            force: Vec3::zeros(),
            moment: Vec3::zeros(),
        };
        for &(x, z, fy) in points {
            let f = Vec3::new(0.0, fy, 0.0);
            w.force += f;
            w.moment += Vec3::new(x, 0.0, z).cross(&f);
        }
        w
    }

    /// Agreement of a lever or weight with its hand value (m, or 1).
    const COP_TOL: f64 = 1e-12;

    /// Two rows of normal forces: the centre of pressure is their
    /// force-weighted mean position, (x, z) = (sum f x, sum f z) / sum f;
    /// `cop_lever` reports z about tool x and x about tool z.
    #[test]
    fn the_centre_of_pressure_is_the_force_weighted_mean_of_the_points() {
        let w = point_forces(&[(0.02, -0.06, 6.0), (-0.01, 0.04, 2.0)]);
        let (x, z) = (
            (6.0 * 0.02 - 2.0 * 0.01) / 8.0,
            (-6.0 * 0.06 + 2.0 * 0.04) / 8.0,
        );
        let cop = cop_lever(&w);
        assert!((cop.x - z).abs() < COP_TOL, "{cop:?}: z {z}");
        assert!((cop.z - x).abs() < COP_TOL, "{cop:?}: x {x}");
        assert_eq!(cop.y, 0.0);
    }

    /// The weight against its hand formula: the pad's half-extents are 6 cm
    /// across tool x and 2 cm across tool z.
    #[test]
    fn the_gate_weight_rises_linearly_from_f0_to_f1_of_the_half_extent() {
        let gate = [0.5, 0.8];
        let threshold = 0.05;
        // About x: |cop_z| = 4.5 cm = 0.75 a -> (0.75 - 0.5) / 0.3; about z:
        // |cop_x| = 0.8 cm = 0.4 a -> 0.
        let w = cop_weight(&point_forces(&[(-0.008, 0.045, 10.0)]), gate, threshold);
        assert!((w.x - 0.25 / 0.3).abs() < COP_TOL, "{w:?}");
        assert_eq!((w.y, w.z), (0.0, 0.0));
        // An edge corner: both at 1.
        let w = cop_weight(&point_forces(&[(0.02, -0.06, 10.0)]), gate, threshold);
        assert_eq!(w, Vec3::new(1.0, 0.0, 1.0));
        // Below the contact threshold: none.
        let w = cop_weight(&point_forces(&[(0.02, -0.06, 0.04)]), gate, threshold);
        assert_eq!(w, Vec3::zeros());
    }
}
