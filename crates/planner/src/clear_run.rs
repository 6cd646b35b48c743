//! How far a vehicle can fly a piece before it runs into something: what `grid`'s
//! escape asks of its occupancy grid and `bug`'s safety filter of its remembered hits
//! (bucketed by [`NearPoints`]); and the evenly spaced curvatures that `bug` and `vo`
//! choose among.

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

/// Points bucketed in square cells `cell` metres wide, for the question "is some point
/// closer than `cell` to `p`", answered from the 3 x 3 cells round `p` instead of
/// every point: a point closer than a cell to `p` lies in `p`'s cell or a neighbour.
/// The answer is the one a scan of every point gives, decided by the same test. Each
/// cell is a list threaded through the points; the buffers are kept, so rebuilding
/// allocates nothing once they have grown.
#[derive(Debug, Default)]
pub(crate) struct NearPoints {
    origin: DVec2,
    cell: f64,
    inverse_cell: f64,
    side: usize,
    /// Each cell's first point (an index into `points`), row by row; [`NONE`] for
    /// an empty cell.
    heads: Vec<u32>,
    points: Vec<DVec2>,
    /// The point after each point in its cell's list.
    next: Vec<u32>,
}

/// The end of a cell's list.
const NONE: u32 = u32::MAX;

impl NearPoints {
    /// Keeps the points of `from` within `reach` of `centre` (closed), in cells of
    /// `cell` metres (positive) over the square round the disc; returns how many.
    pub(crate) fn rebuild(&mut self, centre: DVec2, reach: f64, cell: f64, from: &[DVec2]) -> usize {
        self.origin = centre - DVec2::splat(reach);
        self.cell = cell;
        self.inverse_cell = cell.recip();
        // Capped: with a cell much finer than the reach, the last row and column
        // also hold the points beyond the cap (still exact: the clamp is monotone).
        self.side = ((2.0 * reach / cell).ceil() as usize).clamp(1, 256);
        self.heads.clear();
        self.heads.resize(self.side * self.side, NONE);
        self.points.clear();
        self.next.clear();
        for &p in from {
            if p.distance_squared(centre) <= reach * reach {
                let i = self.cell_of(p);
                self.next.push(self.heads[i]);
                self.heads[i] = self.points.len() as u32;
                self.points.push(p);
            }
        }
        self.points.len()
    }

    /// Whether no point was kept.
    pub(crate) fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The cell's column or row of coordinate `v` against `origin`, clamped to the
    /// grid (clamping is monotone, so a point and a query within a cell of each
    /// other still land within one cell of each other).
    fn index(&self, v: f64, origin: f64) -> usize {
        // Truncation is the floor wherever the floor is not negative, and every
        // negative floor clamps to 0 as a truncation of it does; `as` saturates (and
        // takes NaN to 0), so far-off queries clamp too. (`floor` is a library call
        // on the baseline x86-64 target.)
        (((v - origin) * self.inverse_cell) as i64).clamp(0, self.side as i64 - 1) as usize
    }

    fn cell_of(&self, p: DVec2) -> usize {
        self.index(p.y, self.origin.y) * self.side + self.index(p.x, self.origin.x)
    }

    /// Whether some kept point is strictly closer than `margin` to `p`. `margin` must
    /// be at most the cell of the last [`NearPoints::rebuild`].
    pub(crate) fn any_within(&self, p: DVec2, margin: f64) -> bool {
        debug_assert!(margin <= self.cell);
        // A cell each way, widened past the round-off of `p ± cell`, so that every
        // point within `margin` (at most a cell) is inside the box.
        let reach = DVec2::splat(self.cell * (1.0 + 1e-9) + p.abs().max_element() * 4.0 * f64::EPSILON);
        let (lo, hi) = (p - reach, p + reach);
        let (x0, x1) = (self.index(lo.x, self.origin.x), self.index(hi.x, self.origin.x));
        let (y0, y1) = (self.index(lo.y, self.origin.y), self.index(hi.y, self.origin.y));
        (y0..=y1).any(|row| {
            (x0..=x1).any(|col| {
                let mut i = self.heads[row * self.side + col];
                while i != NONE {
                    if self.points[i as usize].distance_squared(p) < margin * margin {
                        return true;
                    }
                    i = self.next[i as usize];
                }
                false
            })
        })
    }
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

    // The bucketed answer is the scan's, on random points and on points placed
    // exactly a margin away, on cell edges and on the reach's circle.
    #[test]
    fn near_points_answer_like_a_scan_of_every_point() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut near = NearPoints::default();
        for round in 0..300 {
            let centre = DVec2::new(rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0));
            let reach = rng.random_range(0.5..20.0);
            let cell = rng.random_range(0.05..3.0);
            let mut points: Vec<DVec2> = (0..rng.random_range(0..200))
                .map(|_| centre + DVec2::new(rng.random_range(-1.2..1.2), rng.random_range(-1.2..1.2)) * reach)
                .collect();
            // On the reach's circle and on the corner of the square.
            points.push(centre + DVec2::new(reach, 0.0));
            points.push(centre - DVec2::splat(reach));
            let kept: Vec<DVec2> =
                points.iter().copied().filter(|p| p.distance_squared(centre) <= reach * reach).collect();
            assert_eq!(near.rebuild(centre, reach, cell, &points), kept.len(), "round {round}");
            assert_eq!(near.is_empty(), kept.is_empty());
            for _ in 0..200 {
                let margin = cell * rng.random_range(0.5..=1.0);
                let q = if kept.is_empty() || rng.random_bool(0.5) {
                    centre + DVec2::new(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)) * reach
                } else {
                    // Exactly (to round-off) a margin from a kept point, either side.
                    let p = kept[rng.random_range(0..kept.len())];
                    let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                    p + DVec2::from_angle(angle) * margin * (1.0 + rng.random_range(-1e-12..1e-12))
                };
                let scan = kept.iter().any(|p| p.distance_squared(q) < margin * margin);
                assert_eq!(near.any_within(q, margin), scan, "round {round}, query {q}, margin {margin}");
            }
        }
    }
}
