//! Poses and circles.

use glam::DVec2;

use crate::angle::{Turn, direction};
use crate::error::{GeometryError, check_finite, check_radius};

/// A position in the plane (metres) and a heading (radians, counter-clockwise from +x).
///
/// The heading is kept as given, not wrapped, so that headings along a path are
/// continuous; compare headings with [`Pose::heading_error`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, metres.
    pub position: DVec2,
    /// Heading, radians counter-clockwise from +x.
    pub heading: f64,
}

impl Pose {
    /// A pose at `(x, y)` metres with `heading` radians.
    ///
    /// ```
    /// let p = geometry::Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    /// assert!((p.direction().y - 1.0).abs() < 1e-15);
    /// ```
    pub fn new(x: f64, y: f64, heading: f64) -> Pose {
        Pose { position: DVec2::new(x, y), heading }
    }

    /// A pose at `position` with `heading`.
    pub fn from_position(position: DVec2, heading: f64) -> Pose {
        Pose { position, heading }
    }

    /// The unit vector of the heading.
    #[inline]
    pub fn direction(&self) -> DVec2 {
        direction(self.heading)
    }

    /// Checks that the coordinates and heading are finite.
    pub fn validate(&self) -> Result<(), GeometryError> {
        check_finite("x", self.position.x)?;
        check_finite("y", self.position.y)?;
        check_finite("heading", self.heading)
    }

    /// The smallest angle, in `[0, π]`, between this heading and `other`'s.
    pub fn heading_error(&self, other: &Pose) -> f64 {
        let a = self.direction();
        let b = other.direction();
        a.perp_dot(b).atan2(a.dot(b)).abs()
    }

    /// The turning circle of radius `radius` the vehicle would fly turning `turn`.
    pub fn turning_circle(&self, radius: f64, turn: Turn) -> DirectedCircle {
        DirectedCircle::through(self.position, self.direction(), radius, turn)
    }
}

/// A circle in the plane, no direction: an obstacle, an estimate, a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre, metres.
    pub center: DVec2,
    /// Radius, metres (non-negative).
    pub radius: f64,
}

impl Circle {
    /// A circle of `radius` metres about `center`.
    pub fn new(center: DVec2, radius: f64) -> Circle {
        Circle { center, radius }
    }

    /// Whether `point` is inside or on the circle, allowing `tolerance` metres.
    pub fn contains(&self, point: DVec2, tolerance: f64) -> bool {
        self.center.distance(point) <= self.radius + tolerance
    }

    /// This circle with a direction of travel.
    pub fn directed(&self, turn: Turn) -> DirectedCircle {
        DirectedCircle { center: self.center, radius: self.radius, turn }
    }
}

/// A circle travelled in one direction: a turning circle of the vehicle or an
/// obstacle's avoidance circle followed clockwise or counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectedCircle {
    /// Centre, metres.
    pub center: DVec2,
    /// Radius, metres (positive).
    pub radius: f64,
    /// The direction of travel along the circle.
    pub turn: Turn,
}

impl DirectedCircle {
    /// A directed circle; the radius must be finite and positive.
    pub fn new(center: DVec2, radius: f64, turn: Turn) -> Result<DirectedCircle, GeometryError> {
        check_radius(radius)?;
        check_finite("center.x", center.x)?;
        check_finite("center.y", center.y)?;
        Ok(DirectedCircle { center, radius, turn })
    }

    /// The circle of `radius` on which a vehicle at `point` flying along unit
    /// `direction` turns `turn`.
    #[inline]
    pub fn through(point: DVec2, direction: DVec2, radius: f64, turn: Turn) -> DirectedCircle {
        DirectedCircle { center: point + turn.sign() * radius * direction.perp(), radius, turn }
    }

    /// The point of the circle where travel has unit direction `direction`.
    #[inline]
    pub fn point_with_direction(&self, direction: DVec2) -> DVec2 {
        self.center - self.turn.sign() * self.radius * direction.perp()
    }

    /// The unit direction of travel at `point` (taken as on the circle).
    #[inline]
    pub fn direction_at(&self, point: DVec2) -> DVec2 {
        self.turn.sign() * ((point - self.center) / self.radius).perp()
    }

    /// The same circle, undirected.
    pub fn circle(&self) -> Circle {
        Circle { center: self.center, radius: self.radius }
    }
}
