//! Directed tangent segments between directed circles.
//!
//! One routine serves every case: circles of any two radii, travelled in the same
//! direction (outer tangent) or in opposite directions (inner tangent). Dubins CSC
//! words are its equal-radius special case.
//!
//! The idea: write `s` for a circle's turn sign. A vehicle leaving circle `a` at point
//! `p_a` along unit `u` has `c_a = p_a + s_a r_a perp(u)`; arriving on `b` the same way.
//! So `c_b - c_a = l u + k perp(u)` with `k = s_b r_b - s_a r_a`: the centre offset has
//! coordinates `(l, k)` in the frame `(u, perp u)`. That gives `l = sqrt(|D|² - k²)` and
//! `u = (l D - k perp D) / |D|²` with no trigonometry.

use glam::DVec2;

use crate::pose::DirectedCircle;

/// How far below zero `|D|² - k²` may fall and still count as exact tangency (a
/// tangent of length zero), relative to `|D|` times the size of the coordinates.
///
/// Centres computed from poses carry round-off of ~1e-16 of the coordinates, so `D`
/// is off by that much and `|D|²` by about `2 |D|` times it. 1e-12 leaves a margin;
/// the gap it forgives is ~1e-12 of the coordinates, far below the 1e-9 the paths
/// promise.
const TANGENCY_EPS: f64 = 1e-12;

/// A directed tangent segment from one directed circle to another.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangent {
    /// Where the segment leaves the first circle, metres.
    pub start: DVec2,
    /// Where it arrives on the second circle, metres.
    pub end: DVec2,
    /// Unit direction of travel along the segment.
    pub direction: DVec2,
    /// Length of the segment, metres (may be zero at exact tangency).
    pub length: f64,
}

/// The cheap first half of the construction: the tangent's squared length, before
/// any division or square root, so that callers can prune candidates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TangentSetup {
    d: DVec2,
    d2: f64,
    k: f64,
    /// The squared tangent length, clamped at zero for exact tangency; negative when
    /// no tangent exists.
    pub(crate) length_sq: f64,
    /// Whether `length_sq` was raised to zero from a round-off negative.
    clamped: bool,
}

impl TangentSetup {
    #[inline]
    pub(crate) fn new(from: &DirectedCircle, to: &DirectedCircle) -> TangentSetup {
        let d = to.center - from.center;
        let d2 = d.length_squared();
        let k = to.turn.sign() * to.radius - from.turn.sign() * from.radius;
        let k2 = k * k;
        let mut length_sq = d2 - k2;
        let mut clamped = false;
        if length_sq < 0.0 {
            let scale = from.center.abs().max_element() + to.center.abs().max_element() + from.radius + to.radius;
            if length_sq >= -TANGENCY_EPS * d2.sqrt() * scale && d2 > 0.0 {
                length_sq = 0.0;
                clamped = true;
            }
        }
        TangentSetup { d, d2, k, length_sq, clamped }
    }

    /// Whether the circles coincide in centre and signed radius, where every point
    /// is a tangent of length zero and no direction is singled out.
    #[inline]
    pub(crate) fn is_degenerate(&self, from: &DirectedCircle, to: &DirectedCircle) -> bool {
        let scale = from.center.abs().max_element() + from.radius + to.radius;
        let tol = TANGENCY_EPS * scale;
        // `d2` finite: an overflowed offset is not a coincidence.
        self.d2 <= tol * tol && self.d2.is_finite() && self.k.abs() <= tol
    }

    /// The second half without the end points: the tangent's unit direction and
    /// length, or `None` when it does not exist.
    #[inline]
    pub(crate) fn direction_and_length(&self) -> Option<(DVec2, f64)> {
        if self.length_sq < 0.0 || self.d2 == 0.0 {
            return None;
        }
        let length = self.length_sq.sqrt();
        // Unit by construction (|(l, k)| = |D|) except where a tangency was clamped.
        let mut direction = (length * self.d - self.k * self.d.perp()) * self.d2.recip();
        if self.clamped {
            direction = direction.normalize();
        }
        Some((direction, length))
    }

    /// The second half: the tangent itself, or `None` when it does not exist.
    #[inline]
    pub(crate) fn finish(&self, from: &DirectedCircle, to: &DirectedCircle) -> Option<Tangent> {
        let (direction, length) = self.direction_and_length()?;
        Some(Tangent {
            start: from.point_with_direction(direction),
            end: to.point_with_direction(direction),
            direction,
            length,
        })
    }
}

impl DirectedCircle {
    /// The directed tangent segment leaving `self` and arriving on `to`, both
    /// travelled in their own directions: the outer tangent when the turns agree, the
    /// inner one when they differ.
    ///
    /// `None` when no such tangent exists (one circle inside the other for outer
    /// tangents, overlapping circles for inner ones) or when the circles coincide with
    /// the same direction, where no tangent is singled out.
    ///
    /// ```
    /// use geometry::{DirectedCircle, Turn};
    /// use glam::DVec2;
    /// let a = DirectedCircle::new(DVec2::ZERO, 1.0, Turn::Left).unwrap();
    /// let b = DirectedCircle::new(DVec2::new(4.0, 0.0), 1.0, Turn::Left).unwrap();
    /// let t = a.tangent_to(&b).unwrap();
    /// // Counter-clockwise circles side by side: leave from the bottom, heading +x.
    /// assert!((t.length - 4.0).abs() < 1e-12);
    /// assert!(t.start.distance(DVec2::new(0.0, -1.0)) < 1e-12);
    /// ```
    pub fn tangent_to(&self, to: &DirectedCircle) -> Option<Tangent> {
        let setup = TangentSetup::new(self, to);
        if setup.is_degenerate(self, to) {
            return None;
        }
        setup.finish(self, to)
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: zero lengths, snapped angles
mod tests {
    use super::*;
    use crate::Turn;

    fn circle(x: f64, y: f64, r: f64, turn: Turn) -> DirectedCircle {
        DirectedCircle::new(DVec2::new(x, y), r, turn).unwrap()
    }

    /// A tangent touches both circles, is tangent to each, and its direction is the
    /// direction of travel on each at the touching point.
    fn assert_valid(a: &DirectedCircle, b: &DirectedCircle, t: &Tangent) {
        let tol = 1e-12 * (1.0 + a.center.length() + b.center.length() + a.radius + b.radius);
        assert!((t.start.distance(a.center) - a.radius).abs() < tol);
        assert!((t.end.distance(b.center) - b.radius).abs() < tol);
        assert!(a.direction_at(t.start).distance(t.direction) < 1e-9);
        assert!(b.direction_at(t.end).distance(t.direction) < 1e-9);
        assert!(((t.end - t.start).length() - t.length).abs() < tol);
        assert!((t.end - t.start).dot(t.direction) >= -tol);
    }

    #[test]
    fn outer_and_inner_tangents_of_unequal_circles() {
        let a = circle(0.0, 0.0, 1.0, Turn::Left);
        for (turn, expected) in [(Turn::Left, (25.0f64 - 4.0).sqrt()), (Turn::Right, (25.0f64 - 16.0).sqrt())] {
            let b = circle(5.0, 0.0, 3.0, turn);
            let t = a.tangent_to(&b).expect("tangent exists");
            assert!((t.length - expected).abs() < 1e-12, "{turn:?}: {}", t.length);
            assert_valid(&a, &b, &t);
        }
    }

    #[test]
    fn no_tangent_when_nested_or_overlapping() {
        let a = circle(0.0, 0.0, 5.0, Turn::Left);
        assert!(a.tangent_to(&circle(1.0, 0.0, 1.0, Turn::Left)).is_none());
        assert!(a.tangent_to(&circle(7.0, 0.0, 3.0, Turn::Right)).is_none());
        assert!(a.tangent_to(&a).is_none());
    }

    // Exact tangency: touching circles travelled in opposite directions meet in one
    // point; the tangent exists with length zero instead of being lost to round-off.
    #[test]
    fn touching_circles_give_zero_length_tangent() {
        let a = circle(0.0, 0.0, 1.0, Turn::Left);
        // Centre distance 2 = 1 + 1: the circles touch at (0.6, 0.8).
        let b = circle(1.2, 1.6, 1.0, Turn::Right);
        let t = a.tangent_to(&b).expect("touching circles have a tangent");
        assert!(t.length.abs() < 1e-7);
        assert!(t.start.distance(DVec2::new(0.6, 0.8)) < 1e-7);
        assert_valid(&a, &b, &t);
    }

    #[test]
    fn tangent_invariants_on_a_grid() {
        let mut checked = 0;
        for i in 0..20 {
            for j in 0..20 {
                let (x, y) = (i as f64 * 0.7 - 7.0, j as f64 * 0.55 - 5.0);
                for ta in [Turn::Left, Turn::Right] {
                    for tb in [Turn::Left, Turn::Right] {
                        let a = circle(0.1, -0.2, 1.5, ta);
                        let b = circle(x, y, 0.25 + (i + j) as f64 * 0.1, tb);
                        if let Some(t) = a.tangent_to(&b) {
                            assert_valid(&a, &b, &t);
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 1000);
    }
}
