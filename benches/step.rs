//! One physics step of the arm pressing the wall with the 35-point contact,
//! dt = 1e-4, and the parts of that step; the same step with obstacles
//! (obstacles): a few primitives and the ~10k-triangle panel mesh 0.5 m from
//! the pad beside the wall, and the pad pressing the panel mesh itself
//! (the cases in `step_cases`; `step_ir` steps them a fixed number of times
//! for callgrind); and the check of the arm's links against those surfaces
//! alone.
//!
//! `cargo bench --bench step -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use dynimp::kinematics::{forward_kinematics, tool_jacobian_from};
use dynimp::math::Vec3;
use dynimp::model::{Arm, JointVec};
use dynimp::physics::contact::pad_contact;
use dynimp::physics::pad::Pad;
use dynimp::physics::{LinkCheck, QueryHints, Surface};

mod step_cases;
use step_cases::{
    Case, STEPS_PER_RUN, build_world, check_contact, pose, press_torque, wall,
    wall_and_far_obstacles,
};

/// Times `iters` steps, rebuilding the simulation every `STEPS_PER_RUN` steps.
fn time_steps(model: &Arm, case: Case, iters: u64) -> Duration {
    let q = pose();
    let tau = press_torque(model, &q);
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut sim = build_world(model, case);
        let n = STEPS_PER_RUN.min(iters - done);
        let start = Instant::now();
        for _ in 0..n {
            black_box(sim.step(black_box(&tau)).unwrap());
        }
        total += start.elapsed();
        check_contact(case, &sim);
        done += n;
    }
    total
}

fn bench(c: &mut Criterion) {
    let model = Arm::from_urdf_file("assets/rpy6.urdf").unwrap();
    for (_, name, case) in Case::ALL {
        c.bench_function(name, |b| {
            b.iter_custom(|iters| time_steps(&model, case, iters))
        });
    }
    let q = pose();
    let v = JointVec::<6>::new(0.01, -0.02, 0.03, 0.01, 0.02, -0.01);
    let poses = forward_kinematics(&model, &q);
    c.bench_function("step/part/tool_twist_from_link_frames", |b| {
        b.iter(|| black_box(tool_jacobian_from(black_box(&poses)) * v))
    });
    let surfaces: Vec<Box<dyn Surface>> = vec![Box::new(wall(&model, &q))];
    let pad = Pad::default();
    let x_wt = forward_kinematics(&model, &q).tool;
    let mut hints = QueryHints::default();
    c.bench_function("step/part/pad_contact_35_points", |b| {
        b.iter(|| {
            black_box(pad_contact(
                &surfaces,
                &pad,
                black_box(&x_wt),
                &Vec3::new(1e-3, 0.0, 0.0),
                &Vec3::new(0.0, 0.0, 1e-3),
                0.0,
                &mut hints,
            ))
        })
    });
    // The links' check alone, part of every step above.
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
