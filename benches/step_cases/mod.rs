//! The step benchmarks' cases, shared by `step` (criterion, time) and
//! `step_ir` (a fixed number of steps for callgrind's instruction counts).

use dynimp::dynamics::gravity_torque;
use dynimp::kinematics::{forward_kinematics, tool_jacobian_from};
use dynimp::math::{Mat3, Pose, Vec3};
use dynimp::model::{Arm, JointVec};
use dynimp::physics::{
    ContactMaterial, ContactParams, FrictionParams, MeshData, MeshSurface, PhysicsParams,
    Placement, PrimitiveSurface, Side, Surface, Wall, WallMotion, WallParams, World,
};
use dynimp::shape::Shape;

/// Steps per freshly built simulation (0.2 s of pressing; the arm stays pressed).
pub const STEPS_PER_RUN: u64 = 2000;

/// The pressing posture (rad).
pub fn pose() -> JointVec<6> {
    JointVec::<6>::new(0.1, 0.5, -0.7, 0.3, 0.4, -0.2)
}

/// The wall 0.1 mm behind the pad face: a 10 N press at q.
pub fn wall(model: &Arm, q: &JointVec<6>) -> Wall {
    let x_wt = forward_kinematics(model, q).tool;
    let y = x_wt.rotation.column(1).into_owned();
    Wall::new(&WallParams {
        point_m: (x_wt.translation - y * 1e-4).into(),
        normal: (-y).into(),
        ..WallParams::default()
    })
    .unwrap()
}

pub fn material() -> ContactMaterial {
    ContactMaterial {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 300.0,
        friction: FrictionParams::default(),
    }
}

/// The shipped ~10k-triangle panel (`assets/meshes/panel.stl`, apex at its
/// frame's origin, facing -y) with frame `x_ws`.
pub fn panel(x_ws: Pose) -> MeshSurface {
    let bytes = std::fs::read("assets/meshes/panel.stl").unwrap();
    let data = MeshData::from_bytes(&bytes, "panel.stl").unwrap();
    let placement = Placement::new(x_ws, Side::Outside, WallMotion::default(), [0.0; 3]).unwrap();
    MeshSurface::new("panel", &data, placement, material()).unwrap()
}

/// The panel pressed 0.1 mm at its apex by the pad at q (its -y along the
/// pad's outward normal): only the points near the apex touch.
pub fn pressed_panel(model: &Arm, q: &JointVec<6>) -> MeshSurface {
    let x_wt = forward_kinematics(model, q).tool;
    let y = x_wt.rotation.column(1).into_owned();
    panel(Pose::new(x_wt.rotation, x_wt.translation - y * 1e-4))
}

/// The wall, a sphere, a box, a cylinder and the panel, every obstacle
/// 0.5 m from the pad and clear of the arm: beyond the tool, horizontally
/// away from the base's vertical axis (the links all lie between the base
/// and the tool), so the links' check has nothing to find either.
pub fn wall_and_far_obstacles(model: &Arm, q: &JointVec<6>) -> Vec<Box<dyn Surface>> {
    let x_wt = forward_kinematics(model, q).tool;
    let p = x_wt.translation;
    let out = Vec3::new(p.x, p.y, 0.0).normalize();
    let away = |d: f64| Pose::new(Mat3::identity(), p + out * d);
    let primitive = |name: &str, shape, d| -> Box<dyn Surface> {
        Box::new(
            PrimitiveSurface::new(
                name,
                shape,
                away(d),
                Side::Outside,
                WallMotion::default(),
                [0.0; 3],
                material(),
            )
            .unwrap(),
        )
    };
    vec![
        Box::new(wall(model, q)),
        primitive("ball", Shape::Sphere { radius_m: 0.1 }, 0.6),
        primitive(
            "box",
            Shape::Box {
                half_extents_m: [0.1; 3],
            },
            0.6,
        ),
        primitive(
            "post",
            Shape::Cylinder {
                radius_m: 0.1,
                half_height_m: 0.2,
            },
            0.6,
        ),
        Box::new(panel(Pose::new(x_wt.rotation, p + out * 0.5))),
    ]
}

/// Which surfaces a timed simulation has.
#[derive(Clone, Copy, PartialEq)]
pub enum Case {
    /// The wall alone, pressed.
    Wall,
    /// No surface at all.
    None,
    /// The wall pressed, a sphere, a box, a cylinder and the panel 0.5 m away.
    WallAndFarObstacles,
    /// The panel mesh pressed at its apex.
    PressedPanel,
}

impl Case {
    /// Every case with its command-line name (`step_ir`) and its criterion
    /// benchmark's name (`step`).
    pub const ALL: [(&str, &str, Case); 4] = [
        ("wall", "step/pressing_wall_35_points", Case::Wall),
        ("none", "step/no_surfaces", Case::None),
        (
            "far",
            "step/wall_with_primitives_and_10k_mesh_0.5m_away",
            Case::WallAndFarObstacles,
        ),
        ("panel", "step/pressing_10k_mesh_panel", Case::PressedPanel),
    ];
}

/// Gravity compensation plus 10 N along tool +y through J_v^T.
pub fn press_torque(model: &Arm, q: &JointVec<6>) -> JointVec<6> {
    let poses = forward_kinematics(model, q);
    let j = tool_jacobian_from(&poses);
    let f = poses.tool.rotation.column(1) * 10.0;
    gravity_torque(model, q, &Vec3::new(0.0, 0.0, -9.81)) + j.fixed_rows::<3>(0).transpose() * f
}

/// A fresh simulation of `case` at the pressing posture, at rest.
pub fn build_world(model: &Arm, case: Case) -> World {
    let q = pose();
    let surfaces: Vec<Box<dyn Surface>> = match case {
        Case::Wall => vec![Box::new(wall(model, &q))],
        Case::None => vec![],
        Case::WallAndFarObstacles => wall_and_far_obstacles(model, &q),
        Case::PressedPanel => vec![Box::new(pressed_panel(model, &q))],
    };
    World::new(
        model,
        &q,
        &JointVec::zeros(),
        &PhysicsParams::default(),
        surfaces,
        &ContactParams::default(),
    )
    .unwrap()
}

/// Panics unless the pad is still where `case` puts it (pressed on the
/// wall with all its points, or touching the panel).
pub fn check_contact(case: Case, sim: &World) {
    match case {
        Case::Wall | Case::WallAndFarObstacles => {
            assert_eq!(sim.contact().n_contact, 35, "the pad must stay pressed")
        }
        Case::PressedPanel => assert!(sim.contact().n_contact > 0, "the pad must touch"),
        Case::None => {}
    }
}
