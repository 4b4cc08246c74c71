//! IK timing: warm solves (target 1 mm / 1 mrad from the
//! seed's pose, as in one control step) and cold solves (seed = zero pose),
//! for both methods, each averaged over a fixed set of random problems.
//!
//! `cargo bench --bench ik -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynimp::ik::{IkMethod, IkOptions, solve};
use dynimp::kinematics::{manipulability, tool_jacobian, tool_pose};
use dynimp::math::{Pose, SplitMix64, Vec3, exp_so3};
use dynimp::model::{Arm, JointVec};

/// Problems per case, cycled through by the timing loop.
const PROBLEMS: usize = 64;
/// Warm-start offset of the target from the seed's pose (m, rad).
const WARM_OFFSET_M: f64 = 1e-3;
const WARM_OFFSET_RAD: f64 = 1e-3;
/// Poses below this manipulability (m^3/rad^3) are not used.
const SINGULAR_MANIPULABILITY: f64 = 1e-6;

fn unit(rng: &mut SplitMix64) -> Vec3 {
    Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize()
}

/// (seed, target) pairs; cold pairs use the zero seed.
fn problems(model: &Arm, warm: bool) -> Vec<(JointVec<6>, Pose)> {
    let mut rng = SplitMix64::new(if warm { 1 } else { 2 });
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut out = Vec::with_capacity(PROBLEMS);
    while out.len() < PROBLEMS {
        let q = JointVec::<6>::from_fn(|i, _| rng.range(lower[i], upper[i]));
        if manipulability(&tool_jacobian(model, &q)) < SINGULAR_MANIPULABILITY {
            continue;
        }
        let x = tool_pose(model, &q);
        if !warm {
            out.push((JointVec::zeros(), x));
            continue;
        }
        let target = Pose::new(
            x.rotation * exp_so3(&(unit(&mut rng) * WARM_OFFSET_RAD)),
            x.translation + unit(&mut rng) * WARM_OFFSET_M,
        );
        out.push((q, target));
    }
    out
}

fn bench_ik(c: &mut Criterion) {
    let model =
        Arm::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/rpy6.urdf")).unwrap();
    let options = IkOptions::default();
    for (case, warm) in [("warm", true), ("cold", false)] {
        let set = problems(&model, warm);
        for method in [IkMethod::Search, IkMethod::Dls] {
            let mut k = 0;
            c.bench_function(&format!("ik_{case}_{method}"), |b| {
                b.iter(|| {
                    let (seed, target) = &set[k % PROBLEMS];
                    k += 1;
                    black_box(solve(
                        &model,
                        black_box(target),
                        black_box(seed),
                        method,
                        &options,
                    ))
                })
            });
        }
    }
}

criterion_group!(benches, bench_ik);
criterion_main!(benches);
