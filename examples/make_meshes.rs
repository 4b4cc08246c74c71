//! Writes the shipped mesh assets of `scenarios/surfaces/` (binary STL) and
//! checks each loads as a valid dynimp mesh surface:
//!
//! - `assets/meshes/plane.stl`: the nominal wall as two triangles, the
//!   square |x|, |z| <= 1 m in the plane y = 0 facing -y (placed at the
//!   wall's point by `plane_as_mesh.toml`'s `position_m`, so every vertex
//!   coordinate is exact in f32).
//! - `assets/meshes/panel.stl`: a doubly curved panel, a closed slab whose
//!   front is the elliptic paraboloid `y = x^2 / (2 RX) + z^2 / (2 RZ)`
//!   (radii of curvature RX, RZ at the apex, the origin, facing -y) over
//!   |x| <= HALF_X, |z| <= HALF_Z, and whose back is the plane y = BACK_Y;
//!   N x N vertices per face, about 10k triangles in all.
//!
//! `cargo run --release --example make_meshes` (from the crate root).

use dynimp::math::{Pose, Vec3};
use dynimp::physics::{
    ContactMaterial, FrictionParams, MeshData, MeshSurface, Placement, Side, WallMotion,
};

/// Radius of curvature of the panel along x at its apex (m).
const RX: f64 = 0.6;
/// Radius of curvature of the panel along z at its apex (m).
const RZ: f64 = 1.0;
/// Half width along x (m).
const HALF_X: f64 = 0.2;
/// Half height along z (m).
const HALF_Z: f64 = 0.15;
/// The panel's flat back (m, along +y from the apex).
const BACK_Y: f64 = 0.06;
/// Vertices per side of each face's grid.
const N: usize = 50;

/// A binary STL of `data` (normals written as zero: readers recompute them).
fn stl(data: &MeshData) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend((data.triangles.len() as u32).to_le_bytes());
    for t in &data.triangles {
        out.extend([0u8; 12]);
        for &k in t {
            for c in data.vertices[k as usize].iter() {
                out.extend((*c as f32).to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

fn plane() -> MeshData {
    // Wound either way here; `main` turns it to face -y.
    let v = |x: f64, z: f64| Vec3::new(x, 0.0, z);
    MeshData {
        vertices: vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn panel() -> MeshData {
    let mut vertices = Vec::new();
    let coord = |i: usize, half: f64| -half + 2.0 * half * i as f64 / (N - 1) as f64;
    // Front (k = 0) then back (k = 1) grids, index k N^2 + i N + j.
    for k in 0..2 {
        for i in 0..N {
            for j in 0..N {
                let (x, z) = (coord(i, HALF_X), coord(j, HALF_Z));
                let y = if k == 0 {
                    x * x / (2.0 * RX) + z * z / (2.0 * RZ)
                } else {
                    BACK_Y
                };
                vertices.push(Vec3::new(x, y, z));
            }
        }
    }
    let id = |k: usize, i: usize, j: usize| (k * N * N + i * N + j) as u32;
    let mut triangles = Vec::new();
    for i in 0..N - 1 {
        for j in 0..N - 1 {
            let (a, b, c, d) = (
                id(0, i, j),
                id(0, i + 1, j),
                id(0, i + 1, j + 1),
                id(0, i, j + 1),
            );
            // Front and back wound oppositely; `main` turns the whole mesh
            // outward by the volume check.
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
            let (a, b, c, d) = (
                id(1, i, j),
                id(1, i + 1, j),
                id(1, i + 1, j + 1),
                id(1, i, j + 1),
            );
            triangles.push([a, c, b]);
            triangles.push([a, d, c]);
        }
    }
    // Sides: the boundary loop of the front grid joined to the back's.
    let mut ring = Vec::new();
    ring.extend((0..N - 1).map(|i| (i, 0)));
    ring.extend((0..N - 1).map(|j| (N - 1, j)));
    ring.extend((1..N).rev().map(|i| (i, N - 1)));
    ring.extend((1..N).rev().map(|j| (0, j)));
    for s in 0..ring.len() {
        let (p, q) = (ring[s], ring[(s + 1) % ring.len()]);
        let (f0, f1) = (id(0, p.0, p.1), id(0, q.0, q.1));
        let (b0, b1) = (id(1, p.0, p.1), id(1, q.0, q.1));
        triangles.push([f0, b0, b1]);
        triangles.push([f0, b1, f1]);
    }
    MeshData {
        vertices,
        triangles,
    }
}

/// `data` with every triangle reversed.
fn flipped(mut data: MeshData) -> MeshData {
    for t in &mut data.triangles {
        t.swap(1, 2);
    }
    data
}

/// Whether `data` is accepted as a mesh surface (the orientation check).
fn valid(data: &MeshData) -> Result<(), String> {
    let placement = Placement::new(
        Pose::identity(),
        Side::Outside,
        WallMotion::default(),
        [0.0; 3],
    )
    .map_err(|e| e.to_string())?;
    let material = ContactMaterial {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 300.0,
        friction: FrictionParams::default(),
    };
    MeshSurface::new("check", data, placement, material)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

fn main() {
    // The plane must face -y: its first triangle's normal.
    let mut plane = plane();
    let [a, b, c] = plane.triangles[0].map(|k| plane.vertices[k as usize]);
    if (b - a).cross(&(c - a)).y > 0.0 {
        plane = flipped(plane);
    }
    let mut panel = panel();
    if valid(&panel).is_err() {
        panel = flipped(panel);
    }
    valid(&panel).expect("the panel is a valid closed mesh");
    valid(&plane).expect("the plane is a valid oriented sheet");
    std::fs::write("assets/meshes/plane.stl", stl(&plane)).expect("write plane.stl");
    std::fs::write("assets/meshes/panel.stl", stl(&panel)).expect("write panel.stl");
    println!(
        "assets/meshes/plane.stl: {} triangles; assets/meshes/panel.stl: {} triangles",
        plane.triangles.len(),
        panel.triangles.len()
    );
}
