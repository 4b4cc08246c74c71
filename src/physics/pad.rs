//! The eraser pad: its contact points in the tool frame (paper Section 5.2:
//! a 4 cm x 12 cm rectangle sampled by 35 points) and how a surface's total
//! stiffness and damping are split among them.

use super::material::{ContactMaterial, PointLaw};
use crate::math::Vec3;

/// Grid points across the pad's 4 cm side (tool x).
pub const PAD_POINTS_X: usize = 5;
/// Grid points along the pad's 12 cm side (tool z).
pub const PAD_POINTS_Z: usize = 7;
/// Number of contact points on the pad (paper Section 5.2: 35).
pub const N_PAD_POINTS: usize = PAD_POINTS_X * PAD_POINTS_Z;
/// Pad width along tool x (m), spanned edge to edge by the grid.
pub const PAD_WIDTH_M: f64 = 0.04;
/// Pad length along tool z (m), spanned edge to edge by the grid.
pub const PAD_LENGTH_M: f64 = 0.12;

/// The pad's contact points in the tool frame (m): a 5 x 7 grid over the
/// pad face in the tool x-z plane (y = 0), corners included,
/// x in {-2, -1, 0, 1, 2} cm, z in {-6, -4, ..., 6} cm. Index `iz * 5 + ix`.
pub fn pad_points_tool() -> [Vec3; N_PAD_POINTS] {
    std::array::from_fn(|k| {
        let (ix, iz) = (k % PAD_POINTS_X, k / PAD_POINTS_X);
        let x = PAD_WIDTH_M * (ix as f64 / (PAD_POINTS_X - 1) as f64 - 0.5);
        let z = PAD_LENGTH_M * (iz as f64 / (PAD_POINTS_Z - 1) as f64 - 0.5);
        Vec3::new(x, 0.0, z)
    })
}

/// The pad: its contact points (m, tool frame), the paper's 5 x 7 grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Pad {
    /// Contact points in the tool frame (m), indexed as [`pad_points_tool`].
    pub points_tool: [Vec3; N_PAD_POINTS],
}

impl Default for Pad {
    /// The paper's eraser (Section 5.2).
    fn default() -> Self {
        Self {
            points_tool: pad_points_tool(),
        }
    }
}

impl Pad {
    /// The law of one point against `material`: the material's totals split
    /// equally among the pad's points.
    pub fn point_law(&self, material: &ContactMaterial) -> PointLaw {
        material.per_point(self.points_tool.len())
    }

    /// A ball holding every point: its centre, the points' centroid (m,
    /// tool frame), and its radius, the farthest point's distance from it (m).
    pub fn bounding_ball_tool(&self) -> (Vec3, f64) {
        let n = self.points_tool.len() as f64;
        let center = self.points_tool.iter().sum::<Vec3>() / n;
        let radius = self
            .points_tool
            .iter()
            .map(|p| (p - center).norm())
            .fold(0.0, f64::max);
        (center, radius)
    }
}
