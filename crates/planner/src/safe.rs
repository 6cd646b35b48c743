//! `safe`: a sensing planner that cannot collide in a static world (design §9.11).
//!
//! It keeps the space it has seen free ([`KnownFree`]: cells that lay wholly inside
//! some tick's visible region, or inside the declared launch disc), and commits only
//! paths that stay in it and end in a loiter circle in it (Schouwenaars, How and
//! Feron's receding-horizon safety, 2004): a vehicle that cannot stop then always has
//! a safe continuation, the circle. Every few ticks it proposes paths to the goal (the
//! obstacle-free Dubins path, and hybrid A* over an occupancy grid where unknown space
//! counts as free) and accepts the one whose longest prefix followed by a full loiter
//! circle lies in known-free space and ends nearest the goal; a path that reaches the
//! goal in known-free space is committed whole. On reaching its loiter it circles,
//! seeing more as it turns, until a proposal is accepted.
//!
//! The guarantee needs the visible region ([`Planner::visible_wedges`]; with rays
//! only, the space between two free rays is taken as free, which it need not be),
//! exact ranges and a static world, and a safe commitment from the first tick: a
//! launch disc that holds a loiter circle, or a first view that does.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use geometry::{Arc, DVec2, DirectedCircle, DubinsPath, Path, Pose, Segment, Turn, direction};
use sensor::{SensorConfig, VisibleRegion};

use crate::describe::{self, Description, FIELD_OF_VIEW, Key, Kind, Needs, Problem, RAYS};
use crate::hybrid_astar::{HybridAStar, HybridConfig};
use crate::interface::{Begin, Counters, Decision, Observation, Planner};
use crate::occupancy::OccupancyGrid;

/// The launch disc's radius key.
pub(crate) const LAUNCH_RADIUS: Key = Key {
    name: "launch_radius",
    unit: "m",
    what: "radius of the disc round the start declared free (default: one loiter circle)",
};
/// Whether it reads the visible region.
pub(crate) const VISIBILITY: Key = Key {
    name: "visibility",
    unit: "",
    what: "read the sensor's visible region (false: the fan's rays, no guarantee)",
};
/// The search period key.
pub(crate) const REPLAN_TICKS: Key = Key { name: "replan_ticks", unit: "", what: "ticks between proposals" };

/// The kind's description.
pub(crate) const SAFE: Description = Description {
    name: "safe",
    summary: "commits only paths ending in a loiter circle inside space seen free (cannot collide in a static world)",
    keys: &[
        RAYS,
        FIELD_OF_VIEW,
        describe::CLEARANCE,
        describe::RESOLUTION,
        describe::NODE_LIMIT,
        LAUNCH_RADIUS,
        VISIBILITY,
        REPLAN_TICKS,
    ],
    needs: Needs { senses: true, knows_map: false, range_rates: false, moving: true },
};

/// The eight neighbours of a cell and the distance to each, in cells.
const KING_STEPS: [(i64, i64, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

/// Wedges of the visible region per radian of field of view (one a degree).
const WEDGES_PER_RADIAN: f64 = 180.0 / std::f64::consts::PI;

/// The `safe` kind's keys.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct SafeKeys {
    /// Margin kept from all space not known free, beyond the body radius, metres.
    pub clearance: f64,
    /// Cell size of the known-free and occupancy grids, metres.
    pub resolution: f64,
    /// Poses one hybrid A* search may expand.
    pub node_limit: usize,
    /// The launch disc, metres (absent: one loiter circle's, `2r` plus the margin and
    /// two cells).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub launch_radius: Option<f64>,
    /// Read the visible region (else the rays, with no guarantee).
    pub visibility: bool,
    /// Ticks between proposals (1: every tick).
    pub replan_ticks: u32,
}

impl Default for SafeKeys {
    fn default() -> Self {
        SafeKeys {
            clearance: 1.0,
            resolution: 0.5,
            node_limit: 4000,
            launch_radius: None,
            visibility: true,
            replan_ticks: 4,
        }
    }
}

/// The `safe` kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SafeKind;

impl Kind for SafeKind {
    type Config = SafeKeys;
    const DESCRIPTION: Description = SAFE;

    fn validate(c: &SafeKeys, sensor: &SensorConfig) -> Result<(), String> {
        let positive = |what: &str, x: f64| {
            if x.is_finite() && x > 0.0 { Ok(()) } else { Err(format!("{what} must be positive, got {x}")) }
        };
        positive("resolution", c.resolution)?;
        if !(c.clearance.is_finite() && c.clearance >= 0.0) {
            return Err(format!("clearance must be finite and non-negative, got {}", c.clearance));
        }
        if let Some(l) = c.launch_radius {
            positive("launch_radius", l)?;
        }
        if c.node_limit == 0 || c.replan_ticks == 0 {
            return Err("node_limit and replan_ticks must be at least 1".into());
        }
        if c.visibility && sensor.field_of_view <= 0.0 {
            return Err(
                "the visible region needs a field of view: give the planner `field_of_view` (and `rays`)".into()
            );
        }
        Ok(())
    }

    fn build<'w>(c: &SafeKeys, problem: &Problem<'w>) -> Box<dyn Planner + 'w> {
        Box::new(SafePlanner::new(*c, problem))
    }
}

/// Space seen free: a grid whose cell is free only once it lay wholly inside some
/// tick's visible region (or the launch disc), and, for every cell, how many cells
/// within the safety reach are not known free (outside the grid counts as unknown).
#[derive(Debug, Clone)]
pub struct KnownFree {
    origin: DVec2,
    resolution: f64,
    nx: usize,
    ny: usize,
    free: Vec<bool>,
    not_free_near: Vec<u16>,
    stamp: Vec<(i32, i32)>,
    /// The wedges' boundary directions of the region being marked (a reused buffer).
    bounds: Vec<DVec2>,
}

impl KnownFree {
    /// A grid of `resolution`-metre cells over `[lo, hi]`, where a point is safe when
    /// every point within `reach` metres of it is in a known-free cell.
    pub fn new(lo: DVec2, hi: DVec2, resolution: f64, reach: f64) -> KnownFree {
        let (nx, ny) = crate::occupancy::cells_over(lo, hi, resolution);
        // Every cell that a disc of `reach` about any point of a cell can touch: centres
        // within reach plus a cell's diagonal.
        let stamp = crate::occupancy::disc_stamp(reach + resolution * std::f64::consts::SQRT_2, resolution);
        let count = u16::try_from(stamp.len()).unwrap_or(u16::MAX);
        KnownFree {
            origin: lo,
            resolution,
            nx,
            ny,
            free: vec![false; nx * ny],
            not_free_near: vec![count; nx * ny],
            stamp,
            bounds: Vec::new(),
        }
    }

    fn index(&self, p: DVec2) -> Option<(usize, usize)> {
        let q = (p - self.origin) / self.resolution;
        if !(q.x >= 0.0 && q.y >= 0.0) {
            return None;
        }
        let (ix, iy) = (q.x as usize, q.y as usize);
        (ix < self.nx && iy < self.ny).then_some((ix, iy))
    }

    /// Whether every point within the reach of `p` is known free.
    pub fn safe(&self, p: DVec2) -> bool {
        self.index(p).is_some_and(|(ix, iy)| self.not_free_near[iy * self.nx + ix] == 0)
    }

    /// Whether the cell holding `p` is known free.
    pub fn is_free(&self, p: DVec2) -> bool {
        self.index(p).is_some_and(|(ix, iy)| self.free[iy * self.nx + ix])
    }

    fn mark(&mut self, ix: usize, iy: usize) {
        let c = iy * self.nx + ix;
        if self.free[c] {
            return;
        }
        self.free[c] = true;
        for &(dx, dy) in &self.stamp {
            let (x, y) = (ix as i64 + i64::from(dx), iy as i64 + i64::from(dy));
            if x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny {
                let k = y as usize * self.nx + x as usize;
                self.not_free_near[k] = self.not_free_near[k].saturating_sub(1);
            }
        }
    }

    fn cell_corners(&self, ix: usize, iy: usize) -> [DVec2; 4] {
        let lo = self.origin + self.resolution * DVec2::new(ix as f64, iy as f64);
        let h = self.resolution;
        [lo, lo + DVec2::new(h, 0.0), lo + DVec2::new(h, h), lo + DVec2::new(0.0, h)]
    }

    /// Cells within `[lo, hi]` not yet free, as index ranges.
    fn window(&self, lo: DVec2, hi: DVec2) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let q0 = ((lo - self.origin) / self.resolution).floor().max(DVec2::ZERO);
        let q1 = ((hi - self.origin) / self.resolution).ceil();
        let x = (q0.x as usize)..(q1.x.max(0.0) as usize).min(self.nx);
        let y = (q0.y as usize)..(q1.y.max(0.0) as usize).min(self.ny);
        (x, y)
    }

    /// Marks free every cell wholly inside the disc.
    pub fn mark_disc(&mut self, center: DVec2, radius: f64) {
        let (xs, ys) = self.window(center - DVec2::splat(radius), center + DVec2::splat(radius));
        for iy in ys {
            for ix in xs.clone() {
                if self.cell_corners(ix, iy).iter().all(|c| c.distance(center) < radius) {
                    self.mark(ix, iy);
                }
            }
        }
    }

    /// Marks free every cell wholly inside the region: all its corners in the field
    /// of view, and farther from the apex than none of them is than the free distance
    /// of every wedge the cell spans (a cell is convex, so its corners span its
    /// bearings; a cell holding the apex is left out).
    pub fn mark_region(&mut self, region: &VisibleRegion) {
        let far = region.radii.iter().copied().fold(0.0, f64::max);
        let (lo, hi) = sector_box(region, far);
        let (xs, ys) = self.window(lo, hi);
        // Cheap rejections before the wedge's angle: a centre at least `far` away, or
        // clearly outside the field of view (by more than rounding), is in no wedge
        // nearer than its free distance.
        let half = region.field_of_view / 2.0 + 1e-6;
        let (axis, cos_half) = (direction(region.heading), half.cos());
        let narrow = half < std::f64::consts::PI;
        let wedges = Wedges::new(region, std::mem::take(&mut self.bounds));
        for iy in ys {
            for ix in xs.clone() {
                if self.free[iy * self.nx + ix] {
                    continue;
                }
                let corners = self.cell_corners(ix, iy);
                let centre = 0.5 * (corners[0] + corners[2]);
                let v = centre - region.apex;
                let d2 = v.length_squared();
                if d2 >= far * far || (narrow && v.dot(axis) < cos_half * d2.sqrt()) {
                    continue;
                }
                // Quick rejection: the centre's wedge is among those the cell spans, and
                // the cell's farthest corner is at least as far as its centre.
                let Some((k, d)) = wedges.locate(centre) else { continue };
                if d >= region.radii[k] {
                    continue;
                }
                if covered(&wedges, &corners) {
                    self.mark(ix, iy);
                }
            }
        }
        self.bounds = wedges.bounds;
    }
}

/// Which wedge of a region a point is in. For a field of view below π the boundary
/// directions lie in one half-plane, so the wedge is found by the signs of cross
/// products, by bisection (no `atan2`); wider fields ask the region itself.
struct Wedges<'a> {
    region: &'a VisibleRegion,
    /// The wedges' boundary directions, in order (empty: ask the region).
    bounds: Vec<DVec2>,
}

impl<'a> Wedges<'a> {
    fn new(region: &'a VisibleRegion, mut bounds: Vec<DVec2>) -> Wedges<'a> {
        bounds.clear();
        if region.field_of_view < std::f64::consts::PI && !region.radii.is_empty() {
            bounds.extend((0..=region.radii.len()).map(|i| region.boundary(i)));
        }
        Wedges { region, bounds }
    }

    /// The wedge holding `p` (closed on both sides) and its distance from the apex.
    fn locate(&self, p: DVec2) -> Option<(usize, f64)> {
        let Some((last, inner)) = self.bounds.split_last() else { return self.region.wedge_of(p) };
        let v = p - self.region.apex;
        let d = v.length();
        if d == 0.0 || inner[0].perp_dot(v) < 0.0 || v.perp_dot(*last) < 0.0 {
            return None;
        }
        // The boundaries at or clockwise of `v` are a prefix of `inner`; its wedge
        // starts at the last of them.
        let k = inner.partition_point(|b| b.perp_dot(v) >= 0.0);
        Some((k.saturating_sub(1), d))
    }
}

/// A box holding the region's sector of radius `far`: the apex, the field of view's
/// two edges at `far`, and the circle's extreme points the field of view holds.
fn sector_box(region: &VisibleRegion, far: f64) -> (DVec2, DVec2) {
    let a = region.apex;
    if region.field_of_view >= std::f64::consts::PI {
        return (a - DVec2::splat(far), a + DVec2::splat(far));
    }
    let half = region.field_of_view / 2.0;
    let (mut lo, mut hi) = (a, a);
    let mut take = |p: DVec2| {
        lo = lo.min(p);
        hi = hi.max(p);
    };
    take(a + far * direction(region.heading - half));
    take(a + far * direction(region.heading + half));
    for k in 0..4 {
        let angle = std::f64::consts::FRAC_PI_2 * f64::from(k);
        if geometry::wrap_pi(angle - region.heading).abs() <= half {
            take(a + far * direction(angle));
        }
    }
    // Rounding of the edges' points must not cut a cell the sector holds.
    let pad = DVec2::splat(1e-9 * (1.0 + far));
    (lo - pad, hi + pad)
}

/// Whether the convex cell with these corners lies inside the region.
fn covered(wedges: &Wedges<'_>, corners: &[DVec2; 4]) -> bool {
    let region = wedges.region;
    let mut span: Option<(usize, usize)> = None;
    let mut farthest: f64 = 0.0;
    for c in corners {
        let Some((k, d)) = wedges.locate(*c) else { return false };
        farthest = farthest.max(d);
        span = Some(span.map_or((k, k), |(a, b)| (a.min(k), b.max(k))));
    }
    let Some((a, b)) = span else { return false };
    // A cell that wraps behind the apex spans more than half the wedges: refuse it.
    if b - a > region.radii.len() / 2 + 1 {
        return false;
    }
    region.radii[a..=b].iter().all(|m| farthest < *m)
}

/// The region between consecutive rays of a fan, each wedge as free as the nearer of
/// its two rays (no guarantee: an obstacle may lie between two free rays).
fn fan_region(o: &Observation<'_>, sensor: &SensorConfig, out: &mut VisibleRegion) {
    out.apex = o.pose.position;
    out.heading = o.pose.heading;
    out.field_of_view = sensor.field_of_view;
    out.radii.clear();
    let rays = sensor.rays.max(2);
    let mut hits = o.hits.iter().peekable();
    let mut previous = None;
    for i in 0..rays {
        let bearing = sensor.bearing(i);
        let d = match hits.peek() {
            Some(r) if (r.bearing - bearing).abs() < 1e-12 => {
                let d = r.hit.distance;
                hits.next();
                d
            }
            _ => sensor.range,
        };
        if let Some(p) = previous {
            out.radii.push(f64::min(p, d));
        }
        previous = Some(d);
    }
}

/// What it has committed to.
#[derive(Debug, Clone)]
struct Commitment {
    /// The path flown since `t0`: a prefix, then (unless it reaches the goal) one full
    /// loiter circle.
    path: Path,
    t0: f64,
    /// Where along `path` the loiter begins, and which way it turns (`None`: the path
    /// ends at the goal).
    loiter: Option<(f64, Turn)>,
    /// The proposal's length left after the loiter's start: its optimistic cost to
    /// go from there (0 for a path to the goal).
    score: f64,
}

/// The `safe` planner for one episode.
#[derive(Debug)]
pub struct SafePlanner {
    keys: SafeKeys,
    sensor: SensorConfig,
    turn_radius: f64,
    speed: f64,
    /// Clearance plus body radius.
    margin: f64,
    launch_radius: f64,
    goal: Pose,
    known: Option<KnownFree>,
    grid: Option<OccupancyGrid>,
    search: HybridAStar,
    region: VisibleRegion,
    committed: Option<Commitment>,
    /// Whether it is circling its loiter (a full-rate turn held).
    circling: bool,
    /// When it began circling (or last tried to leave by exploring).
    circling_since: f64,
    /// Ticks to wait after a search that found nothing, and the tick it waits for.
    search_wait: u32,
    search_after: u32,
    /// Centres of loiters it circled a full turn at with nothing accepted: a static
    /// world shows nothing new from there, so no loiter is taken within a turning
    /// radius of one again (it goes to look from elsewhere, [`SafePlanner::explore`]).
    tabu: Vec<DVec2>,
    /// The optimistic grid distance to the goal of every cell (reused buffers).
    field: Vec<f64>,
    heap: BinaryHeap<Reverse<(u64, usize)>>,
    ticks: u32,
    counters: Counters,
    /// Ticks it flew with no safe commitment (outside the guarantee).
    pub unsafe_ticks: u32,
    /// The deliberately broken variant of the tests: every loiter accepted unchecked.
    unchecked_loiter: bool,
    /// Whether it leaves a loiter circled in vain (off only in a test that shows what
    /// exploring gains).
    exploring: bool,
}

impl SafePlanner {
    /// A planner for `problem` (keys validated).
    pub fn new(keys: SafeKeys, problem: &Problem<'_>) -> SafePlanner {
        let r = problem.vehicle.turn_radius;
        let margin = keys.clearance + problem.vehicle.body_radius;
        SafePlanner {
            keys,
            sensor: problem.sensor,
            turn_radius: r,
            speed: problem.vehicle.speed,
            margin,
            launch_radius: keys.launch_radius.unwrap_or(2.0 * r + margin + 2.0 * keys.resolution),
            goal: problem.goal,
            known: None,
            grid: None,
            search: HybridAStar::new(),
            region: VisibleRegion::default(),
            committed: None,
            circling: false,
            circling_since: 0.0,
            search_wait: 0,
            search_after: 0,
            tabu: Vec::new(),
            field: Vec::new(),
            heap: BinaryHeap::new(),
            ticks: 0,
            counters: Counters::default(),
            unsafe_ticks: 0,
            unchecked_loiter: false,
            exploring: true,
        }
    }

    /// The path committed to and when it was, if any (for tests that check every
    /// commitment against the true world).
    pub fn committed(&self) -> Option<(&Path, f64)> {
        self.committed.as_ref().map(|c| (&c.path, c.t0))
    }

    /// The deliberately broken variant the safety test must catch: loiters are
    /// accepted without checking that they stay in known-free space.
    #[doc(hidden)]
    pub fn with_unchecked_loiters(mut self) -> SafePlanner {
        self.unchecked_loiter = true;
        self
    }

    /// The variant that never leaves a loiter to look from elsewhere (for the test
    /// that shows what exploring gains).
    #[doc(hidden)]
    pub fn without_exploring(mut self) -> SafePlanner {
        self.exploring = false;
        self
    }

    /// The known-free grid so far.
    pub fn known_free(&self) -> Option<&KnownFree> {
        self.known.as_ref()
    }

    /// The sampling step along paths, metres.
    fn step(&self) -> f64 {
        self.keys.resolution * 0.5
    }

    /// Whether every point of the full loiter circle from `pose` turning `turn` is safe.
    fn loiter_safe(&self, known: &KnownFree, pose: Pose, turn: Turn) -> bool {
        if self.unchecked_loiter {
            return true;
        }
        let arc = Segment::Arc(Arc::from_pose(
            pose.position,
            direction(pose.heading),
            self.turn_radius,
            turn,
            std::f64::consts::TAU,
        ));
        !self.tabu_near(self.centre_of(pose, turn)) && self.segment_safe(known, &arc)
    }

    /// Whether every point of `segment`, sampled at the step, is safe.
    fn segment_safe(&self, known: &KnownFree, segment: &Segment) -> bool {
        let n = (segment.length() / self.step()).ceil().max(1.0) as usize;
        (0..=n).all(|i| known.safe(segment.point_at(segment.length() * i as f64 / n as f64)))
    }

    /// Whether a loiter about `centre` was already circled in vain.
    fn tabu_near(&self, centre: DVec2) -> bool {
        self.tabu.iter().any(|t| t.distance_squared(centre) < self.turn_radius * self.turn_radius)
    }

    /// The centre of the loiter circle from `pose` turning `turn`.
    fn centre_of(&self, pose: Pose, turn: Turn) -> DVec2 {
        DirectedCircle::through(pose.position, direction(pose.heading), self.turn_radius, turn).center
    }

    /// The centre of the committed loiter, if any.
    fn loiter_centre(&self) -> Option<DVec2> {
        let c = self.committed.as_ref()?;
        let (at, turn) = c.loiter?;
        Some(self.centre_of(c.path.pose_at(at)?, turn))
    }

    /// The optimistic grid distance to the goal of every cell (8-connected over the
    /// cells the search's grid does not block; unknown space counts free).
    fn fill_field(&mut self) {
        let (Some(known), Some(grid)) = (self.known.as_ref(), self.grid.as_ref()) else { return };
        let (nx, ny, h) = (known.nx, known.ny, known.resolution);
        self.field.clear();
        self.field.resize(nx * ny, f64::INFINITY);
        self.heap.clear();
        let Some((gx, gy)) = known.index(self.goal.position) else { return };
        let centre = |c: usize| known.origin + h * DVec2::new((c % nx) as f64 + 0.5, (c / nx) as f64 + 0.5);
        let goal = gy * nx + gx;
        self.field[goal] = 0.0;
        self.heap.push(Reverse((0, goal)));
        // Costs in micrometres as integers, so that the heap is totally ordered.
        const SCALE: f64 = 1e6;
        while let Some(Reverse((d, c))) = self.heap.pop() {
            let d = d as f64 / SCALE;
            if d > self.field[c] {
                continue;
            }
            let (x, y) = ((c % nx) as i64, (c / nx) as i64);
            for (dx, dy, w) in KING_STEPS {
                let (x2, y2) = (x + dx, y + dy);
                if x2 < 0 || y2 < 0 || x2 as usize >= nx || y2 as usize >= ny {
                    continue;
                }
                let k = y2 as usize * nx + x2 as usize;
                let next = d + w * h;
                if next < self.field[k] && !grid.blocked(centre(k)) {
                    self.field[k] = next;
                    self.heap.push(Reverse(((next * SCALE) as u64, k)));
                }
            }
        }
    }

    /// Leaves a loiter that shows nothing new: the loiter circle in known-free space,
    /// away from every loiter circled in vain, nearest the goal by the optimistic grid
    /// distance, that a safe Dubins path reaches from one of eight exits of the
    /// current circle (the shortest such path). The commitment is the arc to the
    /// exit (on the current loiter, checked when committed), the Dubins path and the
    /// full new loiter (both checked safe).
    fn explore(&mut self, pose: Pose, turn: Turn, time: f64) -> Option<Commitment> {
        self.fill_field();
        let known = self.known.as_ref()?;
        let (r, h) = (self.turn_radius, known.resolution);
        let stride = ((r / 4.0 / h).round() as usize).max(1);
        let around = (std::f64::consts::TAU * r / self.step()).ceil() as usize;
        let mut candidates: Vec<(f64, DVec2)> = Vec::new();
        for iy in (0..known.ny).step_by(stride) {
            for ix in (0..known.nx).step_by(stride) {
                let d = self.field[iy * known.nx + ix];
                let c = known.origin + h * DVec2::new(ix as f64 + 0.5, iy as f64 + 0.5);
                if !d.is_finite() || !known.safe(c + DVec2::new(r, 0.0)) || self.tabu_near(c) {
                    continue;
                }
                let on_circle = |i: usize| c + r * direction(std::f64::consts::TAU * i as f64 / around as f64);
                if (0..around).all(|i| known.safe(on_circle(i))) {
                    candidates.push((d, c));
                }
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, c) in &candidates {
            if let Some((length, path, new_turn)) = self.shortest_link(known, pose, turn, c) {
                // Any proposal with a loiter it may take is better than where it
                // went only to look.
                return Some(Commitment { path, t0: time, loiter: Some((length, new_turn)), score: f64::INFINITY });
            }
        }
        None
    }

    /// The shortest way from `pose`, circling `turn`, onto the loiter circle about `c`:
    /// an arc of the current circle to one of eight exits, a Dubins path checked safe
    /// to one of eight entries of the new circle either way round, and that full
    /// circle checked safe. The length before the new circle, the path and its turn.
    fn shortest_link(&self, known: &KnownFree, pose: Pose, turn: Turn, c: DVec2) -> Option<(f64, Path, Turn)> {
        const EXITS: usize = 8;
        const ENTRIES: usize = 8;
        let r = self.turn_radius;
        let mut best: Option<(f64, Path, Turn)> = None;
        for k in 0..EXITS {
            let sweep = std::f64::consts::TAU * k as f64 / EXITS as f64;
            let lead = Segment::Arc(Arc::from_pose(pose.position, direction(pose.heading), r, turn, sweep));
            // The lead is part of the current loiter, checked when it was committed
            // (every point of it keeps the margin inside known-free space, which
            // only grows); checking its own samples again would refuse exits
            // whose samples fall between the committed ones.
            let exit = Pose::from_position(lead.end(), pose.heading + lead.heading_change());
            for new_turn in [Turn::Left, Turn::Right] {
                let circle = DirectedCircle { center: c, radius: r, turn: new_turn };
                for e in 0..ENTRIES {
                    let d = direction(std::f64::consts::TAU * e as f64 / ENTRIES as f64);
                    let entry = Pose::from_position(circle.point_with_direction(d), d.y.atan2(d.x));
                    let Ok(dubins) = DubinsPath::shortest(exit, entry, r) else { continue };
                    let length = lead.length() + dubins.length();
                    if best.as_ref().is_some_and(|(l, _, _)| *l <= length) {
                        continue;
                    }
                    let link = dubins.to_path();
                    let around = Segment::Arc(Arc::from_pose(entry.position, d, r, new_turn, std::f64::consts::TAU));
                    if !link.pieces(0.0, link.length()).all(|(s, _)| self.segment_safe(known, &s))
                        || !self.segment_safe(known, &around)
                    {
                        continue;
                    }
                    let lead = (sweep > 0.0).then_some(lead);
                    let segments = lead.into_iter().chain(link.pieces(0.0, link.length()).map(|(s, _)| s));
                    best = Some((length, Path::new(pose.heading, segments.chain([around])), new_turn));
                }
            }
        }
        best
    }

    /// The commitment `path` (from the current pose) allows: all of it if it reaches
    /// the goal in safe space, else its longest prefix that ends in a safe loiter.
    fn evaluate(&self, known: &KnownFree, path: &Path, t0: f64) -> Option<Commitment> {
        let (length, step) = (path.length(), self.step());
        let n = (length / step).ceil() as usize;
        let mut last_safe = None;
        for i in 0..=n {
            let s = (i as f64 * step).min(length);
            let p = path.pose_at(s)?.position;
            if !known.safe(p) {
                break;
            }
            last_safe = Some(s);
            if i == n {
                return Some(Commitment { path: path.clone(), t0, loiter: None, score: 0.0 });
            }
        }
        let mut s = last_safe?;
        let back = step.max(self.keys.resolution * 2.0);
        loop {
            let pose = path.pose_at(s)?;
            if let Some((bend, turn)) = self.loiter_from(known, pose) {
                let mut segments: Vec<Segment> = path.pieces(0.0, s).map(|(seg, _)| seg).collect();
                let mut at = s;
                let mut from = pose;
                if let Some(bend) = bend {
                    at += bend.length();
                    from = Pose::from_position(bend.end(), pose.heading + bend.heading_change());
                    segments.push(bend);
                }
                segments.push(Segment::Arc(Arc::from_pose(
                    from.position,
                    direction(from.heading),
                    self.turn_radius,
                    turn,
                    std::f64::consts::TAU,
                )));
                let committed = Path::new(path.start_heading(), segments);
                return Some(Commitment { path: committed, t0, loiter: Some((at, turn)), score: length - s });
            }
            if s <= 0.0 {
                return None;
            }
            s = (s - back).max(0.0);
        }
    }

    /// A safe loiter from `pose`: straight away, or after a bend of up to a quarter
    /// turn either way (checked safe too), turning either way; the bend (if any) and
    /// the loiter's turn.
    fn loiter_from(&self, known: &KnownFree, pose: Pose) -> Option<(Option<Segment>, Turn)> {
        for turn in [Turn::Left, Turn::Right] {
            if self.loiter_safe(known, pose, turn) {
                return Some((None, turn));
            }
        }
        for quarter in [1.0, 2.0, 3.0] {
            for bend_turn in [Turn::Left, Turn::Right] {
                let sweep = quarter * std::f64::consts::FRAC_PI_6;
                let bend = Segment::Arc(Arc::from_pose(
                    pose.position,
                    direction(pose.heading),
                    self.turn_radius,
                    bend_turn,
                    sweep,
                ));
                let n = (bend.length() / self.step()).ceil() as usize;
                if !(0..=n).all(|i| known.safe(bend.point_at(bend.length() * i as f64 / n as f64))) {
                    continue;
                }
                let end = Pose::from_position(bend.end(), pose.heading + bend.heading_change());
                for turn in [Turn::Left, Turn::Right] {
                    if self.loiter_safe(known, end, turn) {
                        return Some((Some(bend), turn));
                    }
                }
            }
        }
        None
    }

    /// The proposals from `pose`: the Dubins path if it is safe all the way to the
    /// goal, else hybrid A* on the grid (unknown space free), and the Dubins path's
    /// own safe prefix only if the search finds nothing.
    fn propose(&mut self, pose: Pose, time: f64) -> Option<Commitment> {
        let known = self.known.as_ref()?;
        let dubins = DubinsPath::shortest(pose, self.goal, self.turn_radius).ok().map(|d| d.to_path());
        let straight = dubins.as_ref().and_then(|p| self.evaluate(known, p, time));
        if straight.as_ref().is_some_and(|b| b.loiter.is_none()) {
            return straight;
        }
        // A search that found nothing is not run again at once: the wait doubles with
        // every failure (up to eight proposal periods) and ends with a success.
        if self.ticks < self.search_after {
            return straight;
        }
        let grid = self.grid.as_ref()?;
        let config = HybridConfig { node_limit: self.keys.node_limit, ..HybridConfig::default() };
        let slack = self.margin + grid.resolution() * 2.0;
        let searched = self.search.plan(grid, pose, self.goal, self.turn_radius, slack, &config);
        self.search_wait = match searched {
            Some(_) => 0,
            None => (2 * self.search_wait).clamp(self.keys.replan_ticks, 8 * self.keys.replan_ticks),
        };
        self.search_after = self.ticks + self.search_wait;
        let known = self.known.as_ref()?;
        searched.and_then(|path| self.evaluate(known, &path, time)).or(straight)
    }

    /// Commits to `c`.
    fn commit(&mut self, c: Commitment) -> Decision {
        self.counters.replans += 1;
        self.circling = false;
        let path = c.path.clone();
        self.committed = Some(c);
        Decision::Follow(path)
    }

    fn update_grid(&mut self, o: &Observation<'_>) {
        if let Some(grid) = &mut self.grid {
            grid.add_readings(o.pose, o.hits, &self.sensor, |_| {});
        }
    }

    fn update_known(&mut self, o: &Observation<'_>) {
        let Some(known) = &mut self.known else { return };
        match o.visible.filter(|_| self.keys.visibility) {
            Some(region) => known.mark_region(region),
            None => {
                fan_region(o, &self.sensor, &mut self.region);
                known.mark_region(&self.region);
            }
        }
    }
}

impl Planner for SafePlanner {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        self.goal = goal;
        let margin = self.sensor.range + 4.0 * self.turn_radius + self.launch_radius;
        let (lo, hi) = (
            start.position.min(goal.position) - DVec2::splat(margin),
            start.position.max(goal.position) + DVec2::splat(margin),
        );
        let reach = self.margin + self.step() * 0.5;
        let mut known = KnownFree::new(lo, hi, self.keys.resolution, reach);
        known.mark_disc(start.position, self.launch_radius);
        self.known = Some(known);
        // Inflated as far as the safety check reaches, so that the search proposes
        // what the check can accept.
        self.grid = Some(OccupancyGrid::new(lo, hi, self.keys.resolution, reach + self.keys.resolution));
        // The first commitment, from the launch disc alone; the first tick may improve
        // it with what it sees.
        match self.propose(start, 0.0) {
            Some(c) => {
                let path = c.path.clone();
                self.committed = Some(c);
                Begin::Follow(path)
            }
            // No safe commitment yet (the launch disc holds no loiter circle): circle
            // at the start, where space is most likely free, until one is found.
            None => {
                let arc = Arc::from_pose(
                    start.position,
                    direction(start.heading),
                    self.turn_radius,
                    Turn::Left,
                    std::f64::consts::TAU,
                );
                Begin::Follow(Path::new(start.heading, [Segment::Arc(arc)]))
            }
        }
    }

    fn visible_wedges(&self) -> Option<usize> {
        self.keys.visibility.then(|| ((self.sensor.field_of_view * WEDGES_PER_RADIAN).ceil() as usize).max(1))
    }

    fn tick(&mut self, o: &Observation<'_>) -> Decision {
        self.update_known(o);
        self.update_grid(o);
        self.ticks += 1;
        if self.committed.is_none() {
            self.unsafe_ticks += 1;
        }
        if self.committed.as_ref().is_some_and(|c| c.loiter.is_none()) {
            return Decision::Keep;
        }
        let along = self.committed.as_ref().map(|c| self.speed * (o.time - c.t0));
        let on_loiter =
            self.committed.as_ref().zip(along).is_some_and(|(c, s)| c.loiter.is_some_and(|(at, _)| s >= at));
        let arriving = on_loiter && !self.circling;
        let due = self.committed.is_none() || arriving || self.ticks.is_multiple_of(self.keys.replan_ticks);
        if due {
            if let Some(c) = self.propose(o.pose, o.time) {
                let better = match &self.committed {
                    None => true,
                    Some(current) => c.loiter.is_none() || c.score < current.score - self.keys.resolution,
                };
                if better {
                    return self.commit(c);
                }
            } else if self.committed.is_none() {
                self.counters.infeasible_replans += 1;
            }
        }
        // Nothing better: fly what is committed; on the loiter, keep circling it, and
        // after a full turn with nothing accepted, go to look from elsewhere.
        let Some((_, turn)) = self.committed.as_ref().and_then(|c| c.loiter) else { return Decision::Keep };
        if on_loiter && !self.circling {
            self.circling = true;
            self.circling_since = o.time;
            return Decision::Turn(turn);
        }
        let full_turn = std::f64::consts::TAU * self.turn_radius / self.speed;
        if self.exploring && due && self.circling && o.time - self.circling_since >= full_turn {
            if let Some(centre) = self.loiter_centre()
                && !self.tabu_near(centre)
            {
                self.tabu.push(centre);
            }
            self.circling_since = o.time;
            if let Some(c) = self.explore(o.pose, turn, o.time) {
                return self.commit(c);
            }
        }
        Decision::Keep
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The bisection finds the wedge `atan2` does, except within rounding of a
    /// boundary (where either wedge is right: both are closed).
    #[test]
    fn wedges_by_cross_products_match_the_angle() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut compared = 0;
        for _ in 0..200 {
            let region = VisibleRegion {
                apex: DVec2::new(rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0)),
                heading: rng.random_range(-7.0..7.0),
                field_of_view: rng.random_range(0.1..3.1),
                radii: vec![10.0; rng.random_range(1..200)],
            };
            let wedges = Wedges::new(&region, Vec::new());
            for _ in 0..500 {
                let p = region.apex + DVec2::new(rng.random_range(-40.0..40.0), rng.random_range(-40.0..40.0));
                let (by_angle, by_cross) = (region.wedge_of(p), wedges.locate(p));
                let v = p - region.apex;
                let near_boundary = (0..=region.radii.len()).any(|i| {
                    region.boundary(i).perp_dot(v).abs() < 1e-9 * v.length() && region.boundary(i).dot(v) > 0.0
                });
                if !near_boundary {
                    assert_eq!(by_angle, by_cross, "{region:?} {p}");
                    compared += 1;
                }
            }
        }
        assert!(compared > 90_000, "{compared}");
    }
}
