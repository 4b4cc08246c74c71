//! One physics step of the arm pressing the wall with the 35-point contact,
//! dt = 1e-4, and the parts of that step; the same step with obstacles
//! (issue 10): a few primitives and the ~10k-triangle panel mesh 0.5 m from
//! the pad beside the wall, and the pad pressing the panel mesh itself;
//! and the check of the arm's links against those surfaces alone.
//!
//! `cargo bench --bench step -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use dynimp::dynamics::gravity_torque;
use dynimp::kinematics::{forward_kinematics, tool_jacobian_from};
use dynimp::math::{Mat3, Pose, Vec3};
use dynimp::model::{Arm, JointVec};
use dynimp::physics::contact::pad_contact;
use dynimp::physics::pad::Pad;
use dynimp::physics::{
    ContactMaterial, ContactParams, FrictionParams, LinkCheck, MeshData, MeshSurface,
    PhysicsParams, Placement, PrimitiveShape, PrimitiveSurface, Side, Surface, Wall, WallMotion,
    WallParams, World,
};

/// Steps per freshly built simulation (0.2 s of pressing; the arm stays pressed).
const STEPS_PER_RUN: u64 = 2000;

fn pose() -> JointVec<6> {
    JointVec::<6>::new(0.1, 0.5, -0.7, 0.3, 0.4, -0.2)
}

/// The wall 0.1 mm behind the pad face: a 10 N press at q.
fn wall(model: &Arm, q: &JointVec<6>) -> Wall {
    let x_wt = forward_kinematics(model, q).tool;
    let y = x_wt.rotation.column(1).into_owned();
    Wall::new(&WallParams {
        point_m: (x_wt.translation - y * 1e-4).into(),
        normal: (-y).into(),
        ..WallParams::default()
    })
    .unwrap()
}

fn material() -> ContactMaterial {
    ContactMaterial {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 300.0,
        friction: FrictionParams::default(),
    }
}

/// The shipped ~10k-triangle panel (`assets/meshes/panel.stl`, apex at its
/// frame's origin, facing -y) with frame `x_ws`.
fn panel(x_ws: Pose) -> MeshSurface {
    let bytes = std::fs::read("assets/meshes/panel.stl").unwrap();
    let data = MeshData::from_bytes(&bytes, "panel.stl").unwrap();
    let placement = Placement::new(x_ws, Side::Outside, WallMotion::default(), [0.0; 3]).unwrap();
    MeshSurface::new("panel", &data, placement, material()).unwrap()
}

/// The panel pressed 0.1 mm at its apex by the pad at q (its -y along the
/// pad's outward normal): only the points near the apex touch.
fn pressed_panel(model: &Arm, q: &JointVec<6>) -> MeshSurface {
    let x_wt = forward_kinematics(model, q).tool;
    let y = x_wt.rotation.column(1).into_owned();
    panel(Pose::new(x_wt.rotation, x_wt.translation - y * 1e-4))
}

/// The wall, a sphere, a box, a cylinder and the panel, every obstacle
/// 0.5 m from the pad (behind it, along -y of the tool).
fn wall_and_far_obstacles(model: &Arm, q: &JointVec<6>) -> Vec<Box<dyn Surface>> {
    let x_wt = forward_kinematics(model, q).tool;
    let y = x_wt.rotation.column(1).into_owned();
    let away = |d: f64| Pose::new(Mat3::identity(), x_wt.translation - y * d);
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
        primitive("ball", PrimitiveShape::Sphere { radius_m: 0.1 }, 0.6),
        primitive(
            "box",
            PrimitiveShape::Box {
                half_extents_m: [0.1; 3],
            },
            0.6,
        ),
        primitive(
            "post",
            PrimitiveShape::Cylinder {
                radius_m: 0.1,
                half_height_m: 0.2,
            },
            0.6,
        ),
        Box::new(panel(Pose::new(x_wt.rotation, x_wt.translation - y * 0.5))),
    ]
}

/// Which surfaces a timed simulation has.
#[derive(Clone, Copy, PartialEq)]
enum Case {
    Wall,
    None,
    WallAndFarObstacles,
    PressedPanel,
}

/// Gravity compensation plus 10 N along tool +y through J_v^T.
fn press_torque(model: &Arm, q: &JointVec<6>) -> JointVec<6> {
    let poses = forward_kinematics(model, q);
    let j = tool_jacobian_from(&poses);
    let f = poses.tool.rotation.column(1) * 10.0;
    gravity_torque(model, q, &Vec3::new(0.0, 0.0, -9.81)) + j.fixed_rows::<3>(0).transpose() * f
}

/// Times `iters` steps, rebuilding the simulation every `STEPS_PER_RUN` steps.
fn time_steps(model: &Arm, case: Case, iters: u64) -> Duration {
    let q = pose();
    let tau = press_torque(model, &q);
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let surfaces: Vec<Box<dyn Surface>> = match case {
            Case::Wall => vec![Box::new(wall(model, &q))],
            Case::None => vec![],
            Case::WallAndFarObstacles => wall_and_far_obstacles(model, &q),
            Case::PressedPanel => vec![Box::new(pressed_panel(model, &q))],
        };
        let mut sim = World::new(
            model,
            &q,
            &JointVec::zeros(),
            &PhysicsParams::default(),
            surfaces,
            &ContactParams::default(),
        )
        .unwrap();
        let n = STEPS_PER_RUN.min(iters - done);
        let start = Instant::now();
        for _ in 0..n {
            black_box(sim.step(black_box(&tau)).unwrap());
        }
        total += start.elapsed();
        match case {
            Case::Wall | Case::WallAndFarObstacles => {
                assert_eq!(sim.contact().n_contact, 35, "the pad must stay pressed")
            }
            Case::PressedPanel => assert!(sim.contact().n_contact > 0, "the pad must touch"),
            Case::None => {}
        }
        done += n;
    }
    total
}

fn bench(c: &mut Criterion) {
    let model = Arm::from_urdf_file("assets/rpy6.urdf").unwrap();
    c.bench_function("step/pressing_wall_35_points", |b| {
        b.iter_custom(|iters| time_steps(&model, Case::Wall, iters))
    });
    c.bench_function("step/no_surfaces", |b| {
        b.iter_custom(|iters| time_steps(&model, Case::None, iters))
    });
    c.bench_function("step/wall_with_primitives_and_10k_mesh_0.5m_away", |b| {
        b.iter_custom(|iters| time_steps(&model, Case::WallAndFarObstacles, iters))
    });
    c.bench_function("step/pressing_10k_mesh_panel", |b| {
        b.iter_custom(|iters| time_steps(&model, Case::PressedPanel, iters))
    });
    let q = pose();
    let v = JointVec::<6>::new(0.01, -0.02, 0.03, 0.01, 0.02, -0.01);
    let poses = forward_kinematics(&model, &q);
    c.bench_function("step/part/tool_twist_from_link_frames", |b| {
        b.iter(|| black_box(tool_jacobian_from(black_box(&poses)) * v))
    });
    let surfaces: Vec<Box<dyn Surface>> = vec![Box::new(wall(&model, &q))];
    let pad = Pad::default();
    let x_wt = forward_kinematics(&model, &q).tool;
    c.bench_function("step/part/pad_contact_35_points", |b| {
        b.iter(|| {
            black_box(pad_contact(
                &surfaces,
                &pad,
                black_box(&x_wt),
                &Vec3::new(1e-3, 0.0, 0.0),
                &Vec3::new(0.0, 0.0, 1e-3),
                0.0,
            ))
        })
    });
    // The links' check alone (issue 10, section 4), part of every step above.
    let links = LinkCheck::new(&model.collisions);
    let mut hits = Vec::new();
    c.bench_function("step/part/link_check_7_shapes_wall", |b| {
        b.iter(|| {
            links.check(black_box(&poses), &surfaces, 0.0, &mut hits);
            black_box(hits.len())
        })
    });
    let obstacles = wall_and_far_obstacles(&model, &q);
    c.bench_function(
        "step/part/link_check_7_shapes_wall_primitives_10k_mesh",
        |b| {
            b.iter(|| {
                links.check(black_box(&poses), &obstacles, 0.0, &mut hits);
                black_box(hits.len())
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
