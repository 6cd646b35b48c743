//! The first-hit ray query at 10, 100 and 1,000 obstacles, at constant obstacle
//! density (the region grows with the count), rays of 30 m from random poses.
//!
//! Run: `cargo bench -p sensor --bench ray`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use geometry::{Circle, DVec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{FieldSpec, ShapeMix};

const RAYS: usize = 1000;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("first_hit");
    group.throughput(Throughput::Elements(RAYS as u64));
    for count in [10usize, 100, 1000] {
        // About one obstacle per 400 m², as in a 10-obstacle 200 m x 20 m corridor.
        let side = (400.0 * count as f64).sqrt();
        let spec = FieldSpec {
            count,
            region: (DVec2::ZERO, DVec2::splat(side)),
            shapes: ShapeMix::EVEN,
            size: (1.0, 4.0),
            rotate: true,
            keep_out: Vec::<Circle>::new(),
            min_gap: 1.0,
            max_attempts: 1000,
        };
        let world = spec.generate(7).expect("field places");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let rays: Vec<(DVec2, DVec2)> = (0..RAYS)
            .map(|_| {
                let p = DVec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side));
                (p, geometry::direction(rng.random_range(0.0..std::f64::consts::TAU)))
            })
            .collect();
        group.bench_with_input(BenchmarkId::from_parameter(count), &rays, |b, rays| {
            b.iter(|| {
                let mut hits = 0usize;
                for (p, d) in rays {
                    hits += usize::from(world.cast_ray(black_box(*p), black_box(*d), 30.0).is_some());
                }
                hits
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
