//! The two exact pieces every path is made of: straight lines and circular arcs.
//!
//! Both are parametrised by arc length `t` in `[0, length]` metres. Directions are unit
//! vectors, rotated exactly; a heading scalar is only produced at the [`Path`] level.
//!
//! [`Path`]: crate::Path

use glam::DVec2;

use crate::angle::{ANGLE_SNAP, Turn, sweep_angle};
use crate::pose::{Circle, DirectedCircle};

/// A straight piece: from `start` along unit `direction` for `length` metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// First point, metres.
    pub start: DVec2,
    /// Unit direction of travel.
    pub direction: DVec2,
    /// Length, metres (non-negative).
    pub length: f64,
}

/// A circular piece: along `circle` in its direction, starting where travel has unit
/// direction `start_direction`, sweeping `sweep` radians (in `[0, 2π)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    /// The circle travelled, with its direction.
    pub circle: DirectedCircle,
    /// Unit direction of travel at the first point.
    pub start_direction: DVec2,
    /// Angle swept, radians, non-negative.
    pub sweep: f64,
}

/// One piece of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// A straight line.
    Line(Line),
    /// A circular arc.
    Arc(Arc),
}

/// Up to two arc-length parameters where a segment crosses a circle, in increasing
/// order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Crossings {
    params: [f64; 2],
    count: usize,
}

impl Crossings {
    fn push(&mut self, t: f64) {
        if self.count < 2 {
            self.params[self.count] = t;
            self.count += 1;
        }
    }

    fn sorted(mut self) -> Crossings {
        if self.count == 2 && self.params[1] < self.params[0] {
            self.params.swap(0, 1);
        }
        self
    }

    /// The crossing parameters, metres along the segment.
    pub fn as_slice(&self) -> &[f64] {
        &self.params[..self.count]
    }
}

impl Line {
    /// The line from `start` to `end`; `None` if they coincide.
    pub fn between(start: DVec2, end: DVec2) -> Option<Line> {
        let d = end - start;
        let length = d.length();
        (length > 0.0).then(|| Line { start, direction: d / length, length })
    }

    /// Last point.
    pub fn end(&self) -> DVec2 {
        self.start + self.length * self.direction
    }

    /// The point `t` metres along.
    #[inline]
    pub fn point_at(&self, t: f64) -> DVec2 {
        self.start + t * self.direction
    }

    /// The smallest distance from any point of the line to `q`, metres.
    pub fn distance_to_point(&self, q: DVec2) -> f64 {
        let t = (q - self.start).dot(self.direction).clamp(0.0, self.length);
        self.point_at(t).distance(q)
    }

    /// Where the line crosses the boundary of `circle` (tangent contact counts once).
    pub fn crossings(&self, circle: &Circle) -> Crossings {
        let w = self.start - circle.center;
        let b = w.dot(self.direction);
        // Distance of the carrier line from the centre, computed without cancellation.
        let h = w.perp_dot(self.direction);
        let disc = circle.radius * circle.radius - h * h;
        let mut out = Crossings::default();
        if disc < 0.0 {
            return out;
        }
        let root = disc.sqrt();
        let roots = if root > 0.0 { &[-b - root, -b + root][..] } else { &[-b][..] };
        for &t in roots {
            if (0.0..=self.length).contains(&t) {
                out.push(t);
            }
        }
        out.sorted()
    }
    /// The smallest distance between this line and `other`, metres; zero when they
    /// touch or cross.
    pub fn distance_to_line(&self, other: &Line) -> f64 {
        let (a0, a1, b0, b1) = (self.start, self.end(), other.start, other.end());
        if proper_crossing(a0, a1, b0, b1) {
            return 0.0;
        }
        // Otherwise the closest pair has an endpoint in it.
        self.distance_to_point(b0)
            .min(self.distance_to_point(b1))
            .min(other.distance_to_point(a0))
            .min(other.distance_to_point(a1))
    }

    /// The axis-aligned bounding box, `(min, max)` corners.
    pub fn aabb(&self) -> (DVec2, DVec2) {
        let end = self.end();
        (self.start.min(end), self.start.max(end))
    }
}

/// Whether segments `a0 a1` and `b0 b1` cross at a point interior to both (touching
/// and collinear overlaps are left to the endpoint distances, which are zero there).
fn proper_crossing(a0: DVec2, a1: DVec2, b0: DVec2, b1: DVec2) -> bool {
    let d1 = (a1 - a0).perp_dot(b0 - a0);
    let d2 = (a1 - a0).perp_dot(b1 - a0);
    let d3 = (b1 - b0).perp_dot(a0 - b0);
    let d4 = (b1 - b0).perp_dot(a1 - b0);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

impl Arc {
    /// The arc along `circle` from where travel has direction `from` to where it has
    /// direction `to` (both unit vectors).
    pub fn between_directions(circle: DirectedCircle, from: DVec2, to: DVec2) -> Arc {
        Arc { circle, start_direction: from, sweep: sweep_angle(from, to, circle.turn) }
    }

    /// Length, metres.
    #[inline]
    pub fn length(&self) -> f64 {
        self.circle.radius * self.sweep
    }

    /// Signed heading change over the whole arc, radians (positive to the left).
    #[inline]
    pub fn heading_change(&self) -> f64 {
        self.circle.turn.sign() * self.sweep
    }

    /// The unit direction of travel `t` metres along.
    #[inline]
    pub fn direction_at(&self, t: f64) -> DVec2 {
        let angle = self.circle.turn.sign() * t / self.circle.radius;
        DVec2::from_angle(angle).rotate(self.start_direction)
    }

    /// The point `t` metres along.
    #[inline]
    pub fn point_at(&self, t: f64) -> DVec2 {
        self.circle.point_with_direction(self.direction_at(t))
    }

    /// First point.
    pub fn start(&self) -> DVec2 {
        self.circle.point_with_direction(self.start_direction)
    }

    /// Last point.
    pub fn end(&self) -> DVec2 {
        self.point_at(self.length())
    }

    /// Whether the radius direction `radial` (a unit vector from the centre) falls
    /// within the arc, and if so how many radians into it.
    fn angle_into(&self, radial: DVec2) -> Option<f64> {
        // The radial direction of the start point, for either turn, is
        // -sign * perp(start_direction).
        let start_radial = -self.circle.turn.sign() * self.start_direction.perp();
        let phi = sweep_angle(start_radial, radial, self.circle.turn);
        // Symmetric with the snap at the start: a hair past the end still counts.
        (phi <= self.sweep + ANGLE_SNAP).then_some(phi.min(self.sweep))
    }

    /// The smallest distance from any point of the arc to `q`, metres.
    pub fn distance_to_point(&self, q: DVec2) -> f64 {
        let v = q - self.circle.center;
        let dist = v.length();
        if dist == 0.0 {
            return self.circle.radius;
        }
        if self.angle_into(v / dist).is_some() {
            (dist - self.circle.radius).abs()
        } else {
            self.start().distance(q).min(self.end().distance(q))
        }
    }

    /// Where the arc crosses the boundary of `circle`, as arc-length parameters.
    pub fn crossings(&self, circle: &Circle) -> Crossings {
        let mut out = Crossings::default();
        let r0 = self.circle.radius;
        let r1 = circle.radius;
        let d_vec = circle.center - self.circle.center;
        let d = d_vec.length();
        if d == 0.0 || d > r0 + r1 || d < (r0 - r1).abs() {
            return out;
        }
        // Foot of the radical line along the centre line, and half-chord.
        let a = (d * d + r0 * r0 - r1 * r1) / (2.0 * d);
        let h = (r0 * r0 - a * a).max(0.0).sqrt();
        let axis = d_vec / d;
        for side in [1.0, -1.0] {
            let radial = (a * axis + side * h * axis.perp()) / r0;
            if let Some(phi) = self.angle_into(radial.normalize()) {
                out.push(phi * r0);
            }
            if h == 0.0 {
                break;
            }
        }
        out.sorted()
    }
    /// The smallest distance between the arc and `line`, metres; zero when they touch
    /// or cross.
    ///
    /// The closest pair of points either has an endpoint in it, or is interior to
    /// both: then it is perpendicular to the line and radial on the arc, so the arc
    /// point is one of the two points of the circle on the line's normal through the
    /// centre.
    pub fn distance_to_line(&self, line: &Line) -> f64 {
        let circle = self.circle.circle();
        let center = circle.center;
        let r = circle.radius;
        for t in line.crossings(&circle).as_slice() {
            let radial = (line.point_at(*t) - center) / r;
            if self.angle_into(radial.normalize_or_zero()).is_some() {
                return 0.0;
            }
        }
        let mut best = line
            .distance_to_point(self.start())
            .min(line.distance_to_point(self.end()))
            .min(self.distance_to_point(line.start))
            .min(self.distance_to_point(line.end()));
        let normal = line.direction.perp();
        for radial in [normal, -normal] {
            if self.angle_into(radial).is_some() {
                best = best.min(line.distance_to_point(center + r * radial));
            }
        }
        best
    }

    /// The axis-aligned bounding box, `(min, max)` corners: the end points and every
    /// axis extreme of the circle the arc passes.
    pub fn aabb(&self) -> (DVec2, DVec2) {
        let (start, end) = (self.start(), self.end());
        let (mut lo, mut hi) = (start.min(end), start.max(end));
        for radial in [DVec2::X, DVec2::Y, -DVec2::X, -DVec2::Y] {
            if self.angle_into(radial).is_some() {
                let p = self.circle.center + self.circle.radius * radial;
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }
}

impl Segment {
    /// Length, metres.
    #[inline]
    pub fn length(&self) -> f64 {
        match self {
            Segment::Line(l) => l.length,
            Segment::Arc(a) => a.length(),
        }
    }

    /// Signed heading change over the segment, radians.
    #[inline]
    pub fn heading_change(&self) -> f64 {
        match self {
            Segment::Line(_) => 0.0,
            Segment::Arc(a) => a.heading_change(),
        }
    }

    /// Signed heading change over the first `t` metres, radians.
    #[inline]
    pub fn heading_change_at(&self, t: f64) -> f64 {
        match self {
            Segment::Line(_) => 0.0,
            Segment::Arc(a) => a.circle.turn.sign() * t / a.circle.radius,
        }
    }

    /// The point `t` metres along.
    #[inline]
    pub fn point_at(&self, t: f64) -> DVec2 {
        match self {
            Segment::Line(l) => l.point_at(t),
            Segment::Arc(a) => a.point_at(t),
        }
    }

    /// Unit direction of travel `t` metres along.
    #[inline]
    pub fn direction_at(&self, t: f64) -> DVec2 {
        match self {
            Segment::Line(l) => l.direction,
            Segment::Arc(a) => a.direction_at(t),
        }
    }

    /// First point.
    pub fn start(&self) -> DVec2 {
        match self {
            Segment::Line(l) => l.start,
            Segment::Arc(a) => a.start(),
        }
    }

    /// Last point.
    pub fn end(&self) -> DVec2 {
        match self {
            Segment::Line(l) => l.end(),
            Segment::Arc(a) => a.end(),
        }
    }

    /// Unit direction at the first point.
    pub fn start_direction(&self) -> DVec2 {
        match self {
            Segment::Line(l) => l.direction,
            Segment::Arc(a) => a.start_direction,
        }
    }

    /// Unit direction at the last point.
    pub fn end_direction(&self) -> DVec2 {
        self.direction_at(self.length())
    }

    /// `Some(turn)` for an arc, `None` for a line.
    pub fn turn(&self) -> Option<Turn> {
        match self {
            Segment::Line(_) => None,
            Segment::Arc(a) => Some(a.circle.turn),
        }
    }

    /// The smallest distance from any point of the segment to `q`, metres.
    pub fn distance_to_point(&self, q: DVec2) -> f64 {
        match self {
            Segment::Line(l) => l.distance_to_point(q),
            Segment::Arc(a) => a.distance_to_point(q),
        }
    }

    /// The smallest distance from the segment to the disc `circle`, metres; negative
    /// by the depth of penetration when the segment enters it (the distance from the
    /// centre minus the radius).
    pub fn clearance_to_circle(&self, circle: &Circle) -> f64 {
        self.distance_to_point(circle.center) - circle.radius
    }

    /// Where the segment crosses the boundary of `circle`, as arc-length parameters.
    pub fn crossings(&self, circle: &Circle) -> Crossings {
        match self {
            Segment::Line(l) => l.crossings(circle),
            Segment::Arc(a) => a.crossings(circle),
        }
    }
    /// The smallest distance between the segment and the line segment `line`,
    /// metres; zero when they touch or cross.
    pub fn distance_to_line(&self, line: &Line) -> f64 {
        match self {
            Segment::Line(l) => l.distance_to_line(line),
            Segment::Arc(a) => a.distance_to_line(line),
        }
    }

    /// The axis-aligned bounding box, `(min, max)` corners.
    pub fn aabb(&self) -> (DVec2, DVec2) {
        match self {
            Segment::Line(l) => l.aabb(),
            Segment::Arc(a) => a.aabb(),
        }
    }
    /// The piece of this segment from `t0` to `t1` metres along (clamped to the
    /// segment, `t1` below `t0` gives a zero-length piece at `t0`).
    pub fn slice(&self, t0: f64, t1: f64) -> Segment {
        let len = self.length();
        let t0 = t0.clamp(0.0, len);
        let t1 = t1.clamp(t0, len);
        match self {
            Segment::Line(l) => Segment::Line(Line { start: l.point_at(t0), direction: l.direction, length: t1 - t0 }),
            Segment::Arc(a) => Segment::Arc(Arc {
                circle: a.circle,
                start_direction: a.direction_at(t0),
                sweep: (t1 - t0) / a.circle.radius,
            }),
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: zero lengths, snapped angles
mod tests {
    use std::f64::consts::{FRAC_PI_2, PI};

    use super::*;
    use crate::angle::direction;

    fn quarter_arc() -> Arc {
        // Unit circle about the origin, counter-clockwise from (1, 0) to (0, 1).
        let circle = DirectedCircle { center: DVec2::ZERO, radius: 1.0, turn: Turn::Left };
        Arc { circle, start_direction: DVec2::Y, sweep: FRAC_PI_2 }
    }

    #[test]
    fn arc_endpoints_and_directions() {
        let a = quarter_arc();
        assert!(a.start().distance(DVec2::X) < 1e-15);
        assert!(a.end().distance(DVec2::Y) < 1e-15);
        assert!(a.direction_at(a.length()).distance(-DVec2::X) < 1e-15);
        assert!((a.length() - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn right_arc_goes_clockwise() {
        let circle = DirectedCircle { center: DVec2::ZERO, radius: 2.0, turn: Turn::Right };
        let a = Arc { circle, start_direction: -DVec2::Y, sweep: PI };
        assert!(a.start().distance(DVec2::new(2.0, 0.0)) < 1e-15);
        assert!(a.end().distance(DVec2::new(-2.0, 0.0)) < 1e-14);
        assert!(a.point_at(a.length() / 2.0).distance(DVec2::new(0.0, -2.0)) < 1e-14);
    }

    #[test]
    fn arc_distance_inside_and_outside_its_span() {
        let a = quarter_arc();
        // Radially outward of the middle of the arc.
        let q = 3.0 * direction(PI / 4.0);
        assert!((a.distance_to_point(q) - 2.0).abs() < 1e-15);
        // Opposite side of the circle: nearest is an endpoint.
        let q = DVec2::new(-1.0, -1.0);
        let expect = q.distance(DVec2::X).min(q.distance(DVec2::Y));
        assert!((a.distance_to_point(q) - expect).abs() < 1e-15);
        // The centre is at radius from every point.
        assert!((a.distance_to_point(DVec2::ZERO) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn line_distance_and_crossings() {
        let l = Line::between(DVec2::new(-2.0, 0.5), DVec2::new(2.0, 0.5)).unwrap();
        let c = Circle::new(DVec2::ZERO, 1.0);
        assert!((l.distance_to_point(DVec2::ZERO) - 0.5).abs() < 1e-15);
        let x = l.crossings(&c);
        assert_eq!(x.as_slice().len(), 2);
        let half = (1.0f64 - 0.25).sqrt();
        assert!((x.as_slice()[0] - (2.0 - half)).abs() < 1e-14);
        assert!((x.as_slice()[1] - (2.0 + half)).abs() < 1e-14);
        // Tangent contact counts once.
        let t = Line::between(DVec2::new(-2.0, 1.0), DVec2::new(2.0, 1.0)).unwrap();
        assert_eq!(t.crossings(&c).as_slice().len(), 1);
        assert!(Line::between(DVec2::ONE, DVec2::ONE).is_none());
    }

    #[test]
    fn arc_crossings_match_circle_intersection() {
        let a = quarter_arc();
        // A circle through (1,0)-ish region: centred at (1,1) radius 1 meets the unit
        // circle at (1,0) and (0,1): both endpoints of the arc.
        let c = Circle::new(DVec2::ONE, 1.0);
        let x = a.crossings(&c);
        assert_eq!(x.as_slice().len(), 2);
        assert!(x.as_slice()[0].abs() < 1e-12);
        assert!((x.as_slice()[1] - FRAC_PI_2).abs() < 1e-12);
        // Far away: none.
        assert!(a.crossings(&Circle::new(DVec2::new(10.0, 0.0), 1.0)).as_slice().is_empty());
    }
}
