//! The known-map planner: the shortest path from a start pose to a goal pose around
//! known circles, in the family of tangent-graph paths (the paper's "basic Dubins").
//!
//! The family: an arc on a start turning circle, then any number of (directed tangent
//! segment, arc on an avoidance circle) pairs, then a tangent onto a goal turning
//! circle and an arc to the goal pose; plus the six direct Dubins words. Every segment
//! and arc must keep out of every avoidance circle (touching allowed). An avoidance
//! circle smaller than the turning radius blocks but has no arcs of its own.
//!
//! What the family leaves out: turns at the minimum radius in free space between
//! obstacles (a path that must reverse direction between two circles), and CCC words
//! anywhere but directly from start to goal. In cluttered scenes the true optimum may
//! therefore be shorter, or exist where this planner reports [`PlanError::NoPath`].
//!
//! Search: A* over tangent states (a state is "arrived on circle Z by the tangent from
//! Y"), with the straight-line distance to the goal as the heuristic (consistent:
//! every edge is at least as long as the displacement it makes). Tangents are built
//! lazily, when their circle is first expanded; each tangent is checked for
//! collisions when it is built (eagerly, so that a blocked one never enters the
//! queue), and the verdict is shared with its reverse. Arcs are checked when the
//! state that needs them is popped.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use geometry::{
    Arc, Circle, DVec2, DirectedCircle, DubinsPath, Line, Path, Pose, Segment, Turn, angle_of, sweep_between_angles,
};

use crate::error::PlanError;
use crate::grid::CircleGrid;

/// Distances within this many metres of an avoidance circle's radius count as
/// touching, not entering: tangent segments touch their circles up to round-off.
pub const TOUCH_EPS: f64 = 1e-9;

/// State bit: closed by the search.
const CLOSED: u8 = 1;

/// What is known of one tangent segment's collisions (shared with its reverse).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    /// Not checked yet.
    Unknown,
    /// Checked: it hits no avoidance circle.
    Free,
    /// Checked: it enters an avoidance circle.
    Blocked,
}

/// What a node of the graph is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Start,
    Goal,
    Obstacle,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    circle: DirectedCircle,
    role: Role,
    /// Range into `TangentGraph::neighbors`: the blockers that overlap this circle, the
    /// only ones that can block an arc on it.
    neighbors: (u32, u32),
    /// Index of the blocker this node follows (obstacle nodes), to skip in checks.
    blocker: Option<u32>,
}

#[derive(Debug, Clone, Copy)]
struct Edge {
    to: u32,
    start: DVec2,
    direction: DVec2,
    /// `angle_of(direction)`, so that arc costs need no `atan2`.
    angle: f64,
    length: f64,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    /// At a start circle, at the start pose.
    Root { node: u32 },
    /// Arrived by edge `edge` of node `from` (its end lies on the edge's `to` node).
    Arrive { from: u32, edge: u32 },
    /// The final arc on the goal circle the parent arrived on.
    Finish,
    /// A direct Dubins word from start to goal.
    Direct { path: usize },
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    g: f64,
    kind: Kind,
    parent: u32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Queued {
    f: f64,
    entry: u32,
}

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f; ties broken by entry order, so the search is deterministic.
        other.f.total_cmp(&self.f).then_with(|| other.entry.cmp(&self.entry))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The tangent-graph planner, with buffers kept between calls so that repeated
/// planning reuses its memory.
#[derive(Debug, Default)]
pub struct TangentGraph {
    nodes: Vec<Node>,
    blockers: Vec<Circle>,
    neighbors: Vec<u32>,
    edges: Vec<Vec<Edge>>,
    built: Vec<bool>,
    /// First state index of each node's edges (valid once built).
    state_offset: Vec<u32>,
    /// Per state: the [`CLOSED`] bit.
    state: Vec<u8>,
    entries: Vec<Entry>,
    heap: BinaryHeap<Queued>,
    direct: Vec<DubinsPath>,
    start_direction: DVec2,
    /// The blockers binned for line checks.
    grid: CircleGrid,
    /// `[from * nodes + to]`: whether the tangent between the two nodes is free, shared
    /// with its reverse.
    line_free: Vec<Verdict>,
    /// How many states the last search closed (for benchmarks and tests).
    expanded: usize,
}

impl TangentGraph {
    /// A planner with empty buffers.
    pub fn new() -> TangentGraph {
        TangentGraph::default()
    }

    /// How many states the last call to [`TangentGraph::plan`] expanded.
    pub fn last_expansions(&self) -> usize {
        self.expanded
    }

    /// The shortest tangent-graph path from `start` to `goal` with minimum turning
    /// radius `turn_radius` metres around the avoidance circles `circles` (already
    /// inflated: the path keeps out of each disc, touching allowed). Circles of radius
    /// at least `turn_radius` are followed in both directions; smaller ones only block.
    ///
    /// # Errors
    /// [`PlanError::Invalid`] for a bad pose, radius or circle; [`PlanError::NoPath`]
    /// when no path of the family is collision-free.
    ///
    /// ```
    /// use geometry::{Circle, DVec2, Pose};
    /// use planner::TangentGraph;
    /// let mut planner = TangentGraph::new();
    /// let around = [Circle::new(DVec2::new(10.0, 0.0), 3.0)];
    /// let path = planner.plan(Pose::new(0.0, 0.0, 0.0), Pose::new(20.0, 0.0, 0.0), 1.0, &around)?;
    /// assert!(path.length() > 20.0);
    /// # Ok::<(), planner::PlanError>(())
    /// ```
    pub fn plan(&mut self, start: Pose, goal: Pose, turn_radius: f64, circles: &[Circle]) -> Result<Path, PlanError> {
        // Validates the poses and the radius.
        let dubins = DubinsPath::each_word(start, goal, turn_radius)?;
        for c in circles {
            if !(c.center.is_finite() && c.radius.is_finite() && c.radius > 0.0) {
                return Err(PlanError::Invalid(geometry::GeometryError::InvalidRadius { radius: c.radius }));
            }
        }
        self.setup(start, goal, turn_radius, circles);
        self.direct.clear();
        self.direct.extend(dubins.into_iter().flatten());
        self.search(start, goal)
    }

    fn setup(&mut self, start: Pose, goal: Pose, r: f64, circles: &[Circle]) {
        self.nodes.clear();
        self.blockers.clear();
        self.neighbors.clear();
        self.entries.clear();
        self.heap.clear();
        self.state.clear();
        self.expanded = 0;
        self.start_direction = start.direction();
        self.blockers.extend_from_slice(circles);
        self.grid.rebuild(circles);
        let push = |nodes: &mut Vec<Node>, circle: DirectedCircle, role, blocker| {
            nodes.push(Node { circle, role, neighbors: (0, 0), blocker });
        };
        for turn in [Turn::Left, Turn::Right] {
            push(&mut self.nodes, start.turning_circle(r, turn), Role::Start, None);
        }
        for turn in [Turn::Left, Turn::Right] {
            push(&mut self.nodes, goal.turning_circle(r, turn), Role::Goal, None);
        }
        let followable = r * (1.0 - 1e-12);
        for (i, c) in circles.iter().enumerate() {
            if c.radius >= followable {
                for turn in [Turn::Left, Turn::Right] {
                    push(&mut self.nodes, c.directed(turn), Role::Obstacle, Some(i as u32));
                }
            }
        }
        for node in &mut self.nodes {
            let from = self.neighbors.len() as u32;
            let own = node.circle.circle();
            for (k, b) in self.blockers.iter().enumerate() {
                if Some(k as u32) != node.blocker && own.center.distance(b.center) < own.radius + b.radius {
                    self.neighbors.push(k as u32);
                }
            }
            node.neighbors = (from, self.neighbors.len() as u32);
        }
        let n = self.nodes.len();
        if self.edges.len() < n {
            self.edges.resize_with(n, Vec::new);
        }
        self.built.clear();
        self.built.resize(n, false);
        self.line_free.clear();
        self.line_free.resize(n * n, Verdict::Unknown);
        self.state_offset.clear();
        self.state_offset.resize(n, 0);
    }

    fn push(&mut self, g: f64, h: f64, kind: Kind, parent: u32) {
        let entry = self.entries.len() as u32;
        self.entries.push(Entry { g, kind, parent });
        self.heap.push(Queued { f: g + h, entry });
    }

    fn search(&mut self, start: Pose, goal: Pose) -> Result<Path, PlanError> {
        let h0 = start.position.distance(goal.position);
        for node in 0..2 {
            self.push(0.0, h0, Kind::Root { node }, u32::MAX);
        }
        for i in 0..self.direct.len() {
            self.push(self.direct[i].length(), 0.0, Kind::Direct { path: i }, u32::MAX);
        }
        while let Some(Queued { entry, .. }) = self.heap.pop() {
            let e = self.entries[entry as usize];
            match e.kind {
                Kind::Direct { path } => {
                    let p = self.direct[path];
                    if p.segments().iter().all(|s| self.segment_clear(s)) {
                        return Ok(p.to_path());
                    }
                }
                Kind::Finish => {
                    let (node, direction, _) = self.arrival(e.parent);
                    let arc = Arc::between_directions(self.nodes[node as usize].circle, direction, goal.direction());
                    if self.arc_clear(node, &arc) {
                        return Ok(self.reconstruct(entry, start, goal));
                    }
                }
                Kind::Root { node } => self.expand(entry, node, start.direction(), angle_of(start.direction()), goal),
                Kind::Arrive { from, edge } => {
                    let state = (self.state_offset[from as usize] + edge) as usize;
                    if self.state[state] & CLOSED != 0 {
                        continue;
                    }
                    let (parent_node, parent_dir, _) = self.arrival(e.parent);
                    debug_assert_eq!(parent_node, from);
                    let ed = self.edges[from as usize][edge as usize];
                    // The tangent was checked when the edge was built; the arc depends
                    // on where the parent arrived.
                    let arc = Arc::between_directions(self.nodes[from as usize].circle, parent_dir, ed.direction);
                    if !self.arc_clear(from, &arc) {
                        continue;
                    }
                    self.state[state] |= CLOSED;
                    self.expanded += 1;
                    self.expand(entry, ed.to, ed.direction, ed.angle, goal);
                }
            }
        }
        Err(PlanError::NoPath)
    }

    /// The node an entry stands on, the direction of travel there and its angle.
    fn arrival(&self, entry: u32) -> (u32, DVec2, f64) {
        let e = self.entries[entry as usize];
        match e.kind {
            Kind::Root { node } => (node, self.start_direction, angle_of(self.start_direction)),
            Kind::Arrive { from, edge } => {
                let ed = self.edges[from as usize][edge as usize];
                (ed.to, ed.direction, ed.angle)
            }
            Kind::Finish | Kind::Direct { .. } => unreachable!("finished entries have no successors"),
        }
    }

    fn expand(&mut self, entry: u32, node: u32, direction: DVec2, angle: f64, goal: Pose) {
        let g = self.entries[entry as usize].g;
        let here = self.nodes[node as usize];
        if here.role == Role::Goal {
            let sweep = geometry::sweep_angle(direction, goal.direction(), here.circle.turn);
            self.push(g + here.circle.radius * sweep, 0.0, Kind::Finish, entry);
            return;
        }
        self.build_edges(node);
        for k in 0..self.edges[node as usize].len() {
            let ed = self.edges[node as usize][k];
            let sweep = sweep_between_angles(angle, ed.angle, here.circle.turn);
            let g2 = g + here.circle.radius * sweep + ed.length;
            let end = ed.start + ed.length * ed.direction;
            self.push(g2, end.distance(goal.position), Kind::Arrive { from: node, edge: k as u32 }, entry);
        }
    }

    fn build_edges(&mut self, node: u32) {
        if self.built[node as usize] {
            return;
        }
        let from = self.nodes[node as usize];
        let mut edges = std::mem::take(&mut self.edges[node as usize]);
        edges.clear();
        for (j, to) in self.nodes.iter().enumerate() {
            let skip = j == node as usize
                || to.role == Role::Start
                // Start to goal directly is what the Dubins words cover.
                || (from.role == Role::Start && to.role == Role::Goal)
                // The same circle the other way round.
                || (to.blocker.is_some() && to.blocker == from.blocker);
            if skip {
                continue;
            }
            // Eager: a tangent is checked once, when its circle is first expanded, so
            // only free tangents enter the queue (most far ones are blocked). The
            // tangent from Y to Z is, travelled backwards, the tangent from Z to Y with
            // both turns flipped (nodes come in pairs, so the flip is `^ 1`): one check
            // answers both.
            let Some(t) = from.circle.tangent_to(&to.circle) else { continue };
            let n = self.nodes.len();
            let known = self.line_free[node as usize * n + j];
            let free = if known != Verdict::Unknown {
                known == Verdict::Free
            } else {
                let free = self.line_clear(t.start, t.direction, t.length);
                let verdict = if free { Verdict::Free } else { Verdict::Blocked };
                self.line_free[node as usize * n + j] = verdict;
                self.line_free[(j ^ 1) * n + (node as usize ^ 1)] = verdict;
                free
            };
            if free {
                let angle = angle_of(t.direction);
                edges.push(Edge { to: j as u32, start: t.start, direction: t.direction, angle, length: t.length });
            }
        }
        self.edges[node as usize] = edges;
        self.built[node as usize] = true;
        self.state_offset[node as usize] = self.state.len() as u32;
        let added = self.edges[node as usize].len();
        self.state.resize(self.state.len() + added, 0);
    }

    /// Whether a segment (line or arc) keeps out of every blocker, touching allowed.
    fn segment_clear(&self, segment: &Segment) -> bool {
        match segment {
            Segment::Line(l) => self.line_clear(l.start, l.direction, l.length),
            Segment::Arc(_) => {
                segment.length() <= 0.0
                    || self.blockers.iter().all(|b| segment.distance_to_point(b.center) >= b.radius - TOUCH_EPS)
            }
        }
    }

    /// Whether the line from `start` along unit `direction` for `length` metres keeps
    /// out of every blocker, touching allowed. Only the blockers of the grid cells the
    /// line crosses are tested, nearest first, each first against the carrier line.
    fn line_clear(&self, start: DVec2, direction: DVec2, length: f64) -> bool {
        if length <= 0.0 {
            return true;
        }
        let blocks = |k: u32| {
            let b = self.blockers[k as usize];
            let w = b.center - start;
            let reach = b.radius - TOUCH_EPS;
            let along = w.dot(direction);
            if along < -reach || along > length + reach || direction.perp_dot(w).abs() >= reach {
                return false;
            }
            (start + along.clamp(0.0, length) * direction).distance(b.center) < reach
        };
        !self.grid.any_along(start, direction, length, blocks)
    }

    /// Whether an arc on node `node`'s circle keeps out of the blockers overlapping it.
    fn arc_clear(&self, node: u32, arc: &Arc) -> bool {
        if arc.sweep <= 0.0 {
            return true;
        }
        let (from, to) = self.nodes[node as usize].neighbors;
        self.neighbors[from as usize..to as usize].iter().all(|&k| {
            let b = self.blockers[k as usize];
            arc.distance_to_point(b.center) >= b.radius - TOUCH_EPS
        })
    }

    fn reconstruct(&self, finish: u32, start: Pose, goal: Pose) -> Path {
        let mut chain = Vec::new();
        let mut at = self.entries[finish as usize].parent;
        while at != u32::MAX {
            chain.push(at);
            at = self.entries[at as usize].parent;
        }
        chain.reverse();
        let mut segments = Vec::with_capacity(2 * chain.len() + 1);
        let (mut node, mut direction, _) = self.arrival(chain[0]);
        for &entry in &chain[1..] {
            let Kind::Arrive { from, edge } = self.entries[entry as usize].kind else { unreachable!("only arrivals") };
            let ed = self.edges[from as usize][edge as usize];
            segments.push(Segment::Arc(Arc::between_directions(
                self.nodes[from as usize].circle,
                direction,
                ed.direction,
            )));
            segments.push(Segment::Line(Line { start: ed.start, direction: ed.direction, length: ed.length }));
            node = ed.to;
            direction = ed.direction;
        }
        segments.push(Segment::Arc(Arc::between_directions(
            self.nodes[node as usize].circle,
            direction,
            goal.direction(),
        )));
        Path::new(start.heading, segments)
    }
}

/// The avoidance circles of known circular obstacles: each inflated by `clearance` and
/// never smaller than the turning radius, `max(R + clearance, r)`.
pub fn avoidance_circles(obstacles: impl IntoIterator<Item = Circle>, clearance: f64, turn_radius: f64) -> Vec<Circle> {
    obstacles.into_iter().map(|c| Circle::new(c.center, (c.radius + clearance).max(turn_radius))).collect()
}

/// How far outside an avoidance circle the vehicle is put when its inflation
/// shrinks, and by how much the goal guard clears a goal circle, metres.
pub const GUARD_MARGIN: f64 = 1e-3;

/// The avoidance circle about `center` of `radius` metres for a vehicle at `x`: whole
/// when the vehicle is at least [`GUARD_MARGIN`] outside it, else shrunk to leave the
/// vehicle that far outside but never below `core` metres (the obstacle itself);
/// `None` when the vehicle is within `core` of the centre (no plan can start there).
/// The one rule the online planner's estimates and the predictive plan's movers share.
pub fn shrunk_avoidance(center: DVec2, radius: f64, core: f64, x: DVec2) -> Option<Circle> {
    let d = center.distance(x);
    if d >= radius + GUARD_MARGIN {
        Some(Circle::new(center, radius))
    } else {
        (d >= core).then(|| Circle::new(center, (d - GUARD_MARGIN).max(core)))
    }
}
