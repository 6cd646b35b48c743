//! Occupancy grids (MovingAI maps, occupancy images): blocked cells merged into few
//! axis-aligned rectangles that cover exactly the blocked cells, each an obstacle.

use geometry::DVec2;
use sensor::Obstacle;

/// A grid of cells, row 0 at the top (as the files write it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Row-major, `true` where blocked.
    pub blocked: Vec<bool>,
}

/// Cells `[x0, x1) x [y0, y1)` of a grid (rows from the top).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellRect {
    /// First column.
    pub x0: usize,
    /// First row.
    pub y0: usize,
    /// One past the last column.
    pub x1: usize,
    /// One past the last row.
    pub y1: usize,
}

/// How a grid sits in the world: metres per cell and where its lower-left corner is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Metres per cell.
    pub cell: f64,
    /// The world position of the grid's lower-left corner, metres.
    pub origin: DVec2,
}

impl Placement {
    /// The world position of the centre of cell `(x, y)` (row `y` from the top) of a
    /// grid `height` rows high.
    pub fn center(&self, x: usize, y: usize, height: usize) -> DVec2 {
        self.origin + self.cell * DVec2::new(x as f64 + 0.5, (height - y) as f64 - 0.5)
    }
}

impl Grid {
    /// Whether cell `(x, y)` is blocked (outside the grid counts as blocked).
    pub fn is_blocked(&self, x: usize, y: usize) -> bool {
        x >= self.width || y >= self.height || self.blocked[y * self.width + x]
    }

    /// The number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked.iter().filter(|b| **b).count()
    }

    /// Rectangles that cover exactly the blocked cells, without overlap: from each
    /// blocked cell not yet covered (row-major), the longest run to the right, then as
    /// many rows down as the whole run stays blocked and uncovered.
    pub fn rectangles(&self) -> Vec<CellRect> {
        let mut covered = vec![false; self.blocked.len()];
        let free =
            |covered: &[bool], x: usize, y: usize| self.blocked[y * self.width + x] && !covered[y * self.width + x];
        let mut out = Vec::new();
        for y0 in 0..self.height {
            for x0 in 0..self.width {
                if !free(&covered, x0, y0) {
                    continue;
                }
                let mut x1 = x0 + 1;
                while x1 < self.width && free(&covered, x1, y0) {
                    x1 += 1;
                }
                let mut y1 = y0 + 1;
                while y1 < self.height && (x0..x1).all(|x| free(&covered, x, y1)) {
                    y1 += 1;
                }
                for y in y0..y1 {
                    covered[y * self.width + x0..y * self.width + x1].fill(true);
                }
                out.push(CellRect { x0, y0, x1, y1 });
            }
        }
        out
    }

    /// The merged rectangles as obstacles, placed in the world.
    ///
    /// # Errors
    /// [`sensor::SensorError`] for a placement that is not finite.
    pub fn obstacles(&self, at: Placement) -> Result<Vec<Obstacle>, sensor::SensorError> {
        self.rectangles()
            .iter()
            .map(|r| {
                let (w, h) = ((r.x1 - r.x0) as f64 * at.cell, (r.y1 - r.y0) as f64 * at.cell);
                let lower_left = at.origin + at.cell * DVec2::new(r.x0 as f64, (self.height - r.y1) as f64);
                Obstacle::rectangle(lower_left + DVec2::new(w, h) / 2.0, w, h, 0.0)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> Grid {
        let blocked = rows.iter().flat_map(|r| r.chars().map(|c| c == '@')).collect();
        Grid { width: rows[0].len(), height: rows.len(), blocked }
    }

    /// Every blocked cell in exactly one rectangle, no free cell in any.
    fn exact_cover(g: &Grid) {
        let mut count = vec![0; g.blocked.len()];
        for r in g.rectangles() {
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    count[y * g.width + x] += 1;
                }
            }
        }
        for (i, (c, b)) in count.iter().zip(&g.blocked).enumerate() {
            assert_eq!(*c, usize::from(*b), "cell {i}");
        }
    }

    #[test]
    fn rectangles_cover_the_blocked_cells_exactly() {
        let g = grid(&["@@..@", "@@..@", "....@", "@@@@@"]);
        exact_cover(&g);
        assert_eq!(g.rectangles().len(), 3, "{:?}", g.rectangles());
        // Pseudo-random grids.
        let mut s: u64 = 7;
        for _ in 0..200 {
            let (w, h) = (1 + (s % 13) as usize, 1 + (s / 13 % 11) as usize);
            let blocked = (0..w * h)
                .map(|_| {
                    s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    s >> 61 < 3
                })
                .collect();
            exact_cover(&Grid { width: w, height: h, blocked });
        }
    }

    #[test]
    fn placement_puts_row_zero_at_the_top() {
        let g = grid(&["@.", ".."]);
        let at = Placement { cell: 2.0, origin: DVec2::new(10.0, 20.0) };
        let o = g.obstacles(at).unwrap();
        assert_eq!(o.len(), 1);
        assert_eq!(o[0].aabb(), (DVec2::new(10.0, 22.0), DVec2::new(12.0, 24.0)));
        assert_eq!(at.center(1, 1, 2), DVec2::new(13.0, 21.0));
    }
}
