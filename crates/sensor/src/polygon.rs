//! Simple polygons in world coordinates: containment, exact distances, convexity.

use geometry::{DVec2, Line, Segment};

use crate::error::SensorError;

/// A simple polygon (no self-intersections, non-zero area), vertices counter-clockwise
/// in world coordinates, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    vertices: Vec<DVec2>,
    convex: bool,
    bounds: (DVec2, DVec2),
}

/// Vertices closer than this (metres) are one vertex: no obstacle edge is that short.
const MIN_EDGE: f64 = 1e-9;

impl Polygon {
    /// The polygon through `vertices`, in either orientation (it is stored
    /// counter-clockwise).
    ///
    /// # Errors
    /// [`SensorError::InvalidPolygon`] for fewer than three vertices, a non-finite
    /// coordinate, an edge shorter than 1e-9 m, zero area or crossing edges.
    pub fn new(mut vertices: Vec<DVec2>) -> Result<Polygon, SensorError> {
        let invalid = |reason| Err(SensorError::InvalidPolygon { reason });
        if vertices.len() < 3 {
            return invalid("a polygon needs at least three vertices");
        }
        if vertices.iter().any(|v| !v.is_finite()) {
            return invalid("a vertex is not finite");
        }
        let n = vertices.len();
        if (0..n).any(|i| vertices[i].distance(vertices[(i + 1) % n]) < MIN_EDGE) {
            return invalid("two consecutive vertices coincide");
        }
        let area = signed_area(&vertices);
        let scale = vertices.iter().map(|v| v.length_squared()).fold(1.0, f64::max);
        if area.abs() <= 1e-12 * scale {
            return invalid("the polygon has zero area");
        }
        if area < 0.0 {
            vertices.reverse();
        }
        if has_crossing_edges(&vertices) {
            return invalid("edges cross: the polygon is not simple");
        }
        let convex = is_convex(&vertices);
        let lo = vertices.iter().copied().fold(DVec2::INFINITY, DVec2::min);
        let hi = vertices.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
        Ok(Polygon { vertices, convex, bounds: (lo, hi) })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Whether every interior angle is at most π.
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    /// The edges, counter-clockwise, as line segments.
    pub fn edges(&self) -> impl Iterator<Item = Line> + '_ {
        let n = self.vertices.len();
        (0..n).filter_map(move |i| Line::between(self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Whether `p` is inside or on the boundary (crossing number; boundary points
    /// count as inside within round-off).
    pub fn contains(&self, p: DVec2) -> bool {
        if !self.in_box(p) {
            return false;
        }
        let mut inside = false;
        let n = self.vertices.len();
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        // Boundary points may fall either way above; count them in.
        inside || self.boundary_distance(p) <= 1e-12
    }

    /// Whether `p` is in the bounding box, with the boundary tolerance.
    fn in_box(&self, p: DVec2) -> bool {
        let (lo, hi) = self.bounds;
        p.cmpge(lo - 1e-12).all() && p.cmple(hi + 1e-12).all()
    }

    /// The axis-aligned bounding box, `(min, max)` corners.
    pub fn aabb(&self) -> (DVec2, DVec2) {
        self.bounds
    }

    /// The distance from `p` to the boundary, metres.
    pub fn boundary_distance(&self, p: DVec2) -> f64 {
        self.edges().map(|e| e.distance_to_point(p)).fold(f64::INFINITY, f64::min)
    }

    /// The distance from `p` to the polygon as a solid (zero inside), metres.
    pub fn distance_to_point(&self, p: DVec2) -> f64 {
        if self.contains(p) { 0.0 } else { self.boundary_distance(p) }
    }

    /// The exact distance from a path segment to the solid polygon (zero when it
    /// touches, crosses or lies inside), metres.
    pub fn distance_to_segment(&self, segment: &Segment) -> f64 {
        if self.contains(segment.start()) {
            return 0.0;
        }
        // Outside at the start: entering means crossing an edge.
        let mut best = f64::INFINITY;
        for edge in self.edges() {
            best = best.min(segment.distance_to_line(&edge));
            if best == 0.0 {
                break;
            }
        }
        best
    }

    /// The exact distance between two solid polygons, metres.
    pub fn distance_to_polygon(&self, other: &Polygon) -> f64 {
        if self.contains(other.vertices[0]) || other.contains(self.vertices[0]) {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for a in self.edges() {
            for b in other.edges() {
                best = best.min(a.distance_to_line(&b));
            }
        }
        best
    }

    /// The polygon moved: each vertex `v` becomes `f(v)`. Orientation is restored if
    /// `f` mirrors.
    pub(crate) fn mapped(&self, f: impl Fn(DVec2) -> DVec2) -> Result<Polygon, SensorError> {
        Polygon::new(self.vertices.iter().map(|v| f(*v)).collect())
    }
}

/// The signed area (positive counter-clockwise), by the shoelace formula on
/// coordinates relative to the first vertex.
fn signed_area(v: &[DVec2]) -> f64 {
    let o = v[0];
    let mut sum = 0.0;
    for i in 1..v.len() - 1 {
        sum += (v[i] - o).perp_dot(v[i + 1] - o);
    }
    sum / 2.0
}

fn is_convex(v: &[DVec2]) -> bool {
    let n = v.len();
    (0..n).all(|i| {
        let (a, b, c) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
        (b - a).perp_dot(c - b) >= -1e-12 * (b - a).length() * (c - b).length()
    })
}

/// Whether two non-adjacent edges touch or two adjacent ones overlap.
fn has_crossing_edges(v: &[DVec2]) -> bool {
    let n = v.len();
    let edge = |i: usize| Line::between(v[i], v[(i + 1) % n]).expect("edges checked non-degenerate");
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Adjacent edges share a vertex; they overlap only if they fold back.
                let (a, b) = if j == i + 1 { (i, j) } else { (j, i) };
                let (p, q, r) = (v[a], v[(a + 1) % n], v[(b + 1) % n]);
                let (d1, d2) = (q - p, r - q);
                if d1.perp_dot(d2).abs() <= 1e-12 * d1.length() * d2.length() && d1.dot(d2) < 0.0 {
                    return true;
                }
            } else if edge(i).distance_to_line(&edge(j)) <= 1e-12 {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact cases: distances of zero
mod tests {
    use super::*;

    fn square() -> Polygon {
        Polygon::new(vec![DVec2::ZERO, DVec2::new(0.0, 2.0), DVec2::new(2.0, 2.0), DVec2::new(2.0, 0.0)]).unwrap()
    }

    #[test]
    fn clockwise_input_is_stored_counter_clockwise() {
        let p = square();
        assert!(signed_area(p.vertices()) > 0.0);
        assert!(p.is_convex());
    }

    #[test]
    fn containment_and_distances() {
        let p = square();
        assert!(p.contains(DVec2::ONE));
        assert!(p.contains(DVec2::new(2.0, 1.0)), "boundary counts as inside");
        assert!(!p.contains(DVec2::new(3.0, 1.0)));
        assert_eq!(p.distance_to_point(DVec2::ONE), 0.0);
        assert!((p.distance_to_point(DVec2::new(5.0, 6.0)) - 5.0).abs() < 1e-15);
        assert!((p.boundary_distance(DVec2::new(1.0, 0.5)) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn invalid_polygons_are_typed() {
        let bow = vec![DVec2::ZERO, DVec2::new(2.0, 2.0), DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0)];
        assert!(matches!(Polygon::new(bow), Err(SensorError::InvalidPolygon { .. })));
        let flat = vec![DVec2::ZERO, DVec2::ONE, DVec2::new(2.0, 2.0)];
        assert!(matches!(Polygon::new(flat), Err(SensorError::InvalidPolygon { .. })));
        assert!(Polygon::new(vec![DVec2::ZERO, DVec2::ONE]).is_err());
        assert!(Polygon::new(vec![DVec2::ZERO, DVec2::NAN, DVec2::ONE]).is_err());
    }
}
