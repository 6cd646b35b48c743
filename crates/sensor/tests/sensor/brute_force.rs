//! The BVH against brute force on random worlds: the same first hit and the same
//! clearance, every time.

use geometry::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::ObstacleId;

use crate::random_world;

#[test]
fn first_hit_and_clearance_match_brute_force() {
    let mut rays = 0;
    let mut hits = 0;
    for seed in 0..20 {
        let world = random_world(seed, 60);
        let mut rng = ChaCha8Rng::seed_from_u64(seed + 1000);
        for _ in 0..500 {
            let origin = DVec2::new(rng.random_range(-10.0..110.0), rng.random_range(-10.0..110.0));
            let dir = geometry::direction(rng.random_range(0.0..std::f64::consts::TAU));
            let range = rng.random_range(1.0..60.0);
            let fast = world.cast_ray(origin, dir, range);
            let slow = world
                .obstacles()
                .iter()
                .enumerate()
                .filter_map(|(i, o)| o.cast_ray(origin, dir, range).map(|(d, _)| (d, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            rays += 1;
            match (fast, slow) {
                (None, None) => {}
                (Some(f), Some((d, i))) => {
                    hits += 1;
                    assert!((f.distance - d).abs() < 1e-12, "seed {seed}: {} vs {d}", f.distance);
                    // Ties (two obstacles at the same distance) may pick either.
                    if f.obstacle != ObstacleId(i as u32) {
                        let other = world.obstacle(f.obstacle).cast_ray(origin, dir, range).unwrap().0;
                        assert!((other - d).abs() < 1e-12);
                    }
                    let on_boundary = world.obstacle(f.obstacle).signed_distance(f.point);
                    assert!(
                        f.distance == 0.0 || on_boundary.abs() < 1e-9,
                        "hit {f:?} is {on_boundary} off the boundary"
                    );
                }
                other => panic!("seed {seed}: bvh and brute force disagree: {other:?}"),
            }
            // Clearance of the origin.
            let (id, c) = world.clearance(origin).unwrap();
            let brute = world.obstacles().iter().map(|o| o.signed_distance(origin)).fold(f64::INFINITY, f64::min);
            assert!((c - brute).abs() < 1e-12, "seed {seed}: clearance {c} vs {brute}");
            assert!((world.obstacle(id).signed_distance(origin) - brute).abs() < 1e-12);
        }
    }
    println!("rays checked against brute force: {rays}, hits {hits}");
    assert!(hits > rays / 5, "the test should exercise hits: {hits} of {rays}");
}
