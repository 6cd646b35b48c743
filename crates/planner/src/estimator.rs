//! The circle estimates made from an obstacle track's points (design §6.4; the
//! tracks themselves live in the online planner).
//!
//! The one idea: an estimate is a circle of radius `R` (the growth schedule `R1`,
//! `R1·growth`, ... capped at `R_max`, never below what the points need) slid as far
//! away from the vehicle as containing every detected point allows. So an obstacle is
//! assumed to extend behind what was seen, never in front of it, and **every estimate
//! contains every point of its track**.

use geometry::{Circle, CircleMoments, DVec2, circumcircle, convex_hull, min_enclosing_circle};

use crate::error::{ConfigError, ConfigField, check_positive};

/// Points of a circumcircle fit must be pairwise at least this far apart, metres.
pub const FIT_MIN_SPACING: f64 = 0.5;
/// The third point of a circumcircle fit must be at least this far off the line
/// through the other two, metres; also the smallest chord that defines a slide axis.
pub const FIT_MIN_OFFSET: f64 = 0.1;
/// Tolerance of "a track point lies outside the fitted circle", metres: the
/// circumcircle of three of the points passes through them only up to round-off.
const FIT_CONTAIN_EPS: f64 = 1e-6;
/// Relative tolerance of [`Estimate::contains_all`]: the slide puts the limiting point
/// on the circle, up to round-off.
const CONTAIN_REL_EPS: f64 = 1e-9;

/// How the core circle of an estimate is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fit {
    /// Shape unknown (paper Fig 8(a)): the minimum enclosing circle of the points.
    None,
    /// Shape known to be round (paper Fig 5, 8(b)): the circle through the first, the
    /// last and the farthest-off point, once they are well spaced.
    Circumcircle,
    /// Ours: a least-squares (Taubin) fit, raised to cover every point.
    LeastSquares,
}

crate::named!(Fit, "fit", {
    None => "none",
    Circumcircle => "circumcircle",
    LeastSquares => "least_squares",
});

/// The estimator's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// First estimate's radius `R1`, metres.
    pub r1: f64,
    /// Growth factor between estimates of one track (`R2 = growth · R1`); 1 gives the
    /// fixed-radius baseline.
    pub growth: f64,
    /// Cap on the scheduled radius `R_max`, metres.
    pub r_max: f64,
    /// The core circle.
    pub fit: Fit,
}

impl Default for EstimatorConfig {
    /// The defaults of design §6.1: `R1 = 4 m`, `growth = 1.5`, `R_max = 50 m`, no fit.
    fn default() -> Self {
        EstimatorConfig { r1: 4.0, growth: 1.5, r_max: 50.0, fit: Fit::None }
    }
}

impl EstimatorConfig {
    /// The fixed-radius baseline: every estimate has radius `radius`.
    pub fn fixed(radius: f64) -> EstimatorConfig {
        EstimatorConfig { r1: radius, growth: 1.0, r_max: radius, fit: Fit::None }
    }

    /// Checks the ranges: `r1 > 0`, `growth >= 1`, `r_max >= r1`.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive(ConfigField::R1, self.r1)?;
        if !(self.growth.is_finite() && self.growth >= 1.0) {
            return Err(ConfigError::OutOfRange {
                field: ConfigField::Growth,
                expected: "finite and at least 1",
                value: self.growth,
            });
        }
        check_positive(ConfigField::RMax, self.r_max)?;
        if self.r_max < self.r1 {
            return Err(ConfigError::RMaxBelowR1 { r_max: self.r_max, r1: self.r1 });
        }
        Ok(())
    }

    /// The scheduled radius of estimate `k` (1-based): `min(R1 · growth^(k-1), R_max)`.
    pub fn scheduled_radius(&self, k: u32) -> f64 {
        let exponent = k.saturating_sub(1).min(4096) as i32;
        (self.r1 * self.growth.powi(exponent)).min(self.r_max)
    }
}

/// Which rule made the core circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoreKind {
    /// Minimum enclosing circle of the points.
    Enclosing,
    /// The circumcircle of three well-spaced points.
    Circumcircle,
    /// A least-squares fit.
    LeastSquares,
}

/// One estimate of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The estimated obstacle: centre `c` and radius `R`.
    pub circle: Circle,
    /// The core circle `(c0, rho0)` it was slid from.
    pub core: Circle,
    /// Which rule made the core.
    pub core_kind: CoreKind,
    /// Its index within its track, from 1.
    pub k: u32,
}

impl Estimate {
    /// Whether every one of `points` is inside (within 1e-9 (1 + R) m).
    pub fn contains_all(&self, points: &[DVec2]) -> bool {
        points.iter().all(|p| self.circle.contains(*p, CONTAIN_REL_EPS * (1.0 + self.circle.radius)))
    }
}

/// A track's points as the estimator reads them, kept up to date point by point so
/// that an estimate costs the same however long the track is:
/// - the first and the last point (the circumcircle rule);
/// - the convex hull: a disc contains every point exactly when it contains every hull
///   vertex, the enclosing circle, the farthest pair and the farthest distance from a
///   point are the hull's, and the farthest point from a line is a hull vertex, so
///   everything but the least-squares fit reads the hull alone;
/// - running moments for the least-squares fit ([`CircleMoments`]).
///
/// The enclosing circle and the farthest pair depend on the points alone, not on the
/// vehicle, so they are kept too. A point inside the hull changes only the moments
/// (constant time); one outside rebuilds the hull from its vertices and the point, and
/// the farthest pair and (if the point is outside it) the enclosing circle from the
/// hull (time in the hull's size).
#[derive(Debug, Clone, Default)]
pub struct TrackPoints {
    first: Option<DVec2>,
    last: Option<DVec2>,
    count: usize,
    hull: Vec<DVec2>,
    scratch: Vec<DVec2>,
    moments: CircleMoments,
    enclosing: Option<Circle>,
    farthest: Option<(DVec2, DVec2)>,
}

impl TrackPoints {
    /// No points.
    pub fn new() -> TrackPoints {
        TrackPoints::default()
    }

    /// The points of `points`, in order.
    pub fn from_points(points: &[DVec2]) -> TrackPoints {
        let mut t = TrackPoints::new();
        points.iter().for_each(|p| t.push(*p));
        t
    }

    /// Forgets every point (keeps the buffers).
    pub fn clear(&mut self) {
        self.first = None;
        self.last = None;
        self.count = 0;
        self.hull.clear();
        self.moments = CircleMoments::new();
        self.enclosing = None;
        self.farthest = None;
    }

    /// Adds a point.
    pub fn push(&mut self, p: DVec2) {
        self.first.get_or_insert(p);
        self.last = Some(p);
        self.count += 1;
        self.moments.push(p);
        if !self.hull_contains(p) {
            self.scratch.clear();
            self.scratch.extend_from_slice(&self.hull);
            self.scratch.push(p);
            self.hull = convex_hull(&self.scratch);
            self.farthest = farthest_pair(&self.hull);
            // A point inside the enclosing circle leaves it as it is.
            if self.enclosing.is_none_or(|c| c.center.distance(p) > c.radius) {
                self.enclosing = min_enclosing_circle(&self.hull);
            }
        }
    }

    /// Replaces the points by `points`, in order, all at once: what clearing and
    /// pushing each would give (to round-off: one hull of all the points, then its
    /// farthest pair and enclosing circle), in time `n log n` rather than up to `n`
    /// hull rebuilds.
    pub fn assign(&mut self, points: impl IntoIterator<Item = DVec2>) {
        self.clear();
        self.scratch.clear();
        for p in points {
            self.first.get_or_insert(p);
            self.last = Some(p);
            self.count += 1;
            self.moments.push(p);
            self.scratch.push(p);
        }
        if self.count > 0 {
            self.hull = convex_hull(&self.scratch);
            self.farthest = farthest_pair(&self.hull);
            self.enclosing = min_enclosing_circle(&self.hull);
        }
    }

    /// The smallest circle containing every point.
    pub fn enclosing_circle(&self) -> Option<Circle> {
        self.enclosing
    }

    /// The farthest pair of points, if at least [`FIT_MIN_OFFSET`] apart.
    pub fn farthest_pair(&self) -> Option<(DVec2, DVec2)> {
        self.farthest
    }

    /// Whether `p` is inside or on the hull (a hull of fewer than three vertices
    /// contains nothing: it is rebuilt, which is cheap at that size).
    fn hull_contains(&self, p: DVec2) -> bool {
        let h = &self.hull;
        h.len() >= 3 && (0..h.len()).all(|i| (h[(i + 1) % h.len()] - h[i]).perp_dot(p - h[i]) >= 0.0)
    }

    /// How many points.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The convex hull's vertices, counter-clockwise (the distinct points, when fewer
    /// than three or collinear).
    pub fn hull(&self) -> &[DVec2] {
        &self.hull
    }

    /// The first point.
    pub fn first(&self) -> Option<DVec2> {
        self.first
    }

    /// The last point.
    pub fn last(&self) -> Option<DVec2> {
        self.last
    }

    /// The running moments of every point.
    pub fn moments(&self) -> &CircleMoments {
        &self.moments
    }
}

/// What an estimate is made from: a track's points, the estimate's index in the track
/// and where the vehicle is.
#[derive(Debug, Clone, Copy)]
pub struct Sighting<'a> {
    /// The track's detected points (at least one).
    pub points: &'a TrackPoints,
    /// The estimate's index within its track, from 1 (`k`).
    pub k: u32,
    /// The vehicle's position, metres.
    pub position: DVec2,
    /// The vehicle's unit heading.
    pub heading: DVec2,
}

/// The core circle of `points` under `fit`.
fn core(fit: Fit, points: &TrackPoints) -> (Circle, CoreKind) {
    let hull = points.hull();
    let enclosing = || (points.enclosing_circle().expect("a track has a point"), CoreKind::Enclosing);
    match fit {
        Fit::None => enclosing(),
        Fit::Circumcircle => circumcircle_core(points).map(|c| (c, CoreKind::Circumcircle)).unwrap_or_else(enclosing),
        Fit::LeastSquares => match points.moments().fit() {
            Ok(c) => {
                let cover = hull.iter().map(|p| p.distance(c.center)).fold(c.radius, f64::max);
                (Circle::new(c.center, cover), CoreKind::LeastSquares)
            }
            Err(_) => enclosing(),
        },
    }
}

/// The circle through the first point, the last point and the point farthest from the
/// line through them, when those are well spaced and every track point lies inside.
fn circumcircle_core(points: &TrackPoints) -> Option<Circle> {
    let (a, b) = (points.first()?, points.last()?);
    let hull = points.hull();
    if a.distance(b) < FIT_MIN_SPACING {
        return None;
    }
    let axis = (b - a).normalize();
    let off = |p: DVec2| axis.perp_dot(p - a).abs();
    let m = *hull.iter().max_by(|p, q| off(**p).total_cmp(&off(**q)))?;
    if off(m) < FIT_MIN_OFFSET || m.distance(a) < FIT_MIN_SPACING || m.distance(b) < FIT_MIN_SPACING {
        return None;
    }
    let circle = circumcircle(a, b, m).ok()?;
    hull.iter().all(|p| p.distance(circle.center) <= circle.radius + FIT_CONTAIN_EPS).then_some(circle)
}

/// Hulls up to this size are searched pair by pair; larger ones by rotating calipers.
const BRUTE_FORCE_HULL: usize = 32;

/// The farthest pair of a hull's vertices (the farthest pair of the points), if at
/// least [`FIT_MIN_OFFSET`] apart.
fn farthest_pair(hull: &[DVec2]) -> Option<(DVec2, DVec2)> {
    let best = if hull.len() > BRUTE_FORCE_HULL { calipers(hull) } else { every_pair(hull) };
    best.filter(|(d, ..)| *d >= FIT_MIN_OFFSET * FIT_MIN_OFFSET).map(|(_, p, q)| (p, q))
}

/// The farthest pair by rotating calipers over a counter-clockwise convex polygon: for
/// each edge, the vertex farthest from its line (which only advances), in linear time.
fn calipers(h: &[DVec2]) -> Option<(f64, DVec2, DVec2)> {
    let n = h.len();
    let area = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let mut best: Option<(f64, DVec2, DVec2)> = None;
    let mut consider = |p: DVec2, q: DVec2| {
        let d = p.distance_squared(q);
        if best.is_none_or(|(b, ..)| d > b) {
            best = Some((d, p, q));
        }
    };
    let mut j = 1;
    for i in 0..n {
        let next = (i + 1) % n;
        // At most n steps in all: the antipodal vertex goes round once.
        let mut steps = 0;
        while steps < n && area(h[i], h[next], h[(j + 1) % n]) > area(h[i], h[next], h[j]) {
            j = (j + 1) % n;
            steps += 1;
        }
        consider(h[i], h[j]);
        consider(h[next], h[j]);
    }
    best
}

fn every_pair(points: &[DVec2]) -> Option<(f64, DVec2, DVec2)> {
    let mut best: Option<(f64, DVec2, DVec2)> = None;
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            let d = p.distance_squared(*q);
            if best.is_none_or(|(b, ..)| d > b) {
                best = Some((d, *p, *q));
            }
        }
    }
    best
}

/// The unit axis the centre slides along, pointing away from the vehicle at `x`
/// (flying along unit `heading`).
fn slide_axis(points: &TrackPoints, core: &Circle, kind: CoreKind, x: DVec2, heading: DVec2) -> DVec2 {
    if kind == CoreKind::Enclosing
        && let Some((p, q)) = points.farthest_pair()
    {
        let normal = (q - p).perp().normalize();
        let mid = (p + q) / 2.0;
        // The side of the chord away from the vehicle.
        return if normal.dot(mid - x) >= 0.0 { normal } else { -normal };
    }
    let away = core.center - x;
    let len = away.length();
    if len > 0.0 { away / len } else { heading }
}

/// The centre `c0 + t n` with the largest `t` for which the circle of radius `radius`
/// still contains every point of the hull `hull` (`radius` must be at least the core's).
fn slide(core: &Circle, radius: f64, hull: &[DVec2], axis: DVec2) -> DVec2 {
    let t = hull
        .iter()
        .map(|p| {
            let d = *p - core.center;
            let along = d.dot(axis);
            let across = d.perp_dot(axis);
            along + (radius * radius - across * across).max(0.0).sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    core.center + t.max(0.0) * axis
}

/// The `k`-th estimate of a sighting, for a vehicle with turning radius
/// `turn_radius` and `clearance` metres of inflation to come.
pub fn estimate(config: &EstimatorConfig, sighting: &Sighting<'_>, turn_radius: f64, clearance: f64) -> Estimate {
    let (core, core_kind) = core(config.fit, sighting.points);
    let floor = turn_radius - clearance;
    let radius = match core_kind {
        // A round obstacle whose shape is known is not inflated to the schedule.
        CoreKind::Circumcircle => core.radius.max(floor),
        _ => config.scheduled_radius(sighting.k).max(floor).max(core.radius),
    };
    with_radius(core, core_kind, radius, sighting)
}

/// The estimate of `core` (made by `core_kind` from the sighting's points) at
/// `radius`, slid away from the vehicle.
pub fn with_radius(core: Circle, core_kind: CoreKind, radius: f64, sighting: &Sighting<'_>) -> Estimate {
    let radius = radius.max(core.radius);
    let hull = sighting.points.hull();
    let axis = slide_axis(sighting.points, &core, core_kind, sighting.position, sighting.heading);
    let center = slide(&core, radius, hull, axis);
    Estimate { circle: Circle::new(center, radius), core, core_kind, k: sighting.k }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: scheduled radii are products of exact numbers
mod tests {
    use super::*;

    #[test]
    fn one_point_puts_the_point_on_the_near_side() {
        let points = TrackPoints::from_points(&[DVec2::new(10.0, 0.0)]);
        let seen = Sighting { points: &points, k: 1, position: DVec2::ZERO, heading: DVec2::X };
        let e = estimate(&EstimatorConfig::default(), &seen, 1.0, 2.0);
        assert!(e.circle.center.distance(DVec2::new(14.0, 0.0)) < 1e-12);
        assert_eq!(e.circle.radius, 4.0);
    }

    #[test]
    fn calipers_find_the_farthest_pair() {
        // Hulls of random clouds, large enough for the calipers: the same distance as
        // every pair.
        let mut state = 1u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [40usize, 200, 2000] {
            for _ in 0..20 {
                let pts: Vec<DVec2> = (0..n).map(|_| DVec2::new(next() * 10.0, next() * 3.0 - 1.5)).collect();
                let hull = convex_hull(&pts);
                let (a, b) = (calipers(&hull).unwrap(), every_pair(&hull).unwrap());
                assert!((a.0 - b.0).abs() <= 1e-12 * b.0, "{n}: {} vs {}", a.0, b.0);
            }
        }
    }

    #[test]
    fn track_points_match_the_whole_set() {
        // The kept hull, enclosing circle and farthest pair equal those of every point.
        let pts: Vec<DVec2> = (0..500)
            .map(|i| DVec2::new((i as f64 * 0.37).cos() * (5.0 + (i % 7) as f64 * 0.1), (i as f64 * 0.37).sin() * 5.0))
            .collect();
        let t = TrackPoints::from_points(&pts);
        let all = min_enclosing_circle(&pts).unwrap();
        let kept = t.enclosing_circle().unwrap();
        assert!(kept.center.distance(all.center) < 1e-12 && (kept.radius - all.radius).abs() < 1e-12);
        let hull = convex_hull(&pts);
        assert_eq!(t.hull(), &hull[..]);
        let (p, q) = t.farthest_pair().unwrap();
        assert!((p.distance(q) - every_pair(&pts).unwrap().0.sqrt()).abs() < 1e-12);
        assert_eq!((t.len(), t.first(), t.last()), (500, pts.first().copied(), pts.last().copied()));
        // Assigned all at once: the same hull, moments, ends and circles.
        let mut u = TrackPoints::from_points(&[DVec2::new(-50.0, 3.0)]);
        u.assign(pts.iter().copied());
        assert_eq!(u.hull(), t.hull());
        assert_eq!(u.moments(), t.moments());
        assert_eq!((u.len(), u.first(), u.last()), (t.len(), t.first(), t.last()));
        let (a, b) = (u.enclosing_circle().unwrap(), kept);
        assert!(a.center.distance(b.center) < 1e-12 && (a.radius - b.radius).abs() < 1e-12);
        let (p2, q2) = u.farthest_pair().unwrap();
        assert!((p2.distance(q2) - p.distance(q)).abs() < 1e-12);
        u.assign(std::iter::empty());
        assert!(u.is_empty() && u.hull().is_empty() && u.enclosing_circle().is_none());
    }

    #[test]
    fn growth_schedule() {
        let c = EstimatorConfig { r1: 2.0, growth: 2.0, r_max: 10.0, fit: Fit::None };
        assert_eq!([1, 2, 3, 4, 100].map(|k| c.scheduled_radius(k)), [2.0, 4.0, 8.0, 10.0, 10.0]);
        assert_eq!(EstimatorConfig::fixed(3.0).scheduled_radius(7), 3.0);
        assert!(EstimatorConfig { growth: 0.5, ..c }.validate().is_err());
        assert!(EstimatorConfig { r_max: 1.0, ..c }.validate().is_err());
    }

    #[test]
    fn two_points_slide_across_their_chord() {
        // A wall seen at two points across the heading: the centre goes behind it.
        let pts = [DVec2::new(10.0, -1.0), DVec2::new(10.0, 1.0)];
        let points = TrackPoints::from_points(&pts);
        let seen = Sighting { points: &points, k: 2, position: DVec2::ZERO, heading: DVec2::X };
        let e = estimate(&EstimatorConfig::default(), &seen, 1.0, 2.0);
        assert!(e.contains_all(&pts));
        assert!(e.circle.center.x > 10.0 && e.circle.center.y.abs() < 1e-12);
        assert_eq!(e.circle.radius, 6.0);
    }
}
