//! Arcs above [`LARGE_RADIUS`] are computed in their start frame, not through their
//! centre (see `Arc`). Two independent checks of that form:
//!
//! - across the split, an arc just above `LARGE_RADIUS` answers every query like the
//!   same arc just below it, which is computed through its centre by the ordinary
//!   formulas (the two radii differ by an ulp, the arcs by far less than 1e-9 m over
//!   sweeps up to 2π);
//! - at radii from 1e16 m to 1e300 m, over at most 1 km, the arc leaves its tangent
//!   line by at most `L² / 2R < 1e-10` m, so it answers like that `Line`, whose
//!   formulas share nothing with the arc's.

use geometry::{Arc, Circle, DVec2, LARGE_RADIUS, Line, Segment, Turn, direction};
use proptest::prelude::*;

use crate::fixed_config;

const TOL: f64 = 1e-9;

/// An arc from `start` along `heading`, of `radius`, sweeping `sweep` radians.
fn arc(start: DVec2, heading: f64, radius: f64, left: bool, sweep: f64) -> Arc {
    let turn = if left { Turn::Left } else { Turn::Right };
    Arc::from_pose(start, direction(heading), radius, turn, sweep)
}

/// The two arcs either side of the split, from one start pose.
fn pair(start: DVec2, heading: f64, left: bool, sweep: f64) -> (Arc, Arc) {
    let below = arc(start, heading, LARGE_RADIUS, left, sweep);
    let above_r = f64::from_bits(LARGE_RADIUS.to_bits() + 1);
    let above = arc(start, heading, above_r, left, sweep * LARGE_RADIUS / above_r);
    assert!(!below.is_large() && above.is_large());
    (below, above)
}

/// Whether two sorted crossing lists agree to `tol` metres.
fn same_crossings(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

proptest! {
    #![proptest_config(fixed_config(2000))]

    #[test]
    fn an_arc_answers_alike_either_side_of_the_split(
        (sx, sy, heading) in (-100.0..100.0f64, -100.0..100.0f64, 0.0..std::f64::consts::TAU),
        left in any::<bool>(),
        sweep in prop_oneof![0.0..1e-3f64, 0.0..6.2f64],
        (u, off, ang) in (0.0..=1.0f64, -300.0..300.0f64, 0.0..std::f64::consts::TAU),
        (rho, lang, llen) in (0.05..200.0f64, 0.0..std::f64::consts::TAU, 0.0..400.0f64),
    ) {
        let (below, above) = pair(DVec2::new(sx, sy), heading, left, sweep);
        let length = below.length();
        prop_assert!((above.length() - length).abs() <= TOL);
        for t in [0.0, u * length, length] {
            let gap = below.point_at(t).distance(above.point_at(t));
            prop_assert!(gap <= TOL, "point at {t}: {gap:e} m apart");
        }
        prop_assert!(below.end().distance(above.end()) <= TOL);
        // A query point near the arc, off it along its normal or anywhere around.
        let on = below.point_at(u * length);
        let q = on + off * direction(ang);
        let (d0, d1) = (below.distance_to_point(q), above.distance_to_point(q));
        prop_assert!((d0 - d1).abs() <= TOL, "distance to {q}: {d0} against {d1}");
        prop_assert!(above.circle_distance(q) <= d1 + TOL);
        // Crossings of a circle about q, away from tangency and from the arc's ends
        // (where either form may snap a crossing on or off the arc).
        let circle = Circle::new(q, rho);
        let centre_gap = ((q - below.circle.center).length() - below.circle.radius).abs();
        let (x0, x1) = (below.crossings(&circle), above.crossings(&circle));
        let near_end = |x: &[f64]| x.iter().any(|t| *t <= 1e-4 || *t >= length - 1e-4);
        if (centre_gap - rho).abs() > 1e-6 && !near_end(x0.as_slice()) && !near_end(x1.as_slice()) {
            prop_assert!(
                same_crossings(x0.as_slice(), x1.as_slice(), 1e-6),
                "crossings {:?} against {:?}", x0.as_slice(), x1.as_slice()
            );
        }
        // Distance to a line segment from q.
        let line = Line { start: q, direction: direction(lang), length: llen };
        let (l0, l1) = (below.distance_to_line(&line), above.distance_to_line(&line));
        prop_assert!((l0 - l1).abs() <= TOL, "distance to {line:?}: {l0} against {l1}");
        let ((lo0, hi0), (lo1, hi1)) = (below.aabb(), above.aabb());
        prop_assert!(lo0.distance(lo1) <= TOL && hi0.distance(hi1) <= TOL, "boxes {lo0} {hi0} / {lo1} {hi1}");
    }

    #[test]
    fn an_arc_of_radius_1e16_and_more_answers_like_its_line(
        (e, sx, sy) in (16.0..300.0f64, -1e6..1e6f64, -1e6..1e6f64),
        (heading, left, length) in (0.0..std::f64::consts::TAU, any::<bool>(), 0.0..1e3f64),
        (u, off, ang) in (-0.5..1.5f64, -50.0..50.0f64, 0.0..std::f64::consts::TAU),
        (rho, lang, llen) in (0.05..60.0f64, 0.0..std::f64::consts::TAU, 0.0..100.0f64),
    ) {
        let radius = 10f64.powf(e);
        let start = DVec2::new(sx, sy);
        let a = arc(start, heading, radius, left, length / radius);
        let l = Line { start, direction: direction(heading), length };
        // Coordinates up to 1e6 m carry 1e-10 m of round-off each.
        let tol = TOL + 8.0 * f64::EPSILON * start.abs().max_element();
        for t in [0.0, 0.5 * length, length] {
            prop_assert!(a.point_at(t).distance(l.point_at(t)) <= tol);
        }
        let q = l.point_at(u * length) + off * direction(ang);
        let (da, dl) = (a.distance_to_point(q), l.distance_to_point(q));
        prop_assert!((da - dl).abs() <= tol, "distance to {q}: arc {da}, line {dl}");
        let circle = Circle::new(q, rho);
        let (xa, xl) = (a.crossings(&circle), l.crossings(&circle));
        let tangent = (l.distance_to_point(q) - rho).abs() < 1e-6
            || xl.as_slice().iter().chain(xa.as_slice()).any(|t| *t <= 1e-4 || *t >= length - 1e-4);
        if !tangent {
            prop_assert!(same_crossings(xa.as_slice(), xl.as_slice(), 1e-6), "{:?} against {:?}", xa.as_slice(), xl.as_slice());
        }
        let other = Line { start: q, direction: direction(lang), length: llen };
        let (ka, kl) = (a.distance_to_line(&other), l.distance_to_line(&other));
        prop_assert!((ka - kl).abs() <= tol, "distance to {other:?}: arc {ka}, line {kl}");
        let ((la, ha), (ll, hl)) = (a.aabb(), l.aabb());
        prop_assert!(la.distance(ll) <= tol && ha.distance(hl) <= tol);
        prop_assert_eq!(Segment::Arc(a).length(), a.length());
    }
}

/// The degenerate large arcs: zero sweep, a query at the start, and a full turn.
#[test]
fn degenerate_large_arcs() {
    let a = arc(DVec2::new(5.0, -3.0), 0.7, 1e12, true, 0.0);
    assert_eq!(a.length(), 0.0);
    assert_eq!(a.point_at(0.0), DVec2::new(5.0, -3.0));
    assert_eq!(a.end(), a.start());
    assert_eq!(a.distance_to_point(a.start()), 0.0);
    let q = DVec2::new(8.0, 1.0);
    assert!((a.distance_to_point(q) - 5.0).abs() < 1e-12);
    let (lo, hi) = a.aabb();
    assert_eq!((lo, hi), (a.start(), a.start()));
    // A whole turn of radius 2e4 m comes back to its start, and its box is the circle's.
    let r = 2e4;
    let full = arc(DVec2::ZERO, 0.0, r, true, std::f64::consts::TAU);
    assert!(full.end().length() < 1e-9, "{}", full.end());
    let (lo, hi) = full.aabb();
    assert!(lo.distance(DVec2::new(-r, 0.0)) < 1e-9 && hi.distance(DVec2::new(r, 2.0 * r)) < 1e-9, "{lo} {hi}");
    // Its far side is 2r from the start, and the centre is r from every point.
    assert!((full.point_at(std::f64::consts::PI * r).distance(DVec2::new(0.0, 2.0 * r))) < 1e-9);
    assert!((full.distance_to_point(DVec2::new(0.0, r)) - r).abs() < 1e-9);
}
