//! The word of a long query by classification, without building all four CSC words.
//!
//! Shkel and Lumelsky ("Classification of the Dubins set", Robotics and Autonomous
//! Systems 34, 2001, with the corrections of Lim et al., "Circling back: Dubins set
//! classification revisited", 2023) show that when the goal is far enough from the
//! start (the "long" case, [`Class::of`]) the shortest path is CSC, and that the
//! quadrants of the two headings relative to the start-goal line, with at most two
//! sign tests, name the one or two words that can be shortest (design §4.5).
//!
//! The answer must be the one the all-six search gives, bit for bit, so wherever
//! round-off could put a query on the wrong side of a boundary this module decides
//! nothing or keeps more words:
//! - a heading within [`LONG_EPS`] (relative) of a quadrant boundary, or a query
//!   within it of the long case's limit, goes to the all-six search;
//! - a switching function within it of zero keeps the words of both branches;
//! - where the table compares two words' lengths ("the shorter of X and Y"), both
//!   are built and the search between them is the all-six search's own (the same
//!   lengths, the same tie rule), so the two agree even on ties.
//!
//! The sign tests that compare an arc with a half turn need no angle: the sweep of a
//! right turn from `u` to `v` is below π exactly when `v` lies clockwise of `u`, the
//! sign of `u × v`.

use glam::DVec2;

use super::{Candidate, Candidates, DubinsWord, Ends, FRAGILE};

/// Relative tolerance of the classification's tests (see the module doc). Directions
/// and the normalised distance carry round-off of about 1e-16 of the coordinate scale
/// over the distance, so this leaves seven orders of magnitude.
const LONG_EPS: f64 = 1e-9;

/// The words as bits, in the order of [`DubinsWord::ALL`].
const LSL: u8 = 1;
const RSR: u8 = 2;
const LSR: u8 = 4;
const RSL: u8 = 8;
const CSC: [(u8, DubinsWord); 4] =
    [(LSL, DubinsWord::LSL), (RSR, DubinsWord::RSR), (LSR, DubinsWord::LSR), (RSL, DubinsWord::RSL)];

/// The sign of a switching function, or `Unsure` within the tolerance of zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sign {
    Negative,
    Positive,
    Unsure,
}

impl Sign {
    fn of(x: f64, tol: f64) -> Sign {
        if x > tol {
            Sign::Positive
        } else if x < -tol {
            Sign::Negative
        } else {
            Sign::Unsure
        }
    }

    fn negated(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Positive => Sign::Negative,
            Sign::Unsure => Sign::Unsure,
        }
    }

    /// The words of the branch this sign takes; both branches' when unsure.
    fn pick(self, negative: u8, positive: u8) -> u8 {
        match self {
            Sign::Negative => negative,
            Sign::Positive => positive,
            Sign::Unsure => negative | positive,
        }
    }
}

/// A long query's class `A_ij`: the quadrants of `a` (the start heading less the
/// direction to the goal) and `b` (the goal heading less it).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Class {
    a_quadrant: u8,
    b_quadrant: u8,
    /// The sign of `a - b` (decided by `sin(a - b)`: used only when both lie in one
    /// quadrant).
    a_minus_b: Sign,
    /// The tolerance of the sign tests, radians.
    tol: f64,
}

/// The quadrant (1 to 4) of the angle with sine `s` and cosine `c`, neither zero.
fn quadrant(s: f64, c: f64) -> u8 {
    match (s > 0.0, c > 0.0) {
        (true, true) => 1,
        (true, false) => 2,
        (false, false) => 3,
        (false, true) => 4,
    }
}

impl Class {
    /// The class of a query in the long case, `None` outside it or within the
    /// tolerance of a boundary.
    fn of(ends: &Ends, goal: DVec2) -> Option<Class> {
        let delta = goal - ends.start.position;
        let dist = delta.length();
        if !(dist > 0.0 && dist.is_finite()) {
            return None;
        }
        let e = delta / dist;
        let (h0, h1) = (ends.start_direction, ends.goal_direction);
        let (ca, sa) = (e.dot(h0), e.perp_dot(h0));
        let (cb, sb) = (e.dot(h1), e.perp_dot(h1));
        let tol = LONG_EPS * (ends.scale / dist).max(1.0);
        if [ca, sa, cb, sb].iter().any(|v| v.abs() <= tol) {
            return None;
        }
        // The long case: d > |sa| + |sb| + sqrt(4 - (ca + cb)²), d the distance in
        // radii. Written as g² + (ca + cb)² - 4 > 0 with g the left side less the
        // sines, it is also the squared inner tangent length in radii² less a
        // lower bound; keeping it above the fragility threshold keeps every CSC
        // word, built or not, clear of the double-double fallback's band.
        let r = ends.radius;
        let g = dist / r - sa.abs() - sb.abs();
        let margin = g * g + (ca + cb) * (ca + cb) - 4.0;
        let fragile_band = 4.0 * FRAGILE * ends.scale * ends.scale;
        if !(g > 0.0 && margin > tol && r * r * margin > fragile_band) {
            return None;
        }
        Some(Class {
            a_quadrant: quadrant(sa, ca),
            b_quadrant: quadrant(sb, cb),
            a_minus_b: Sign::of(sa * cb - ca * sb, tol),
            tol,
        })
    }
}

/// Adds to `candidates` the words the classification leaves for a long query and
/// returns `true`; returns `false`, adding nothing, when the query is not in the
/// long case (the caller then builds all six).
pub(super) fn add_long_case_words(ends: &Ends, goal: DVec2, candidates: &mut Candidates) -> bool {
    let Some(class) = Class::of(ends, goal) else {
        return false;
    };
    let (h0, h1) = (ends.start_direction, ends.goal_direction);
    // The word a sign test needs (RSR or LSL) and the signs of its first and last
    // sweeps less π: a right turn from u to v sweeps more than π when u × v > 0, a
    // left turn when u × v < 0.
    let mut tested: Option<(u8, Candidate)> = None;
    let mut signs = |word: DubinsWord, bit: u8| -> Option<(Sign, Sign)> {
        let c = candidates.csc(ends, word);
        // Every CSC word exists in the long case; a missing one means the arithmetic
        // did not hold, and the all-six search decides.
        if !c.lower_bound.is_finite() {
            return None;
        }
        tested = Some((bit, c));
        let first = Sign::of(h0.perp_dot(c.enter), class.tol);
        let last = Sign::of(c.enter.perp_dot(h1), class.tol);
        Some(if bit == RSR { (first, last) } else { (first.negated(), last.negated()) })
    };
    let words = match (class.a_quadrant, class.b_quadrant) {
        (1, 1) => Some(RSL),
        (1, 2) => signs(DubinsWord::RSR, RSR).map(|(t, _)| t.pick(RSR | RSL, LSR | RSL)),
        (1, 3) => signs(DubinsWord::RSR, RSR).map(|(t, _)| t.pick(RSR, LSR)),
        (1, 4) => signs(DubinsWord::RSR, RSR).map(|(t, q)| t.pick(q.pick(RSR, RSL), LSR)),
        (2, 1) => signs(DubinsWord::LSL, LSL).map(|(_, q)| q.pick(LSL | RSL, LSR | RSL)),
        (2, 2) => Some(class.a_minus_b.pick(RSR | RSL, LSL | RSL)),
        (2, 3) => Some(RSR),
        (2, 4) => signs(DubinsWord::RSR, RSR).map(|(_, q)| q.pick(RSR, RSL)),
        (3, 1) => signs(DubinsWord::LSL, LSL).map(|(_, q)| q.pick(LSL, LSR)),
        (3, 2) => Some(LSL),
        (3, 3) => Some(class.a_minus_b.pick(RSR | LSR, LSL | LSR)),
        (3, 4) => signs(DubinsWord::RSR, RSR).map(|(_, q)| q.pick(RSR | LSR, LSR | RSL)),
        (4, 1) => signs(DubinsWord::LSL, LSL).map(|(t, q)| t.pick(q.pick(LSL, LSR), RSL)),
        (4, 2) => signs(DubinsWord::LSL, LSL).map(|(t, _)| t.pick(LSL, RSL)),
        (4, 3) => signs(DubinsWord::LSL, LSL).map(|(t, _)| t.pick(LSL | LSR, LSR | RSL)),
        _ => Some(LSR), // (4, 4); quadrants are 1 to 4
    };
    let Some(words) = words else {
        *candidates = Candidates::new();
        return false;
    };
    for (bit, word) in CSC {
        if words & bit == 0 {
            continue;
        }
        match tested {
            Some((tested_bit, c)) if tested_bit == bit => candidates.push(c),
            _ => candidates.add_csc(ends, word),
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrants_follow_the_classification_convention() {
        assert_eq!(quadrant(0.5, 0.5), 1);
        assert_eq!(quadrant(0.5, -0.5), 2);
        assert_eq!(quadrant(-0.5, -0.5), 3);
        assert_eq!(quadrant(-0.5, 0.5), 4);
    }

    #[test]
    fn an_unsure_sign_keeps_both_branches() {
        assert_eq!(Sign::of(1e-12, 1e-9).pick(LSL, RSR), LSL | RSR);
        assert_eq!(Sign::of(-1.0, 1e-9).pick(LSL, RSR), LSL);
        assert_eq!(Sign::of(1.0, 1e-9).negated().pick(LSL, RSR), LSL);
    }
}
