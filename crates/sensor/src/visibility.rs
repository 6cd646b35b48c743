//! What the sensor sees as a region, not only as rays: the field of view cut into
//! narrow wedges, and in each wedge the exact distance to the nearest obstacle point
//! inside it (capped at the range). Every point of a wedge nearer than that is free,
//! and visible (the segment from the apex to it stays in the wedge and nearer still),
//! so the union of those circular sectors, and of the triangles inscribed in them
//! ([`VisibleRegion::polygon`]), is an inner approximation of the truly visible free
//! space, curved boundaries included.

use geometry::{DVec2, Pose};

use crate::obstacle::{Footprint, Obstacle};
use crate::world::World;

/// The visible free region of one tick: wedge `k` spans bearings
/// `[-fov/2 + k·δ, -fov/2 + (k+1)·δ]` from the heading (`δ = fov / wedges`), and
/// `radii[k]` is the free distance in it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VisibleRegion {
    /// Where it was seen from.
    pub apex: DVec2,
    /// The heading it was seen along, radians.
    pub heading: f64,
    /// The field of view, radians (`< 2π`).
    pub field_of_view: f64,
    /// Per wedge, the distance to the nearest obstacle point inside the wedge, or the
    /// range if none is nearer, metres.
    pub radii: Vec<f64>,
}

impl VisibleRegion {
    /// The angular width of one wedge, radians.
    pub fn wedge_angle(&self) -> f64 {
        self.field_of_view / self.radii.len().max(1) as f64
    }

    /// The direction of wedge boundary `i` (0 to `radii.len()`), a unit vector.
    pub fn boundary(&self, i: usize) -> DVec2 {
        geometry::direction(self.heading - self.field_of_view / 2.0 + self.wedge_angle() * i as f64)
    }

    /// The wedge holding `p` and its distance from the apex, if `p` is in the field of
    /// view (not the apex itself).
    pub fn wedge_of(&self, p: DVec2) -> Option<(usize, f64)> {
        let v = p - self.apex;
        let d = v.length();
        if d == 0.0 || self.radii.is_empty() {
            return None;
        }
        let bearing = geometry::wrap_pi(libm::atan2(v.y, v.x) - self.heading);
        let from_edge = bearing + self.field_of_view / 2.0;
        if !(0.0..=self.field_of_view).contains(&from_edge) {
            return None;
        }
        let k = ((from_edge / self.wedge_angle()) as usize).min(self.radii.len() - 1);
        Some((k, d))
    }

    /// Whether `p` lies in the region: nearer than its wedge's free distance.
    pub fn contains(&self, p: DVec2) -> bool {
        self.wedge_of(p).is_some_and(|(k, d)| d < self.radii[k])
    }

    /// The region as a simple polygon (the triangles inscribed in the wedges'
    /// sectors, joined): the apex, then for each wedge the two points on its boundary
    /// rays at its free distance less [`crate::CONTACT_EPS`] (the sectors are open:
    /// an obstacle may touch one at its free distance). An inner approximation of the
    /// visible free space, closed.
    pub fn polygon(&self) -> Vec<DVec2> {
        let mut out = Vec::with_capacity(2 * self.radii.len() + 1);
        out.push(self.apex);
        for (k, &m) in self.radii.iter().enumerate() {
            let m = (m - crate::CONTACT_EPS).max(0.0);
            out.push(self.apex + m * self.boundary(k));
            out.push(self.apex + m * self.boundary(k + 1));
        }
        out
    }
}

/// Whether `q` is in the closed wedge from `a` counter-clockwise to `b` (less than π
/// apart), seen from the origin.
fn in_wedge(q: DVec2, a: DVec2, b: DVec2) -> bool {
    a.perp_dot(q) >= 0.0 && q.perp_dot(b) >= 0.0
}

/// The distance from the origin to the nearest point of `o` (shifted by `-shift`)
/// inside the wedge `(a, b)`, if below `limit`: the first hits of the two boundary
/// rays, and the points of the boundary nearest the origin locally (a vertex, an
/// edge's foot, a circle's nearest point) that lie inside the wedge.
fn wedge_distance(o: &Obstacle, apex: DVec2, (a, b): (DVec2, DVec2), limit: f64) -> Option<f64> {
    if o.contains(apex) {
        return Some(0.0);
    }
    let mut best = f64::INFINITY;
    for d in [a, b] {
        if let Some((t, _)) = o.cast_ray(apex, d, limit) {
            best = best.min(t);
        }
    }
    match o.footprint() {
        Footprint::Circle(c) => {
            let v = c.center - apex;
            if in_wedge(v, a, b) {
                best = best.min(v.length() - c.radius);
            }
        }
        Footprint::Polygon(p) => {
            let vs = p.vertices();
            for (i, &v0) in vs.iter().enumerate() {
                let v1 = vs[(i + 1) % vs.len()];
                let (p0, e) = (v0 - apex, v1 - v0);
                if in_wedge(p0, a, b) {
                    best = best.min(p0.length());
                }
                let s = -p0.dot(e) / e.length_squared();
                if s > 0.0 && s < 1.0 {
                    let foot = p0 + s * e;
                    if in_wedge(foot, a, b) {
                        best = best.min(foot.length());
                    }
                }
            }
        }
    }
    (best < limit).then_some(best)
}

/// Whether the disc may meet the closed wedge `(a, b)` from `apex` (conservatively:
/// false only when it misses it by more than rounding could hide).
fn disc_meets_wedge(disc: geometry::Circle, apex: DVec2, (a, b): (DVec2, DVec2)) -> bool {
    let v = disc.center - apex;
    if in_wedge(v, a, b) {
        return true;
    }
    let reach = disc.radius * (1.0 + 1e-9) + 1e-9 * (1.0 + v.abs().max_element());
    let ray_gap = |d: DVec2| if v.dot(d) <= 0.0 { v.length() } else { d.perp_dot(v).abs() };
    ray_gap(a) <= reach || ray_gap(b) <= reach
}

impl World {
    /// The free distance from `apex` in the wedge between unit directions `a` and `b`
    /// (`b` counter-clockwise of `a`, less than π apart) at time `t`: the distance to
    /// the nearest obstacle point inside it, or `limit` if none is nearer.
    pub fn wedge_clearance_at(&self, t: f64, apex: DVec2, (a, b): (DVec2, DVec2), limit: f64) -> f64 {
        let mut best = limit;
        // The obstacles whose box is nearer than the best so far: the BVH's search;
        // those whose enclosing disc misses the wedge have no point in it.
        let may_meet = |o: &Obstacle| disc_meets_wedge(o.enclosing_circle(), apex, (a, b));
        if let Some((_, d)) =
            self.nearest_static(apex, best, |o| may_meet(o).then(|| wedge_distance(o, apex, (a, b), best)).flatten())
        {
            best = best.min(d);
        }
        for id in self.movers() {
            let shift = self.motion(id).offset(t);
            if let Some(d) = wedge_distance(self.obstacle(id), apex - shift, (a, b), best) {
                best = best.min(d);
            }
        }
        best
    }

    /// The region visible from `pose` at time `t` within `range` metres and
    /// `field_of_view` radians centred on the heading, cut into `wedges` wedges,
    /// written into `out` (its buffer reused: no allocation once it has grown).
    pub fn visible_region_at(
        &self,
        t: f64,
        pose: Pose,
        (range, field_of_view, wedges): (f64, f64, usize),
        out: &mut VisibleRegion,
    ) {
        out.apex = pose.position;
        out.heading = pose.heading;
        out.field_of_view = field_of_view;
        out.radii.clear();
        out.radii.resize(wedges.max(1), range);
        let mut a = out.boundary(0);
        for k in 0..out.radii.len() {
            let b = out.boundary(k + 1);
            out.radii[k] = self.wedge_clearance_at(t, pose.position, (a, b), range);
            a = b;
        }
    }
}
