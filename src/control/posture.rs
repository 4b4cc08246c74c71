//! Switch matrices and the posture component decomposition (paper Section 3.2).
//!
//! A hybrid task frees some translational axes (force-controlled, `S_f`) and
//! some rotational axes (moment-controlled, `S_m`). Translations separate
//! component-wise: `p_hat = S_p p_ref + S_f p`. Rotations do not, so the paper
//! decomposes the posture error into elementary rotations in an order chosen
//! so that the free axes' rotations can be split off exactly:
//!
//! `E = R_ref^T R = R_free R_ctrl`, with `R_free` the product of rotations
//! about the free (moment-controlled) tool axes and `R_ctrl` about the
//! posture-controlled ones. The virtual target `R_hat = R_ref R_free` then
//! follows the current posture about the free axes, and the residual
//! `R_hat^T R = R_ctrl` that position control corrects is a rotation about
//! the controlled axes only. (This is the paper's condition
//! `R_hat = R(u, theta_u) R_ref` written in the tool frame.)

use crate::math::{Mat3, Vec3, rot_x, rot_y, rot_z};

/// Which of the three tool axes (x, y, z) are selected: the diagonal of a
/// switch matrix (`true` = 1).
pub type AxisMask = [bool; 3];

/// `S v`: zeroes the components of `v` whose mask entry is `false`.
pub fn select(mask: &AxisMask, v: &Vec3) -> Vec3 {
    Vec3::from_fn(|i, _| if mask[i] { v[i] } else { 0.0 })
}

/// `(I - S) v`: zeroes the components of `v` whose mask entry is `true`.
pub fn select_complement(mask: &AxisMask, v: &Vec3) -> Vec3 {
    v - select(mask, v)
}

/// Elementary rotation about axis `axis` (0 = x, 1 = y, 2 = z) by `angle` (rad).
pub fn elementary_rotation(axis: usize, angle: f64) -> Mat3 {
    match axis {
        0 => rot_x(angle),
        1 => rot_y(angle),
        _ => rot_z(angle),
    }
}

/// Tait-Bryan decomposition `R = R_i(a) R_j(b) R_k(c)` for the axis order
/// `(i, j, k)`, a permutation of (0, 1, 2). Returns `(a, b, c)` (rad) with
/// `b` in [-pi/2, pi/2].
pub fn tait_bryan(r: &Mat3, order: [usize; 3]) -> [f64; 3] {
    let [i, j, k] = order;
    // Parity of the permutation: +1 for (x y z), (y z x), (z x y).
    let e = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let b = (e * r[(i, k)]).clamp(-1.0, 1.0).asin();
    let a = (-e * r[(j, k)]).atan2(r[(k, k)]);
    let c = (-e * r[(i, j)]).atan2(r[(i, i)]);
    [a, b, c]
}

/// The decomposition order for a set of free axes: the free axes first (in
/// x, y, z order), then the controlled ones.
pub fn decomposition_order(free: &AxisMask) -> [usize; 3] {
    let mut order = [0usize; 3];
    let mut n = 0;
    for pass_free in [true, false] {
        for (axis, &is_free) in free.iter().enumerate() {
            if is_free == pass_free {
                order[n] = axis;
                n += 1;
            }
        }
    }
    order
}

/// The posture component decomposition of `E = R_ref^T R`: returns the
/// rotation angles (rad) about each free tool axis (0 for controlled axes),
/// such that `E = R_free R_ctrl` with `R_free` built from those angles by
/// [`free_rotation`].
pub fn free_angles(error: &Mat3, free: &AxisMask) -> Vec3 {
    let order = decomposition_order(free);
    let angles = tait_bryan(error, order);
    let mut out = Vec3::zeros();
    for (slot, &axis) in order.iter().enumerate() {
        if free[axis] {
            out[axis] = angles[slot];
        }
    }
    out
}

/// `R_free`: the product, in decomposition order, of rotations about the free
/// axes by `angles` (rad; entries of controlled axes are ignored).
pub fn free_rotation(angles: &Vec3, free: &AxisMask) -> Mat3 {
    decomposition_order(free)
        .iter()
        .filter(|&&axis| free[axis])
        .fold(Mat3::identity(), |acc, &axis| {
            acc * elementary_rotation(axis, angles[axis])
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{SplitMix64, exp_so3, log_so3};

    /// Round-trip tolerance of the decompositions (rad).
    const DECOMPOSITION_TOL_RAD: f64 = 1e-12;

    const ALL_ORDERS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];

    #[test]
    fn tait_bryan_round_trips_for_every_order() {
        let mut rng = SplitMix64::new(3);
        for order in ALL_ORDERS {
            for _ in 0..200 {
                let (a, b, c) = (
                    rng.range(-3.0, 3.0),
                    rng.range(-1.5, 1.5),
                    rng.range(-3.0, 3.0),
                );
                let r = elementary_rotation(order[0], a)
                    * elementary_rotation(order[1], b)
                    * elementary_rotation(order[2], c);
                let [a2, b2, c2] = tait_bryan(&r, order);
                assert!((a2 - a).abs() < DECOMPOSITION_TOL_RAD, "{order:?}");
                assert!((b2 - b).abs() < DECOMPOSITION_TOL_RAD, "{order:?}");
                assert!((c2 - c).abs() < DECOMPOSITION_TOL_RAD, "{order:?}");
            }
        }
    }

    #[test]
    fn residual_after_freeing_is_about_controlled_axes_only() {
        // Paper's wiping task: moments controlled about tool x and z, posture about y.
        let free: AxisMask = [true, false, true];
        let mut rng = SplitMix64::new(11);
        for _ in 0..500 {
            let w = Vec3::new(
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
            );
            let e = exp_so3(&w);
            let r_free = free_rotation(&free_angles(&e, &free), &free);
            let residual = log_so3(&(r_free.transpose() * e));
            assert!(
                residual.x.abs() < DECOMPOSITION_TOL_RAD
                    && residual.z.abs() < DECOMPOSITION_TOL_RAD,
                "{residual:?}"
            );
        }
    }

    #[test]
    fn a_pure_rotation_about_a_free_axis_is_followed_exactly() {
        let free: AxisMask = [true, false, true];
        let e = rot_z(0.2);
        let angles = free_angles(&e, &free);
        assert!((angles - Vec3::new(0.0, 0.0, 0.2)).norm() < DECOMPOSITION_TOL_RAD);
        let e = rot_y(0.2);
        assert!(free_angles(&e, &free).norm() < DECOMPOSITION_TOL_RAD);
    }

    #[test]
    fn switch_matrices_are_complementary() {
        let mask: AxisMask = [false, true, false];
        let v = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(select(&mask, &v), Vec3::new(0.0, 2.0, 0.0));
        assert_eq!(select_complement(&mask, &v), Vec3::new(1.0, 0.0, 3.0));
        assert_eq!(select(&mask, &v) + select_complement(&mask, &v), v);
    }
}
