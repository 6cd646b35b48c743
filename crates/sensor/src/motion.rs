//! How an obstacle moves: not at all, at a constant velocity, or at a constant speed
//! reflecting off the sides of a region (design §2.3, §10).
//!
//! A motion is an offset added to the obstacle's footprint as it was built (its
//! position at time 0): piecewise linear in time, so that every query on a moving
//! obstacle is a query on a fixed one in its own frame, and stays exact.

use geometry::DVec2;

use crate::error::{SensorError, finite};

/// An obstacle's motion: its offset from where it was built, as a function of time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Motion {
    /// It stays where it was built.
    #[default]
    Static,
    /// It translates at `velocity` m/s for ever.
    Linear {
        /// Metres per second.
        velocity: DVec2,
    },
    /// It translates at `velocity` m/s and each component of its velocity flips when
    /// its bounding box meets a side of a region: the offset stays in `[lo, hi]`
    /// componentwise (`lo <= 0 <= hi`). The offset per axis is a triangle wave, in
    /// closed form.
    Bounce {
        /// The velocity at time 0, metres per second.
        velocity: DVec2,
        /// The smallest offset per axis, metres.
        lo: DVec2,
        /// The largest offset per axis, metres.
        hi: DVec2,
    },
}

/// One axis of a bounce: the unfolded coordinate `v t` folded into `[lo, hi]`.
/// Returns the offset and the velocity at `t`.
fn fold(v: f64, lo: f64, hi: f64, t: f64) -> (f64, f64) {
    let w = hi - lo;
    if v == 0.0 || w <= 0.0 {
        return (0.0, 0.0);
    }
    let y = (v * t - lo).rem_euclid(2.0 * w);
    if y <= w { (lo + y, v) } else { (lo + 2.0 * w - y, -v) }
}

/// The first time after `t` at which the axis of [`fold`] reflects.
fn next_reflection(v: f64, lo: f64, hi: f64, t: f64) -> f64 {
    let w = hi - lo;
    if v == 0.0 || w <= 0.0 {
        return f64::INFINITY;
    }
    // Reflections are where the unfolded coordinate v t crosses lo + k w.
    let k = ((v * t - lo) / w).floor();
    let mut best = f64::INFINITY;
    for dk in -1..=2 {
        let tk = (lo + (k + f64::from(dk)) * w) / v;
        if tk > t && tk < best {
            best = tk;
        }
    }
    best
}

impl Motion {
    /// A linear motion.
    ///
    /// # Errors
    /// [`SensorError::NotFinite`] for a non-finite component.
    pub fn linear(velocity: DVec2) -> Result<Motion, SensorError> {
        finite("obstacle velocity x", velocity.x)?;
        finite("obstacle velocity y", velocity.y)?;
        Ok(if velocity == DVec2::ZERO { Motion::Static } else { Motion::Linear { velocity } })
    }

    /// A bounce of an obstacle whose bounding box is `aabb` inside `region` (both
    /// `(min, max)` corners). A box that starts beyond a side of the region turns back
    /// where it starts on that side.
    ///
    /// # Errors
    /// [`SensorError`] for a non-finite velocity or region, or a region with a
    /// negative extent.
    pub fn bounce(velocity: DVec2, aabb: (DVec2, DVec2), region: (DVec2, DVec2)) -> Result<Motion, SensorError> {
        finite("obstacle velocity x", velocity.x)?;
        finite("obstacle velocity y", velocity.y)?;
        for v in [region.0.x, region.0.y, region.1.x, region.1.y] {
            finite("bounce region corner", v)?;
        }
        if region.1.x < region.0.x || region.1.y < region.0.y {
            return Err(SensorError::InvalidRegion);
        }
        let lo = (region.0 - aabb.0).min(DVec2::ZERO);
        let hi = (region.1 - aabb.1).max(DVec2::ZERO);
        Ok(if velocity == DVec2::ZERO { Motion::Static } else { Motion::Bounce { velocity, lo, hi } })
    }

    /// Whether it never moves.
    pub fn is_static(&self) -> bool {
        matches!(self, Motion::Static)
    }

    /// Its speed, m/s (constant: a bounce flips components, not the speed's size,
    /// except on an axis with no room, which stays still).
    pub fn speed(&self) -> f64 {
        match *self {
            Motion::Static => 0.0,
            Motion::Linear { velocity } => velocity.length(),
            Motion::Bounce { velocity, lo, hi } => {
                let room = (hi - lo).cmpgt(DVec2::ZERO);
                DVec2::new(if room.x { velocity.x } else { 0.0 }, if room.y { velocity.y } else { 0.0 }).length()
            }
        }
    }

    /// The largest speed of each velocity component, m/s: no offset component changes
    /// faster.
    pub fn max_component_speed(&self) -> DVec2 {
        match *self {
            Motion::Static => DVec2::ZERO,
            Motion::Linear { velocity } | Motion::Bounce { velocity, .. } => velocity.abs(),
        }
    }

    /// The offset from the built position at time `t`, metres.
    pub fn offset(&self, t: f64) -> DVec2 {
        match *self {
            Motion::Static => DVec2::ZERO,
            Motion::Linear { velocity } => velocity * t,
            Motion::Bounce { velocity, lo, hi } => {
                DVec2::new(fold(velocity.x, lo.x, hi.x, t).0, fold(velocity.y, lo.y, hi.y, t).0)
            }
        }
    }

    /// The velocity at time `t`, m/s (at a reflection, the one after it).
    pub fn velocity(&self, t: f64) -> DVec2 {
        match *self {
            Motion::Static => DVec2::ZERO,
            Motion::Linear { velocity } => velocity,
            Motion::Bounce { velocity, lo, hi } => {
                // The velocity on [t, next reflection): the fold's halfway there, so
                // that at a reflection it is the one after it.
                let axis = |v: f64, lo: f64, hi: f64| {
                    let next = next_reflection(v, lo, hi, t);
                    fold(v, lo, hi, if next.is_finite() { 0.5 * (t + next) } else { t }).1
                };
                DVec2::new(axis(velocity.x, lo.x, hi.x), axis(velocity.y, lo.y, hi.y))
            }
        }
    }

    /// The first time after `t` at which the velocity changes (infinite if never).
    pub fn next_change(&self, t: f64) -> f64 {
        match *self {
            Motion::Static | Motion::Linear { .. } => f64::INFINITY,
            Motion::Bounce { velocity, lo, hi } => {
                next_reflection(velocity.x, lo.x, hi.x, t).min(next_reflection(velocity.y, lo.y, hi.y, t))
            }
        }
    }

    /// The pieces of `[t0, t1]` on which the velocity is constant, in order, each as
    /// `(from, to, velocity)`; calls `each` on them (no allocation).
    pub fn pieces(&self, t0: f64, t1: f64, mut each: impl FnMut(f64, f64, DVec2)) {
        let mut a = t0;
        // A bounce in a box narrower than a tick could reflect many times; the guard
        // keeps the loop finite whatever the numbers.
        for _ in 0..1_000_000 {
            if a >= t1 {
                return;
            }
            let b = self.next_change(a).min(t1);
            each(a, b, self.velocity((a + b) / 2.0));
            a = b;
        }
        each(a, t1, self.velocity((a + t1) / 2.0));
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases
mod tests {
    use super::*;

    #[test]
    fn linear_offset_is_velocity_times_time() {
        let m = Motion::linear(DVec2::new(1.0, -2.0)).unwrap();
        assert_eq!(m.offset(3.0), DVec2::new(3.0, -6.0));
        assert_eq!(m.next_change(1.0), f64::INFINITY);
        assert!(Motion::linear(DVec2::new(f64::NAN, 0.0)).is_err());
        assert!(Motion::linear(DVec2::ZERO).unwrap().is_static());
    }

    #[test]
    fn bounce_reflects_inside_the_region() {
        // A 2 m box from x = 0..2 in a region 0..10: the offset runs 0..8 and back.
        let m =
            Motion::bounce(DVec2::new(2.0, 0.0), (DVec2::ZERO, DVec2::splat(2.0)), (DVec2::ZERO, DVec2::splat(10.0)))
                .unwrap();
        assert!((m.offset(1.0).x - 2.0).abs() < 1e-12);
        assert!((m.offset(4.0).x - 8.0).abs() < 1e-12);
        assert!((m.offset(5.0).x - 6.0).abs() < 1e-12);
        assert!((m.offset(8.0).x - 0.0).abs() < 1e-12);
        assert!((m.offset(9.0).x - 2.0).abs() < 1e-12);
        assert_eq!(m.velocity(5.0).x, -2.0);
        assert_eq!(m.velocity(4.0).x, -2.0, "at the reflection: the velocity after it");
        assert!((m.next_change(1.0) - 4.0).abs() < 1e-12);
        assert!((m.next_change(4.0) - 8.0).abs() < 1e-12);
        let mut pieces = Vec::new();
        m.pieces(3.0, 9.0, |a, b, v| pieces.push((a, b, v.x)));
        assert_eq!(pieces.len(), 3);
        assert_eq!((pieces[0].2, pieces[1].2, pieces[2].2), (2.0, -2.0, 2.0));
        // Offsets are continuous and stay in range over many periods.
        for i in 0..10_000 {
            let t = f64::from(i) * 0.0137;
            let x = m.offset(t).x;
            assert!((-1e-12..=8.0 + 1e-12).contains(&x), "t = {t}: {x}");
        }
    }

    #[test]
    fn a_box_with_no_room_stays() {
        let m = Motion::bounce(
            DVec2::new(1.0, 1.0),
            (DVec2::ZERO, DVec2::new(10.0, 1.0)),
            (DVec2::ZERO, DVec2::new(10.0, 5.0)),
        )
        .unwrap();
        assert_eq!(m.offset(3.0).x, 0.0);
        assert!((m.offset(3.0).y - 3.0).abs() < 1e-12);
        assert_eq!(m.speed(), 1.0);
    }
}
