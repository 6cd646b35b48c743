//! `DubinsPath::shortest` beside `dubins_paths`' `DubinsPath::shortest_from`, on the
//! same 10,000 fixed-seed queries: positions uniform in [-10, 10]², headings uniform,
//! radii log-uniform in [0.1, 10].
//!
//! Run: `cargo bench -p geometry --bench dubins`. Each iteration answers all 10,000
//! queries; criterion's throughput line gives queries per second.

use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dubins_paths::f64::{DubinsPath as TheirPath, PosRot};
use geometry::{DubinsPath, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const QUERIES: usize = 10_000;

fn queries() -> Vec<(Pose, Pose, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(0xD0B1_2026);
    (0..QUERIES)
        .map(|_| {
            let pose = |rng: &mut ChaCha8Rng| {
                Pose::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0), rng.random_range(0.0..TAU))
            };
            let a = pose(&mut rng);
            let b = pose(&mut rng);
            let r = 10f64.powf(rng.random_range(-1.0..1.0));
            (a, b, r)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let qs = queries();
    let theirs: Vec<(PosRot, PosRot, f64)> = qs
        .iter()
        .map(|(a, b, r)| {
            (
                PosRot::from_floats(a.position.x, a.position.y, a.heading),
                PosRot::from_floats(b.position.x, b.position.y, b.heading),
                *r,
            )
        })
        .collect();
    let mut group = c.benchmark_group("dubins");
    group.throughput(Throughput::Elements(QUERIES as u64));
    group.bench_function("geometry::DubinsPath::shortest", |bench| {
        bench.iter(|| {
            let mut total = 0.0;
            for (a, b, r) in &qs {
                total += DubinsPath::shortest(black_box(*a), black_box(*b), black_box(*r)).map_or(0.0, |p| p.length());
            }
            total
        })
    });
    // The double-double fallback alone, on every query (what a fragile query costs).
    group.bench_function("geometry::DubinsPath::shortest_double_double", |bench| {
        bench.iter(|| {
            let mut total = 0.0;
            for (a, b, r) in &qs {
                total += DubinsPath::shortest_double_double(black_box(*a), black_box(*b), black_box(*r))
                    .map_or(0.0, |p| p.length());
            }
            total
        })
    });
    group.bench_function("dubins_paths::DubinsPath::shortest_from", |bench| {
        bench.iter(|| {
            let mut total = 0.0;
            for (a, b, r) in &theirs {
                total +=
                    TheirPath::shortest_from(black_box(*a), black_box(*b), black_box(*r)).map_or(0.0, |p| p.length());
            }
            total
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
