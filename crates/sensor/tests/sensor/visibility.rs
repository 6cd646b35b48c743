//! The visible region is an inner approximation of the visible free space, and tight:
//! each wedge's free distance is the nearest obstacle point inside it, checked against
//! a dense fan of rays cast inside the wedge.

use std::f64::consts::TAU;

use geometry::{DVec2, Line, Pose, Segment};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{Arms, Obstacle, VisibleRegion, World};

fn random_world(rng: &mut ChaCha8Rng) -> World {
    let mut obstacles = Vec::new();
    for _ in 0..rng.random_range(1..12) {
        let c = DVec2::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
        let size = rng.random_range(0.3..6.0);
        let rotation = rng.random_range(0.0..TAU);
        let o = match rng.random_range(0..4) {
            0 => Obstacle::circle(c, size),
            1 => Obstacle::rectangle(c, size, rng.random_range(0.2..8.0), rotation),
            2 => Obstacle::l_shape(Arms {
                center: c,
                width: 2.0 * size + 1.0,
                height: 2.0 * size + 1.0,
                thickness: 0.5,
                rotation,
            }),
            _ => Obstacle::u_shape(Arms {
                center: c,
                width: 2.0 * size + 2.0,
                height: size + 1.0,
                thickness: 0.4,
                rotation,
            }),
        };
        obstacles.push(o.unwrap());
    }
    World::new(obstacles)
}

fn free_and_visible(world: &World, apex: DVec2, p: DVec2) {
    assert!(world.containing(p).is_none(), "{p} claimed free is inside an obstacle");
    let d = (p - apex).length();
    if d > 1e-9 {
        let seg = Segment::Line(Line { start: apex, direction: (p - apex) / d, length: d });
        assert!(world.segment_clearance(&seg).is_none_or(|(_, c)| c > 0.0), "{p} is not visible");
    }
}

#[test]
fn every_point_claimed_is_free_and_visible_and_each_radius_is_tight() {
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let mut region = VisibleRegion::default();
    let mut wedges_checked = 0;
    for _ in 0..300 {
        let world = random_world(&mut rng);
        let apex = DVec2::new(rng.random_range(-35.0..35.0), rng.random_range(-35.0..35.0));
        if world.containing(apex).is_some() {
            continue;
        }
        let pose = Pose::new(apex.x, apex.y, rng.random_range(0.0..TAU));
        let (range, fov) = (rng.random_range(5.0..40.0), rng.random_range(0.2..6.0));
        let wedges = rng.random_range(1..90);
        world.visible_region_at(0.0, pose, (range, fov, wedges), &mut region);
        // Points claimed: free, and the segment to them from the apex clear.
        for _ in 0..200 {
            let k = rng.random_range(0..wedges);
            let along = rng.random_range(0.0..1.0);
            let dir = region.boundary(k).lerp(region.boundary(k + 1), along).normalize();
            let p = apex + region.radii[k] * rng.random_range(0.0..0.999_999) * dir;
            free_and_visible(&world, apex, p);
            // And any point `contains` claims.
            let q = apex + DVec2::new(rng.random_range(-range..range), rng.random_range(-range..range));
            if region.contains(q) {
                free_and_visible(&world, apex, q);
            }
        }
        // The polygon's vertices are claimed too (on the sectors' boundaries).
        for v in region.polygon().iter().skip(1) {
            assert!(world.containing(*v).is_none());
        }
        // Tight: a dense fan inside each wedge meets an obstacle no nearer than the
        // radius, and some ray of it comes close to it.
        for k in 0..wedges {
            let m = region.radii[k];
            let mut nearest = range;
            for i in 0..=400 {
                let dir = region.boundary(k).lerp(region.boundary(k + 1), f64::from(i) / 400.0).normalize();
                if let Some(hit) = world.cast_ray(apex, dir, range) {
                    nearest = nearest.min(hit.distance);
                }
            }
            assert!(nearest >= m - 1e-9, "wedge {k}: a ray hits at {nearest} < {m}");
            let width = m * region.wedge_angle() / 400.0;
            assert!(nearest - m <= 0.05 + 40.0 * width, "wedge {k}: radius {m}, nearest ray hit {nearest}");
            wedges_checked += 1;
        }
    }
    assert!(wedges_checked > 5_000, "{wedges_checked}");
}

#[test]
fn an_empty_field_of_view_is_the_whole_sector() {
    let world = World::new(vec![Obstacle::circle(DVec2::new(-20.0, 0.0), 2.0).unwrap()]);
    let mut region = VisibleRegion::default();
    world.visible_region_at(0.0, Pose::new(0.0, 0.0, 0.0), (30.0, 2.0, 20), &mut region);
    assert!(region.radii.iter().all(|r| *r == 30.0));
    // A circle dead ahead: the middle wedges stop at its nearest point.
    let world = World::new(vec![Obstacle::circle(DVec2::new(10.0, 0.0), 2.0).unwrap()]);
    world.visible_region_at(0.0, Pose::new(0.0, 0.0, 0.0), (30.0, 2.0, 20), &mut region);
    assert!((region.radii[9] - 8.0).abs() < 1e-12 && (region.radii[10] - 8.0).abs() < 1e-12, "{:?}", region.radii);
    assert_eq!(region.radii[0], 30.0);
}
