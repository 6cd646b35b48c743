//! A uniform grid over the avoidance circles, so that a line segment is checked only
//! against the circles of the cells it crosses, nearest first.

use geometry::{Circle, DVec2};

/// Circles binned into square cells at least as wide as the widest circle.
#[derive(Debug, Default)]
pub(crate) struct CircleGrid {
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// CSR layout: the circles of cell `i` are `items[starts[i]..starts[i + 1]]`.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// Scratch: the next free slot of each cell while filling `items`.
    fill: Vec<u32>,
}

/// Keeps the grid's memory linear in the number of circles, however sparse they are.
const MAX_CELLS_PER_CIRCLE: usize = 4;

impl CircleGrid {
    /// Rebuilds the grid over `circles`, reusing its buffers.
    pub(crate) fn rebuild(&mut self, circles: &[Circle]) {
        self.starts.clear();
        self.items.clear();
        self.nx = 0;
        self.ny = 0;
        if circles.is_empty() {
            return;
        }
        let lo = circles.iter().map(|c| c.center - DVec2::splat(c.radius)).fold(DVec2::INFINITY, DVec2::min);
        let hi = circles.iter().map(|c| c.center + DVec2::splat(c.radius)).fold(DVec2::NEG_INFINITY, DVec2::max);
        let size = (hi - lo).max(DVec2::splat(1e-9));
        let widest = circles.iter().map(|c| 2.0 * c.radius).fold(0.0, f64::max);
        let budget = (MAX_CELLS_PER_CIRCLE * circles.len() + 16) as f64;
        let cell = widest.max((size.x * size.y / budget).sqrt()).max(1e-9);
        self.origin = lo;
        self.cell = cell;
        self.nx = ((size.x / cell).ceil() as usize).max(1);
        self.ny = ((size.y / cell).ceil() as usize).max(1);
        let cells = self.nx * self.ny;
        let mut counts = std::mem::take(&mut self.starts);
        counts.resize(cells + 1, 0);
        let frame = (self.origin, self.cell, self.nx, self.ny);
        let range = |c: &Circle| {
            let a = cell_of(frame, c.center - DVec2::splat(c.radius));
            let b = cell_of(frame, c.center + DVec2::splat(c.radius));
            (a, b)
        };
        for c in circles {
            let ((x0, y0), (x1, y1)) = range(c);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    counts[y * self.nx + x + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        self.items.resize(counts[cells] as usize, 0);
        let mut fill = std::mem::take(&mut self.fill);
        fill.clear();
        fill.extend_from_slice(&counts);
        for (k, c) in circles.iter().enumerate() {
            let ((x0, y0), (x1, y1)) = range(c);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let i = y * self.nx + x;
                    self.items[fill[i] as usize] = k as u32;
                    fill[i] += 1;
                }
            }
        }
        self.starts = counts;
        self.fill = fill;
    }

    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        cell_of((self.origin, self.cell, self.nx, self.ny), p)
    }

    /// Whether `blocked(k)` holds for some circle `k` in a cell the segment from
    /// `start` along unit `direction` for `length` metres crosses; cells are visited
    /// in order along the segment, stopping at the first blocked one.
    pub(crate) fn any_along(
        &self,
        start: DVec2,
        direction: DVec2,
        length: f64,
        mut blocked: impl FnMut(u32) -> bool,
    ) -> bool {
        if self.nx == 0 {
            return false;
        }
        // Clip the segment to the grid's box (slab test).
        let lo = self.origin;
        let hi = self.origin + DVec2::new(self.nx as f64, self.ny as f64) * self.cell;
        let inv = direction.recip();
        let t1 = (lo - start) * inv;
        let t2 = (hi - start) * inv;
        let enter = t1.min(t2).max_element().max(0.0);
        let exit = t1.max(t2).min_element().min(length);
        // Also false for NaN (a degenerate direction): nothing to check.
        if enter.partial_cmp(&exit).is_none_or(|o| o == std::cmp::Ordering::Greater) {
            return false;
        }
        let p = start + enter * direction;
        let (mut x, mut y) = self.cell_of(p);
        let step = |d: f64| if d > 0.0 { 1isize } else { -1 };
        let (sx, sy) = (step(direction.x), step(direction.y));
        let next_boundary = |i: usize, s: isize, o: f64| o + (i as f64 + if s > 0 { 1.0 } else { 0.0 }) * self.cell;
        let mut t_max_x =
            if direction.x == 0.0 { f64::INFINITY } else { enter + (next_boundary(x, sx, lo.x) - p.x) / direction.x };
        let mut t_max_y =
            if direction.y == 0.0 { f64::INFINITY } else { enter + (next_boundary(y, sy, lo.y) - p.y) / direction.y };
        // Infinite for an axis-parallel direction: that axis never steps.
        let dx = self.cell / direction.x.abs();
        let dy = self.cell / direction.y.abs();
        loop {
            let i = y * self.nx + x;
            let cell = &self.items[self.starts[i] as usize..self.starts[i + 1] as usize];
            if cell.iter().any(|&k| blocked(k)) {
                return true;
            }
            if t_max_x.min(t_max_y) > exit {
                return false;
            }
            if t_max_x < t_max_y {
                let nx = x as isize + sx;
                if nx < 0 || nx >= self.nx as isize {
                    return false;
                }
                x = nx as usize;
                t_max_x += dx;
            } else {
                let ny = y as isize + sy;
                if ny < 0 || ny >= self.ny as isize {
                    return false;
                }
                y = ny as usize;
                t_max_y += dy;
            }
        }
    }
}

/// The cell of `p` in the frame `(origin, cell size, nx, ny)`, clamped to the grid.
fn cell_of((origin, cell, nx, ny): (DVec2, f64, usize, usize), p: DVec2) -> (usize, usize) {
    // Clamped at zero first, so truncation is floor (and no libm call).
    let q = ((p - origin) / cell).max(DVec2::ZERO);
    ((q.x as usize).min(nx - 1), (q.y as usize).min(ny - 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid's answer against testing every circle, on random segments.
    #[test]
    fn grid_matches_brute_force() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for round in 0..50 {
            let circles: Vec<Circle> = (0..(5 + round * 4))
                .map(|_| Circle::new(DVec2::new(rnd() * 200.0 - 50.0, rnd() * 80.0 - 40.0), 0.5 + rnd() * 6.0))
                .collect();
            let mut grid = CircleGrid::default();
            grid.rebuild(&circles);
            for _ in 0..200 {
                let start = DVec2::new(rnd() * 260.0 - 80.0, rnd() * 120.0 - 60.0);
                let direction = geometry::direction(rnd() * std::f64::consts::TAU);
                let length = rnd() * 150.0;
                let line = geometry::Line { start, direction, length };
                let hit = |k: u32| line.distance_to_point(circles[k as usize].center) < circles[k as usize].radius;
                let brute = (0..circles.len() as u32).any(hit);
                assert_eq!(grid.any_along(start, direction, length, hit), brute, "round {round}: {line:?}");
            }
            // Axis-parallel lines.
            for direction in [DVec2::X, -DVec2::X, DVec2::Y, -DVec2::Y] {
                let start = DVec2::new(rnd() * 200.0 - 50.0, rnd() * 80.0 - 40.0);
                let line = geometry::Line { start, direction, length: 100.0 };
                let hit = |k: u32| line.distance_to_point(circles[k as usize].center) < circles[k as usize].radius;
                let brute = (0..circles.len() as u32).any(hit);
                assert_eq!(grid.any_along(start, direction, 100.0, hit), brute);
            }
        }
    }
}
