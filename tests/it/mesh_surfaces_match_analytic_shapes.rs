//! Triangle-mesh surfaces against the analytic shapes they stand for
//! (the shipped two-triangle plane equals the wall's
//! half-space, a tessellated sphere stays within its tessellation bound of
//! the ball, and bad meshes are refused in one line naming the file).

use dynimp::math::{Mat3, Pose, SplitMix64, Vec3};
use dynimp::physics::{
    MeshData, MeshNormals, MeshSurface, Placement, Side, Surface, Wall, WallMotion, WallParams,
};

use crate::support::material;

/// Agreement (m) of the mesh plane and the half-space: both are one
/// subtraction and one projection from the same numbers, so rounding of
/// ~0.4 m coordinates (1e-16 relative) only.
const PLANE_TOL_M: f64 = 1e-13;
/// Slack (m) on the tessellation bound for rounding.
const ROUNDING_M: f64 = 1e-12;

fn mesh(data: &MeshData, at: Vec3) -> MeshSurface {
    let placement = Placement::new(
        Pose::new(Mat3::identity(), at),
        Side::Outside,
        WallMotion::default(),
        [0.0; 3],
    )
    .unwrap();
    MeshSurface::new("m", data, placement, material()).unwrap()
}

#[test]
fn the_plane_mesh_is_the_wall() {
    let bytes = std::fs::read("assets/meshes/plane.stl").unwrap();
    let data = MeshData::from_bytes(&bytes, "plane.stl").unwrap();
    assert_eq!(data.triangles.len(), 2);
    let point = Vec3::new(0.10, 0.37, 0.6);
    let m = mesh(&data, point);
    let wall = Wall::new(&WallParams {
        point_m: point.into(),
        normal: [0.0, -1.0, 0.0],
        ..WallParams::default()
    })
    .unwrap();
    let mut rng = SplitMix64::new(7);
    for _ in 0..500 {
        // Within the square, on both sides, up to 5 mm off the plane.
        let p = point
            + Vec3::new(
                rng.range(-0.5, 0.5),
                rng.range(-5e-3, 5e-3),
                rng.range(-0.5, 0.5),
            );
        let (a, b) = (m.signed_distance(&p, 0.0), wall.signed_distance(&p, 0.0));
        assert!(
            (a.distance_m - b.distance_m).abs() < PLANE_TOL_M,
            "{p:?}: {a:?} vs {b:?}"
        );
        assert!(
            (a.normal_w - b.normal_w).norm() < 1e-9,
            "{p:?}: {a:?} vs {b:?}"
        );
        assert_eq!(
            m.query(&p, 0.0).is_some(),
            wall.query(&p, 0.0).is_some(),
            "{p:?}"
        );
    }
}

/// A UV sphere of radius `r` about the origin: `n` segments in longitude,
/// `n / 2` in latitude, vertices on the sphere, counter-clockwise outside.
fn uv_sphere(r: f64, n: usize) -> MeshData {
    let rings = n / 2;
    let mut vertices = vec![Vec3::new(0.0, 0.0, r)];
    for i in 1..rings {
        let th = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..n {
            let ph = std::f64::consts::TAU * j as f64 / n as f64;
            vertices.push(Vec3::new(
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ));
        }
    }
    vertices.push(Vec3::new(0.0, 0.0, -r));
    let south = (vertices.len() - 1) as u32;
    let at = |i: usize, j: usize| (1 + (i - 1) * n + j % n) as u32;
    let mut triangles = Vec::new();
    for j in 0..n {
        triangles.push([0, at(1, j), at(1, j + 1)]);
        triangles.push([south, at(rings - 1, j + 1), at(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..n {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    MeshData {
        vertices,
        triangles,
    }
}

#[test]
fn the_sphere_mesh_is_within_its_tessellation_error_of_the_ball() {
    let r = 0.3;
    let data = uv_sphere(r, 48);
    // The inscribed polyhedron K holds the ball of radius r_in (its nearest
    // face plane) and lies in the ball of radius r; the signed distance
    // falls as the set grows, so sd_r(p) <= sd_K(p) <= sd_r_in(p):
    // 0 <= sd_K - (|p| - r) <= r - r_in.
    let r_in = data
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| data.vertices[k as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            n.dot(&a).abs()
        })
        .fold(f64::INFINITY, f64::min);
    let bound = r - r_in;
    assert!(bound > 0.0 && bound < 2e-3, "r - r_in = {bound}");
    let centre = Vec3::new(0.0, 0.67, 0.6);
    let m = mesh(&data, centre);
    let mut rng = SplitMix64::new(11);
    for _ in 0..500 {
        let dir = Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let p = centre + dir * rng.range(0.2, 0.4);
        let exact = (p - centre).norm() - r;
        let d = m.signed_distance(&p, 0.0).distance_m - exact;
        assert!(
            (-ROUNDING_M..=bound + ROUNDING_M).contains(&d),
            "{p:?}: {d} not in [0, {bound}]"
        );
    }
}

/// Largest angle (rad) between the ball's normal and the smooth mesh
/// normal near the 48-segment UV sphere: the blend of radial vertex
/// normals at the nearest point q is q / |q|, off p / |p| by about
/// |p - q| sin(facet tilt) / |q| <= 5 mm x 0.07 / 0.3 m = 1.2e-3 rad; the
/// vertex pseudo-normals' own tilt (unequal triangles above and below a
/// latitude ring) adds less. 5e-3 rad, against the facets' ~0.065 rad.
const SMOOTH_NORMAL_TOL_RAD: f64 = 5e-3;
/// The facet normals are off by up to half the 2 pi / 48 = 0.13 rad
/// facet angle; 0.03 rad shows they are (the smooth tolerance is 6x below).
const FACET_NORMAL_MIN_RAD: f64 = 0.03;

#[test]
fn smooth_normals_follow_the_ball_that_facets_only_approximate() {
    let r = 0.3;
    let data = uv_sphere(r, 48);
    let centre = Vec3::new(0.0, 0.67, 0.6);
    let facets = mesh(&data, centre);
    let smooth = mesh(&data, centre).with_normals(MeshNormals::Smooth);
    let mut rng = SplitMix64::new(3);
    let (mut worst_facet, mut worst_smooth) = (0.0_f64, 0.0_f64);
    for _ in 0..2000 {
        let dir = Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let p = centre + dir * (r + rng.range(-5e-3, 5e-3));
        let (f, s) = (
            facets.signed_distance(&p, 0.0),
            smooth.signed_distance(&p, 0.0),
        );
        // Only the normal differs: the distance is the mesh's own.
        assert_eq!(f.distance_m, s.distance_m, "{p:?}");
        worst_facet = worst_facet.max(f.normal_w.angle(&dir));
        worst_smooth = worst_smooth.max(s.normal_w.angle(&dir));
    }
    assert!(
        worst_smooth < SMOOTH_NORMAL_TOL_RAD,
        "smooth normals off by {worst_smooth} rad"
    );
    assert!(
        worst_facet > FACET_NORMAL_MIN_RAD,
        "facet normals off by {worst_facet} rad"
    );
}

/// The one-line error of a scenario whose wall is the mesh `stl`.
fn refusal(stl: &[u8]) -> String {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("bad.stl"), stl).unwrap();
    let text = dynimp::builtins::scenario_text("surfaces/plane_as_mesh")
        .unwrap()
        .replace("../../assets/meshes/plane.stl", "bad.stl");
    let path = tmp.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    let e = dynimp::scenario::Scenario::load(&path)
        .unwrap_err()
        .to_string();
    assert!(!e.contains('\n'), "{e}");
    assert!(e.contains("surface[0].file"), "{e}");
    assert!(e.contains("bad.stl"), "{e}");
    e
}

/// An ASCII STL of the given triangles.
fn ascii_stl(triangles: &[[[f64; 3]; 3]]) -> Vec<u8> {
    let mut s = String::from("solid t\n");
    for t in triangles {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for v in t {
            s.push_str(&format!("   vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid t\n");
    s.into_bytes()
}

#[test]
fn bad_meshes_are_refused_naming_the_file() {
    let (a, b, c, d) = (
        [-1.0, 0.0, -1.0],
        [1.0, 0.0, -1.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
    );
    // The second triangle wound against the first across their shared edge.
    let e = refusal(&ascii_stl(&[[a, b, c], [a, d, c]]));
    assert!(e.contains("not consistently oriented"), "{e}");
    // A triangle with two equal corners.
    let e = refusal(&ascii_stl(&[[a, b, c], [a, c, c]]));
    assert!(e.contains("degenerate") || e.contains("refuses"), "{e}");
    // Not a mesh at all.
    let e = refusal(b"hello");
    assert!(e.contains("mesh"), "{e}");
    // A closed tetrahedron wound inward.
    let (o, x, y, z) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let e = refusal(&ascii_stl(&[[o, x, y], [o, y, z], [o, z, x], [x, z, y]]));
    assert!(e.contains("faces inward"), "{e}");
}
