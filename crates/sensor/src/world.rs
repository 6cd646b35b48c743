//! A world of obstacles with a parry2d BVH over their bounding boxes, and the queries
//! the sensor, the planner and the flight loop ask of it.
//!
//! Every query is exact for the geometry it is given (rays through parry's analytic
//! ray casts, distances through exact point-, segment- and arc-to-edge formulas); the
//! BVH only decides which obstacles to look at, so a query over `n` obstacles costs
//! about `log n` leaf tests.

use geometry::{DVec2, Segment};
use parry2d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
use parry2d_f64::query::Ray;

use crate::obstacle::Obstacle;

/// Distances below this many metres (beyond the body radius) are contact: a path
/// segment that comes within `body_radius + CONTACT_EPS` of an obstacle collides. Far below any length the
/// planner works with, far above the round-off of coordinates of a few kilometres.
pub const CONTACT_EPS: f64 = 1e-9;

/// An obstacle's index in its [`World`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObstacleId(pub u32);

/// The first obstacle a ray meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance from the ray's origin, metres.
    pub distance: f64,
    /// The point hit, on the obstacle's boundary.
    pub point: DVec2,
    /// Which obstacle.
    pub obstacle: ObstacleId,
    /// Outward unit normal of the boundary at the point.
    pub normal: DVec2,
}

/// The obstacles of an episode. Immutable once built.
pub struct World {
    obstacles: Vec<Obstacle>,
    bvh: Bvh,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World").field("obstacles", &self.obstacles).finish()
    }
}

impl Clone for World {
    fn clone(&self) -> World {
        World::new(self.obstacles.clone())
    }
}

fn leaf_box(obstacle: &Obstacle) -> parry2d_f64::bounding_volume::Aabb {
    let (lo, hi) = obstacle.aabb();
    parry2d_f64::bounding_volume::Aabb::new(lo, hi)
}

/// Distance between a node's box and the box `(lo, hi)`: a lower bound of the
/// distance between anything inside them.
fn box_gap(node: &BvhNode, lo: DVec2, hi: DVec2) -> f64 {
    let gap = (node.mins() - hi).max(lo - node.maxs()).max(DVec2::ZERO);
    gap.length()
}

/// Where the ray `origin + t d` (`inv` = 1/d componentwise) enters the node's box: the
/// entry parameter clamped at zero, or infinity if it misses. The slab test without
/// branches; a zero direction component gives infinite slabs, and `min`/`max`
/// ignore the NaN of `0 * inf` on a box face.
#[inline]
fn slab_entry(node: &BvhNode, origin: DVec2, inv: DVec2) -> f64 {
    let t1 = (node.mins() - origin) * inv;
    let t2 = (node.maxs() - origin) * inv;
    let enter = t1.min(t2).max_element().max(0.0);
    let leave = t1.max(t2).min_element();
    if enter <= leave { enter } else { f64::INFINITY }
}

impl World {
    /// The world of `obstacles`; obstacle `i` gets [`ObstacleId`]`(i)`.
    pub fn new(obstacles: Vec<Obstacle>) -> World {
        let boxes: Vec<_> = obstacles.iter().map(leaf_box).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
        World { obstacles, bvh }
    }

    /// A world with no obstacles.
    pub fn empty() -> World {
        World::new(Vec::new())
    }

    /// The obstacles, indexed by [`ObstacleId`].
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// One obstacle.
    pub fn obstacle(&self, id: ObstacleId) -> &Obstacle {
        &self.obstacles[id.0 as usize]
    }

    /// How many obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The obstacle containing `p` (inside or on the boundary), if any.
    pub fn containing(&self, p: DVec2) -> Option<ObstacleId> {
        self.nearest_within(p, p, 0.0, |o| o.distance_to_point(p)).map(|(id, _)| id)
    }

    /// The nearest obstacle to `p` and the signed distance to its boundary (negative
    /// inside), metres; `None` in an empty world.
    pub fn clearance(&self, p: DVec2) -> Option<(ObstacleId, f64)> {
        let (id, d) = self.nearest_within(p, p, f64::INFINITY, |o| o.distance_to_point(p))?;
        if d > 0.0 {
            Some((id, d))
        } else {
            // Inside one obstacle (or several touching): report its depth.
            Some((id, self.obstacle(id).signed_distance(p)))
        }
    }

    /// The first obstacle the ray from `origin` along unit `direction` meets within
    /// `max_range` metres.
    pub fn cast_ray(&self, origin: DVec2, direction: DVec2, max_range: f64) -> Option<RayHit> {
        let ray = Ray::new(origin, direction);
        let inv = direction.recip();
        let (leaf, _) = self.bvh.find_best(
            max_range,
            |node: &BvhNode, _| slab_entry(node, origin, inv),
            |leaf, best| self.obstacles[leaf as usize].ray_distance(&ray, best),
        )?;
        let id = ObstacleId(leaf);
        let (distance, normal) = self.obstacle(id).cast_ray(origin, direction, max_range)?;
        Some(RayHit { distance, point: origin + distance * direction, obstacle: id, normal })
    }

    /// The obstacle nearest to a path segment (line or arc) and the exact distance
    /// between them (zero when they touch or overlap), metres; `None` in an empty
    /// world.
    pub fn segment_clearance(&self, segment: &Segment) -> Option<(ObstacleId, f64)> {
        let (lo, hi) = segment.aabb();
        self.nearest_within(lo, hi, f64::INFINITY, |o| o.distance_to_segment(segment))
    }

    /// The obstacle a vehicle of `body_radius` metres flying `segment` collides with:
    /// one closer than `body_radius + CONTACT_EPS` (SPEC §1: contact at exactly the body
    /// radius counts, decided by the tolerance, not by round-off). Exact for lines and
    /// arcs; no sampling.
    pub fn segment_collision(&self, segment: &Segment, body_radius: f64) -> Option<ObstacleId> {
        let (lo, hi) = segment.aabb();
        let limit = body_radius + CONTACT_EPS;
        self.nearest_within(lo, hi, limit, |o| o.distance_to_segment(segment)).map(|(id, _)| id)
    }

    /// The obstacle minimising `distance`, among those whose box is closer than
    /// `limit` to the query box `(lo, hi)`, if its distance is below `limit` (or zero
    /// when `limit` is zero).
    fn nearest_within(
        &self,
        lo: DVec2,
        hi: DVec2,
        limit: f64,
        distance: impl Fn(&Obstacle) -> f64,
    ) -> Option<(ObstacleId, f64)> {
        // find_best keeps costs strictly below its bound; a zero limit means contact.
        let bound = if limit > 0.0 { limit } else { f64::MIN_POSITIVE };
        let (leaf, d) = self.bvh.find_best(
            bound,
            |node: &BvhNode, _| box_gap(node, lo, hi),
            |leaf, _| Some(distance(&self.obstacles[leaf as usize])),
        )?;
        Some((ObstacleId(leaf), d))
    }
}
