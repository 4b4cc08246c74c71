//! A triangle-mesh surface (`shape = "mesh"`): parry's `TriMesh` with its
//! BVH, placed, moving and sided like the primitives ([`super::placement`]).
//!
//! The sign comes from the mesh's orientation: parry's pseudo-normals
//! (`TriMeshFlags::ORIENTED`; angle-weighted at vertices, averaged at edges,
//! Baerentzen & Aanaes 2005) say whether a point lies behind the nearest
//! feature, so a point is inside when it is behind its nearest feature's
//! pseudo-normal. That is exact for a closed, consistently oriented mesh and
//! one-sided for an open oriented sheet (a patch of wall).
//!
//! Queries are bounded: a point farther than [`QUERY_MAX_DISTANCE_M`] from
//! the mesh's bounding box cannot touch it and is answered without the BVH;
//! nearer points ask the BVH for the nearest triangle within
//! [`QUERY_MAX_DISTANCE_M`] and only fall back to the unbounded projection
//! when none is (a point deep inside a large closed mesh). A pad point's
//! search starts from the triangle it found last step (its
//! [`QueryHint`]): bounded by that triangle's distance it visits only the
//! BVH nodes near the point and finds exactly the triangle the full search
//! would. A pad whose bounding ball is that far from the box skips the mesh
//! with one test ([`Surface::may_touch_ball`]).

use std::sync::Arc;

use rapier3d_f64::parry::query::{PointQuery, PointQueryWithLocation};
use rapier3d_f64::parry::shape::{TriMesh, TriMeshFlags, TrianglePointLocation};
use serde::{Deserialize, Serialize};

use super::material::ContactMaterial;
use super::placement::{Placement, box_distance};
use super::surface::{CollisionView, QueryHint, SignedDistance, Surface, SurfaceContact};
use super::{from_glam, to_glam, to_glam_pose};
use crate::math::{Pose, Vec3};
pub use crate::shape::MeshData;

/// Most triangles a mesh may have: 1e6 triangles are ~100 MB of parry mesh
/// and BVH, beyond any obstacle this simulator needs (the shipped panel has
/// ~10k); the 16 MB input-file limit already caps a binary STL at ~335k.
pub const MAX_MESH_TRIANGLES: usize = 1_000_000;

/// A triangle whose area is below this fraction of the squared diagonal of
/// the mesh's bounding box is degenerate (no reliable normal): 1e-12 is a
/// 1 um^2 triangle on a 1 m mesh, far below any meaningful facet.
pub const DEGENERATE_AREA_FRACTION: f64 = 1e-12;

/// Distance (m) within which a point's nearest triangle is searched with
/// the BVH before the unbounded search: 5 cm, five times the default 1 cm
/// penetration bound, so every point in contact is answered by the bounded
/// search.
pub const QUERY_MAX_DISTANCE_M: f64 = 0.05;

/// Slack (m) over the hinted triangle's distance in a warm-started search:
/// a nanometre, far above the rounding of a distance (~1e-17 m at 0.1 m),
/// so the bound always holds the hinted triangle, and far below the mesh's
/// scale, so the search stays local.
pub const WARM_SLACK_M: f64 = 1e-9;

/// Distance (m) below which a point counts as on the mesh, where the
/// projection gives no direction and the normal is the triangle's.
const ON_SURFACE_M: f64 = 1e-12;

/// Which normal a mesh reports for contact and for a path following it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshNormals {
    /// The normal of the feature found: the triangle's own on its face, the
    /// direction to the nearest edge or vertex point off it (the mesh is
    /// the surface; the normal jumps from facet to facet).
    #[default]
    Facets,
    /// Interpolated vertex normals (Phong): the nearest point's barycentric
    /// blend of parry's angle-weighted vertex pseudo-normals, normalised. A
    /// modelling choice for a mesh that stands for a smooth surface; the
    /// distance (so the depth) is the mesh's own either way.
    Smooth,
}

/// Why a mesh was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct MeshError(pub String);

/// A validated triangle-mesh surface.
#[derive(Clone)]
pub struct MeshSurface {
    name: String,
    mesh: Arc<TriMesh>,
    /// Bounding box of the mesh in its frame S (min, max corners, m).
    aabb_s: (Vec3, Vec3),
    placement: Placement,
    material: ContactMaterial,
    normals: MeshNormals,
}

impl std::fmt::Debug for MeshSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshSurface")
            .field("name", &self.name)
            .field("triangles", &self.mesh.num_triangles())
            .field("placement", &self.placement)
            .finish()
    }
}

impl MeshData {
    /// Reads an STL (binary or ASCII) or OBJ file's bytes with `mesh-loader`
    /// (the format from `file_name`'s extension); every mesh of the file is
    /// merged into one.
    pub fn from_bytes(bytes: &[u8], file_name: &str) -> Result<Self, MeshError> {
        let scene = mesh_loader::Loader::default()
            .merge_meshes(true)
            .load_from_slice(bytes, file_name)
            .map_err(|e| match e.kind() {
                // mesh-loader's own text for these prints a `{path:?}` placeholder.
                std::io::ErrorKind::Unsupported => MeshError(format!(
                    "cannot read the mesh: '{file_name}' is not an STL or OBJ file (by its extension .stl or .obj, or an ASCII STL's leading `solid`)"
                )),
                _ => MeshError(format!("cannot read the mesh: {e}")),
            })?;
        let mut data = MeshData {
            vertices: Vec::new(),
            triangles: Vec::new(),
        };
        for mesh in &scene.meshes {
            let base = data.vertices.len() as u32;
            data.vertices.extend(
                mesh.vertices
                    .iter()
                    .map(|v| Vec3::new(v[0] as f64, v[1] as f64, v[2] as f64)),
            );
            data.triangles
                .extend(mesh.faces.iter().map(|f| f.map(|i| i + base)));
        }
        Ok(data)
    }
}

impl MeshSurface {
    /// A mesh surface named `name` from `data` placed by `placement`.
    ///
    /// Refused: no triangle, more than [`MAX_MESH_TRIANGLES`], a non-finite
    /// vertex or an index out of range, a degenerate triangle
    /// ([`DEGENERATE_AREA_FRACTION`]), an edge used twice in the same
    /// direction (inconsistent orientation or more than two triangles on it),
    /// or a closed mesh whose triangles face inward (negative volume).
    pub fn new(
        name: &str,
        data: &MeshData,
        placement: Placement,
        material: ContactMaterial,
    ) -> Result<Self, MeshError> {
        let n = data.triangles.len();
        if n == 0 {
            return Err(MeshError("the mesh has no triangle".into()));
        }
        if n > MAX_MESH_TRIANGLES {
            return Err(MeshError(format!(
                "the mesh has {n} triangles, more than {MAX_MESH_TRIANGLES}"
            )));
        }
        if let Some(i) = data
            .vertices
            .iter()
            .position(|v| !v.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError(format!("vertex {i} is not finite")));
        }
        let nv = data.vertices.len() as u32;
        if let Some(i) = data
            .triangles
            .iter()
            .position(|t| t.iter().any(|&k| k >= nv))
        {
            return Err(MeshError(format!(
                "triangle {i} names a vertex beyond the {nv} given"
            )));
        }
        let vertices = data.vertices.iter().map(to_glam).collect();
        let mesh = TriMesh::with_flags(
            vertices,
            data.triangles.clone(),
            TriMeshFlags::MERGE_DUPLICATE_VERTICES,
        )
        .map_err(|e| MeshError(format!("parry refuses the mesh: {e}")))?;
        let aabb = mesh.local_aabb();
        let aabb_s = (from_glam(aabb.mins), from_glam(aabb.maxs));
        let diagonal2 = (aabb_s.1 - aabb_s.0).norm_squared();
        let corners = |t: &[u32; 3]| t.map(|k| from_glam(mesh.vertices()[k as usize]));
        for (i, t) in mesh.indices().iter().enumerate() {
            let [a, b, c] = corners(t);
            let area = 0.5 * (b - a).cross(&(c - a)).norm();
            if area <= DEGENERATE_AREA_FRACTION * diagonal2 {
                return Err(MeshError(format!(
                    "triangle {i} is degenerate (area {area:e} m^2)"
                )));
            }
        }
        let closed = check_orientation(mesh.indices())?;
        if closed {
            // Divergence theorem: the volume is sum a . (b x c) / 6, > 0 when
            // the triangles are counter-clockwise seen from outside.
            let volume: f64 = mesh
                .indices()
                .iter()
                .map(|t| {
                    let [a, b, c] = corners(t);
                    a.dot(&b.cross(&c)) / 6.0
                })
                .sum();
            if volume <= 0.0 {
                return Err(MeshError(format!(
                    "the closed mesh faces inward (volume {volume:e} m^3): its triangles must be counter-clockwise seen from outside"
                )));
            }
        }
        let mut mesh = mesh;
        mesh.set_flags(TriMeshFlags::MERGE_DUPLICATE_VERTICES | TriMeshFlags::ORIENTED)
            .map_err(|e| MeshError(format!("parry refuses the mesh's topology: {e}")))?;
        Ok(Self {
            name: name.to_string(),
            mesh: Arc::new(mesh),
            aabb_s,
            placement,
            material,
            normals: MeshNormals::Facets,
        })
    }

    /// The same surface reporting `normals` (default [`MeshNormals::Facets`]).
    pub fn with_normals(mut self, normals: MeshNormals) -> Self {
        self.normals = normals;
        self
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.mesh.num_triangles()
    }

    /// The triangles as the physics queries them, in the mesh's frame S
    /// (m; a viewer draws this).
    pub fn mesh_data(&self) -> MeshData {
        MeshData {
            vertices: self.mesh.vertices().iter().map(|&v| from_glam(v)).collect(),
            triangles: self.mesh.indices().to_vec(),
        }
    }

    /// Signed distance of `p_s` (m, frame S) and the outward unit normal (S
    /// axes), searching all distances.
    fn solid_distance(&self, p_s: &Vec3) -> (f64, Vec3) {
        self.bounded_distance(p_s, f64::MAX)
            .map_or((f64::INFINITY, Vec3::z()), |(d, n, _)| (d, n))
    }

    /// [`Self::solid_distance`] and the nearest triangle when that triangle
    /// is within `max_dist_m`, else `None`.
    fn bounded_distance(&self, p_s: &Vec3, max_dist_m: f64) -> Option<(f64, Vec3, u32)> {
        let pt = to_glam(p_s);
        let (proj, (tri, location)) = self
            .mesh
            .project_local_point_and_get_location_with_max_dist(pt, false, max_dist_m)?;
        let d = p_s - from_glam(proj.point);
        let dist = d.norm();
        if let Some(n) = self.smooth_normal(tri, &location) {
            let signed = if proj.is_inside { -dist } else { dist };
            return Some((if dist > ON_SURFACE_M { signed } else { 0.0 }, n, tri));
        }
        if dist > ON_SURFACE_M {
            return Some(if proj.is_inside {
                (-dist, -d / dist, tri)
            } else {
                (dist, d / dist, tri)
            });
        }
        let n = self
            .mesh
            .triangle(tri)
            .normal()
            .map_or_else(Vec3::z, from_glam);
        Some((0.0, n, tri))
    }

    /// With [`MeshNormals::Smooth`], the interpolated vertex normal at
    /// `location` on triangle `tri` (S axes); else `None`.
    fn smooth_normal(&self, tri: u32, location: &TrianglePointLocation) -> Option<Vec3> {
        if self.normals != MeshNormals::Smooth {
            return None;
        }
        let pseudo = self.mesh.pseudo_normals_if_oriented()?;
        let bc = location.barycentric_coordinates()?;
        let corners = self.mesh.indices()[tri as usize];
        let n: Vec3 = (0..3)
            .map(|k| from_glam(pseudo.vertices_pseudo_normal[corners[k] as usize]) * bc[k])
            .sum();
        n.try_normalize(0.0)
    }

    /// [`Self::bounded_distance`] within [`QUERY_MAX_DISTANCE_M`], started
    /// from the triangle in `hint`, and the triangle found left in `hint`.
    ///
    /// The nearest triangle is no farther than the hinted one, so the BVH
    /// search bounded by the hinted triangle's distance (plus
    /// [`WARM_SLACK_M`]) prunes every subtree the full search would visit
    /// in vain and finds the same triangle: parry's search visits the BVH in
    /// a fixed order and keeps the first triangle of least distance, and a
    /// subtree beyond the bound holds no triangle at the least distance.
    fn warm_bounded_distance(&self, p_s: &Vec3, hint: &mut QueryHint) -> Option<(f64, Vec3)> {
        let bound = hint
            .0
            .filter(|&tri| (tri as usize) < self.mesh.num_triangles())
            .map(|tri| {
                let pt = to_glam(p_s);
                let proj = self.mesh.triangle(tri).project_local_point(pt, false);
                (proj.point - pt).length() + WARM_SLACK_M
            })
            .filter(|&b| b < QUERY_MAX_DISTANCE_M);
        let found = bound
            .and_then(|b| self.bounded_distance(p_s, b))
            .or_else(|| self.bounded_distance(p_s, QUERY_MAX_DISTANCE_M));
        *hint = QueryHint(found.map(|(_, _, tri)| tri));
        found.map(|(d, n, _)| (d, n))
    }
}

/// Checks every directed edge appears once (consistent orientation, at most
/// two triangles per edge); returns whether the mesh is closed (every edge
/// has its opposite).
fn check_orientation(triangles: &[[u32; 3]]) -> Result<bool, MeshError> {
    let mut edges = std::collections::HashMap::with_capacity(triangles.len() * 3);
    for (i, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let e = (t[k], t[(k + 1) % 3]);
            if let Some(j) = edges.insert(e, i) {
                return Err(MeshError(format!(
                    "triangles {j} and {i} run along the edge between vertices {} and {} in the same direction: the mesh is not consistently oriented (or more than two triangles share the edge)",
                    e.0, e.1
                )));
            }
        }
    }
    Ok(edges.keys().all(|&(a, b)| edges.contains_key(&(b, a))))
}

impl Surface for MeshSurface {
    fn name(&self) -> &str {
        &self.name
    }

    fn signed_distance(&self, p_w: &Vec3, t: f64) -> SignedDistance {
        self.placement
            .signed_distance(p_w, t, |p_s| self.solid_distance(p_s))
    }

    fn query(&self, p_w: &Vec3, t: f64) -> Option<SurfaceContact> {
        let mut out = [None];
        self.query_many(
            std::slice::from_ref(p_w),
            t,
            &mut [QueryHint::default()],
            &mut out,
        );
        out[0]
    }

    fn query_many(
        &self,
        points_w: &[Vec3],
        t: f64,
        hints: &mut [QueryHint],
        out: &mut [Option<SurfaceContact>],
    ) {
        let inside_side = self.placement.side() == super::primitive::Side::Inside;
        let x_ws = self.placement.pose(t);
        let r_sw = x_ws.rotation.transpose();
        let velocity_w = self.placement.velocity_w(t);
        for ((p_w, hint), o) in points_w.iter().zip(hints.iter_mut()).zip(out.iter_mut()) {
            let p_s = r_sw * (p_w - x_ws.translation);
            // Outside the box by more than the bound: outside the solid, no
            // contact (unless the solid is the complement).
            let answer = if box_distance(&self.aabb_s, &p_s) > QUERY_MAX_DISTANCE_M {
                (!inside_side).then_some(None)
            } else {
                self.warm_bounded_distance(&p_s, hint).map(Some)
            };
            let (mut distance_m, mut n_s) = match answer {
                Some(Some(d)) => d,
                Some(None) => {
                    *o = None;
                    continue;
                }
                None => self.solid_distance(&p_s),
            };
            if inside_side {
                distance_m = -distance_m;
                n_s = -n_s;
            }
            *o = (distance_m < 0.0).then(|| SurfaceContact {
                depth_m: -distance_m,
                normal_w: x_ws.rotation * n_s,
                velocity_w,
            });
        }
    }

    fn may_touch_ball(&self, center_w: &Vec3, radius_m: f64, t: f64) -> bool {
        // Beyond the box by more than the search bound every point of the
        // ball is answered "outside" by `query_many`'s own box test.
        self.placement
            .ball_may_touch(&self.aabb_s, center_w, radius_m + QUERY_MAX_DISTANCE_M, t)
    }

    fn pose(&self, t: f64) -> Pose {
        self.placement.pose(t)
    }

    fn material(&self) -> &ContactMaterial {
        &self.material
    }

    fn collision(&self, t: f64) -> Option<CollisionView<'_>> {
        Some(CollisionView {
            shape: self.mesh.as_ref(),
            x_w_shape: to_glam_pose(&self.placement.pose(t)),
            inside: self.placement.side() == super::primitive::Side::Inside,
        })
    }

    fn shape(&self) -> Option<crate::shape::Shape<MeshData>> {
        Some(crate::shape::Shape::Mesh(self.mesh_data()))
    }
}
