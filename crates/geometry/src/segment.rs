//! The two exact pieces every path is made of: straight lines and circular arcs.
//!
//! Both are parametrised by arc length `t` in `[0, length]` metres. Directions are unit
//! vectors, rotated exactly; a heading scalar is only produced at the [`Path`] level.
//!
//! [`Path`]: crate::Path

use std::f64::consts::TAU;

use glam::DVec2;

use crate::angle::{ANGLE_SNAP, Turn, sweep_angle};
use crate::pose::{Circle, DirectedCircle, Pose};

/// Arcs of a larger radius (metres) are computed from their start point and
/// direction, not from their centre.
///
/// Through the centre, a point of an arc is `centre - radius * radial`: two numbers of
/// size `radius` whose difference is a coordinate, so about `4 ε radius` (ε = 2^-52)
/// is lost to cancellation. Up to this radius that is below 1e-11 m, far inside the
/// 1e-9 m the paths promise, and every turning radius a vehicle flies is below it; a
/// planner's nearly straight steer (curvature 1e-17, say) is not, and its arc is
/// computed in its own start frame, where nothing of size `radius` is ever formed
/// (see [`Arc`]). The split keeps the ordinary arcs' arithmetic exactly as it was.
pub const LARGE_RADIUS: f64 = 1e4;

/// Within this many metres of an end, a point of a large arc's circle counts as on
/// the arc: the arc-length form of [`ANGLE_SNAP`] at [`LARGE_RADIUS`] (1e-6 m), so
/// that the two kinds of arc snap alike where they meet.
const LARGE_ARC_SNAP: f64 = ANGLE_SNAP * LARGE_RADIUS;

/// Whether a piece of constant `curvature` (1/m) flown for `span` metres from a point
/// whose coordinates are of size `scale` metres is a straight line in `f64`.
///
/// The arc leaves its tangent line by at most `span² |curvature| / 2` (four times its
/// sagitta over the chord, since a flight compares it with the line it would fly
/// instead, not with the chord). When that is below half an ulp of the coordinates it
/// is flown through (`ε/2 · max(scale + span, 1 m)`, ε = 2^-52), the arc and the line
/// round to the same points, and their headings differ by less than `ε` radians over
/// the span: the line is the arc. Zero, subnormal and non-finite curvatures (NaN is
/// no turn) are straight at any span.
pub fn flies_straight(curvature: f64, span: f64, scale: f64) -> bool {
    let k = curvature.abs();
    if !k.is_finite() || k == 0.0 {
        return true;
    }
    let span = span.abs();
    span * span * k <= f64::EPSILON * (scale.abs() + span).max(1.0)
}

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
///
/// Make one with [`Arc::new`] (from its circle) or [`Arc::from_pose`] (from where it
/// starts); `start` must be the circle's point with `start_direction`. An arc of radius
/// up to [`LARGE_RADIUS`] is computed through its centre; a larger one from `start`
/// and `start_direction` in its own frame (x along the start direction, y toward the
/// centre), where every formula is written without a term of size `radius`: points as
/// `t sinc(θ)` along and `t sin(θ/2) sinc(θ/2)` across (`θ = t / radius`), the
/// distance to its circle as `(κ|v|² - 2 v_y) / (|(κ v_x, κ v_y - 1)| + 1)` for `v`
/// from the start (`κ = 1 / radius`), crossings through the radical line of the two
/// circles, and where a point falls on the arc from `atan2(κ v_x, 1 - κ v_y)`. Its
/// `circle.center` is then indicative only (it carries `ε radius` of round-off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    /// The circle travelled, with its direction.
    pub circle: DirectedCircle,
    /// Unit direction of travel at the first point.
    pub start_direction: DVec2,
    /// Angle swept, radians, non-negative.
    pub sweep: f64,
    /// The first point, metres (exact for a large arc; see the type's doc).
    pub start: DVec2,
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

/// `sin(x) / x`, 1 at 0; accurate for every finite `x` (for a tiny or subnormal `x`,
/// `sin(x)` rounds to `x` itself).
#[inline]
fn sinc(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { x.sin() / x }
}

impl Arc {
    /// The arc along `circle` starting where travel has unit direction
    /// `start_direction`, sweeping `sweep` radians.
    #[inline]
    pub fn new(circle: DirectedCircle, start_direction: DVec2, sweep: f64) -> Arc {
        Arc { circle, start_direction, sweep, start: circle.point_with_direction(start_direction) }
    }

    /// The arc of `radius` metres turning `turn` from `start` along unit `direction`,
    /// sweeping `sweep` radians. A large arc ([`LARGE_RADIUS`]) keeps `start` exactly.
    pub fn from_pose(start: DVec2, direction: DVec2, radius: f64, turn: Turn, sweep: f64) -> Arc {
        let circle = DirectedCircle::through(start, direction, radius, turn);
        let mut arc = Arc::new(circle, direction, sweep);
        if arc.is_large() {
            arc.start = start;
        }
        arc
    }

    /// The arc along `circle` from where travel has direction `from` to where it has
    /// direction `to` (both unit vectors).
    pub fn between_directions(circle: DirectedCircle, from: DVec2, to: DVec2) -> Arc {
        Arc::new(circle, from, sweep_angle(from, to, circle.turn))
    }

    /// Whether it is computed in its start frame (radius above [`LARGE_RADIUS`]).
    #[inline]
    pub fn is_large(&self) -> bool {
        self.circle.radius > LARGE_RADIUS
    }

    /// Unit vector from the start point toward the centre.
    #[inline]
    fn inward(&self) -> DVec2 {
        self.circle.turn.sign() * self.start_direction.perp()
    }

    /// `q` in the start frame: metres along the start direction and toward the centre.
    #[inline]
    fn local(&self, q: DVec2) -> (f64, f64) {
        let v = q - self.start;
        (v.dot(self.start_direction), v.dot(self.inward()))
    }

    /// A world direction in the start frame.
    #[inline]
    fn local_direction(&self, u: DVec2) -> (f64, f64) {
        (u.dot(self.start_direction), u.dot(self.inward()))
    }

    /// A large arc: how many metres into it the point of its circle lies whose radial
    /// direction is `(a, b)` in the start frame (any non-zero length), if it is on the
    /// arc; snapped like [`Arc::angle_into`], by [`LARGE_ARC_SNAP`] metres.
    fn large_param(&self, a: f64, b: f64) -> Option<f64> {
        let r = self.circle.radius;
        // Counter-clockwise in the start frame from the start's radial (0, -1).
        let phi = a.atan2(-b);
        let t = if phi >= 0.0 {
            phi * r
        } else if -phi * r <= LARGE_ARC_SNAP {
            0.0
        } else {
            (phi + TAU) * r
        };
        let length = self.length();
        (t <= length + LARGE_ARC_SNAP).then_some(t.min(length))
    }

    /// A large arc: `q`'s radial direction (scaled by 1/radius, in the start frame) and
    /// its signed distance from the circle (positive outside), both without a term of
    /// size `radius`.
    fn large_radial(&self, q: DVec2) -> (f64, f64, f64) {
        let k = 1.0 / self.circle.radius;
        let (x, y) = self.local(q);
        let (a, b) = (k * x, k * y - 1.0);
        let signed = (k * (x * x + y * y) - 2.0 * y) / (a.hypot(b) + 1.0);
        (a, b, signed)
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
        if self.is_large() {
            let theta = t / self.circle.radius;
            let half = 0.5 * theta;
            let along = t * sinc(theta);
            let across = t * half.sin() * sinc(half);
            return self.start + along * self.start_direction + across * self.inward();
        }
        self.circle.point_with_direction(self.direction_at(t))
    }

    /// First point.
    #[inline]
    pub fn start(&self) -> DVec2 {
        self.start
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

    /// The distance from `q` to the arc's whole circle, metres: a lower bound of
    /// [`Arc::distance_to_point`].
    pub fn circle_distance(&self, q: DVec2) -> f64 {
        if self.is_large() {
            return self.large_radial(q).2.abs();
        }
        ((q - self.circle.center).length() - self.circle.radius).abs()
    }

    /// The smallest distance from any point of the arc to `q`, metres.
    pub fn distance_to_point(&self, q: DVec2) -> f64 {
        if self.is_large() {
            let (a, b, signed) = self.large_radial(q);
            if a == 0.0 && b == 0.0 {
                return self.circle.radius;
            }
            return if self.large_param(a, b).is_some() {
                signed.abs()
            } else {
                self.start.distance(q).min(self.end().distance(q))
            };
        }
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
        if self.is_large() {
            return self.large_crossings(circle);
        }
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

    /// [`Arc::crossings`] of a large arc: the points of `circle` on the radical line
    /// of the two circles, `κ x X + (κ y - 1) Y = κ (x² + y² - ρ²) / 2` in the start
    /// frame (`(x, y)` the centre of `circle`, `ρ` its radius).
    fn large_crossings(&self, circle: &Circle) -> Crossings {
        let mut out = Crossings::default();
        let k = 1.0 / self.circle.radius;
        let rho = circle.radius;
        let (x, y) = self.local(circle.center);
        let m = DVec2::new(k * x, k * y - 1.0);
        let m_len = m.length();
        if m_len == 0.0 {
            return out;
        }
        // Signed distance from the centre of `circle` to the radical line, along m.
        let h = (y - 0.5 * k * (x * x + y * y + rho * rho)) / m_len;
        if h.abs() > rho {
            return out;
        }
        let half_chord = (rho * rho - h * h).max(0.0).sqrt();
        let normal = m / m_len;
        let foot = DVec2::new(x, y) + h * normal;
        for side in [1.0, -1.0] {
            let p = foot + side * half_chord * normal.perp();
            if let Some(t) = self.large_param(k * p.x, k * p.y - 1.0) {
                out.push(t);
            }
            if half_chord == 0.0 {
                break;
            }
        }
        out.sorted()
    }

    /// Whether a large arc crosses or touches `line`: the roots in `τ` of
    /// `κ τ² + 2 (κ A·e - e_y) τ + (κ |A|² - 2 A_y) = 0` (the line `A + τ e` in the
    /// start frame meeting the circle `κ |P|² = 2 P_y`), in the stable form that keeps
    /// the near root finite and exact as `κ` goes to zero.
    fn large_meets_line(&self, line: &Line) -> bool {
        let k = 1.0 / self.circle.radius;
        let (ax, ay) = self.local(line.start);
        let (ex, ey) = self.local_direction(line.direction);
        let b = k * (ax * ex + ay * ey) - ey;
        let c = k * (ax * ax + ay * ay) - 2.0 * ay;
        let disc = b * b - k * c;
        if disc < 0.0 {
            return false;
        }
        let q = -(b + disc.sqrt().copysign(b));
        let roots = if q == 0.0 { [0.0, 0.0] } else { [q / k, c / q] };
        roots.into_iter().filter(|tau| (0.0..=line.length).contains(tau)).any(|tau| {
            let (px, py) = (ax + tau * ex, ay + tau * ey);
            self.large_param(k * px, k * py - 1.0).is_some()
        })
    }

    /// The point of the arc whose radial direction is the world unit vector `radial`,
    /// if the arc passes it.
    fn point_with_radial(&self, radial: DVec2) -> Option<DVec2> {
        if self.is_large() {
            let (a, b) = self.local_direction(radial);
            return self.large_param(a, b).map(|t| self.point_at(t));
        }
        self.angle_into(radial).map(|_| self.circle.center + self.circle.radius * radial)
    }

    /// The smallest distance between the arc and `line`, metres; zero when they touch
    /// or cross.
    ///
    /// The closest pair of points either has an endpoint in it, or is interior to
    /// both: then it is perpendicular to the line and radial on the arc, so the arc
    /// point is one of the two points of the circle on the line's normal through the
    /// centre.
    pub fn distance_to_line(&self, line: &Line) -> f64 {
        if self.is_large() {
            if self.large_meets_line(line) {
                return 0.0;
            }
        } else {
            let circle = self.circle.circle();
            for t in line.crossings(&circle).as_slice() {
                let radial = (line.point_at(*t) - circle.center) / circle.radius;
                if self.angle_into(radial.normalize_or_zero()).is_some() {
                    return 0.0;
                }
            }
        }
        let mut best = line
            .distance_to_point(self.start())
            .min(line.distance_to_point(self.end()))
            .min(self.distance_to_point(line.start))
            .min(self.distance_to_point(line.end()));
        let normal = line.direction.perp();
        for radial in [normal, -normal] {
            if let Some(p) = self.point_with_radial(radial) {
                best = best.min(line.distance_to_point(p));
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
            if let Some(p) = self.point_with_radial(radial) {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }
}

impl Segment {
    /// The piece a vehicle at `pose` flies at constant `curvature` (1/m, positive to
    /// the left) for `length` metres: a [`Line`] where [`flies_straight`] says the arc
    /// is one over that length, else an [`Arc`] from the pose.
    pub fn constant_curvature(pose: Pose, curvature: f64, length: f64) -> Segment {
        if flies_straight(curvature, length, pose.position.abs().max_element()) {
            return Segment::Line(Line { start: pose.position, direction: pose.direction(), length });
        }
        let turn = if curvature > 0.0 { Turn::Left } else { Turn::Right };
        let k = curvature.abs();
        Segment::Arc(Arc::from_pose(pose.position, pose.direction(), 1.0 / k, turn, length * k))
    }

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
                start: a.point_at(t0),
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
        Arc::new(circle, DVec2::Y, FRAC_PI_2)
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
        let a = Arc::new(circle, -DVec2::Y, PI);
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
