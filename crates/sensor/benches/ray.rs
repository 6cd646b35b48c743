//! The first-hit ray query at 10, 100 and 1,000 obstacles, at constant obstacle
//! density (the region grows with the count), rays of 30 m from random poses; and
//! among 20 moving obstacles, one tick's ray either cast in each obstacle's frame (what
//! the world does) or cast on a world rebuilt where the obstacles are then.
//!
//! Run: `cargo bench -p sensor --bench ray`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use geometry::{Circle, DVec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{FieldMotion, FieldSpec, ObstacleId, ShapeMix, World};

const RAYS: usize = 1000;

/// `count` obstacles of every shape, enclosing radius 1-4 m, in `[0, corner]`.
fn field(count: usize, corner: DVec2) -> FieldSpec {
    FieldSpec {
        count,
        region: (DVec2::ZERO, corner),
        shapes: ShapeMix::EVEN,
        size: (1.0, 4.0),
        rotate: true,
        keep_out: Vec::<Circle>::new(),
        min_gap: 1.0,
        max_attempts: 1000,
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("first_hit");
    group.throughput(Throughput::Elements(RAYS as u64));
    for count in [10usize, 100, 1000] {
        // About one obstacle per 400 m², as in a 10-obstacle 200 m x 20 m corridor.
        let side = (400.0 * count as f64).sqrt();
        let spec = field(count, DVec2::splat(side));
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

/// One ray a tick among 20 moving obstacles: per-obstacle frames against a BVH
/// rebuilt at each tick's positions (both give the same hits).
fn moving(c: &mut Criterion) {
    let spec = field(20, DVec2::new(200.0, 60.0));
    let base = spec.generate(7).expect("field places");
    let motion = FieldMotion { speed: (0.5, 1.5), heading: (0.0, std::f64::consts::TAU), bounce: true };
    let motions = motion.motions(&spec, base.obstacles(), 7).expect("motions");
    let world = World::moving(base.obstacles().to_vec(), motions).expect("a moving world");
    // A flight along the corridor's middle, one tick every 0.05 s.
    let ticks: Vec<(f64, DVec2)> = (0..RAYS).map(|i| (i as f64 * 0.05, DVec2::new(0.1 * i as f64, 30.0))).collect();
    let mut group = c.benchmark_group("moving_ray_20");
    group.throughput(Throughput::Elements(RAYS as u64));
    group.bench_function("frames", |b| {
        b.iter(|| {
            let mut hits = 0usize;
            for (t, p) in &ticks {
                hits += usize::from(world.cast_ray_at(black_box(*t), black_box(*p), DVec2::X, 30.0).is_some());
            }
            hits
        })
    });
    group.bench_function("rebuilt_bvh", |b| {
        b.iter(|| {
            let mut hits = 0usize;
            for (t, p) in &ticks {
                let snapshot = World::new(
                    (0..world.len()).map(|i| world.obstacle_at(ObstacleId(i as u32), *t).expect("moves")).collect(),
                );
                hits += usize::from(snapshot.cast_ray(black_box(*p), DVec2::X, 30.0).is_some());
            }
            hits
        })
    });
    group.finish();
}

criterion_group!(benches, bench, moving);
criterion_main!(benches);
