//! Circles from points: through three points, least squares over many, and the
//! smallest circle enclosing a set.

use glam::DVec2;

use crate::error::GeometryError;
use crate::pose::Circle;

/// Points closer than this, relative to the spread of the points, are duplicates.
///
/// Distances carry round-off of ~1e-16 of the coordinates; two points 1e-12 of the
/// spread apart are indistinguishable for any fit that follows.
const DUPLICATE_EPS: f64 = 1e-12;

/// The sine of the angle at which three points count as collinear. At 1e-12 the
/// circumradius would exceed ~1e12 times the points' spread: no finite circle a
/// planner could use.
const COLLINEAR_EPS: f64 = 1e-12;

/// The circle through three points.
///
/// # Errors
/// [`GeometryError::DuplicatePoints`] when two points coincide,
/// [`GeometryError::CollinearPoints`] when the three lie on a line;
/// [`GeometryError::NonFinite`] for a NaN or infinite coordinate.
///
/// ```
/// use glam::DVec2;
/// let c = geometry::circumcircle(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0), DVec2::new(-1.0, 0.0))?;
/// assert!(c.center.length() < 1e-15 && (c.radius - 1.0).abs() < 1e-15);
/// # Ok::<(), geometry::GeometryError>(())
/// ```
pub fn circumcircle(a: DVec2, b: DVec2, c: DVec2) -> Result<Circle, GeometryError> {
    for (what, p) in [("a", a), ("b", b), ("c", c)] {
        if !p.is_finite() {
            return Err(GeometryError::NonFinite { what, value: if p.x.is_finite() { p.y } else { p.x } });
        }
    }
    let ab = b - a;
    let ac = c - a;
    let bc = c - b;
    let spread = ab.length().max(ac.length()).max(bc.length());
    let min_side = ab.length().min(ac.length()).min(bc.length());
    if spread == 0.0 || min_side <= DUPLICATE_EPS * spread {
        return Err(GeometryError::DuplicatePoints);
    }
    let cross = ab.perp_dot(ac);
    if cross.abs() <= COLLINEAR_EPS * ab.length() * ac.length() {
        return Err(GeometryError::CollinearPoints);
    }
    // Centre relative to `a` (small numbers, no cancellation against the absolute
    // coordinates).
    let (b2, c2) = (ab.length_squared(), ac.length_squared());
    let offset = DVec2::new(ac.y * b2 - ab.y * c2, ab.x * c2 - ac.x * b2) / (2.0 * cross);
    Ok(Circle::new(a + offset, offset.length()))
}

/// A least-squares circle through `points` (Taubin's algebraic fit), computed on
/// coordinates centred on the points' mean and scaled by their spread, so that it is
/// as accurate far from the origin as near it.
///
/// Exact for points on a circle; for noisy points its centre and radius are within
/// the noise. Its radius is the fit's own, not raised to cover the points.
///
/// # Errors
/// [`GeometryError::TooFewPoints`] below three points,
/// [`GeometryError::DuplicatePoints`] when all points coincide,
/// [`GeometryError::CollinearPoints`] when they lie on a line (no finite circle),
/// [`GeometryError::NonFinite`] for a NaN or infinite coordinate.
pub fn fit_circle(points: &[DVec2]) -> Result<Circle, GeometryError> {
    if points.len() < 3 {
        return Err(GeometryError::TooFewPoints { needed: 3, got: points.len() });
    }
    if let Some(p) = points.iter().find(|p| !p.is_finite()) {
        return Err(GeometryError::NonFinite { what: "point", value: if p.x.is_finite() { p.y } else { p.x } });
    }
    let n = points.len() as f64;
    let mean = points.iter().copied().sum::<DVec2>() / n;
    let scale = points.iter().map(|p| (*p - mean).length()).fold(0.0, f64::max);
    if scale == 0.0 {
        return Err(GeometryError::DuplicatePoints);
    }
    // Moments of the centred, scaled points.
    let (mut mxx, mut myy, mut mxy, mut mxz, mut myz, mut mzz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let q = (*p - mean) / scale;
        let z = q.length_squared();
        mxx += q.x * q.x;
        myy += q.y * q.y;
        mxy += q.x * q.y;
        mxz += q.x * z;
        myz += q.y * z;
        mzz += z * z;
    }
    let m = Moments { mxx: mxx / n, myy: myy / n, mxy: mxy / n, mxz: mxz / n, myz: myz / n, mzz: mzz / n };
    let c = taubin(&m)?;
    Ok(Circle::new(mean + c.center * scale, c.radius * scale))
}

/// Second, third and fourth moments of points centred on their mean (and scaled), `z`
/// standing for `x² + y²`: all Taubin's fit needs.
#[derive(Debug, Clone, Copy)]
struct Moments {
    mxx: f64,
    myy: f64,
    mxy: f64,
    mxz: f64,
    myz: f64,
    mzz: f64,
}

/// Taubin's fit from the centred, scaled moments: the circle in those coordinates.
fn taubin(m: &Moments) -> Result<Circle, GeometryError> {
    let Moments { mxx, myy, mxy, mxz, myz, mzz } = *m;
    let mz = mxx + myy;
    let cov_xy = mxx * myy - mxy * mxy;
    // Collinear points have a rank-one scatter matrix.
    if cov_xy.abs() <= COLLINEAR_EPS * mz * mz {
        return Err(GeometryError::CollinearPoints);
    }
    let var_z = mzz - mz * mz;
    // Taubin's characteristic polynomial, whose smallest non-negative root is the
    // eigenvalue of the fit; Newton from zero reaches it monotonically.
    let a3 = 4.0 * mz;
    let a2 = -3.0 * mz * mz - mzz;
    let a1 = var_z * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz;
    let a0 = mxz * (mxz * myy - myz * mxy) + myz * (myz * mxx - mxz * mxy) - var_z * cov_xy;
    let (mut x, mut y) = (0.0f64, a0);
    for _ in 0..100 {
        let dy = a1 + x * (2.0 * a2 + 3.0 * a3 * x);
        if dy == 0.0 {
            break;
        }
        let x_new = x - y / dy;
        // Converged when the step no longer moves the root.
        if !x_new.is_finite() || (x_new - x).abs() <= f64::EPSILON * x.abs() {
            break;
        }
        let y_new = a0 + x_new * (a1 + x_new * (a2 + x_new * a3));
        if y_new.abs() >= y.abs() {
            break;
        }
        x = x_new;
        y = y_new;
    }
    let det = x * x - x * mz + cov_xy;
    if det.abs() <= COLLINEAR_EPS * mz * mz {
        return Err(GeometryError::CollinearPoints);
    }
    let cx = (mxz * (myy - x) - myz * mxy) / det / 2.0;
    let cy = (myz * (mxx - x) - mxz * mxy) / det / 2.0;
    let center = DVec2::new(cx, cy);
    let radius = (center.length_squared() + mz).sqrt();
    if !radius.is_finite() {
        return Err(GeometryError::CollinearPoints);
    }
    Ok(Circle::new(center, radius))
}

/// Running sums for Taubin's fit, so that a growing point set is fitted in constant
/// time per point: the same fit as [`fit_circle`] (to round-off), from sums of the
/// points' offsets from the first point (small numbers, so the centring does not
/// cancel against absolute coordinates).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CircleMoments {
    origin: DVec2,
    n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    syy: f64,
    sxy: f64,
    sxw: f64,
    syw: f64,
    sww: f64,
}

impl CircleMoments {
    /// No points.
    pub fn new() -> CircleMoments {
        CircleMoments::default()
    }

    /// Adds a point.
    pub fn push(&mut self, p: DVec2) {
        if self.n == 0.0 {
            self.origin = p;
        }
        let d = p - self.origin;
        let w = d.length_squared();
        self.n += 1.0;
        self.sx += d.x;
        self.sy += d.y;
        self.sxx += d.x * d.x;
        self.syy += d.y * d.y;
        self.sxy += d.x * d.y;
        self.sxw += d.x * w;
        self.syw += d.y * w;
        self.sww += w * w;
    }

    /// How many points.
    pub fn count(&self) -> usize {
        self.n as usize
    }

    /// Taubin's fit of the points so far.
    ///
    /// # Errors
    /// As [`fit_circle`]: too few, coincident or collinear points, or a non-finite sum.
    pub fn fit(&self) -> Result<Circle, GeometryError> {
        let n = self.n;
        if n < 3.0 {
            return Err(GeometryError::TooFewPoints { needed: 3, got: self.count() });
        }
        if !(self.sww.is_finite() && self.sxw.is_finite() && self.syw.is_finite()) {
            return Err(GeometryError::NonFinite { what: "moment", value: self.sww });
        }
        // Central moments from the sums: with e = d - mean and w = |d|^2,
        // z = |e|^2 = mz + (w - W) - 2 mean·e.
        let (mx, my) = (self.sx / n, self.sy / n);
        let mxx = self.sxx / n - mx * mx;
        let myy = self.syy / n - my * my;
        let mxy = self.sxy / n - mx * my;
        let big_w = (self.sxx + self.syy) / n;
        let xw = self.sxw / n - mx * big_w;
        let yw = self.syw / n - my * big_w;
        let mxz = xw - 2.0 * (mx * mxx + my * mxy);
        let myz = yw - 2.0 * (mx * mxy + my * myy);
        let mz = mxx + myy;
        let var_w = self.sww / n - big_w * big_w;
        let me2 = mx * mx * mxx + 2.0 * mx * my * mxy + my * my * myy;
        let mzz = mz * mz + var_w + 4.0 * me2 - 4.0 * (mx * xw + my * yw);
        if mz.is_nan() || mz <= 0.0 {
            return Err(GeometryError::DuplicatePoints);
        }
        // Scaled to unit RMS spread, as fit_circle scales to unit spread.
        let s = mz.sqrt();
        let (s2, s3, s4) = (s * s, s * s * s, s * s * s * s);
        let m = Moments { mxx: mxx / s2, myy: myy / s2, mxy: mxy / s2, mxz: mxz / s3, myz: myz / s3, mzz: mzz / s4 };
        let c = taubin(&m)?;
        Ok(Circle::new(self.origin + DVec2::new(mx, my) + c.center * s, c.radius * s))
    }
}

/// The smallest circle containing every point of `points` (Welzl's construction,
/// iterative, on a fixed-seed shuffle of the points: expected linear time and a
/// deterministic answer).
///
/// One point gives a circle of radius zero; an empty slice gives `None`.
pub fn min_enclosing_circle(points: &[DVec2]) -> Option<Circle> {
    // Welzl's expected linear time needs the points in random order: points along a
    // sensor sweep come sorted, the worst case. A fixed-seed shuffle keeps it
    // deterministic (the circle is unique; only the work depends on the order).
    let mut shuffled = points.to_vec();
    let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ points.len() as u64;
    for i in (1..shuffled.len()).rev() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        shuffled.swap(i, (state % (i as u64 + 1)) as usize);
    }
    welzl(&shuffled)
}

fn welzl(points: &[DVec2]) -> Option<Circle> {
    let (&first, rest) = points.split_first()?;
    let mut circle = Circle::new(first, 0.0);
    for (i, &p) in rest.iter().enumerate() {
        if encloses(&circle, p) {
            continue;
        }
        // p is on the boundary of the circle of points[..=i+1].
        circle = Circle::new(p, 0.0);
        for (j, &q) in points[..=i].iter().enumerate() {
            if encloses(&circle, q) {
                continue;
            }
            circle = diameter_circle(p, q);
            for &w in &points[..j] {
                if !encloses(&circle, w) {
                    circle = circle_on_three(p, q, w);
                }
            }
        }
    }
    Some(circle)
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain);
/// collinear and repeated points are dropped. Fewer than three distinct points come
/// back as they are (sorted).
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 {
                let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                if (b - a).perp_dot(p - b) <= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Containment with a relative slack for round-off, so that boundary points computed
/// from the circle itself count as inside.
fn encloses(circle: &Circle, p: DVec2) -> bool {
    circle.center.distance(p) <= circle.radius * (1.0 + 1e-12) + 1e-12
}

fn diameter_circle(a: DVec2, b: DVec2) -> Circle {
    Circle::new((a + b) / 2.0, a.distance(b) / 2.0)
}

/// The smallest circle with `a`, `b`, `c` on or inside it and `a`, `b` on it: the
/// circumcircle, or for (near-)collinear points the circle on the farthest pair.
fn circle_on_three(a: DVec2, b: DVec2, c: DVec2) -> Circle {
    match circumcircle(a, b, c) {
        Ok(circle) => circle,
        Err(_) => {
            let pairs = [(a, b), (a, c), (b, c)];
            let (p, q) =
                pairs.into_iter().max_by(|x, y| x.0.distance(x.1).total_cmp(&y.0.distance(y.1))).expect("three pairs");
            diameter_circle(p, q)
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: zero lengths, snapped angles
mod tests {
    use super::*;
    use crate::angle::direction;

    #[test]
    fn circumcircle_far_from_origin() {
        let c0 = DVec2::new(1e6, -3e5);
        let pts = [0.1, 2.0, 4.0].map(|a| c0 + 7.5 * direction(a));
        let c = circumcircle(pts[0], pts[1], pts[2]).unwrap();
        assert!(c.center.distance(c0) < 1e-8);
        assert!((c.radius - 7.5).abs() < 1e-8);
    }

    #[test]
    fn circumcircle_degenerate_inputs_are_typed() {
        let a = DVec2::new(1.0, 2.0);
        assert_eq!(circumcircle(a, a, DVec2::ZERO), Err(GeometryError::DuplicatePoints));
        assert_eq!(circumcircle(a, a, a), Err(GeometryError::DuplicatePoints));
        assert_eq!(
            circumcircle(DVec2::ZERO, DVec2::new(1.0, 1.0), DVec2::new(3.0, 3.0)),
            Err(GeometryError::CollinearPoints)
        );
        assert!(matches!(circumcircle(DVec2::NAN, a, DVec2::ZERO), Err(GeometryError::NonFinite { .. })));
    }

    #[test]
    fn fit_is_exact_on_a_circle_and_rejects_lines() {
        let c0 = DVec2::new(-40.0, 12.0);
        let pts: Vec<DVec2> = (0..7).map(|i| c0 + 3.0 * direction(0.2 * i as f64)).collect();
        let c = fit_circle(&pts).unwrap();
        assert!(c.center.distance(c0) < 1e-9, "{:?}", c);
        assert!((c.radius - 3.0).abs() < 1e-9);
        let line: Vec<DVec2> = (0..5).map(|i| DVec2::new(i as f64, 2.0 * i as f64)).collect();
        assert_eq!(fit_circle(&line), Err(GeometryError::CollinearPoints));
        assert_eq!(fit_circle(&[DVec2::ONE; 4]), Err(GeometryError::DuplicatePoints));
        assert_eq!(fit_circle(&[DVec2::ONE, DVec2::ZERO]), Err(GeometryError::TooFewPoints { needed: 3, got: 2 }));
    }

    #[test]
    fn hull_of_a_square_with_inner_points() {
        let pts = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::ONE, DVec2::new(0.0, 1.0), DVec2::splat(0.5)];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        // Counter-clockwise.
        let area: f64 = (0..4).map(|i| h[i].perp_dot(h[(i + 1) % 4])).sum();
        assert!((area - 2.0).abs() < 1e-15);
    }

    #[test]
    fn enclosing_circle_of_a_sorted_arc_is_fast_and_exact() {
        // 20,000 points along an arc, in order: the worst order for plain Welzl.
        let c0 = DVec2::new(5.0, -2.0);
        let pts: Vec<DVec2> = (0..20_000).map(|i| c0 + 10.0 * direction(i as f64 * 1e-4)).collect();
        let c = min_enclosing_circle(&pts).unwrap();
        let chord = pts[0].distance(pts[pts.len() - 1]);
        assert!((c.radius - chord / 2.0).abs() < 1e-9, "{} vs {}", c.radius, chord / 2.0);
        assert!(pts.iter().all(|p| c.center.distance(*p) <= c.radius * (1.0 + 1e-9)));
    }

    #[test]
    fn enclosing_circle_small_cases() {
        assert!(min_enclosing_circle(&[]).is_none());
        let one = min_enclosing_circle(&[DVec2::ONE]).unwrap();
        assert_eq!(one.radius, 0.0);
        let two = min_enclosing_circle(&[DVec2::ZERO, DVec2::new(2.0, 0.0)]).unwrap();
        assert!((two.radius - 1.0).abs() < 1e-15 && two.center.distance(DVec2::X) < 1e-15);
        // An obtuse triangle: the circle on its longest side, not its circumcircle.
        let t = [DVec2::ZERO, DVec2::new(4.0, 0.0), DVec2::new(2.0, 0.5)];
        let c = min_enclosing_circle(&t).unwrap();
        assert!((c.radius - 2.0).abs() < 1e-12);
        // Collinear points.
        let l = [DVec2::ZERO, DVec2::new(1.0, 1.0), DVec2::new(3.0, 3.0), DVec2::new(2.0, 2.0)];
        let c = min_enclosing_circle(&l).unwrap();
        assert!((c.radius - 18f64.sqrt() / 2.0).abs() < 1e-12);
    }
}
