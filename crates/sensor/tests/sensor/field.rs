//! Random fields: determinism, a golden fingerprint, keep-outs and gaps honoured,
//! and a clear error when a field cannot be placed.

use geometry::{Circle, DVec2};
use sensor::{FieldSpec, Footprint, SensorError, ShapeMix, World};

fn spec() -> FieldSpec {
    FieldSpec {
        count: 30,
        region: (DVec2::new(0.0, -50.0), DVec2::new(200.0, 50.0)),
        shapes: ShapeMix::EVEN,
        size: (2.0, 8.0),
        rotate: true,
        keep_out: vec![Circle::new(DVec2::new(0.0, 0.0), 15.0), Circle::new(DVec2::new(200.0, 0.0), 15.0)],
        min_gap: 3.0,
        max_attempts: 5000,
    }
}

/// FNV-1a over the bit patterns of every coordinate: any change to the generator or
/// to the platform's arithmetic changes it.
fn fingerprint(world: &World) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for o in world.obstacles() {
        match o.footprint() {
            Footprint::Circle(c) => {
                eat(c.center.x);
                eat(c.center.y);
                eat(c.radius);
            }
            Footprint::Polygon(p) => p.vertices().iter().for_each(|v| {
                eat(v.x);
                eat(v.y);
            }),
        }
    }
    h
}

#[test]
fn same_seed_same_world() {
    let a = spec().generate(11).unwrap();
    let b = spec().generate(11).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_ne!(fingerprint(&a), fingerprint(&spec().generate(12).unwrap()));
}

// Golden: pins the generator. If this moves, every committed result that uses a
// random field moves too: regenerate them and say why.
#[test]
fn golden_fingerprint() {
    let world = spec().generate(2026).unwrap();
    assert_eq!(world.len(), 30);
    assert_eq!(fingerprint(&world), GOLDEN, "fingerprint {:#018x}", fingerprint(&world));
}

const GOLDEN: u64 = 0x1d67_b052_b2a1_97d3;

#[test]
fn keep_outs_gaps_and_region_are_honoured() {
    let spec = spec();
    for seed in 0..20 {
        let world = spec.generate(seed).unwrap();
        let obstacles = world.obstacles();
        for (i, a) in obstacles.iter().enumerate() {
            for k in &spec.keep_out {
                assert!(a.distance_to_point(k.center) >= k.radius, "seed {seed}: obstacle {i} in a keep-out");
            }
            let (lo, hi) = a.aabb();
            assert!(lo.cmpge(spec.region.0).all() && hi.cmple(spec.region.1).all());
            for b in &obstacles[i + 1..] {
                assert!(a.distance_to_obstacle(b) >= spec.min_gap - 1e-9, "seed {seed}: gap below minimum");
            }
        }
        // Every shape appears across the seeds.
    }
    let kinds: std::collections::HashSet<_> = (0..5)
        .flat_map(|s| spec.generate(s).unwrap().obstacles().iter().map(|o| o.kind()).collect::<Vec<_>>())
        .collect();
    assert_eq!(kinds.len(), 4, "{kinds:?}");
}

#[test]
fn impossible_field_is_a_clear_error() {
    let crowded = FieldSpec { count: 500, max_attempts: 50, ..spec() };
    match crowded.generate(1) {
        Err(SensorError::CannotPlace { index, requested: 500, attempts: 50 }) => assert!(index < 500),
        other => panic!("expected CannotPlace, got {other:?}"),
    }
    let huge = FieldSpec { count: 10_000_000, ..spec() };
    assert!(matches!(huge.generate(1), Err(SensorError::TooLarge { .. })));
    let bad = FieldSpec { size: (5.0, 1.0), ..spec() };
    assert!(bad.generate(1).is_err());
    let bad = FieldSpec { region: (DVec2::ZERO, DVec2::new(0.0, 10.0)), ..spec() };
    assert!(bad.generate(1).is_err());
}

#[test]
fn region_narrower_than_an_obstacle_does_not_panic() {
    // Regression (b66964e): centres were drawn with
    // `random_range(lo + margin ..= hi - margin)`, the margin being half the region's
    // width when the obstacle is wider than the region. For this region round-off makes
    // `lo + margin` (1.7776183620255286) exceed `hi - margin` (1.7776183620255284), an
    // empty range, and rand panicked. Centres are now `lo + margin + u * span` with the
    // span clamped at zero: the obstacle sits at the region's centre.
    let (lo, hi) = (0.08903267279834784_f64, 3.466204051252709_f64);
    let half = (hi - lo) / 2.0;
    assert!(lo + half > hi - half, "the case no longer reproduces the round-off");
    let spec = FieldSpec {
        count: 3,
        region: (DVec2::new(lo, -40.0), DVec2::new(hi, 40.0)),
        // Discs, whose drawn centre is their enclosing circle's.
        shapes: ShapeMix { circle: 1.0, rectangle: 0.0, convex: 0.0, l_shape: 0.0, u_shape: 0.0 },
        size: (2.0, 3.0),
        rotate: true,
        keep_out: Vec::new(),
        min_gap: 0.0,
        max_attempts: 50,
    };
    for seed in 0..200 {
        match spec.generate(seed) {
            Ok(world) => assert!(world.obstacles().iter().all(|o| {
                let c = o.enclosing_circle().center;
                (c.x - (lo + half)).abs() < 1e-9 && c.y.is_finite()
            })),
            Err(e) => assert!(matches!(e, SensorError::CannotPlace { .. }), "seed {seed}: {e}"),
        }
    }
}
