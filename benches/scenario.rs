//! The whole `wipe_dynamic` run: 0.8 s at dt = 1e-4
//! (8000 physics steps) with contact, the hybrid controller with dynamic
//! impedance and IK, and the recorder; no file output. Its goal is set
//! against MuJoCo, not in milliseconds: docs/performance.md.
//!
//! `cargo bench --bench scenario -- --warm-up-time 1 --measurement-time 5`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dynimp::scenario::Scenario;
use dynimp::sim::{RunOptions, run};

fn bench(c: &mut Criterion) {
    let scenario = Scenario::load(Path::new("scenarios/wipe_dynamic.toml")).unwrap();
    let mut group = c.benchmark_group("scenario");
    group.sample_size(10);
    group.bench_function("wipe_dynamic", |b| {
        b.iter(|| black_box(run(black_box(&scenario), &RunOptions::default()).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
