//! A world of obstacles with a parry2d BVH over their bounding boxes, and the queries
//! the sensor, the planner and the flight loop ask of it.
//!
//! Every query is exact for the geometry it is given (rays through parry's analytic
//! ray casts, distances through exact point-, segment- and arc-to-edge formulas); the
//! BVH only decides which obstacles to look at, so a query over `n` obstacles costs
//! about `log n` leaf tests.
//!
//! Obstacles may move ([`Motion`]): the BVH holds the static ones, and the queries
//! that take a time (`*_at`, [`World::swept_clearance`]) also visit each moving one in
//! its own frame (the query shifted by its offset), so they stay exact. In a world
//! with no moving obstacle those queries are the static ones, bit for bit.

use geometry::{DVec2, Segment};
use parry2d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
use parry2d_f64::query::Ray;

use crate::error::SensorError;
use crate::motion::Motion;
use crate::moving::swept_distance;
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
    /// The obstacle's velocity when the ray was cast, m/s (zero if static).
    pub velocity: DVec2,
}

/// The obstacles of an episode and how they move. Immutable once built.
///
/// Its queries are exact: which obstacle contains a point, how far the nearest one is,
/// the first hit of a ray, and how close a line or arc passes.
///
/// ```
/// use geometry::{DVec2, Line, Segment};
/// use sensor::{Obstacle, World};
///
/// let world = World::new(vec![
///     Obstacle::circle(DVec2::new(20.0, 0.0), 5.0)?,
///     Obstacle::rectangle(DVec2::new(40.0, 10.0), 4.0, 2.0, 0.0)?,
/// ]);
/// assert!(world.containing(DVec2::new(21.0, 1.0)).is_some());
/// let (_, clearance) = world.clearance(DVec2::new(0.0, 0.0)).unwrap();
/// assert!((clearance - 15.0).abs() < 1e-12);
/// let hit = world.cast_ray(DVec2::ZERO, DVec2::X, 100.0).unwrap();
/// assert!((hit.distance - 15.0).abs() < 1e-12 && hit.normal == -DVec2::X);
/// // A line 6 m beside the circle's centre passes 1 m from it.
/// let line = Segment::Line(Line::between(DVec2::new(0.0, 6.0), DVec2::new(30.0, 6.0)).unwrap());
/// let (_, pass) = world.segment_clearance(&line).unwrap();
/// assert!((pass - 1.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct World {
    obstacles: Vec<Obstacle>,
    /// One per obstacle, or empty when none moves.
    motions: Vec<Motion>,
    /// The moving obstacles' ids.
    movers: Vec<u32>,
    /// The BVH's leaf `i` is obstacle `statics[i]` (empty: obstacle `i`).
    statics: Vec<u32>,
    /// Over the static obstacles.
    bvh: Bvh,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World").field("obstacles", &self.obstacles).finish()
    }
}

impl Clone for World {
    fn clone(&self) -> World {
        World {
            obstacles: self.obstacles.clone(),
            motions: self.motions.clone(),
            movers: self.movers.clone(),
            statics: self.statics.clone(),
            bvh: self.bvh.clone(),
        }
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

/// A lower bound of the distance between anything in the box `(lo, hi)` and
/// `segment`, whose own box is `(slo, shi)`: the larger of the gap between the boxes
/// and, for a line, the box's distance to the line's carrier, for an arc how far the
/// box lies inside or outside the arc's circle; tighter than the gap between the boxes
/// alone for a long diagonal line or a large arc. Less a nanometre against round-off (it prunes, so it must not exceed
/// the truth).
fn segment_box_gap(lo: DVec2, hi: DVec2, segment: &Segment, (slo, shi): (DVec2, DVec2)) -> f64 {
    let boxes = (lo - shi).max(slo - hi).max(DVec2::ZERO).length();
    let own = match segment {
        Segment::Line(l) => {
            // The box's distance to the line's carrier: its centre's distance less
            // the box's half extent across the line.
            let normal = l.direction.perp();
            let (centre, half) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
            (normal.dot(centre - l.start).abs() - normal.abs().dot(half)).max(0.0)
        }
        Segment::Arc(a) => {
            let (c, r) = (a.circle.center, a.circle.radius);
            let far = (c - lo).abs().max((c - hi).abs()).length();
            let near = (lo - c).max(c - hi).max(DVec2::ZERO).length();
            (near - r).max(r - far).max(0.0)
        }
    };
    (boxes.max(own) - 1e-9).max(0.0)
}

/// Where the ray `origin + t d` (`inv` = 1/d componentwise) enters the node's box: the
/// entry parameter clamped at zero, or infinity if it misses. The slab test without
/// branches; a zero direction component gives infinite slabs, and `min`/`max`
/// ignore the NaN of `0 * inf` on a box face.
#[inline]
fn slab_entry(node: &BvhNode, origin: DVec2, inv: DVec2) -> f64 {
    box_entry(node.mins(), node.maxs(), origin, inv)
}

/// Where the ray `origin + t d` (`inv` = 1/d) enters the box `(lo, hi)`, as
/// [`slab_entry`] for a node.
#[inline]
fn box_entry(lo: DVec2, hi: DVec2, origin: DVec2, inv: DVec2) -> f64 {
    let t1 = (lo - origin) * inv;
    let t2 = (hi - origin) * inv;
    let enter = t1.min(t2).max_element().max(0.0);
    let leave = t1.max(t2).min_element();
    if enter <= leave { enter } else { f64::INFINITY }
}

impl World {
    /// The world of `obstacles`; obstacle `i` gets [`ObstacleId`]`(i)`.
    pub fn new(obstacles: Vec<Obstacle>) -> World {
        let boxes: Vec<_> = obstacles.iter().map(leaf_box).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
        World { obstacles, motions: Vec::new(), movers: Vec::new(), statics: Vec::new(), bvh }
    }

    /// The world of `obstacles`, obstacle `i` moving by `motions[i]` (positions as
    /// built are those at time 0).
    ///
    /// # Errors
    /// [`SensorError::MotionCount`] unless there is one motion per obstacle.
    pub fn moving(obstacles: Vec<Obstacle>, motions: Vec<Motion>) -> Result<World, SensorError> {
        if motions.len() != obstacles.len() {
            return Err(SensorError::MotionCount { obstacles: obstacles.len(), motions: motions.len() });
        }
        if motions.iter().all(Motion::is_static) {
            return Ok(World::new(obstacles));
        }
        let ids = 0..obstacles.len() as u32;
        let (movers, statics): (Vec<u32>, Vec<u32>) = ids.partition(|&i| !motions[i as usize].is_static());
        let boxes: Vec<_> = statics.iter().map(|&i| leaf_box(&obstacles[i as usize])).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
        Ok(World { obstacles, motions, movers, statics, bvh })
    }

    /// Whether no obstacle moves.
    pub fn is_static(&self) -> bool {
        self.movers.is_empty()
    }

    /// How obstacle `id` moves.
    pub fn motion(&self, id: ObstacleId) -> Motion {
        self.motions.get(id.0 as usize).copied().unwrap_or_default()
    }

    /// The moving obstacles' ids.
    pub fn movers(&self) -> impl Iterator<Item = ObstacleId> + '_ {
        self.movers.iter().map(|&i| ObstacleId(i))
    }

    /// The fastest obstacle's speed, m/s (0 in a static world).
    pub fn max_speed(&self) -> f64 {
        self.motions.iter().map(Motion::speed).fold(0.0, f64::max)
    }

    /// Obstacle `id` where it is at time `t` (a translated copy; for plots and for
    /// planners given the truth).
    ///
    /// # Errors
    /// [`SensorError`] only if the translated coordinates overflow.
    pub fn obstacle_at(&self, id: ObstacleId, t: f64) -> Result<Obstacle, SensorError> {
        let offset = self.motion(id).offset(t);
        let o = self.obstacle(id);
        if offset == DVec2::ZERO { Ok(o.clone()) } else { o.transformed(offset, 0.0, 1.0) }
    }

    fn leaf_id(&self, leaf: u32) -> u32 {
        if self.statics.is_empty() { leaf } else { self.statics[leaf as usize] }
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
        self.containing_at(0.0, p)
    }

    /// The obstacle containing `p` at time `t`, if any.
    pub fn containing_at(&self, t: f64, p: DVec2) -> Option<ObstacleId> {
        self.nearest_within(p, p, 0.0, |o| o.distance_to_point(p))
            .map(|(id, _)| id)
            .or_else(|| self.movers().find(|&id| self.obstacle(id).contains(p - self.motion(id).offset(t))))
    }

    /// The nearest obstacle to `p` and the signed distance to its boundary (negative
    /// inside), metres; `None` in an empty world.
    pub fn clearance(&self, p: DVec2) -> Option<(ObstacleId, f64)> {
        self.clearance_at(0.0, p)
    }

    /// [`World::clearance`] with every obstacle where it is at time `t`.
    pub fn clearance_at(&self, t: f64, p: DVec2) -> Option<(ObstacleId, f64)> {
        let mut best = self.nearest_within(p, p, f64::INFINITY, |o| o.distance_to_point(p));
        for id in self.movers() {
            let d = self.obstacle(id).distance_to_point(p - self.motion(id).offset(t));
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((id, d));
            }
        }
        let (id, d) = best?;
        if d > 0.0 {
            Some((id, d))
        } else {
            // Inside one obstacle (or several touching): report its depth.
            Some((id, self.obstacle(id).signed_distance(p - self.motion(id).offset(t))))
        }
    }

    /// The first obstacle the ray from `origin` along unit `direction` meets within
    /// `max_range` metres.
    pub fn cast_ray(&self, origin: DVec2, direction: DVec2, max_range: f64) -> Option<RayHit> {
        self.cast_ray_at(0.0, origin, direction, max_range)
    }

    /// [`World::cast_ray`] with every obstacle where it is at time `t`.
    pub fn cast_ray_at(&self, t: f64, origin: DVec2, direction: DVec2, max_range: f64) -> Option<RayHit> {
        let first = self.cast_ray_static(origin, direction, max_range);
        self.cast_ray_among(t, origin, direction, max_range, first, self.movers())
    }

    /// The first static obstacle the ray meets within `max_range` metres (moving ones
    /// are left out).
    pub fn cast_ray_static(&self, origin: DVec2, direction: DVec2, max_range: f64) -> Option<RayHit> {
        let ray = Ray::new(origin, direction);
        let inv = direction.recip();
        let found = self.bvh.find_best(
            max_range,
            |node: &BvhNode, _| slab_entry(node, origin, inv),
            |leaf, best| self.obstacles[self.leaf_id(leaf) as usize].ray_distance(&ray, best),
        );
        found.and_then(|(leaf, _)| {
            let id = ObstacleId(self.leaf_id(leaf));
            let (distance, normal) = self.obstacle(id).cast_ray(origin, direction, max_range)?;
            Some(RayHit { distance, point: origin + distance * direction, obstacle: id, normal, velocity: DVec2::ZERO })
        })
    }

    /// The ray's first hit at time `t` among `movers` (in increasing id order: the
    /// world's own order) and `first`, the first static hit: with every mover, what
    /// [`World::cast_ray_at`] returns; with a subset that holds every mover the ray can
    /// reach, the same, bit for bit.
    pub fn cast_ray_among(
        &self,
        t: f64,
        origin: DVec2,
        direction: DVec2,
        max_range: f64,
        first: Option<RayHit>,
        movers: impl IntoIterator<Item = ObstacleId>,
    ) -> Option<RayHit> {
        let inv = direction.recip();
        let mut best = first;
        for id in movers {
            let range = best.map_or(max_range, |h| h.distance);
            let motion = self.motion(id);
            let o = self.obstacle(id);
            let local = origin - motion.offset(t);
            let (lo, hi) = o.aabb();
            if box_entry(lo, hi, local, inv) > range {
                continue;
            }
            if let Some((distance, normal)) = o.cast_ray(local, direction, range)
                && best.is_none_or(|h| distance < h.distance)
            {
                let point = origin + distance * direction;
                best = Some(RayHit { distance, point, obstacle: id, normal, velocity: motion.velocity(t) });
            }
        }
        best
    }

    /// Whether moving obstacle `id` can come within the box `(lo, hi)` between times
    /// `t0` and `t1` (its box, moved by its offset at `t0` and grown by its largest
    /// component speed times the time, meets the query box grown by `margin`).
    pub fn mover_may_enter(&self, id: ObstacleId, (lo, hi): (DVec2, DVec2), (t0, t1): (f64, f64), margin: f64) -> bool {
        let (elo, ehi) = self.mover_box(id, t0, t1);
        (elo - margin).cmple(hi).all() && lo.cmple(ehi + margin).all()
    }

    /// A box holding moving obstacle `id` between times `t0` and `t1`: its box moved by
    /// its offset at `t0` and grown by its largest component speed times the time
    /// (each offset component moves at most that fast; a bounce only flips its sign).
    fn mover_box(&self, id: ObstacleId, t0: f64, t1: f64) -> (DVec2, DVec2) {
        let motion = self.motion(id);
        let offset = motion.offset(t0);
        let reach = motion.max_component_speed() * (t1 - t0).max(0.0);
        let (olo, ohi) = self.obstacle(id).aabb();
        (olo + offset - reach, ohi + offset + reach)
    }

    /// The obstacle nearest to a path segment (line or arc) and the exact distance
    /// between them (zero when they touch or overlap), metres; `None` in an empty
    /// world.
    pub fn segment_clearance(&self, segment: &Segment) -> Option<(ObstacleId, f64)> {
        self.nearest_to_segment(segment, f64::INFINITY, |o| o.distance_to_segment(segment))
    }

    /// The obstacle a vehicle of `body_radius` metres flying `segment` collides with:
    /// one closer than `body_radius + CONTACT_EPS` (design §2.4: contact at exactly the body
    /// radius counts, decided by the tolerance, not by round-off). Exact for lines and
    /// arcs; no sampling.
    pub fn segment_collision(&self, segment: &Segment, body_radius: f64) -> Option<ObstacleId> {
        let limit = body_radius + CONTACT_EPS;
        self.nearest_to_segment(segment, limit, |o| o.distance_to_segment(segment)).map(|(id, _)| id)
    }

    /// The obstacle nearest to a vehicle flying `segment` at `speed` m/s from time
    /// `t0`, every obstacle moving as it does, and the distance between them (zero on
    /// contact), metres. Static obstacles are measured exactly, moving ones to within
    /// [`crate::MOVING_TOLERANCE`] and never above the truth (see [`crate::swept_distance`]).
    /// A moving obstacle is only reported if it comes closer than `limit` (or than
    /// the nearest static one): pass the smallest distance that still matters (a
    /// running minimum passed here is never lowered by a value above the truth, so
    /// the minimum over many queries keeps the tolerance).
    pub fn swept_clearance(&self, segment: &Segment, t0: f64, speed: f64, limit: f64) -> Option<(ObstacleId, f64)> {
        let (lo, hi) = segment.aabb();
        let mut best = self.nearest_to_segment(segment, f64::INFINITY, |o| o.distance_to_segment(segment));
        if self.movers.is_empty() {
            return best;
        }
        let t1 = t0 + if speed > 0.0 { segment.length() / speed } else { 0.0 };
        // A lower bound on a mover's distance: the gap between the query box and a box
        // holding the obstacle over the flight.
        let gap = |id: ObstacleId| {
            let (olo, ohi) = self.mover_box(id, t0, t1);
            (olo - hi).max(lo - ohi).max(DVec2::ZERO).length()
        };
        let visit = |id: ObstacleId, gap: f64, best: &mut Option<(ObstacleId, f64)>| {
            let bound = best.map_or(limit, |(_, b)| b.min(limit));
            if gap >= bound {
                return;
            }
            let d = swept_distance(self.obstacle(id), &self.motion(id), segment, t0, speed, bound);
            if best.is_none_or(|(_, b)| d < b) {
                *best = Some((id, d));
            }
        };
        // The mover nearest by its box first, so that its distance bounds the rest
        // (most are then passed over on their boxes); no allocation.
        let first = self.movers().map(|id| (id, gap(id))).min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((id, g)) = first {
            visit(id, g, &mut best);
        }
        for id in self.movers().filter(|id| Some(*id) != first.map(|f| f.0)) {
            visit(id, gap(id), &mut best);
        }
        best
    }

    /// The static obstacle minimising `cost` (`None`: not a candidate), among those
    /// whose box is nearer `p` than `limit`, if its cost is below `limit`.
    pub(crate) fn nearest_static(
        &self,
        p: DVec2,
        limit: f64,
        cost: impl Fn(&Obstacle) -> Option<f64>,
    ) -> Option<(ObstacleId, f64)> {
        self.nearest_by(limit, |node| box_gap(node, p, p), cost)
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
        self.nearest_by(limit, |node| box_gap(node, lo, hi), |o| Some(distance(o)))
    }

    /// [`World::nearest_within`] for a path segment: boxes are passed over by their
    /// distance to the segment itself ([`segment_box_gap`]), not to its box.
    fn nearest_to_segment(
        &self,
        segment: &Segment,
        limit: f64,
        distance: impl Fn(&Obstacle) -> f64,
    ) -> Option<(ObstacleId, f64)> {
        let own = segment.aabb();
        self.nearest_by(limit, |node| segment_box_gap(node.mins(), node.maxs(), segment, own), |o| Some(distance(o)))
    }

    /// The static obstacle minimising `cost` (`None`: not a candidate), among those
    /// whose box's `gap` is below `limit`, if its cost is below `limit` (or zero when
    /// `limit` is zero).
    fn nearest_by(
        &self,
        limit: f64,
        gap: impl Fn(&BvhNode) -> f64,
        cost: impl Fn(&Obstacle) -> Option<f64>,
    ) -> Option<(ObstacleId, f64)> {
        // find_best keeps costs strictly below its bound; a zero limit means contact.
        let bound = if limit > 0.0 { limit } else { f64::MIN_POSITIVE };
        let (leaf, d) = self.bvh.find_best(
            bound,
            |node: &BvhNode, _| gap(node),
            |leaf, _| cost(&self.obstacles[self.leaf_id(leaf) as usize]),
        )?;
        Some((ObstacleId(self.leaf_id(leaf)), d))
    }
}
