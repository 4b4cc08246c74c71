//! The arm's links against the surfaces: the URDF's
//! collision shapes as read, hand-placed links against a plane, a box (also
//! moving) and a pipe's inner wall with depths from hand formulas, and the
//! the mesh branch against a mesh plane, and the
//! shipped `obstacle_in_the_way` scenario reporting `link_in_surface` for
//! link 6 in the box when the tool's path says it enters it, while the
//! nominal wipe reports none.

use std::f64::consts::{FRAC_PI_2, PI};

use dynimp::builtins;
use dynimp::kinematics::{ChainPoses, forward_kinematics};
use dynimp::math::{Mat3, Pose, Vec3, rot_x, rot_y};
use dynimp::model::{Arm, LinkCollision, ModelError};
use dynimp::physics::links::RIM_SAMPLES;
use dynimp::physics::{
    LinkCheck, LinkHit, MeshData, MeshSurface, Placement, PrimitiveSurface, Side, Surface, Wall,
    WallMotion, WallParams,
};
use dynimp::shape::{NoMesh, Shape};
use dynimp::sim::health::ProblemKind;
use dynimp::sim::{self, Recorder, RunOptions, StepView};

use crate::support::{self, arm, material};

/// Depth agreement (m) for a link against a half-space: parry's answer is
/// the link's support point, exact up to rounding of a few products.
const PLANE_DEPTH_TOL_M: f64 = 1e-12;
/// Depth agreement (m) for a cylinder against a box: GJK/EPA on a curved
/// support map stops within its convergence tolerance (well below 1 um).
const EPA_DEPTH_TOL_M: f64 = 1e-6;

/// Any chain pose: the hand-placed shapes hang from the fixed root.
fn poses() -> ChainPoses<6> {
    forward_kinematics(&arm(), &Default::default())
}

/// A cylinder link fixed to the root at `origin` (its axis the frame's z).
fn cylinder(origin: Pose, radius_m: f64, length_m: f64) -> LinkCheck {
    LinkCheck::new(&[LinkCollision {
        link: "probe".into(),
        body: None,
        origin,
        geometry: Shape::Cylinder {
            radius_m,
            half_height_m: length_m / 2.0,
        },
    }])
}

fn hits(check: &LinkCheck, surface: Box<dyn Surface>, t: f64) -> Vec<LinkHit> {
    let mut out = Vec::new();
    check.check(&poses(), &[surface], t, &mut out);
    out
}

/// The default wall's material (1e5 N/m, 300 N s/m in total).
fn primitive(shape: Shape<NoMesh>, at: Vec3, side: Side, motion: WallMotion) -> Box<dyn Surface> {
    Box::new(
        PrimitiveSurface::new(
            "s",
            shape,
            Pose::new(Mat3::identity(), at),
            side,
            motion,
            [0.0, 0.0, -1.0],
            material(),
        )
        .unwrap(),
    )
}

#[test]
fn the_urdf_gives_every_link_its_cylinder_and_link6_stops_short_of_the_pad() {
    let arm = arm();
    let links: Vec<&str> = arm.collisions.iter().map(|c| c.link.as_str()).collect();
    assert_eq!(
        links,
        [
            "base_link",
            "link1",
            "link2",
            "link3",
            "link4",
            "link5",
            "link6"
        ]
    );
    let last = arm.collisions.last().unwrap();
    let Shape::Cylinder {
        radius_m,
        half_height_m,
    } = last.geometry
    else {
        panic!("{last:?}")
    };
    assert!(radius_m <= 0.02, "{radius_m}");
    // Link 6's cylinder runs along its z up to 5 mm short of the pad face
    // (the tool frame's origin, on link 6's z axis).
    let top = last.origin.translation.z + half_height_m;
    assert!(
        (arm.tool.translation.z - top - 0.005).abs() < 1e-12,
        "{top}"
    );
    assert_eq!(last.body, Some(5));
}

#[test]
fn a_mesh_collision_is_refused_naming_the_file_and_link() {
    let text = builtins::ARM_URDF.replace(
        "<collision><geometry><cylinder radius=\"0.08\" length=\"0.02\"/></geometry></collision>",
        "<collision><geometry><mesh filename=\"base.stl\"/></geometry></collision>",
    );
    assert_ne!(text, builtins::ARM_URDF);
    let e = Arm::from_urdf_str(&text).unwrap_err();
    assert!(matches!(e, ModelError::Collision { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("base_link") && msg.contains("base.stl"),
        "{msg}"
    );
    assert!(!msg.contains('\n'), "{msg}");
}

#[test]
fn a_tilted_cylinder_in_a_plane_is_as_deep_as_its_deepest_point() {
    // The default wall: the plane y = 0.37 m, its solid at y > 0.37.
    let wall = || Box::new(Wall::new(&WallParams::default()).unwrap()) as Box<dyn Surface>;
    let (r, l, cy) = (0.03, 0.2, 0.30);
    let tilt = -PI / 3.0;
    let origin = Pose::new(rot_x(tilt), Vec3::new(0.0, cy, 0.6));
    let axis = rot_x(tilt) * Vec3::z();
    // Deepest point along +y: the centre, half the axis, and the rim's reach.
    let expected = cy + l / 2.0 * axis.y.abs() + r * (1.0 - axis.y * axis.y).sqrt() - 0.37;
    let found = hits(&cylinder(origin, r, l), wall(), 0.0);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        (found[0].depth_m - expected).abs() < PLANE_DEPTH_TOL_M,
        "{found:?} vs {expected}"
    );
    // Moved back 5 cm: clear of the wall.
    let clear = Pose::new(rot_x(tilt), Vec3::new(0.0, cy - 0.05, 0.6));
    assert!(hits(&cylinder(clear, r, l), wall(), 0.0).is_empty());
}

#[test]
fn a_cylinder_under_a_box_and_a_moving_box_give_the_overlap() {
    // Box |x|, |y| <= 0.1, z in [0.9, 1.1]; a cylinder along x under it,
    // its top 5 mm above the box's bottom face.
    let shape = Shape::Box {
        half_extents_m: [0.1, 0.1, 0.1],
    };
    let (r, zc) = (0.02, 0.885);
    let probe = cylinder(Pose::new(rot_y(FRAC_PI_2), Vec3::new(0.0, 0.0, zc)), r, 0.1);
    let still = primitive(
        shape,
        Vec3::new(0.0, 0.0, 1.0),
        Side::Outside,
        WallMotion::default(),
    );
    let found = hits(&probe, still, 0.0);
    let expected = zc + r - 0.9;
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        (found[0].depth_m - expected).abs() < EPA_DEPTH_TOL_M,
        "{found:?} vs {expected}"
    );
    // The box moves down (direction -z) by A sin(2 pi f t): at a quarter
    // period it is A lower, the overlap A deeper.
    let motion = WallMotion {
        amplitude_m: 0.003,
        frequency_hz: 5.0,
        phase_rad: 0.0,
    };
    let moving = primitive(shape, Vec3::new(0.0, 0.0, 1.0), Side::Outside, motion);
    let quarter = 0.25 / motion.frequency_hz;
    let found = hits(&probe, moving, quarter);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        (found[0].depth_m - (expected + motion.amplitude_m)).abs() < EPA_DEPTH_TOL_M,
        "{found:?}"
    );
}

#[test]
fn a_link_inside_a_pipe_is_fine_and_one_through_its_wall_is_in_the_solid() {
    let (big_r, r) = (0.5, 0.05);
    let pipe = || {
        primitive(
            Shape::Cylinder {
                radius_m: big_r,
                half_height_m: 0.5,
            },
            Vec3::zeros(),
            Side::Inside,
            WallMotion::default(),
        )
    };
    // An upright cylinder whose axis is rho from the pipe's: it reaches
    // rho + r from the axis, rho + r - R beyond the wall. The angle puts
    // the deepest point between two rim samples.
    let (rho, phi): (f64, f64) = (0.47, 0.3);
    let at = Vec3::new(rho * phi.cos(), rho * phi.sin(), 0.0);
    let found = hits(
        &cylinder(Pose::new(Mat3::identity(), at), r, 0.2),
        pipe(),
        0.0,
    );
    let expected = rho + r - big_r;
    // The rim samples can only miss the deepest point by their spacing.
    let sampling_m = 2.0 * r * (PI / (2.0 * RIM_SAMPLES as f64)).sin();
    assert_eq!(found.len(), 1, "{found:?}");
    let d = found[0].depth_m;
    assert!(
        d <= expected + 1e-12 && d >= expected - sampling_m,
        "{d} vs {expected}"
    );
    // Well inside the pipe: nothing.
    let inside = Pose::new(Mat3::identity(), Vec3::new(0.2, 0.0, 0.0));
    assert!(hits(&cylinder(inside, r, 0.2), pipe(), 0.0).is_empty());
}

/// Box of `obstacle_in_the_way.toml` in the x-z plane (m): x range, bottom, top.
const BOX_X_M: [f64; 2] = [-0.16, -0.10];
const BOX_Z_M: [f64; 2] = [0.61, 0.71];
/// Link 6's collision radius (m, assets/rpy6.urdf).
const LINK6_RADIUS_M: f64 = 0.02;
/// How far (m) link 6's axis may sit from the tool origin's line along the
/// tool y axis at the box: the posture error (asserted below this run's
/// `POSTURE_BOUND_DEG`) over the 0.17 m of the link.
const POSTURE_BOUND_DEG: f64 = 0.5;
const AXIS_OFFSET_M: f64 = 0.17 * POSTURE_BOUND_DEG * PI / 180.0;
/// The tool moves at 0.3 m/s (0.24 m in 0.8 s): the axis offset shifts the
/// entry by at most offset / speed (plus one step of 1e-4 s).
const ENTRY_TIME_TOL_S: f64 = AXIS_OFFSET_M / 0.3 + 1e-4;

/// Link 6's overlap with the box by hand, its axis through the tool origin
/// along world y: a disc of radius r against the box's x-z rectangle.
fn hand_depth(tool: &Vec3) -> f64 {
    let dx = (BOX_X_M[0] - tool.x).max(tool.x - BOX_X_M[1]).max(0.0);
    let dz = (BOX_Z_M[0] - tool.z).max(tool.z - BOX_Z_M[1]).max(0.0);
    LINK6_RADIUS_M - dx.hypot(dz)
}

/// Records the first hit, the deepest, and the hand prediction's first.
#[derive(Default)]
struct Watch {
    first_hit: Option<(f64, String, String)>,
    max_depth_m: f64,
    hand_first_s: Option<f64>,
    hand_max_m: f64,
}

impl Recorder for Watch {
    fn record(&mut self, view: &StepView) {
        for hit in view.world.link_hits() {
            self.first_hit.get_or_insert_with(|| {
                (
                    view.t,
                    view.world.link_check().link_name(hit.link).to_string(),
                    view.world.surfaces()[hit.surface].name().to_string(),
                )
            });
            self.max_depth_m = self.max_depth_m.max(hit.depth_m);
        }
        let d = hand_depth(&view.world.tool_pose().translation);
        if d > 0.0 {
            self.hand_first_s.get_or_insert(view.t);
            self.hand_max_m = self.hand_max_m.max(d);
        }
    }
}

#[test]
fn the_obstacle_scenario_reports_link6_in_the_box_when_the_path_enters_it() {
    let scenario = dynimp::scenario::load_builtin("surfaces/obstacle_in_the_way").unwrap();
    let mut watch = Watch::default();
    let out = sim::run_with(&scenario, &RunOptions::default(), &mut [&mut watch]).unwrap();
    let posture = ["roll", "pitch", "yaw"].map(|c| {
        out.summary
            .metrics
            .0
            .iter()
            .find(|(ch, _)| ch.name() == c)
            .and_then(|(_, m)| m.max_abs_error_after_transient)
            .unwrap()
    });
    assert!(
        posture.iter().all(|p| *p < POSTURE_BOUND_DEG),
        "posture error {posture:?} deg"
    );
    let (t_hit, link, surface) = watch.first_hit.clone().expect("link 6 meets the box");
    assert_eq!((link.as_str(), surface.as_str()), ("link6", "box"));
    let t_hand = watch.hand_first_s.expect("the tool's path enters the box");
    assert!(
        (t_hit - t_hand).abs() <= ENTRY_TIME_TOL_S,
        "hit at {t_hit} s, by hand {t_hand} s"
    );
    assert!(
        (watch.max_depth_m - watch.hand_max_m).abs() <= AXIS_OFFSET_M,
        "{} m vs {} m by hand",
        watch.max_depth_m,
        watch.hand_max_m
    );
    let problems: Vec<_> = out
        .summary
        .health
        .problems
        .iter()
        .filter(|p| p.kind == ProblemKind::LinkInSurface)
        .collect();
    assert_eq!(problems.len(), 1, "{:?}", out.summary.health);
    let p = problems[0];
    assert_eq!(p.t_s, Some(t_hit));
    assert!(
        p.message.contains("'link6'") && p.message.contains("'box'"),
        "{}",
        p.message
    );
    assert!(
        p.message
            .contains(&format!("{:.2} mm", watch.max_depth_m * 1e3)),
        "{}",
        p.message
    );
}

#[test]
fn the_nominal_wipe_reports_no_link() {
    let scenario = dynimp::scenario::load_builtin("tuned/wipe_dynamic").unwrap();
    let mut watch = Watch::default();
    let out = sim::run_with(&scenario, &RunOptions::default(), &mut [&mut watch]).unwrap();
    assert!(watch.first_hit.is_none(), "{:?}", watch.first_hit);
    assert!(out.summary.health.ok, "{:?}", out.summary.health);
}

/// A link against the nominal wall as a two-triangle mesh
/// (`assets/meshes/plane.stl`, the plane y = 0.37 m, its solid at y > 0.37):
/// the mesh branch samples the link's inscribed capsule, so for a cylinder
/// lying along the plane or standing through it the deepest ball is exactly
/// as deep as the cylinder.
fn mesh_wall() -> Box<dyn Surface> {
    let bytes = std::fs::read(support::repo().join("assets/meshes/plane.stl")).unwrap();
    let data = MeshData::from_bytes(&bytes, "plane.stl").unwrap();
    let at = Pose::new(Mat3::identity(), Vec3::new(0.0, 0.37, 0.6));
    let placement = Placement::new(at, Side::Outside, WallMotion::default(), [0.0; 3]).unwrap();
    Box::new(MeshSurface::new("plane", &data, placement, material()).unwrap())
}

#[test]
fn a_cylinder_along_or_through_a_mesh_plane_is_as_deep_as_by_hand() {
    let wall = || Box::new(Wall::new(&WallParams::default()).unwrap()) as Box<dyn Surface>;
    let (r, l, delta) = (0.03, 0.2, 4e-3);
    // Lying along world x, its side delta into the solid.
    let lying = Pose::new(rot_y(FRAC_PI_2), Vec3::new(0.0, 0.37 - r + delta, 0.6));
    // Standing along world y through the plane, its centre on it: half its
    // length is in the solid.
    let through = Pose::new(rot_x(FRAC_PI_2), Vec3::new(0.0, 0.37, 0.6));
    for (origin, expected) in [(lying, delta), (through, l / 2.0)] {
        for (what, surface) in [("mesh", mesh_wall()), ("half-space", wall())] {
            let found = hits(&cylinder(origin, r, l), surface, 0.0);
            assert_eq!(found.len(), 1, "{what}: {found:?}");
            assert!(
                (found[0].depth_m - expected).abs() < PLANE_DEPTH_TOL_M,
                "{what}: {found:?} vs {expected}"
            );
        }
    }
    // Moved back clear of the plane: no hit on the mesh either.
    let clear = Pose::new(rot_y(FRAC_PI_2), Vec3::new(0.0, 0.37 - r - 1e-3, 0.6));
    assert!(hits(&cylinder(clear, r, l), mesh_wall(), 0.0).is_empty());
}
