//! The distance between a moving obstacle and a vehicle flying a line or an arc over
//! the same time: the swept check of SPEC §1 for moving obstacles.
//!
//! In the obstacle's frame (its offset subtracted) the vehicle's motion over a stretch
//! of constant obstacle velocity `u` is `p(τ) = q(v τ) − offset(t_a) − u τ`, with `q`
//! the flown piece. A line stays a line (direction `v d − u`): its distance to the
//! obstacle is the exact segment distance, no tolerance. An arc becomes an arc minus
//! a linear drift, a curve whose second derivative has the constant length `v² / R`
//! (the drift is linear, so only the arc bends). Such a curve stays within
//! `(v² / R) h² / 8` of the chord between its ends over any time interval of length
//! `h`, so over that interval
//!
//! `dist(p, S) >= dist(chord, S) − (v² / R) h² / 8`
//!
//! with the chord's distance exact. A branch and bound over time on that bound (the
//! upper bound from the exact distance of sampled points) brackets the minimum: the
//! value returned is never above the true minimum distance and at most
//! [`MOVING_TOLERANCE`] below it, so a contact is never missed.

use geometry::{DVec2, Line, Segment};

use crate::motion::Motion;
use crate::obstacle::Obstacle;

/// How far below the true minimum distance the swept distance to a moving obstacle
/// on an arc may be, metres (it is never above it).
pub const MOVING_TOLERANCE: f64 = 1e-10;

/// Intervals the branch and bound keeps at once: it descends depth first, so this
/// bounds its depth (2^-60 of a tick is far below any time scale that matters).
const MAX_DEPTH: usize = 60;

/// Distance from the solid `obstacle`, moved by `motion`, to a vehicle that flies
/// `segment` at `speed` m/s starting at time `t0` seconds: never above the true
/// minimum over the flight, at most [`MOVING_TOLERANCE`] below it, zero on contact.
/// Once the distance is known to be at least `limit`, refinement stops and the value
/// returned is only known to be at least `limit − MOVING_TOLERANCE`.
pub fn swept_distance(obstacle: &Obstacle, motion: &Motion, segment: &Segment, t0: f64, speed: f64, limit: f64) -> f64 {
    if motion.is_static() {
        return obstacle.distance_to_segment(segment);
    }
    let length = segment.length();
    if length <= 0.0 || speed <= 0.0 {
        return obstacle.distance_to_point(segment.start() - motion.offset(t0));
    }
    let t1 = t0 + length / speed;
    let mut best = f64::INFINITY;
    motion.pieces(t0, t1, |ta, tb, u| {
        let (sa, sb) = (speed * (ta - t0), (speed * (tb - t0)).min(length));
        let offset = motion.offset(ta);
        let d = match segment {
            Segment::Line(line) => {
                let a = line.point_at(sa) - offset;
                chord_distance(obstacle, a, line.point_at(sb) - offset - u * (tb - ta))
            }
            Segment::Arc(arc) => {
                let bend = speed * speed / arc.circle.radius;
                let at = |tau: f64| arc.point_at((sa + speed * tau).min(sb)) - offset - u * tau;
                arc_minimum(obstacle, at, tb - ta, bend, best.min(limit))
            }
        };
        best = best.min(d);
    });
    best
}

/// Exact distance from `obstacle` to the segment from `a` to `b` (a point if they
/// coincide).
fn chord_distance(obstacle: &Obstacle, a: DVec2, b: DVec2) -> f64 {
    match Line::between(a, b) {
        Some(l) => obstacle.distance_to_segment(&Segment::Line(l)),
        None => obstacle.distance_to_point(a),
    }
}

/// The branch and bound of the module doc over `τ ∈ [0, span]` for the curve `at`
/// whose second derivative has length at most `bend`.
fn arc_minimum(obstacle: &Obstacle, at: impl Fn(f64) -> DVec2, span: f64, bend: f64, limit: f64) -> f64 {
    let chord = |a, b| chord_distance(obstacle, a, b);
    let (p0, p1) = (at(0.0), at(span));
    let mut upper = obstacle.distance_to_point(p0).min(obstacle.distance_to_point(p1));
    if upper <= 0.0 {
        // Contact: the minimum is zero, exactly.
        return 0.0;
    }
    let mut lower = f64::INFINITY;
    // (from, to, point at from, point at to), depth first; no allocation.
    let mut stack = [(0.0, 0.0, DVec2::ZERO, DVec2::ZERO); MAX_DEPTH + 1];
    stack[0] = (0.0, span, p0, p1);
    let mut n = 1;
    while n > 0 {
        n -= 1;
        let (a, b, pa, pb) = stack[n];
        let h = b - a;
        let bound = chord(pa, pb) - bend * h * h / 8.0;
        if bound >= upper.min(limit) - MOVING_TOLERANCE || n + 2 > MAX_DEPTH {
            lower = lower.min(bound);
            continue;
        }
        let m = 0.5 * (a + b);
        let pm = at(m);
        upper = upper.min(obstacle.distance_to_point(pm));
        if upper <= 0.0 {
            return 0.0;
        }
        stack[n] = (m, b, pm, pb);
        stack[n + 1] = (a, m, pa, pm);
        n += 2;
    }
    upper.min(lower).max(0.0)
}
