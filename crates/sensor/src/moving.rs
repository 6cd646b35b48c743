//! The distance between a moving obstacle and a vehicle flying a line or an arc over
//! the same time: the swept check of design §2.4 for moving obstacles.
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
//!
//! A caller that keeps a running minimum passes it as the `limit`: refinement stops
//! once the distance is known to be at least the limit, and the value returned is then
//! itself at least the limit, so it never lowers that minimum. The bound therefore
//! holds for the minimum over any number of successive queries (a flight's
//! `min_clearance`), not only for each query: it is at most `MOVING_TOLERANCE` below
//! the true minimum over the whole episode. (Stopping at `limit − MOVING_TOLERANCE`
//! instead let each query lower a running minimum by up to the tolerance again, and
//! episodes came out up to 1.85e-10 m below the truth.)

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
/// returned is then at least `limit` (and still never above the truth), so that the
/// smaller of it and a running minimum passed as `limit` keeps the bound.
pub fn swept_distance(obstacle: &Obstacle, motion: &Motion, segment: &Segment, t0: f64, speed: f64, limit: f64) -> f64 {
    swept_within(obstacle, motion, segment, (t0, speed), limit, MOVING_TOLERANCE)
}

/// [`swept_distance`] to `tolerance` metres.
fn swept_within(
    obstacle: &Obstacle,
    motion: &Motion,
    segment: &Segment,
    (t0, speed): (f64, f64),
    limit: f64,
    tolerance: f64,
) -> f64 {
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
                arc_minimum(obstacle, at, (tb - ta, bend), best.min(limit), tolerance)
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
/// whose second derivative has length at most `bend`: an interval is settled once its
/// bound is within `tolerance` of the best distance sampled, or at least `limit`.
fn arc_minimum(
    obstacle: &Obstacle,
    at: impl Fn(f64) -> DVec2,
    (span, bend): (f64, f64),
    limit: f64,
    tolerance: f64,
) -> f64 {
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
        if bound >= (upper - tolerance).min(limit) || n + 2 > MAX_DEPTH {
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

#[cfg(test)]
mod tests {
    use geometry::{Arc, Turn, direction};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Regression (issue 28): a flight's `min_clearance` is the running minimum of one
    /// query per tick, each passed the minimum so far as its limit. Stopping at
    /// `limit − MOVING_TOLERANCE` let each query lower it by the tolerance again:
    /// episodes came out up to 1.85e-10 m below the truth. Here 300 flights of 200
    /// arc ticks each past a moving circle or rectangle, chained as the flight chains
    /// them, against the same ticks measured one by one to 1e-13 m: the episode's
    /// minimum is never above the truth and at most `MOVING_TOLERANCE` below it.
    #[test]
    fn a_running_minimum_over_many_queries_keeps_the_tolerance() {
        const REFERENCE: f64 = 1e-13;
        let mut rng = ChaCha8Rng::seed_from_u64(28);
        let mut worst: f64 = 0.0;
        for flight in 0..300 {
            let speed = rng.random_range(1.0..20.0);
            let step = speed / 20.0;
            let radius = rng.random_range(3.0..30.0);
            let turn = if rng.random_bool(0.5) { Turn::Left } else { Turn::Right };
            let heading = rng.random_range(0.0..std::f64::consts::TAU);
            // The obstacle passes the arc's middle within a few metres. Every other
            // circle has its closest approach exactly at the end of tick 99: the
            // relative position is then normal to the relative velocity, on the
            // outside of the turn (a minimum). That is where a query's settling at
            // the running minimum less the tolerance lowered it twice.
            let whole = Arc::from_pose(DVec2::ZERO, direction(heading), radius, turn, 200.0 * step / radius);
            let meet = whole.point_at(100.0 * step);
            let size = rng.random_range(0.5..4.0);
            let velocity = rng.random_range(0.0..3.0 * speed) * direction(rng.random_range(0.0..6.3));
            let gap = rng.random_range(0.0..3.0);
            let relative = speed * whole.direction_at(100.0 * step) - velocity;
            let outside = -turn.sign() * whole.direction_at(100.0 * step).perp();
            let normal = relative.perp().normalize() * relative.perp().normalize().dot(outside).signum();
            let place = match flight % 4 {
                0 => meet + (size + gap) * normal,
                _ => meet + (size + gap) * direction(rng.random_range(0.0..6.3)),
            };
            let at_zero = place - velocity * (100.0 / 20.0);
            let obstacle = if flight % 2 == 0 {
                Obstacle::circle(at_zero, size).unwrap()
            } else {
                Obstacle::rectangle(at_zero, 2.0 * size, size, rng.random_range(0.0..3.0)).unwrap()
            };
            let motion = Motion::linear(velocity).unwrap();
            let (mut running, mut truth) = (f64::INFINITY, f64::INFINITY);
            for tick in 0..200 {
                let piece = Segment::Arc(whole).slice(f64::from(tick) * step, f64::from(tick + 1) * step);
                let t0 = f64::from(tick) / 20.0;
                let d = swept_distance(&obstacle, &motion, &piece, t0, speed, running);
                running = running.min(d);
                truth = truth.min(swept_within(&obstacle, &motion, &piece, (t0, speed), f64::INFINITY, REFERENCE));
            }
            // `truth` is within 1e-13 m below the true minimum and never above it.
            assert!(running <= truth + REFERENCE + 1e-14, "flight {flight}: {running} above the truth {truth}");
            let below = truth - running;
            assert!(below <= MOVING_TOLERANCE, "flight {flight}: {below:e} m below the truth");
            worst = worst.max(below);
        }
        println!("300 flights of 200 chained moving queries: at most {worst:e} m below the truth");
    }
}
