//! Criterion benchmarks of the engine: the full step on generated scenes at
//! the original's 25k particles up to 1M.

use std::hint::black_box;

use aerate_benches::{SPACING, warmed};
use aerate_core::WaterFrame;
use aerate_tests::scenes::{pool_of, splash_of};
use aerate_tests::seeds::SEED_1;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(20);
    for &n in &[25_000usize, 250_000, 1_000_000] {
        for (name, water) in [
            ("pool", pool_of(SEED_1, n, SPACING)),
            ("splash", splash_of(SEED_1, n, SPACING)),
        ] {
            let mut sim = warmed(&water, 10);
            let frame =
                WaterFrame::try_new(&water.positions, &water.velocities).expect("same lengths");
            group.throughput(Throughput::Elements(water.len() as u64));
            group.bench_with_input(BenchmarkId::new(name, n), &frame, |b, frame| {
                b.iter(|| black_box(sim.step(frame, 1.0 / 25.0).expect("valid dt")));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
