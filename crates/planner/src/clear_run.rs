//! How far a vehicle can fly a piece before it runs into something: what `grid`'s
//! escape asks of its occupancy grid and `bug`'s safety filter of its remembered hits;
//! and the evenly spaced curvatures that `bug` and `vo` choose among.

use geometry::{DVec2, Segment};

/// How far, metres (at most `length`), along `piece` the vehicle flies before the
/// first sample where `blocked` holds: the distance of the sample before it. Samples
/// every `step` metres, the last at `length`.
pub(crate) fn clear_run(piece: &Segment, length: f64, step: f64, blocked: impl Fn(DVec2) -> bool) -> f64 {
    let n = (length / step).ceil() as usize;
    let at = |i: usize| (i as f64 * step).min(length);
    (1..=n).find(|&i| blocked(piece.point_at(at(i)))).map_or(length, |i| at(i - 1))
}

/// `count` curvatures evenly over `[-k_max, k_max]` (1/m), in increasing order: the
/// `i`-th is `k_max (2i / (count - 1) - 1)`. Both ends are exact, and for an odd
/// `count` the middle one is exactly 0 (`2m / 2m` is exactly 1), where
/// `-k_max + 2 k_max i / (count - 1)` gives 1.4e-17 for `k_max = 1/9`: an arc of radius
/// 7e16 m instead of a line. (`bug` has always formed its curvatures this way, so its
/// candidates are as they were; `vo`'s other than the middle one move by an ulp.)
/// `count` must be at least 2.
pub(crate) fn curvature_grid(k_max: f64, count: u32) -> impl Iterator<Item = f64> {
    let last = f64::from(count.max(2) - 1);
    (0..count.max(2)).map(move |i| k_max * (2.0 * f64::from(i) / last - 1.0))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: the grid's zero and ends
mod tests {
    use super::*;

    // Regression: vo's straight candidate at r = 9 m was 1.4e-17 1/m, not 0, and the
    // flight flew it as an arc of radius 7e16 m (positions jumped metres in a tick).
    #[test]
    fn curvature_grid_has_an_exact_zero_and_exact_ends() {
        for r in [0.7, 1.0, 3.0, 4.5, 9.0, 13.7, 1e3] {
            let k_max = 1.0 / r;
            let grid: Vec<f64> = curvature_grid(k_max, 21).collect();
            assert_eq!(grid.len(), 21);
            assert_eq!(grid[10], 0.0, "r = {r}");
            assert_eq!((grid[0], grid[20]), (-k_max, k_max));
            for (i, k) in (0u32..).zip(&grid) {
                // Even spacing, to round-off.
                let exact = k_max * (f64::from(i) - 10.0) / 10.0;
                assert!((k - exact).abs() <= 2.0 * f64::EPSILON * k_max, "r = {r}, i = {i}");
            }
            assert!(grid.windows(2).all(|w| w[0] < w[1]));
        }
        // The old form of vo, for the record of why: not zero at r = 9 m.
        let k_max = 1.0f64 / 9.0;
        assert_ne!(-k_max + 2.0 * k_max * 10.0 / 20.0, 0.0);
        // Three curvatures: left, straight, right.
        assert_eq!(curvature_grid(1.0, 3).collect::<Vec<_>>(), [-1.0, 0.0, 1.0]);
    }
}
