//! Exact segment-to-circle distances and crossings against dense sampling.

use geometry::{Arc, Circle, DVec2, DirectedCircle, Line, Segment, Turn, direction};
use proptest::prelude::*;

use crate::fixed_config;

fn segment() -> impl Strategy<Value = Segment> {
    prop_oneof![
        (-10.0..10.0f64, -10.0..10.0f64, 0.0..6.3f64, 0.0..15.0f64).prop_map(|(x, y, h, len)| {
            Segment::Line(Line { start: DVec2::new(x, y), direction: direction(h), length: len })
        }),
        (-10.0..10.0f64, -10.0..10.0f64, 0.1..8.0f64, 0.0..6.3f64, 0.0..6.2f64, any::<bool>()).prop_map(
            |(x, y, r, h, sweep, left)| {
                let turn = if left { Turn::Left } else { Turn::Right };
                let circle = DirectedCircle::new(DVec2::new(x, y), r, turn).unwrap();
                Segment::Arc(Arc::new(circle, direction(h), sweep))
            }
        ),
    ]
}

/// Distance and crossings found by sampling the segment densely.
fn sampled(seg: &Segment, c: &Circle, n: usize) -> (f64, Vec<f64>) {
    let len = seg.length();
    let mut best = f64::INFINITY;
    let mut crossings = Vec::new();
    let mut prev_inside = None;
    for i in 0..=n {
        let t = len * i as f64 / n as f64;
        let d = seg.point_at(t).distance(c.center);
        best = best.min(d);
        let inside = d < c.radius;
        if let Some(p) = prev_inside
            && p != inside
        {
            crossings.push(t);
        }
        prev_inside = Some(inside);
    }
    (best, crossings)
}

proptest! {
    #![proptest_config(fixed_config(3000))]

    #[test]
    fn distance_and_crossings_match_sampling(
        seg in segment(),
        cx in -12.0..12.0f64, cy in -12.0..12.0f64, r in 0.05..6.0f64,
    ) {
        let c = Circle::new(DVec2::new(cx, cy), r);
        let n = 20_000;
        let (d_sampled, x_sampled) = sampled(&seg, &c, n);
        let d = seg.distance_to_point(c.center);
        let step = seg.length() / n as f64;
        // Exact is never above sampling, and sampling comes within a step of it.
        prop_assert!(d <= d_sampled + 1e-12, "exact {d} above sampled {d_sampled}");
        prop_assert!(d_sampled - d <= step + 1e-9, "exact {d} far below sampled {d_sampled}");
        prop_assert!((seg.clearance_to_circle(&c) - (d - r)).abs() < 1e-15);
        // Every sign change seen by sampling is a reported crossing nearby.
        let exact = seg.crossings(&c);
        for t in &x_sampled {
            prop_assert!(
                exact.as_slice().iter().any(|e| (e - t).abs() <= step + 1e-9),
                "sampled crossing at {t} missing from {:?}", exact.as_slice()
            );
        }
        // Every reported crossing is on the circle and on the segment.
        for t in exact.as_slice() {
            prop_assert!(*t >= -1e-12 && *t <= seg.length() + 1e-12);
            prop_assert!((seg.point_at(*t).distance(c.center) - r).abs() < 1e-8);
        }
    }
}

proptest! {
    #![proptest_config(fixed_config(3000))]

    #[test]
    fn distance_to_line_and_aabb_match_sampling(
        seg in segment(),
        x0 in -12.0..12.0f64, y0 in -12.0..12.0f64, h in 0.0..6.2f64, len in 0.0..10.0f64,
    ) {
        let line = Line { start: DVec2::new(x0, y0), direction: direction(h), length: len };
        let n = 20_000;
        let step = seg.length() / n as f64;
        let (mut sampled, mut lo, mut hi) = (f64::INFINITY, DVec2::INFINITY, DVec2::NEG_INFINITY);
        for i in 0..=n {
            let p = seg.point_at(seg.length() * i as f64 / n as f64);
            sampled = sampled.min(line.distance_to_point(p));
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let exact = seg.distance_to_line(&line);
        prop_assert!(exact >= 0.0);
        prop_assert!(exact <= sampled + 1e-9, "exact {exact} above sampled {sampled}");
        prop_assert!(sampled - exact <= step + 1e-9, "exact {exact} far below sampled {sampled}");
        let (alo, ahi) = seg.aabb();
        prop_assert!(alo.cmple(lo + 1e-9).all() && ahi.cmpge(hi - 1e-9).all(), "box {alo} {ahi} misses {lo} {hi}");
        prop_assert!((lo - alo).max_element() <= step + 1e-9 && (ahi - hi).max_element() <= step + 1e-9);
    }
}

#[test]
fn crossing_segments_have_distance_zero() {
    let a = Line::between(DVec2::new(-1.0, -1.0), DVec2::new(1.0, 1.0)).unwrap();
    let b = Line::between(DVec2::new(-1.0, 1.0), DVec2::new(1.0, -1.0)).unwrap();
    assert_eq!(a.distance_to_line(&b), 0.0);
    // An arc through a segment.
    let circle = DirectedCircle::new(DVec2::ZERO, 1.0, Turn::Left).unwrap();
    let arc = Arc::new(circle, DVec2::Y, 1.0);
    let through = Line::between(DVec2::new(0.5, 0.3), DVec2::new(1.5, 0.3)).unwrap();
    assert_eq!(arc.distance_to_line(&through), 0.0);
    // Parallel, apart by 0.5.
    let c = Line::between(DVec2::new(-1.0, -0.5), DVec2::new(1.0, 1.5)).unwrap();
    assert!((a.distance_to_line(&c) - 0.5 / 2f64.sqrt()).abs() < 1e-15);
}
