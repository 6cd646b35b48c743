//! An occupancy grid built from range readings: every ray marks the cells it crosses
//! free and the cell of its hit occupied (evidence counts, clamped), and a second
//! layer counts, for every cell, the occupied cells within `inflation` metres, so that
//! "is this point within the clearance of something seen" is one lookup. Unknown cells
//! count as free.

use geometry::DVec2;

/// Evidence a hit adds to its cell (and the most a cell holds).
const HIT: i8 = 2;
/// Evidence a ray passing through removes.
const MISS: i8 = 1;
/// Evidence is kept in `[-EVIDENCE_CAP, EVIDENCE_CAP]`, so that a few contrary
/// readings change a cell's mind.
const EVIDENCE_CAP: i8 = 6;

/// A square-cell grid over a rectangle of the plane.
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    origin: DVec2,
    resolution: f64,
    nx: usize,
    ny: usize,
    evidence: Vec<i8>,
    /// Occupied cells within the inflation radius of each cell.
    near: Vec<u16>,
    /// Offsets of the cells within the inflation radius.
    stamp: Vec<(i32, i32)>,
    /// Cells that became occupied since the last [`OccupancyGrid::take_new`].
    new: Vec<usize>,
}

/// Cells along x and y of a `resolution`-metre grid covering `[lo, hi]`.
pub(crate) fn cells_over(lo: DVec2, hi: DVec2, resolution: f64) -> (usize, usize) {
    let size = (hi - lo).max(DVec2::splat(resolution));
    ((size.x / resolution).ceil() as usize + 1, (size.y / resolution).ceil() as usize + 1)
}

/// The offsets of the cells whose centre is within `reach` metres of a cell's centre.
pub(crate) fn disc_stamp(reach: f64, resolution: f64) -> Vec<(i32, i32)> {
    let n = (reach / resolution).ceil() as i32;
    let mut stamp = Vec::new();
    for dy in -n..=n {
        for dx in -n..=n {
            if f64::from(dx * dx + dy * dy).sqrt() * resolution <= reach {
                stamp.push((dx, dy));
            }
        }
    }
    stamp
}

impl OccupancyGrid {
    /// A grid of `resolution`-metre cells covering `[lo, hi]`, inflating by
    /// `inflation` metres.
    pub fn new(lo: DVec2, hi: DVec2, resolution: f64, inflation: f64) -> OccupancyGrid {
        let (nx, ny) = cells_over(lo, hi, resolution);
        // Cells whose centre is within the inflation (plus half a cell's diagonal, so
        // that no point within the inflation of an occupied cell's area is missed).
        let stamp = disc_stamp(inflation + resolution * std::f64::consts::FRAC_1_SQRT_2, resolution);
        OccupancyGrid {
            origin: lo,
            resolution,
            nx,
            ny,
            evidence: vec![0; nx * ny],
            near: vec![0; nx * ny],
            stamp,
            new: Vec::new(),
        }
    }

    /// The cell holding `p`, if inside.
    pub fn cell(&self, p: DVec2) -> Option<usize> {
        let q = (p - self.origin) / self.resolution;
        if q.x < 0.0 || q.y < 0.0 || !q.is_finite() {
            return None;
        }
        let (ix, iy) = (q.x as usize, q.y as usize);
        (ix < self.nx && iy < self.ny).then_some(iy * self.nx + ix)
    }

    /// Whether the cell of `p` holds an obstacle seen.
    pub fn occupied(&self, p: DVec2) -> bool {
        self.cell(p).is_some_and(|c| self.evidence[c] > 0)
    }

    /// Whether `p` is within the inflation of an occupied cell.
    pub fn blocked(&self, p: DVec2) -> bool {
        self.cell(p).is_some_and(|c| self.near[c] > 0)
    }

    /// The cell size, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Cells along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Whether cell `c` (row-major) holds an obstacle seen.
    pub fn occupied_cell(&self, c: usize) -> bool {
        self.evidence[c] > 0
    }

    fn set_evidence(&mut self, c: usize, value: i8) {
        let was = self.evidence[c] > 0;
        self.evidence[c] = value.clamp(-EVIDENCE_CAP, EVIDENCE_CAP);
        let is = self.evidence[c] > 0;
        if was != is {
            let (ix, iy) = ((c % self.nx) as i32, (c / self.nx) as i32);
            for &(dx, dy) in &self.stamp {
                let (x, y) = (ix + dx, iy + dy);
                if x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny {
                    let k = y as usize * self.nx + x as usize;
                    self.near[k] = if is { self.near[k].saturating_add(1) } else { self.near[k].saturating_sub(1) };
                }
            }
            if is {
                self.new.push(c);
            }
        }
    }

    /// The cells that meet the box `[lo, hi]`, each with its centre.
    pub(crate) fn cells_meeting(&self, lo: DVec2, hi: DVec2) -> impl Iterator<Item = (usize, DVec2)> + use<> {
        let q0 = ((lo - self.origin) / self.resolution).floor().max(DVec2::ZERO);
        let q1 = ((hi - self.origin) / self.resolution).floor();
        let (x0, y0) = (q0.x as usize, q0.y as usize);
        let (x1, y1) =
            ((q1.x.max(-1.0) as i64).min(self.nx as i64 - 1), (q1.y.max(-1.0) as i64).min(self.ny as i64 - 1));
        let (origin, res, nx) = (self.origin, self.resolution, self.nx);
        (y0 as i64..=y1).flat_map(move |y| {
            (x0 as i64..=x1).map(move |x| {
                let centre = origin + (DVec2::new(x as f64, y as f64) + 0.5) * res;
                (y as usize * nx + x as usize, centre)
            })
        })
    }

    /// Marks cell `c` (row-major) occupied outright (a known map).
    pub(crate) fn mark_occupied_cell(&mut self, c: usize) {
        self.set_evidence(c, EVIDENCE_CAP);
    }

    /// Marks a cell occupied outright (a known map).
    pub fn mark_occupied(&mut self, p: DVec2) {
        if let Some(c) = self.cell(p) {
            self.set_evidence(c, EVIDENCE_CAP);
        }
    }

    /// A ray from `from` along unit `direction`: the cells it crosses up to `length`
    /// metres lose evidence; if it `hit`, the cell at its end gains it.
    pub fn ray(&mut self, from: DVec2, direction: DVec2, length: f64, hit: bool) {
        // Amanatides and Woo's traversal: cell by cell, exactly the cells crossed.
        let q = (from - self.origin) / self.resolution;
        let (mut ix, mut iy) = (q.x.floor() as i64, q.y.floor() as i64);
        let step = (if direction.x >= 0.0 { 1 } else { -1 }, if direction.y >= 0.0 { 1 } else { -1 });
        let next = |i: i64, s: i64, q: f64, d: f64| -> f64 {
            if d == 0.0 {
                f64::INFINITY
            } else {
                let boundary = if s > 0 { (i + 1) as f64 } else { i as f64 };
                (boundary - q) / d * self.resolution
            }
        };
        let (mut tx, mut ty) = (next(ix, step.0, q.x, direction.x), next(iy, step.1, q.y, direction.y));
        let (dtx, dty) = (self.resolution / direction.x.abs(), self.resolution / direction.y.abs());
        let end = self.cell(from + length * direction);
        // The end cell of a hit stops the walk; `usize::MAX` matches no cell.
        let stop = if hit { end.unwrap_or(usize::MAX) } else { usize::MAX };
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        loop {
            if ix >= 0 && iy >= 0 && ix < nx && iy < ny {
                let c = (iy * nx + ix) as usize;
                if c == stop {
                    break;
                }
                // A cell already at the floor stays there (the clamp): nothing to do.
                let e = self.evidence[c];
                if e > -EVIDENCE_CAP {
                    self.set_evidence(c, e - MISS);
                }
            }
            // The nearer boundary is crossed next (on a tie, the one across y), unless
            // it lies beyond the ray.
            if tx < ty {
                if tx > length {
                    break;
                }
                ix += step.0;
                tx += dtx;
            } else {
                if ty > length {
                    break;
                }
                iy += step.1;
                ty += dty;
            }
        }
        if hit && let Some(c) = end {
            self.set_evidence(c, self.evidence[c] + HIT);
        }
    }

    /// One tick of a fan from `pose`: each of `sensor`'s rays frees the cells it
    /// crosses, and a ray with a hit in `hits` (in ray order) occupies its cell;
    /// `on_hit` sees each hit.
    pub fn add_readings(
        &mut self,
        pose: geometry::Pose,
        hits: &[sensor::Reading],
        sensor: &sensor::SensorConfig,
        mut on_hit: impl FnMut(&sensor::Reading),
    ) {
        let mut hits = hits.iter().peekable();
        for i in 0..sensor.rays {
            let bearing = sensor.bearing(i);
            let dir = geometry::direction(pose.heading + bearing);
            match hits.peek() {
                Some(r) if (r.bearing - bearing).abs() < 1e-12 => {
                    self.ray(pose.position, dir, r.hit.distance, true);
                    on_hit(r);
                    hits.next();
                }
                _ => self.ray(pose.position, dir, sensor.range, false),
            }
        }
    }

    /// The cells that became occupied since the last call, then forgets them.
    pub fn take_new(&mut self) -> bool {
        let any = !self.new.is_empty();
        self.new.clear();
        any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_frees_its_cells_and_occupies_its_hit() {
        let mut g = OccupancyGrid::new(DVec2::ZERO, DVec2::new(20.0, 20.0), 0.5, 1.0);
        g.ray(DVec2::new(1.0, 1.0), DVec2::new(1.0, 1.0).normalize(), 10.0, true);
        let end = DVec2::new(1.0, 1.0) + 10.0 * DVec2::new(1.0, 1.0).normalize();
        assert!(g.occupied(end));
        assert!(!g.occupied(DVec2::new(4.0, 4.0)));
        assert!(g.blocked(end + DVec2::new(0.9, 0.0)), "within the inflation");
        assert!(!g.blocked(end + DVec2::new(2.5, 0.0)));
        assert!(g.take_new() && !g.take_new());
        // Repeated misses clear it again.
        for _ in 0..10 {
            g.ray(DVec2::new(1.0, 1.0), DVec2::new(1.0, 1.0).normalize(), 15.0, false);
        }
        assert!(!g.occupied(end) && !g.blocked(end));
    }
}
