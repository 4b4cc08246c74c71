//! Criterion benchmarks of the analytic dynamics and kinematics of the 6-DOF
//! arm (goal: rnea and crba at most 0.5 us per call).
//! Run: `cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynimp::dynamics::{forward_dynamics, mass_matrix, rnea};
use dynimp::kinematics::{forward_kinematics, tool_jacobian};
use dynimp::math::Vec3;
use dynimp::model::{Arm, JointVec};

fn bench_dynamics(c: &mut Criterion) {
    let arm = Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf"))
        .expect("assets/rpy6.urdf loads");
    let q = JointVec::<6>::from_column_slice(&[0.3, -0.5, 0.8, 0.2, -0.4, 0.6]);
    let v = JointVec::<6>::from_column_slice(&[0.5, -1.0, 0.7, 1.2, -0.3, 0.9]);
    let a = JointVec::<6>::from_column_slice(&[1.0, 2.0, -3.0, 0.5, -1.5, 2.5]);
    let tau = JointVec::<6>::from_column_slice(&[1.0, 5.0, 2.0, 0.5, -0.3, 0.1]);
    let gravity = Vec3::new(0.0, 0.0, -9.81);

    c.bench_function("rnea", |b| {
        b.iter(|| rnea(&arm, black_box(&q), black_box(&v), black_box(&a), &gravity))
    });
    c.bench_function("crba", |b| b.iter(|| mass_matrix(&arm, black_box(&q))));
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            forward_dynamics(
                &arm,
                black_box(&q),
                black_box(&v),
                black_box(&tau),
                &gravity,
                true,
            )
        })
    });
    c.bench_function("forward_kinematics", |b| {
        b.iter(|| forward_kinematics(&arm, black_box(&q)))
    });
    c.bench_function("tool_jacobian", |b| {
        b.iter(|| tool_jacobian(&arm, black_box(&q)))
    });
}

criterion_group!(benches, bench_dynamics);
criterion_main!(benches);
