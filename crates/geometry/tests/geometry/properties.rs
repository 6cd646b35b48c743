//! Invariants of Dubins paths and tangents on random inputs.

use std::f64::consts::{PI, TAU};

use geometry::{DVec2, DirectedCircle, DubinsPath, DubinsWord, Pose, Turn};
use proptest::prelude::*;

use crate::fixed_config;

fn pose() -> impl Strategy<Value = Pose> {
    (-20.0..20.0f64, -20.0..20.0f64, -10.0..10.0f64).prop_map(|(x, y, h)| Pose::new(x, y, h))
}

fn radius() -> impl Strategy<Value = f64> {
    (-2.0..1.5f64).prop_map(|e| 10f64.powf(e))
}

/// The tolerance the paths promise on their end pose.
fn end_tol(r: f64) -> f64 {
    1e-9 * r.max(1.0)
}

fn check_path(path: &DubinsPath, start: Pose, goal: Pose, r: f64) -> Result<(), TestCaseError> {
    let len = path.length();
    prop_assert!(len.is_finite() && len >= 0.0);
    // Ends.
    let s0 = path.pose_at(0.0);
    prop_assert!(s0.position.distance(start.position) <= end_tol(r));
    prop_assert!(s0.heading_error(&start) <= 1e-9);
    let end = path.pose_at(len);
    prop_assert!(end.position.distance(goal.position) <= end_tol(r), "end {:?} goal {:?}", end, goal);
    prop_assert!(end.heading_error(&goal) <= 1e-9);
    // Length is the sum of the pieces, each non-negative, arcs under a full turn.
    let sum: f64 = path.segment_lengths().iter().sum();
    prop_assert!((sum - len).abs() <= 1e-12 * len.max(1.0));
    for s in path.segments() {
        prop_assert!(s.length() >= 0.0);
        if s.turn().is_some() {
            prop_assert!(s.length() < TAU * r + 1e-9, "segment {:?} of {:?}", s, path);
        }
    }
    // Continuity of position and heading along the path, and the position moves at
    // unit speed in the heading direction.
    let n = 200;
    let ds = len / n as f64;
    let mut prev = s0;
    for i in 1..=n {
        let p = path.pose_at(i as f64 * ds);
        let step = p.position.distance(prev.position);
        prop_assert!(step <= ds + 1e-9, "jump of {step} over {ds}");
        prop_assert!((p.heading - prev.heading).abs() <= ds / r + 1e-9, "heading jump");
        prev = p;
    }
    Ok(())
}

proptest! {
    #![proptest_config(fixed_config(3000))]

    #[test]
    fn shortest_is_valid_and_no_longer_than_any_word(start in pose(), goal in pose(), r in radius()) {
        let best = DubinsPath::shortest(start, goal, r).unwrap();
        check_path(&best, start, goal, r)?;
        prop_assert!(best.length() >= start.position.distance(goal.position) - 1e-9);
        let mut any = false;
        for path in DubinsPath::each_word(start, goal, r).unwrap().into_iter().flatten() {
            any = true;
            check_path(&path, start, goal, r)?;
            prop_assert!(best.length() <= path.length() + 1e-12 * path.length().max(1.0));
        }
        prop_assert!(any);
    }

    // Near-degenerate queries: the goal on a start turning circle, heading along it,
    // then nudged by a hair in position or by whole turns in heading. Dubins length is
    // discontinuous there (a goal a hair behind the tangent direction needs a loop,
    // and the heading's own rounding is such a hair), so only the general bound holds
    // here; every answer must be a valid path, and `degenerate.rs` checks the lengths
    // of the same family against a 256-bit reference.
    #[test]
    fn near_degenerate_queries(
        start in pose(),
        r in radius(),
        along in 0.0..TAU,
        eps in prop_oneof![Just(0.0), Just(1e-15), Just(1e-12), Just(1e-9)],
        turn in prop_oneof![Just(Turn::Left), Just(Turn::Right)],
        wraps in prop_oneof![-100i32..100, Just(1_000_000), Just(-15_915_494)],
    ) {
        let circle = start.turning_circle(r, turn);
        let radial = geometry::direction(along);
        let on_circle = circle.center + r * radial;
        let direction = circle.direction_at(on_circle);
        let heading = direction.y.atan2(direction.x) + f64::from(wraps) * TAU;
        let goal = Pose::from_position(on_circle + DVec2::splat(eps), heading);
        let best = DubinsPath::shortest(start, goal, r).unwrap();
        check_path(&best, start, goal, r)?;
        prop_assert!(best.length() <= 2.0 * TAU * r + 2.0 * start.position.distance(goal.position) + 1e-6);
    }

    #[test]
    fn tangent_touches_both_circles_in_their_directions(
        a in (-10.0..10.0f64, -10.0..10.0f64, 0.01..5.0f64),
        b in (-10.0..10.0f64, -10.0..10.0f64, 0.01..5.0f64),
        ta in prop_oneof![Just(Turn::Left), Just(Turn::Right)],
        tb in prop_oneof![Just(Turn::Left), Just(Turn::Right)],
    ) {
        let ca = DirectedCircle::new(DVec2::new(a.0, a.1), a.2, ta).unwrap();
        let cb = DirectedCircle::new(DVec2::new(b.0, b.1), b.2, tb).unwrap();
        let d = ca.center.distance(cb.center);
        let needed = if ta == tb { (a.2 - b.2).abs() } else { a.2 + b.2 };
        match ca.tangent_to(&cb) {
            Some(t) => {
                prop_assert!(d >= needed - 1e-9);
                prop_assert!((t.start.distance(ca.center) - a.2).abs() < 1e-9);
                prop_assert!((t.end.distance(cb.center) - b.2).abs() < 1e-9);
                prop_assert!(ca.direction_at(t.start).distance(t.direction) < 1e-9);
                prop_assert!(cb.direction_at(t.end).distance(t.direction) < 1e-9);
                prop_assert!((t.start + t.length * t.direction).distance(t.end) < 1e-9);
                // The line touches each circle and does not cut through it.
                let line = geometry::Line { start: t.start, direction: t.direction, length: t.length };
                prop_assert!(line.distance_to_point(ca.center) >= a.2 - 1e-9);
                prop_assert!(line.distance_to_point(cb.center) >= b.2 - 1e-9);
            }
            None => prop_assert!(d <= needed + 1e-9),
        }
    }
}

#[test]
fn extreme_magnitudes_stay_finite_or_error() {
    let cases = [
        (Pose::new(1e12, -1e12, 0.3), Pose::new(1e12 + 5.0, -1e12, 2.0), 1.0),
        (Pose::new(0.0, 0.0, 1e15), Pose::new(1e-300, 0.0, -1e15), 1e-300),
        (Pose::new(0.0, 0.0, 0.0), Pose::new(1e200, 1e200, 1.0), 1e-200),
        (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0), 1e300),
        (Pose::new(-1e307, 0.0, 0.0), Pose::new(1e307, 0.0, PI), 1.0),
    ];
    for (a, b, r) in cases {
        match DubinsPath::shortest(a, b, r) {
            Ok(p) => {
                assert!(p.length().is_finite() && p.length() >= 0.0, "{a:?} {b:?} {r}: {}", p.length());
                assert!(p.length() >= a.position.distance(b.position) * (1.0 - 1e-9), "{a:?} {b:?} {r}: {p:?}");
            }
            Err(e) => assert_eq!(e, geometry::GeometryError::NotRepresentable, "{a:?} {b:?} {r}"),
        }
    }
}

#[test]
fn each_word_agrees_with_with_word() {
    let a = Pose::new(1.0, 2.0, 0.4);
    let b = Pose::new(2.5, 1.0, -2.0);
    let all = DubinsPath::each_word(a, b, 1.3).unwrap();
    for (path, word) in all.iter().zip(DubinsWord::ALL) {
        match (path, DubinsPath::with_word(a, b, 1.3, word)) {
            (Some(p), Ok(q)) => assert_eq!(p.length(), q.length()),
            (None, Err(_)) => {}
            other => panic!("{word}: {other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(fixed_config(500))]

    // The pieces between two arc lengths are exactly that part of the path.
    #[test]
    fn pieces_cover_the_interval(start in pose(), goal in pose(), r in radius(), a in 0.0..1.0f64, b in 0.0..1.0f64) {
        let path = DubinsPath::shortest(start, goal, r).unwrap().to_path();
        let (a, b) = (a.min(b) * path.length(), a.max(b) * path.length());
        let mut total = 0.0;
        let mut at = a;
        for (piece, heading) in path.pieces(a, b) {
            let expect = path.pose_at(at).unwrap();
            prop_assert!(piece.start().distance(expect.position) < 1e-9);
            prop_assert!((heading - expect.heading).abs() < 1e-9);
            total += piece.length();
            at += piece.length();
            let end = path.pose_at(at).unwrap();
            prop_assert!(piece.end().distance(end.position) < 1e-9 * r.max(1.0) + 1e-9);
        }
        prop_assert!((total - (b - a)).abs() < 1e-9, "{} vs {}", total, b - a);
    }
}

proptest! {
    #![proptest_config(fixed_config(3000))]

    // Extreme magnitudes: coordinates from 1e-6 to 1e9 m, radii from 1e-6 to 1e6 m,
    // headings up to 1e9 rad. Either a valid path (finite, non-negative, no shorter
    // than the chord, ending at the goal to the precision the magnitudes allow) or a
    // typed NotRepresentable, never a NaN or a panic.
    #[test]
    fn extreme_magnitudes_give_valid_paths_or_typed_errors(
        scale in (-6.0..9.0f64).prop_map(|e| 10f64.powf(e)),
        r in (-6.0..6.0f64).prop_map(|e| 10f64.powf(e)),
        a in (-1.0..1.0f64, -1.0..1.0f64, -1e9..1e9f64),
        b in (-1.0..1.0f64, -1.0..1.0f64, -1e9..1e9f64),
    ) {
        let start = Pose::new(a.0 * scale, a.1 * scale, a.2);
        let goal = Pose::new(b.0 * scale, b.1 * scale, b.2);
        match DubinsPath::shortest(start, goal, r) {
            Ok(p) => {
                let len = p.length();
                prop_assert!(len.is_finite() && len >= 0.0);
                prop_assert!(len >= start.position.distance(goal.position) * (1.0 - 1e-9));
                let end = p.end_pose();
                let tol = 1e-9 * (scale + r + 1.0) * 1e3;
                prop_assert!(end.position.distance(goal.position) <= tol, "end off by {}", end.position.distance(goal.position));
            }
            Err(e) => prop_assert_eq!(e, geometry::GeometryError::NotRepresentable),
        }
    }
}
