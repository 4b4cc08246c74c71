//! The surface's tilt felt through the sensor: how far the pad is from
//! flush, from the direction of the contact force.
//!
//! The contact law (paper Section 5.2, docs/paper-readings.md) pushes each point along the surface's
//! normal, plus friction against the point's slip. So on a contact that has
//! not yet turned flush, the force the pad exerts leans off the pad's normal
//! (tool y) by the surface's tilt relative to the pad, and the friction
//! lies along the contact point's slip, which is tangent to the surface.
//! Removing the force's component along the slip leaves the surface normal:
//!
//! ```text
//! t_hat = v_c / |v_c|                    the slip's direction
//! n     = unit(F - (F . t_hat) t_hat)    (F itself while |v_c| <= SLIP_MIN_M_PER_S)
//! e_x   = atan2(n_z, n_y)                the roll that turns tool y onto n
//! e_z   = atan2(-n_x, n_y)               the yaw
//! ```
//!
//! The centre of pressure's velocity is taken as slip, which assumes the
//! surface at rest there and the pad pressing at a steady depth. A velocity
//! within 45 degrees of the felt force is taken as motion along the normal
//! instead (pressing, or a surface moving along its normal), and the force
//! is then used as it is: the law's friction leans the force at most
//! atan(mu) off the normal (22 degrees at the default mu_static 0.4), so a
//! true slip lies at least 68 degrees from it. A velocity with both parts
//! leans the estimate. The estimate only bounds the rate of a turn on an
//! edge contact: below the centre-of-pressure weight's f0 (a flush contact)
//! the controller does not use it.
//!
//! `F` is the sensor's force (tool axes) and `v_c` the velocity of the
//! centre of pressure (tool axes, [`pressure_centre_velocity`]): the tool's
//! velocity plus `w x r_cop`.
//! On a contact whose rotation is about one tool axis (an edge along the
//! other), the angle is exact; the controller uses it to slow the moment
//! admittance's turn as the pad nears flush (`controller.moment.admittance` with `rate = "aligned"`).

use super::centre_of_pressure::cop_lever;
use crate::math::{Vec3, Wrench};

/// Below this slip speed (m/s) the friction's direction is not known and
/// the force is taken as normal (the contact law's friction vanishes with
/// the slip: `physics::contact::friction_coefficient`).
pub const SLIP_MIN_M_PER_S: f64 = 1e-4;

/// A velocity whose angle to the felt force has a cosine above this (45
/// degrees) is taken as normal motion, not slip (the module docs).
pub const NORMAL_MOTION_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The velocity (m/s, tool axes) of the centre of pressure, from the
/// sensor's `wrench` (tool axes, moment about the tool origin at the pad
/// face's centre; Fy must exceed 0) and the tool origin's velocity `v_tool`
/// (m/s) and angular velocity `omega_tool` (rad/s), both in tool axes:
/// `v_tool + omega_tool x r_cop` with `r_cop = (Mz / Fy, 0, -Mx / Fy)` on the
/// pad face ([`cop_lever`] gives the levers about x and z).
pub fn pressure_centre_velocity(wrench: &Wrench, v_tool: &Vec3, omega_tool: &Vec3) -> Vec3 {
    let lever = cop_lever(wrench);
    let r_cop = Vec3::new(lever.z, 0.0, lever.x);
    v_tool + omega_tool.cross(&r_cop)
}

/// The misalignment (rad) per tool rotation axis between the pad's normal
/// (tool y) and the surface normal felt through `force_tool` (N, tool axes,
/// the force the pad exerts), with `slip_tool` the centre of pressure's
/// velocity (m/s, tool axes): the roll about x and the yaw about z that turn
/// tool y onto the normal (the module docs); 0 about y. Zero while the force
/// is at most `threshold_n` (N) or does not press along tool y.
pub fn misalignment(force_tool: &Vec3, slip_tool: &Vec3, threshold_n: f64) -> Vec3 {
    let magnitude = force_tool.norm();
    if magnitude <= threshold_n || force_tool.y <= 0.0 {
        return Vec3::zeros();
    }
    let speed = slip_tool.norm();
    let is_slip = speed > SLIP_MIN_M_PER_S
        && (slip_tool.dot(force_tool) / (speed * magnitude)).abs() < NORMAL_MOTION_COS;
    let normal = if is_slip {
        let t_hat = slip_tool / speed;
        force_tool - t_hat * force_tool.dot(&t_hat)
    } else {
        *force_tool
    };
    Vec3::new(normal.z.atan2(normal.y), 0.0, (-normal.x).atan2(normal.y))
}

/// The moment admittance's rate bound (rad/s) on a misalignment `angle`
/// (rad): `clamp(gain |angle|, floor, limit)`, with `gain` (1/s) the
/// alignment gain, `floor` and `limit` (rad/s) the bounds. With `gain = 0`
/// the bound is `limit` (the alignment off).
pub fn rate_bound(angle: f64, gain: f64, floor: f64, limit: f64) -> f64 {
    if gain > 0.0 {
        (gain * angle.abs()).clamp(floor.min(limit), limit)
    } else {
        limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rot_x, rot_z};
    use std::f64::consts::{FRAC_PI_4, FRAC_PI_6};

    /// Angle tolerance (rad): round-off of atan2 on unit-size inputs.
    const ANGLE_TOL_RAD: f64 = 1e-12;
    /// Rate tolerance (rad/s): round-off of one product of unit-size inputs.
    const RATE_TOL_RAD_S: f64 = 1e-12;
    /// Velocity tolerance (m/s): round-off of a cross product of a 1.6 rad/s
    /// rate and a 6 cm lever.
    const VELOCITY_TOL_M_PER_S: f64 = 1e-12;
    /// The friction coefficient of the hand-built contact (dimensionless).
    const MU: f64 = 0.4;

    /// A contact on a surface tilted by `tilt` about tool `axis` (0 = x,
    /// 2 = z), with normal force 10 N and friction MU against a slip along
    /// the surface's tangent `tangent` (tool axes, before the tilt).
    fn contact(axis: usize, tilt: f64, tangent: Vec3) -> (Vec3, Vec3) {
        let r = if axis == 0 { rot_x(tilt) } else { rot_z(tilt) };
        let normal = r * Vec3::y();
        let slip = r * tangent * 0.3;
        (normal * 10.0 - slip.normalize() * 10.0 * MU, slip)
    }

    #[test]
    fn the_tilt_is_recovered_through_friction_along_any_slip() {
        for (axis, tilt) in [(0, FRAC_PI_6), (0, -0.3), (2, FRAC_PI_6), (2, -FRAC_PI_4)] {
            for tangent in [Vec3::x(), Vec3::z(), Vec3::new(1.0, 0.0, -2.0)] {
                let (f, slip) = contact(axis, tilt, tangent);
                let e = misalignment(&f, &slip, 0.05);
                assert!(
                    (e[axis] - tilt).abs() < ANGLE_TOL_RAD,
                    "{axis} {tilt}: {e:?}"
                );
                assert!(e[2 - axis].abs() < ANGLE_TOL_RAD, "{axis} {tilt}: {e:?}");
                assert_eq!(e.y, 0.0);
            }
        }
    }

    #[test]
    fn without_slip_the_force_is_the_normal_and_without_force_nothing() {
        let f = rot_x(FRAC_PI_6) * Vec3::y() * 10.0;
        let e = misalignment(&f, &Vec3::zeros(), 0.05);
        assert!((e.x - FRAC_PI_6).abs() < ANGLE_TOL_RAD, "{e:?}");
        // Friction against a slip taken as normal leans the estimate: the
        // removal is what makes it exact.
        let (f, slip) = contact(0, FRAC_PI_6, Vec3::z());
        let raw = misalignment(&f, &Vec3::zeros(), 0.05);
        assert!((raw.x - FRAC_PI_6).abs() > 0.1, "{raw:?}");
        assert!((misalignment(&f, &slip, 0.05).x - FRAC_PI_6).abs() < ANGLE_TOL_RAD);
        assert_eq!(
            misalignment(&(Vec3::y() * 0.01), &slip, 0.05),
            Vec3::zeros()
        );
        assert_eq!(
            misalignment(&(-Vec3::y() * 10.0), &slip, 0.05),
            Vec3::zeros()
        );
    }

    #[test]
    fn the_bound_is_proportional_between_floor_and_limit() {
        assert_eq!(rate_bound(0.5, 0.0, 0.1, 1.6), 1.6);
        assert_eq!(rate_bound(0.5, 10.0, 0.1, 1.6), 1.6);
        assert!((rate_bound(-0.05, 10.0, 0.1, 1.6) - 0.5).abs() < RATE_TOL_RAD_S);
        assert_eq!(rate_bound(0.001, 10.0, 0.1, 1.6), 0.1);
        // A floor above the limit is the limit.
        assert_eq!(rate_bound(0.001, 10.0, 2.0, 1.6), 1.6);
    }

    /// A pad pivoting about an edge row: the tool origin moves at
    /// `-w x r_edge`, so the centre of pressure (on the edge) stands still.
    /// The edge's position comes from the sensor's moment alone.
    #[test]
    fn a_pad_pivoting_about_its_edge_has_a_still_centre_of_pressure() {
        // Edge rows at tool z = -6 cm (a turn about x) and x = +2 cm (about z).
        for (edge, omega) in [
            (Vec3::new(0.0, 0.0, -0.06), Vec3::new(1.6, 0.0, 0.0)),
            (Vec3::new(0.02, 0.0, 0.0), Vec3::new(0.0, 0.0, -1.6)),
        ] {
            let force = Vec3::new(0.0, 10.0, 0.0);
            let wrench = Wrench {
                force,
                moment: edge.cross(&force),
            };
            let v_origin = -omega.cross(&edge);
            let v = pressure_centre_velocity(&wrench, &v_origin, &omega);
            assert!(v.norm() < VELOCITY_TOL_M_PER_S, "{edge:?}: {v:?}");
            // The origin itself moves: the check can fail.
            assert!(v_origin.norm() > 0.01);
        }
    }

    /// Motion along the normal is not slip: the force is used as it is, so
    /// pressing in on a flat contact reads no tilt; taken as slip it would
    /// remove the normal force itself.
    #[test]
    fn motion_along_the_force_is_not_slip() {
        let f = Vec3::new(0.0, 10.0, 0.0);
        let pressing = Vec3::new(0.0, 0.05, 1e-3);
        assert_eq!(misalignment(&f, &pressing, 0.05), Vec3::zeros());
    }
}
