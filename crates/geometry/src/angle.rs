//! Turn directions and swept angles between unit vectors.
//!
//! Angles between directions are computed from the vectors themselves (one `atan2` of
//! their cross and dot products), never by subtracting headings: a heading like 1e8 rad
//! carries only about 1e-8 rad of absolute precision, a unit vector carries 1e-16.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::DVec2;

/// A swept angle within this many radians of a full turn is taken as zero.
///
/// Round-off in a direction computed from coordinates of size ~1e3 times the radius is
/// about 1e-13 rad, so a true zero sweep can come out as `2π - 1e-13`; snapping removes
/// that needless full circle. The price is an endpoint error of at most
/// `ANGLE_SNAP * radius`, well inside the 1e-9 relative tolerance the paths promise.
pub const ANGLE_SNAP: f64 = 1e-10;

/// Which way a vehicle turns: left is counter-clockwise, right is clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Turn {
    /// Counter-clockwise.
    Left,
    /// Clockwise.
    Right,
}

impl Turn {
    /// `+1.0` for left (counter-clockwise), `-1.0` for right.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Turn::Left => 1.0,
            Turn::Right => -1.0,
        }
    }

    /// The other direction.
    #[inline]
    pub fn opposite(self) -> Turn {
        match self {
            Turn::Left => Turn::Right,
            Turn::Right => Turn::Left,
        }
    }

    /// `'L'` or `'R'`.
    pub fn letter(self) -> char {
        match self {
            Turn::Left => 'L',
            Turn::Right => 'R',
        }
    }
}

/// The angle in `[0, 2π)` swept when turning from unit direction `from` to unit
/// direction `to` in direction `turn`, with sweeps within [`ANGLE_SNAP`] of a full
/// turn returned as zero.
#[inline]
pub fn sweep_angle(from: DVec2, to: DVec2, turn: Turn) -> f64 {
    let s = turn.sign();
    let mut a = (s * from.perp_dot(to)).atan2(from.dot(to));
    if a < 0.0 {
        a += TAU;
    }
    if a > TAU - ANGLE_SNAP { 0.0 } else { a }
}

/// The angle in `[0, 2π)` swept turning `turn` from the direction of angle
/// `from_angle` to the direction of angle `to_angle` (radians), snapped like
/// [`sweep_angle`]: for callers that have the angles already and want no `atan2`.
#[inline]
pub fn sweep_between_angles(from_angle: f64, to_angle: f64, turn: Turn) -> f64 {
    let a = (turn.sign() * (to_angle - from_angle)).rem_euclid(TAU);
    if a > TAU - ANGLE_SNAP { 0.0 } else { a }
}

/// The angle of unit vector `v`, in `[0, 2π)`.
#[inline]
pub fn angle_of(v: DVec2) -> f64 {
    let a = v.y.atan2(v.x);
    if a < 0.0 { a + TAU } else { a }
}

/// Largest error, radians, of [`fast_atan2`]. The polynomial (Abramowitz & Stegun
/// 4.4.49) promises 1e-5 on `[0, 1]`; the unit test measures it on a dense grid and
/// checks this bound, which leaves a margin of two.
pub(crate) const FAST_ATAN_ERR: f64 = 2e-5;

/// `atan2(y, x)` to within [`FAST_ATAN_ERR`], without a library call and with selects
/// instead of unpredictable branches.
#[inline]
pub(crate) fn fast_atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    // 0/0 only at the origin, where any angle will do; max(.., MIN_POSITIVE) keeps it
    // finite without a branch.
    let t = lo / hi.max(f64::MIN_POSITIVE);
    let t2 = t * t;
    let a = t * (0.999_866_0 + t2 * (-0.330_299_5 + t2 * (0.180_141_0 + t2 * (-0.085_133_0 + t2 * 0.020_835_1))));
    // Arithmetic instead of `if`s, which random directions would mispredict: above
    // the diagonal reflect in π/4, left of the y axis reflect in π/2, below the x
    // axis negate.
    let steep = f64::from(u8::from(ay > ax));
    let a = steep * FRAC_PI_2 + (1.0 - 2.0 * steep) * a;
    let a = FRAC_PI_2 - (FRAC_PI_2 - a).copysign(x);
    a.copysign(y)
}

/// The angle of unit vector `v` in `[0, 2π]`, to within [`FAST_ATAN_ERR`].
#[inline]
pub(crate) fn fast_angle(v: DVec2) -> f64 {
    // atan2(-y, -x) is atan2(y, x) shifted by a half turn.
    PI + fast_atan2(-v.y, -v.x)
}

/// A lower bound on [`sweep_angle`] within `4 * FAST_ATAN_ERR` of it, from the
/// [`fast_angle`]s of the two directions: the pruning bound of
/// [`crate::DubinsPath::shortest`].
///
/// It agrees with the snapping of [`sweep_angle`]: wherever that one may return zero,
/// this one returns zero too, so pruning with it never discards the true minimum.
#[inline]
pub(crate) fn sweep_lower_bound(from_angle: f64, to_angle: f64, turn: Turn) -> f64 {
    let a = turn.sign() * (to_angle - from_angle);
    let a = a + TAU * f64::from(u8::from(a < 0.0));
    // Each angle is off by up to FAST_ATAN_ERR, so a true sweep just above zero can
    // wrap to just below 2π; both ends of the range bound to zero.
    let below_full = f64::from(u8::from(a <= TAU - 2.0 * FAST_ATAN_ERR - 2.0 * ANGLE_SNAP));
    below_full * (a - 2.0 * FAST_ATAN_ERR).max(0.0)
}

/// The unit direction of heading `heading` (radians, counter-clockwise from +x).
#[inline]
pub fn direction(heading: f64) -> DVec2 {
    let (sin, cos) = heading.sin_cos();
    DVec2::new(cos, sin)
}

/// `angle` wrapped into `(-π, π]`.
pub fn wrap_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI { a - TAU } else { a }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: zero lengths, snapped angles
mod tests {
    use super::*;

    #[test]
    fn sweep_quarter_turns() {
        let x = DVec2::X;
        let y = DVec2::Y;
        assert!((sweep_angle(x, y, Turn::Left) - FRAC_PI_2).abs() < 1e-15);
        assert!((sweep_angle(x, y, Turn::Right) - 3.0 * FRAC_PI_2).abs() < 1e-15);
        assert_eq!(sweep_angle(x, x, Turn::Left), 0.0);
        assert!((sweep_angle(x, -x, Turn::Right) - PI).abs() < 1e-15);
    }

    // Regression: a direction a hair clockwise of the start, turned to on the left,
    // must not cost a full circle.
    #[test]
    fn sweep_snaps_near_full_turn_to_zero() {
        let a = direction(0.3);
        let b = direction(0.3 - 1e-13);
        assert_eq!(sweep_angle(a, b, Turn::Left), 0.0);
        assert_eq!(sweep_lower_bound(fast_angle(a), fast_angle(b), Turn::Left), 0.0);
        // Across the 0 / 2π seam of the angles.
        let (a, b) = (direction(-1e-7), direction(1e-7));
        assert!(sweep_lower_bound(fast_angle(a), fast_angle(b), Turn::Left) <= sweep_angle(a, b, Turn::Left));
        assert_eq!(sweep_lower_bound(fast_angle(b), fast_angle(a), Turn::Right), 0.0);
    }

    #[test]
    fn lower_bound_is_below_sweep() {
        for i in 0..2000 {
            let a = direction(i as f64 * 0.37);
            let b = direction(i as f64 * 1.91 + 0.2);
            for turn in [Turn::Left, Turn::Right] {
                let exact = sweep_angle(a, b, turn);
                let lb = sweep_lower_bound(fast_angle(a), fast_angle(b), turn);
                assert!(lb <= exact, "lb {lb} > exact {exact}");
                if exact > 0.0 && exact < TAU - 1e-4 {
                    assert!(exact - lb <= 4.0 * FAST_ATAN_ERR, "lb {lb} far below {exact}");
                }
            }
        }
    }

    #[test]
    fn fast_atan2_error_is_within_its_bound() {
        let mut worst = 0.0f64;
        let n = 2_000_000;
        for i in 0..=n {
            let angle = -PI + TAU * i as f64 / n as f64;
            for scale in [1e-300, 1.0, 1e300] {
                let (y, x) = (angle.sin() * scale, angle.cos() * scale);
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        for (y, x) in [(0.0, 0.0), (0.0, -1.0), (1.0, 0.0), (-1.0, 0.0), (1.0, 1.0), (-1.0, -1.0)] {
            worst = worst.max((fast_atan2(y, x) - f64::atan2(y, x)).abs());
        }
        assert!(worst <= FAST_ATAN_ERR / 1.5, "worst error {worst}");
    }

    #[test]
    fn sweep_from_angles_matches_sweep_of_directions() {
        for i in 0..500 {
            let (a, b) = (i as f64 * 0.731, i as f64 * 2.13 - 5.0);
            for turn in [Turn::Left, Turn::Right] {
                let exact = sweep_angle(direction(a), direction(b), turn);
                let from_angles = sweep_between_angles(angle_of(direction(a)), angle_of(direction(b)), turn);
                let d = (exact - from_angles).abs();
                assert!(d < 1e-12 || (TAU - d) < 1e-9, "{a} {b} {turn:?}: {exact} vs {from_angles}");
            }
        }
        assert_eq!(sweep_between_angles(1.0, 1.0 - 1e-14, Turn::Left), 0.0);
    }

    #[test]
    fn wrap_pi_range() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-15);
        assert!(wrap_pi(1e8).abs() <= PI);
    }
}
