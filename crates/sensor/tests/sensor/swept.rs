//! Swept checks against dense sampling: they find everything sampling finds and
//! report nothing that is not there.

use geometry::{Arc, DVec2, DirectedCircle, Line, Segment, Turn, direction};
use proptest::prelude::*;
use sensor::{Obstacle, World};

use crate::{fixed_config, random_world};

fn segment(origin: DVec2) -> impl Strategy<Value = Segment> {
    prop_oneof![
        (0.0..6.2f64, 0.0..40.0f64).prop_map(move |(h, len)| Segment::Line(Line {
            start: origin,
            direction: direction(h),
            length: len
        })),
        (0.0..6.2f64, 0.5..20.0f64, 0.0..6.2f64, any::<bool>()).prop_map(move |(h, r, sweep, left)| {
            let turn = if left { Turn::Left } else { Turn::Right };
            let start_direction = direction(h);
            let circle = DirectedCircle::through(origin, start_direction, r, turn);
            Segment::Arc(Arc::new(circle, start_direction, sweep))
        }),
    ]
}

proptest! {
    #![proptest_config(fixed_config(400))]

    #[test]
    fn swept_clearance_matches_dense_sampling(
        seed in 0u64..50,
        seg in (0.0..100.0f64, 0.0..100.0f64).prop_flat_map(|(x, y)| segment(DVec2::new(x, y))),
    ) {
        let world = random_world(seed, 40);
        let n = 4000;
        let step = seg.length() / n as f64;
        let mut sampled = f64::INFINITY;
        let mut inside = false;
        for i in 0..=n {
            let p = seg.point_at(seg.length() * i as f64 / n as f64);
            let (_, c) = world.clearance(p).unwrap();
            sampled = sampled.min(c.max(0.0));
            inside |= world.containing(p).is_some();
        }
        let (_, exact) = world.segment_clearance(&seg).unwrap();
        prop_assert!(exact >= 0.0);
        prop_assert!(exact <= sampled + 1e-9, "exact {exact} above sampled {sampled}");
        prop_assert!(sampled - exact <= step + 1e-9, "exact {exact} far below sampled {sampled} (step {step})");
        let hit = world.segment_collision(&seg, 0.0);
        if inside {
            prop_assert!(hit.is_some(), "sampling found a point inside, the swept check did not");
        }
        if hit.is_some() {
            prop_assert!(exact < 1e-9);
        }
        // With a body radius.
        let body = 1.5;
        let hit = world.segment_collision(&seg, body);
        prop_assert_eq!(hit.is_some(), exact < body);
    }

    // The query passes boxes over by their distance to the segment itself (a line's
    // carrier, an arc's circle): it must still find exactly the nearest obstacle's
    // distance, as measuring every obstacle does.
    #[test]
    fn segment_clearance_equals_measuring_every_obstacle(
        seed in 0u64..50,
        seg in (0.0..100.0f64, 0.0..100.0f64).prop_flat_map(|(x, y)| segment(DVec2::new(x, y))),
    ) {
        let world = random_world(seed, 40);
        let every = world.obstacles().iter().map(|o| o.distance_to_segment(&seg)).fold(f64::INFINITY, f64::min);
        let (_, found) = world.segment_clearance(&seg).unwrap();
        prop_assert_eq!(found, every);
        for body in [0.0, 0.5, 2.0, 5.0] {
            prop_assert_eq!(world.segment_collision(&seg, body).is_some(), every < body + sensor::CONTACT_EPS);
        }
    }
}

// A thin wall between two samples 1 m apart: sampling at that step steps over it,
// the swept check does not.
#[test]
fn thin_corner_is_not_stepped_over() {
    let wall = Obstacle::rectangle(DVec2::new(5.5, 0.0), 0.01, 10.0, 0.0).unwrap();
    let world = World::new(vec![wall]);
    let line = Segment::Line(Line::between(DVec2::new(0.0, 0.0), DVec2::new(10.0, 0.0)).unwrap());
    for i in 0..=10 {
        assert!(world.containing(line.point_at(i as f64)).is_none());
    }
    assert!(world.segment_collision(&line, 0.0).is_some());
    // A rotated rectangle's corner poking 1 mm into an arc's path.
    let corner =
        Obstacle::rectangle(DVec2::new(0.0, 10.0 + 2f64.sqrt() - 0.001), 2.0, 2.0, std::f64::consts::FRAC_PI_4)
            .unwrap();
    let world = World::new(vec![corner]);
    let circle = DirectedCircle::new(DVec2::ZERO, 10.0, Turn::Left).unwrap();
    let arc = Segment::Arc(Arc::new(circle, DVec2::Y, std::f64::consts::PI));
    assert!(world.segment_collision(&arc, 0.0).is_some());
    let (_, d) = world.segment_clearance(&arc).unwrap();
    assert_eq!(d, 0.0);
}
