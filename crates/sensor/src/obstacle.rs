//! One obstacle: its exact footprint, its parry2d shape, its bounding box and its
//! minimum enclosing circle.

use geometry::{Circle, DVec2, Segment, min_enclosing_circle};
use parry2d_f64::math::Pose as ParryPose;
use parry2d_f64::query::Ray;
use parry2d_f64::shape::SharedShape;

use crate::error::{SensorError, finite, positive};
use crate::polygon::Polygon;

/// What an obstacle was built as (for reports and plots; the geometry is in its
/// [`Footprint`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObstacleKind {
    /// A disc.
    Circle,
    /// A rectangle, possibly rotated.
    Rectangle,
    /// A convex polygon.
    ConvexPolygon,
    /// A simple polygon that need not be convex (L and U shapes among them).
    Polygon,
}

/// The exact region an obstacle covers, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Footprint {
    /// A disc.
    Circle(Circle),
    /// A simple polygon (rectangles and convex polygons too).
    Polygon(Polygon),
}

/// An obstacle in the plane. Immutable; build a new one to move it.
#[derive(Clone)]
pub struct Obstacle {
    kind: ObstacleKind,
    footprint: Footprint,
    shape: SharedShape,
    pose: ParryPose,
    aabb: (DVec2, DVec2),
    enclosing: Circle,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle").field("kind", &self.kind).field("footprint", &self.footprint).finish()
    }
}

fn rotate(v: DVec2, angle: f64) -> DVec2 {
    // libm, not the platform's sin and cos, so that rotated obstacles are bit-identical
    // on every platform.
    let (s, c) = (libm::sin(angle), libm::cos(angle));
    DVec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

impl Obstacle {
    /// A disc of `radius` metres about `center`.
    ///
    /// # Errors
    /// [`SensorError`] for a non-positive radius or a non-finite centre.
    pub fn circle(center: DVec2, radius: f64) -> Result<Obstacle, SensorError> {
        positive("circle radius", radius)?;
        finite("circle center x", center.x)?;
        finite("circle center y", center.y)?;
        let circle = Circle::new(center, radius);
        Ok(Obstacle {
            kind: ObstacleKind::Circle,
            footprint: Footprint::Circle(circle),
            shape: SharedShape::ball(radius),
            pose: ParryPose::from_translation(center),
            aabb: (center - DVec2::splat(radius), center + DVec2::splat(radius)),
            enclosing: circle,
        })
    }

    /// A `width` x `height` metre rectangle centred on `center`, rotated by `rotation`
    /// radians counter-clockwise.
    ///
    /// # Errors
    /// [`SensorError`] for a non-positive size or non-finite centre or rotation.
    pub fn rectangle(center: DVec2, width: f64, height: f64, rotation: f64) -> Result<Obstacle, SensorError> {
        positive("rectangle width", width)?;
        positive("rectangle height", height)?;
        finite("rectangle rotation", rotation)?;
        let (hw, hh) = (width / 2.0, height / 2.0);
        let corners = [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)]
            .map(|(x, y)| center + rotate(DVec2::new(x, y), rotation))
            .to_vec();
        let mut obstacle = Obstacle::from_polygon(Polygon::new(corners)?)?;
        obstacle.kind = ObstacleKind::Rectangle;
        Ok(obstacle)
    }

    /// A convex polygon through `vertices` (either orientation).
    ///
    /// # Errors
    /// [`SensorError::InvalidPolygon`] if the polygon is not simple or not convex.
    pub fn convex_polygon(vertices: Vec<DVec2>) -> Result<Obstacle, SensorError> {
        let polygon = Polygon::new(vertices)?;
        if !polygon.is_convex() {
            return Err(SensorError::InvalidPolygon { reason: "the polygon is not convex" });
        }
        Obstacle::from_polygon(polygon)
    }

    /// A simple polygon through `vertices`, convex or not.
    ///
    /// # Errors
    /// [`SensorError::InvalidPolygon`] if it is not simple or has zero area.
    pub fn polygon(vertices: Vec<DVec2>) -> Result<Obstacle, SensorError> {
        Obstacle::from_polygon(Polygon::new(vertices)?)
    }

    /// An L shape: an `arms.width` x `arms.height` box with the upper-right part
    /// removed, arms `arms.thickness` thick, its bounding box centred on `arms.center`,
    /// then rotated by `arms.rotation`.
    ///
    /// # Errors
    /// [`SensorError`] for non-positive sizes or a thickness not below both sides.
    pub fn l_shape(arms: Arms) -> Result<Obstacle, SensorError> {
        arm_sizes(arms.width, arms.height, arms.thickness)?;
        let (hw, hh, t) = (arms.width / 2.0, arms.height / 2.0, arms.thickness);
        arms.place(&[(-hw, -hh), (hw, -hh), (hw, -hh + t), (-hw + t, -hh + t), (-hw + t, hh), (-hw, hh)])
    }

    /// A U shape: an `arms.width` x `arms.height` box with a pocket open towards
    /// local +y (before rotation), walls `arms.thickness` thick, its bounding box
    /// centred on `arms.center`.
    ///
    /// # Errors
    /// [`SensorError`] for non-positive sizes or walls that leave no pocket.
    pub fn u_shape(arms: Arms) -> Result<Obstacle, SensorError> {
        arm_sizes(arms.width / 2.0, arms.height, arms.thickness)?;
        let (hw, hh, t) = (arms.width / 2.0, arms.height / 2.0, arms.thickness);
        arms.place(&[
            (-hw, -hh),
            (hw, -hh),
            (hw, hh),
            (hw - t, hh),
            (hw - t, -hh + t),
            (-hw + t, -hh + t),
            (-hw + t, hh),
            (-hw, hh),
        ])
    }

    fn from_polygon(polygon: Polygon) -> Result<Obstacle, SensorError> {
        let vertices = polygon.vertices().to_vec();
        let (kind, shape) = if polygon.is_convex() {
            let shape = SharedShape::convex_polyline(vertices.clone())
                .ok_or(SensorError::InvalidPolygon { reason: "parry could not build the convex polygon" })?;
            (ObstacleKind::ConvexPolygon, shape)
        } else {
            let n = vertices.len() as u32;
            let indices = (0..n).map(|i| [i, (i + 1) % n]).collect();
            (ObstacleKind::Polygon, SharedShape::polyline(vertices.clone(), Some(indices)))
        };
        let (lo, hi) = polygon.aabb();
        let enclosing = min_enclosing_circle(&vertices).expect("a polygon has vertices");
        Ok(Obstacle {
            kind,
            footprint: Footprint::Polygon(polygon),
            shape,
            pose: ParryPose::identity(),
            aabb: (lo, hi),
            enclosing,
        })
    }

    /// This obstacle scaled by `scale` and rotated by `rotation` radians about the
    /// centre of its enclosing circle, then moved by `translation` metres: the jitter
    /// of a scene variant.
    ///
    /// # Errors
    /// [`SensorError`] for a non-positive scale or non-finite inputs.
    pub fn transformed(&self, translation: DVec2, rotation: f64, scale: f64) -> Result<Obstacle, SensorError> {
        positive("scale", scale)?;
        finite("rotation", rotation)?;
        finite("translation x", translation.x)?;
        finite("translation y", translation.y)?;
        let pivot = self.enclosing.center;
        let map = |v: DVec2| pivot + translation + rotate((v - pivot) * scale, rotation);
        match &self.footprint {
            Footprint::Circle(c) => Obstacle::circle(map(c.center), c.radius * scale),
            Footprint::Polygon(p) => {
                let mut moved = Obstacle::from_polygon(p.mapped(map)?)?;
                if self.kind == ObstacleKind::Rectangle {
                    moved.kind = ObstacleKind::Rectangle;
                }
                Ok(moved)
            }
        }
    }

    /// What the obstacle was built as.
    pub fn kind(&self) -> ObstacleKind {
        self.kind
    }

    /// The exact region it covers.
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// Its parry2d shape and the pose that places it in the world.
    pub fn shape(&self) -> (&SharedShape, &ParryPose) {
        (&self.shape, &self.pose)
    }

    /// Axis-aligned bounding box, `(min, max)` corners, metres.
    pub fn aabb(&self) -> (DVec2, DVec2) {
        self.aabb
    }

    /// The smallest circle containing the obstacle (the known-map baseline's circle
    /// for non-circular obstacles).
    pub fn enclosing_circle(&self) -> Circle {
        self.enclosing
    }

    /// Whether `p` is inside or on the boundary.
    pub fn contains(&self, p: DVec2) -> bool {
        match &self.footprint {
            Footprint::Circle(c) => c.center.distance(p) <= c.radius,
            Footprint::Polygon(poly) => poly.contains(p),
        }
    }

    /// Signed distance from `p` to the boundary: positive outside, negative inside,
    /// metres.
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        match &self.footprint {
            Footprint::Circle(c) => c.center.distance(p) - c.radius,
            Footprint::Polygon(poly) => {
                let d = poly.boundary_distance(p);
                if poly.contains(p) { -d } else { d }
            }
        }
    }

    /// Distance from `p` to the solid obstacle (zero inside), metres.
    pub fn distance_to_point(&self, p: DVec2) -> f64 {
        self.signed_distance(p).max(0.0)
    }

    /// Exact distance from a path segment (line or arc) to the solid obstacle, zero
    /// when they touch or overlap, metres.
    pub fn distance_to_segment(&self, segment: &Segment) -> f64 {
        match &self.footprint {
            Footprint::Circle(c) => segment.clearance_to_circle(c).max(0.0),
            Footprint::Polygon(poly) => poly.distance_to_segment(segment),
        }
    }

    /// Exact distance between two solid obstacles, metres.
    pub fn distance_to_obstacle(&self, other: &Obstacle) -> f64 {
        use Footprint::{Circle as C, Polygon as P};
        match (&self.footprint, &other.footprint) {
            (C(a), C(b)) => (a.center.distance(b.center) - a.radius - b.radius).max(0.0),
            (C(c), P(p)) | (P(p), C(c)) => (p.distance_to_point(c.center) - c.radius).max(0.0),
            (P(a), P(b)) => a.distance_to_polygon(b),
        }
    }

    /// The first hit of the ray from `origin` along unit `direction` within `max_range`
    /// metres: distance and outward unit normal. A ray starting inside hits at 0.
    pub fn cast_ray(&self, origin: DVec2, direction: DVec2, max_range: f64) -> Option<(f64, DVec2)> {
        let ray = Ray::new(origin, direction);
        if self.contains(origin) {
            return Some((0.0, -direction));
        }
        let hit = self.shape.cast_ray_and_get_normal(&self.pose, &ray, max_range, true)?;
        Some((hit.time_of_impact, hit.normal))
    }

    /// Distance along the ray to the first hit, for the BVH's leaf test.
    pub(crate) fn ray_distance(&self, ray: &Ray, max_range: f64) -> Option<f64> {
        if self.contains(ray.origin) {
            return Some(0.0);
        }
        self.shape.cast_ray(&self.pose, ray, max_range, true)
    }
}

/// The size and placement of an L or U shape ([`Obstacle::l_shape`],
/// [`Obstacle::u_shape`]), metres and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arms {
    /// The centre of the bounding box.
    pub center: DVec2,
    /// The bounding box's width along local x.
    pub width: f64,
    /// The bounding box's height along local y.
    pub height: f64,
    /// How thick each arm or wall is.
    pub thickness: f64,
    /// The rotation about `center`, counter-clockwise.
    pub rotation: f64,
}

impl Arms {
    /// The simple polygon through `local` vertices, rotated and moved to the centre.
    fn place(&self, local: &[(f64, f64)]) -> Result<Obstacle, SensorError> {
        Obstacle::polygon(local.iter().map(|&(x, y)| self.center + rotate(DVec2::new(x, y), self.rotation)).collect())
    }
}

fn arm_sizes(width: f64, height: f64, thickness: f64) -> Result<(), SensorError> {
    positive("shape width", width)?;
    positive("shape height", height)?;
    positive("shape thickness", thickness)?;
    if thickness >= width.min(height) {
        return Err(SensorError::InvalidPolygon { reason: "thickness must be below the width and height of the arms" });
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use super::*;

    #[test]
    fn rectangle_footprint_and_enclosing_circle() {
        let r = Obstacle::rectangle(DVec2::new(1.0, 2.0), 4.0, 2.0, 0.3).unwrap();
        assert_eq!(r.kind(), ObstacleKind::Rectangle);
        let c = r.enclosing_circle();
        assert!(c.center.distance(DVec2::new(1.0, 2.0)) < 1e-12);
        assert!((c.radius - 5f64.sqrt()).abs() < 1e-12);
        assert!(r.contains(DVec2::new(1.0, 2.0)));
    }

    #[test]
    fn l_and_u_are_non_convex() {
        let l = Obstacle::l_shape(Arms { center: DVec2::ZERO, width: 4.0, height: 4.0, thickness: 1.0, rotation: 0.0 })
            .unwrap();
        let u = Obstacle::u_shape(Arms { center: DVec2::ZERO, width: 6.0, height: 4.0, thickness: 1.0, rotation: 0.0 })
            .unwrap();
        assert_eq!(l.kind(), ObstacleKind::Polygon);
        assert_eq!(u.kind(), ObstacleKind::Polygon);
        // The U's pocket is free; its floor is not.
        assert!(!u.contains(DVec2::new(0.0, 1.0)));
        assert!(u.contains(DVec2::new(0.0, -1.5)));
        assert!(!l.contains(DVec2::new(1.0, 1.0)));
        assert!(
            Obstacle::u_shape(Arms { center: DVec2::ZERO, width: 2.0, height: 4.0, thickness: 1.0, rotation: 0.0 })
                .is_err()
        );
    }

    #[test]
    fn bad_sizes_are_errors() {
        assert!(Obstacle::circle(DVec2::ZERO, 0.0).is_err());
        assert!(Obstacle::circle(DVec2::ZERO, f64::NAN).is_err());
        assert!(Obstacle::rectangle(DVec2::ZERO, -1.0, 1.0, 0.0).is_err());
        assert!(Obstacle::convex_polygon(vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::new(0.5, 0.2)]).is_err());
    }

    #[test]
    fn transformed_keeps_shape() {
        let r = Obstacle::rectangle(DVec2::ZERO, 2.0, 1.0, 0.0).unwrap();
        let t = r.transformed(DVec2::new(5.0, 0.0), FRAC_PI_2, 2.0).unwrap();
        assert_eq!(t.kind(), ObstacleKind::Rectangle);
        let (lo, hi) = t.aabb();
        assert!((hi - lo - DVec2::new(2.0, 4.0)).abs().max_element() < 1e-12);
        assert!(t.contains(DVec2::new(5.0, 0.0)));
    }
}
