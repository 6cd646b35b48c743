//! Hybrid A* (Dolgov, Thrun, Montemerlo and Diebel, 2010) for a Dubins vehicle on an
//! occupancy grid: the search expands continuous poses by three motion primitives of
//! one length (an arc at the full rate either way and a straight), prunes a pose when
//! its cell and heading bin were reached more cheaply, is guided by the larger of two
//! lower bounds on the remaining length (Dolgov et al.'s pair): the obstacle-free Dubins
//! distance, and the 8-connected grid distance to the goal round the occupied cells
//! (a Dial's-algorithm sweep of the grid, made only when a quick search on the Dubins
//! bound alone fails), and tries an analytic Dubins shot to the goal pose as it goes
//! ([`HybridAStar::plan`], the replanner's search). [`HybridAStar::plan_shortest`] is
//! the map reference's: exact clearance checks and the shortest shot rather than the
//! first (design §9.4). Every path either returns is made of exact arcs of radius `r`
//! and lines, and ends exactly at the goal pose.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use geometry::{Arc, DVec2, DirectedCircle, DubinsPath, Line, Path, Pose, Segment, Turn};
use rustc_hash::FxHashMap;

use crate::occupancy::OccupancyGrid;

/// The search's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridConfig {
    /// Heading bins of the closed set.
    pub heading_bins: u32,
    /// The most poses one search expands (bounded work per replan).
    pub node_limit: usize,
}

impl Default for HybridConfig {
    fn default() -> Self {
        HybridConfig { heading_bins: 72, node_limit: 4000 }
    }
}

#[derive(Debug, Clone, Copy)]
struct Node {
    pose: Pose,
    g: f64,
    parent: u32,
    /// The primitive that reached it (none for the root).
    piece: Option<Segment>,
}

/// A pose of [`HybridAStar::plan_shortest`]: the primitive that reached it is made
/// again from its parent's pose when the path is read back, so it is not stored.
#[derive(Debug, Clone, Copy)]
struct Reached {
    pose: Pose,
    g: f64,
    /// A lower bound, metres, on how much farther than the clearance every obstacle
    /// is from the pose (negative: not known).
    room: f64,
    parent: u32,
    /// The primitive's turn: `None` straight.
    turn: Option<Turn>,
}

/// What [`HybridAStar::plan_shortest`] asks of the known map.
#[derive(Clone, Copy)]
pub struct MapQueries<'a> {
    /// Whether a piece keeps the clearance (exactly).
    pub free: &'a dyn Fn(&Segment) -> bool,
    /// A lower bound, metres, on how much farther than the clearance every obstacle
    /// is from a point: a piece that stays within it of the point is `free`.
    pub room: &'a dyn Fn(DVec2) -> f64,
}

impl std::fmt::Debug for MapQueries<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("MapQueries")
    }
}

/// What an entry of the open list stands for ([`HybridAStar::plan`] pushes only
/// poses, as `Fresh`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EntryKind {
    /// A pose, bounded ([`HybridAStar::plan_shortest`]: by the grid distance alone).
    Fresh,
    /// A pose whose bound includes its Dubins distance.
    Bounded,
    /// A pose's Dubins shot to the goal, at its exact length, not yet checked.
    Shot,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    f: f64,
    /// Order of insertion: ties go to the earlier entry.
    seq: u32,
    node: u32,
    kind: EntryKind,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then_with(|| other.seq.cmp(&self.seq))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The search, with buffers kept between calls.
#[derive(Debug, Default)]
pub struct HybridAStar {
    nodes: Vec<Node>,
    open: BinaryHeap<Entry>,
    reached: Vec<Reached>,
    closed: FxHashMap<(i64, i64, u32), f64>,
    expanded: usize,
    /// Grid distance to the goal, in fifths of a cell (`u32::MAX`: unreachable).
    field: Vec<u32>,
    buckets: Vec<Vec<usize>>,
}

/// Grid steps in fifths of a cell: 5 straight, 7 diagonal (5·√2 = 7.07 rounded down,
/// so the distance stays a lower bound).
const STRAIGHT: u32 = 5;
const DIAGONAL: u32 = 7;
/// A knight's move (2, 1): 5·√5 = 11.18, rounded down.
const KNIGHT: u32 = 11;

/// The eight neighbours.
const KING: [(i64, i64, u32); 8] = [
    (-1, -1, DIAGONAL),
    (0, -1, STRAIGHT),
    (1, -1, DIAGONAL),
    (-1, 0, STRAIGHT),
    (1, 0, STRAIGHT),
    (-1, 1, DIAGONAL),
    (0, 1, STRAIGHT),
    (1, 1, DIAGONAL),
];

/// The eight knight's moves.
const KNIGHTS: [(i64, i64, u32); 8] = [
    (-2, -1, KNIGHT),
    (-1, -2, KNIGHT),
    (1, -2, KNIGHT),
    (2, -1, KNIGHT),
    (-2, 1, KNIGHT),
    (-1, 2, KNIGHT),
    (1, 2, KNIGHT),
    (2, 1, KNIGHT),
];

/// The eight neighbours and the eight knight's moves: a grid distance within 2% of
/// the straight-line one in every direction (the worst, at a slope of 1/5, is
/// 1.04 / √1.04 = 1.0198 times it), where eight neighbours alone overshoot by up to 8%.
const KING_AND_KNIGHT: [(i64, i64, u32); 16] = {
    let mut moves = [(0, 0, 0); 16];
    let mut i = 0;
    while i < 8 {
        moves[i] = KING[i];
        moves[i + 8] = KNIGHTS[i];
        i += 1;
    }
    moves
};

/// The most [`KING_AND_KNIGHT`]'s distance exceeds the straight-line one, as a factor.
const KNIGHT_OVERSHOOT: f64 = 1.02;

/// Where a path may go: the grid's blocked cells are off limits, except that within
/// `start_slack` metres of the start only occupied cells are (a vehicle already inside
/// an inflated cell can still leave it).
struct Free<'a> {
    grid: &'a OccupancyGrid,
    start: Pose,
    start_slack: f64,
}

impl Free<'_> {
    fn segment(&self, s: &Segment) -> bool {
        let ds = self.grid.resolution() * 0.5;
        let n = (s.length() / ds).ceil().max(1.0) as usize;
        (0..=n).all(|i| {
            let p = s.point_at(s.length() * i as f64 / n as f64);
            if p.distance(self.start.position) <= self.start_slack {
                !self.grid.occupied(p)
            } else {
                !self.grid.blocked(p)
            }
        })
    }

    fn path(&self, path: &Path) -> bool {
        path.segments().iter().all(|s| self.segment(s))
    }
}

/// The primitives' length on cells of `res` metres at turning radius `r`: long
/// enough to leave the cell, short enough to thread gaps.
fn step_length(res: f64, r: f64) -> f64 {
    (res * 1.5 * std::f64::consts::SQRT_2).max(r * 0.2).min(r * std::f64::consts::FRAC_PI_2)
}

/// The closed set's key of a pose: its cell of `res` metres and its heading bin.
fn closed_key(res: f64, heading_bins: u32) -> impl Fn(Pose) -> (i64, i64, u32) {
    let bins = f64::from(heading_bins.max(8));
    move |p: Pose| {
        let h = p.heading.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * bins;
        ((p.position.x / res).floor() as i64, (p.position.y / res).floor() as i64, (h as u32) % bins as u32)
    }
}

/// A lower bound, metres, on the remaining length from `p` by the grid distance
/// `field` (fifths of a cell): divided by `overshoot` (the most the field's moves
/// exceed a straight line), less `slack` cells (where the poses lie in their
/// cells). Off the grid only the straight line to `goal` bounds it.
fn field_bound(grid: &OccupancyGrid, field: &[u32], goal: DVec2, p: Pose, (overshoot, slack): (f64, f64)) -> f64 {
    match grid.cell(p.position) {
        None => p.position.distance(goal),
        Some(c) if field[c] == u32::MAX => f64::INFINITY,
        Some(c) => (f64::from(field[c]) / f64::from(STRAIGHT) / overshoot - slack).max(0.0) * grid.resolution(),
    }
}

/// The motion primitive of `step` metres from `pose`: straight, or an arc of radius
/// `r` turning `turn`.
fn primitive(pose: Pose, turn: Option<Turn>, r: f64, step: f64) -> Segment {
    match turn {
        None => Segment::Line(Line { start: pose.position, direction: pose.direction(), length: step }),
        Some(t) => {
            let circle = DirectedCircle::through(pose.position, pose.direction(), r, t);
            Segment::Arc(Arc::new(circle, pose.direction(), step / r))
        }
    }
}

fn end_pose(s: &Segment, start: Pose) -> Pose {
    match s {
        Segment::Line(l) => Pose::from_position(l.end(), start.heading),
        Segment::Arc(a) => Pose::from_position(a.end(), start.heading + a.circle.turn.sign() * a.sweep),
    }
}

impl HybridAStar {
    /// An empty search.
    pub fn new() -> HybridAStar {
        HybridAStar::default()
    }

    /// Dial's algorithm from the goal's cell over the cells `passable` admits, with
    /// the moves `moves` (offsets and costs in fifths of a cell).
    fn distance_field(
        &mut self,
        grid: &OccupancyGrid,
        goal: DVec2,
        moves: &[(i64, i64, u32)],
        passable: impl Fn(usize) -> bool,
    ) {
        let (nx, ny) = grid.dims();
        self.field.clear();
        self.field.resize(nx * ny, u32::MAX);
        let Some(g) = grid.cell(goal) else { return };
        let width = moves.iter().map(|m| m.2).max().unwrap_or(STRAIGHT) as usize + 1;
        self.buckets.resize_with(width, Vec::new);
        self.buckets.iter_mut().for_each(Vec::clear);
        self.field[g] = 0;
        self.buckets[0].push(g);
        let (mut d, mut pending) = (0u32, 1usize);
        while pending > 0 {
            let bucket = std::mem::take(&mut self.buckets[d as usize % width]);
            for &c in &bucket {
                pending -= 1;
                if self.field[c] != d {
                    continue;
                }
                let (x, y) = ((c % nx) as i64, (c / nx) as i64);
                for &(dx, dy, cost) in moves {
                    let (x2, y2) = (x + dx, y + dy);
                    if x2 < 0 || y2 < 0 || x2 >= nx as i64 || y2 >= ny as i64 {
                        continue;
                    }
                    let k = y2 as usize * nx + x2 as usize;
                    let nd = d + cost;
                    if passable(k) && nd < self.field[k] {
                        self.field[k] = nd;
                        self.buckets[nd as usize % width].push(k);
                        pending += 1;
                    }
                }
            }
            let mut reuse = bucket;
            reuse.clear();
            if self.buckets[d as usize % width].is_empty() {
                self.buckets[d as usize % width] = reuse;
            }
            d += 1;
        }
    }

    /// How many poses the last search expanded.
    pub fn last_expansions(&self) -> usize {
        self.expanded
    }

    /// A path from `start` to `goal` with turning radius `r` that keeps out of the
    /// grid's blocked cells (within `start_slack` metres of the start only occupied
    /// cells count, so that a vehicle inside an inflation can leave it), or `None`
    /// within the node limit.
    pub fn plan(
        &mut self,
        grid: &OccupancyGrid,
        start: Pose,
        goal: Pose,
        r: f64,
        start_slack: f64,
        config: &HybridConfig,
    ) -> Option<Path> {
        let free = Free { grid, start, start_slack };
        let step = step_length(grid.resolution(), r);
        let key = closed_key(grid.resolution(), config.heading_bins);
        let dubins =
            |p: Pose| DubinsPath::shortest_length(p, goal, r).unwrap_or_else(|_| p.position.distance(goal.position));
        // First with the Dubins bound alone and a quarter of the nodes: enough in open
        // fields. Only if that fails, the grid distance (a sweep of the whole grid).
        let quick = HybridConfig { node_limit: (config.node_limit / 4).max(1), ..*config };
        if let Some(path) = self.search(&free, (start, goal), (r, step), &quick, &key, &dubins) {
            return Some(path);
        }
        // Inflated cells count as passable, so that the distance is a lower bound
        // also within the start's slack.
        self.distance_field(grid, goal.position, &KING, |k| !grid.occupied_cell(k));
        let field = std::mem::take(&mut self.field);
        // Less a cell's diagonal: the pose is anywhere in its cell.
        let grid_distance = |p: Pose| field_bound(grid, &field, goal.position, p, (1.0, std::f64::consts::SQRT_2));
        let heuristic = |p: Pose| dubins(p).max(grid_distance(p));
        let found = self.search(&free, (start, goal), (r, step), config, &key, &heuristic);
        self.field = field;
        found
    }

    /// The shortest path this search can find from `start` to `goal` on a known map
    /// (the map reference's search), where `free` decides exactly whether a piece
    /// keeps its clearance and `raster`'s occupied cells are ones no such piece
    /// enters (they bound the remaining length and key the closed set).
    ///
    /// Unlike [`HybridAStar::plan`], which returns the first collision-free Dubins
    /// shot it meets, every expanded pose offers its shot as a candidate of known
    /// length, and a shot is checked only when nothing left in the open list could
    /// be shorter. The answer is then the shortest of the paths made of primitives
    /// and one final shot that the closed set's pruning leaves, up to the grid
    /// distance's 2% slack in the bound.
    ///
    /// The bound is the larger of the obstacle-free Dubins distance (computed when a
    /// pose is first taken from the open list, not for every successor) and the grid
    /// distance round the occupied cells (eight neighbours and knight's moves, one
    /// Dial's sweep from the goal), less two cells' diagonals for where the poses lie
    /// in their cells and divided by its worst overshoot of the straight line.
    /// `None` when no path exists or the node limit is reached first.
    pub fn plan_shortest(
        &mut self,
        raster: &OccupancyGrid,
        (start, goal): (Pose, Pose),
        r: f64,
        config: &HybridConfig,
        map: &MapQueries<'_>,
    ) -> Option<Path> {
        let step = step_length(raster.resolution(), r);
        let key = closed_key(raster.resolution(), config.heading_bins);
        // A path's samples, half a cell apart, pass through a chain of cells that
        // are not occupied, each a neighbour or a knight's move from the last.
        self.distance_field(raster, goal.position, &KING_AND_KNIGHT, |k| !raster.occupied_cell(k));
        let field = std::mem::take(&mut self.field);
        let loosening = (KNIGHT_OVERSHOOT, 2.0 * std::f64::consts::SQRT_2);
        let grid_bound = |p: Pose| field_bound(raster, &field, goal.position, p, loosening);
        let found = self.search_shortest(map, (start, goal), (r, step), config, &key, &grid_bound);
        self.field = field;
        found
    }

    fn search_shortest(
        &mut self,
        &MapQueries { free, room: room_at }: &MapQueries<'_>,
        (start, goal): (Pose, Pose),
        (r, step): (f64, f64),
        config: &HybridConfig,
        key: &dyn Fn(Pose) -> (i64, i64, u32),
        grid_bound: &dyn Fn(Pose) -> f64,
    ) -> Option<Path> {
        self.reached.clear();
        self.open.clear();
        self.closed.clear();
        self.expanded = 0;
        let mut seq = 0u32;
        let mut push = |open: &mut BinaryHeap<Entry>, f: f64, node: u32, kind: EntryKind| {
            open.push(Entry { f, seq, node, kind });
            seq += 1;
        };
        let bound = |p: Pose| grid_bound(p).max(p.position.distance(goal.position));
        self.reached.push(Reached { pose: start, g: 0.0, room: f64::NEG_INFINITY, parent: u32::MAX, turn: None });
        push(&mut self.open, bound(start), 0, EntryKind::Fresh);
        while let Some(Entry { f, node, kind, .. }) = self.open.pop() {
            let n = self.reached[node as usize];
            match kind {
                EntryKind::Shot => {
                    // Nothing left is shorter: the first free shot is the answer.
                    let shot = DubinsPath::shortest(n.pose, goal, r).ok()?.to_path();
                    if shot.segments().iter().all(free) {
                        return Some(self.read_back(node, (start, r, step), &shot));
                    }
                    continue;
                }
                EntryKind::Fresh | EntryKind::Bounded => {}
            }
            let k = key(n.pose);
            if self.closed.get(&k).is_some_and(|g| *g <= n.g) {
                continue;
            }
            if kind == EntryKind::Fresh {
                let Ok(shot) = DubinsPath::shortest_length(n.pose, goal, r) else { continue };
                push(&mut self.open, n.g + shot, node, EntryKind::Shot);
                let bounded = n.g + shot.max(grid_bound(n.pose));
                if bounded > f {
                    push(&mut self.open, bounded, node, EntryKind::Bounded);
                    continue;
                }
            }
            self.closed.insert(k, n.g);
            self.expanded += 1;
            if self.expanded > config.node_limit {
                return None;
            }
            // Every point of a primitive is within `step` of the pose: with that
            // much room, all three are free without asking the map (the room, a
            // lower bound, is passed on less the step, and measured again where it
            // runs out).
            let room = if n.room >= step { n.room } else { room_at(n.pose.position) };
            for turn in [None, Some(Turn::Left), Some(Turn::Right)] {
                let piece = primitive(n.pose, turn, r, step);
                let pose = end_pose(&piece, n.pose);
                let g = n.g + step;
                if self.closed.get(&key(pose)).is_some_and(|c| *c <= g) || (room < step && !free(&piece)) {
                    continue;
                }
                let f = g + bound(pose);
                if !f.is_finite() {
                    continue;
                }
                let id = self.reached.len() as u32;
                self.reached.push(Reached { pose, g, room: room - step, parent: node, turn });
                push(&mut self.open, f, id, EntryKind::Fresh);
            }
        }
        None
    }

    /// The path of [`HybridAStar::search_shortest`] to pose `last`, then `shot`.
    fn read_back(&self, last: u32, (start, r, step): (Pose, f64, f64), shot: &Path) -> Path {
        let mut pieces = Vec::new();
        let mut at = last;
        while at != 0 {
            let n = &self.reached[at as usize];
            pieces.push(primitive(self.reached[n.parent as usize].pose, n.turn, r, step));
            at = n.parent;
        }
        pieces.reverse();
        pieces.extend(shot.segments().iter().copied());
        Path::new(start.heading, pieces)
    }

    fn search(
        &mut self,
        free: &Free<'_>,
        (start, goal): (Pose, Pose),
        (r, step): (f64, f64),
        config: &HybridConfig,
        key: &dyn Fn(Pose) -> (i64, i64, u32),
        heuristic: &dyn Fn(Pose) -> f64,
    ) -> Option<Path> {
        self.nodes.clear();
        self.open.clear();
        self.closed.clear();
        self.expanded = 0;
        self.nodes.push(Node { pose: start, g: 0.0, parent: u32::MAX, piece: None });
        // Each pose is pushed once, as it is made: its index is its insertion order.
        self.open.push(Entry { f: heuristic(start), seq: 0, node: 0, kind: EntryKind::Fresh });
        while let Some(Entry { node, .. }) = self.open.pop() {
            let n = self.nodes[node as usize];
            let k = key(n.pose);
            if self.closed.get(&k).is_some_and(|g| *g <= n.g) {
                continue;
            }
            self.closed.insert(k, n.g);
            self.expanded += 1;
            if self.expanded > config.node_limit {
                return None;
            }
            // The analytic shot: often near the goal, now and then far from it.
            let h = heuristic(n.pose);
            if (h < 6.0 * r || self.expanded % 10 == 1)
                && let Ok(shot) = DubinsPath::shortest(n.pose, goal, r)
            {
                let shot = shot.to_path();
                if free.path(&shot) {
                    return Some(self.reconstruct(node, start, &shot));
                }
            }
            for turn in [None, Some(Turn::Left), Some(Turn::Right)] {
                let piece = primitive(n.pose, turn, r, step);
                if !free.segment(&piece) {
                    continue;
                }
                let pose = end_pose(&piece, n.pose);
                let g = n.g + step;
                let f = g + heuristic(pose);
                if !f.is_finite() {
                    continue;
                }
                if self.closed.get(&key(pose)).is_some_and(|c| *c <= g) {
                    continue;
                }
                let id = self.nodes.len() as u32;
                self.nodes.push(Node { pose, g, parent: node, piece: Some(piece) });
                self.open.push(Entry { f, seq: id, node: id, kind: EntryKind::Fresh });
            }
        }
        None
    }

    fn reconstruct(&self, last: u32, start: Pose, shot: &Path) -> Path {
        let mut pieces = Vec::new();
        let mut at = last;
        while at != u32::MAX {
            let n = &self.nodes[at as usize];
            if let Some(p) = n.piece {
                pieces.push(p);
            }
            at = n.parent;
        }
        pieces.reverse();
        pieces.extend(shot.segments().iter().copied());
        Path::new(start.heading, pieces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tangent_graph::TangentGraph;
    use geometry::Circle;

    fn grid_with(circles: &[Circle], clearance: f64) -> OccupancyGrid {
        let mut g = OccupancyGrid::new(DVec2::new(-20.0, -40.0), DVec2::new(140.0, 40.0), 0.5, clearance);
        for c in circles {
            let n = (c.radius / 0.25).ceil() as i32;
            for i in -n..=n {
                for j in -n..=n {
                    let p = c.center + DVec2::new(f64::from(i), f64::from(j)) * 0.25;
                    if p.distance(c.center) <= c.radius {
                        g.mark_occupied(p);
                    }
                }
            }
        }
        g
    }

    #[test]
    fn free_space_gives_the_dubins_path() {
        let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(100.0, 10.0, 1.0));
        let grid = grid_with(&[], 2.0);
        let path = HybridAStar::new().plan(&grid, start, goal, 5.0, 0.0, &HybridConfig::default()).unwrap();
        let dubins = DubinsPath::shortest(start, goal, 5.0).unwrap().length();
        assert!(path.length() <= dubins * 1.05, "{} vs {dubins}", path.length());
        let end = path.end_pose().unwrap();
        assert!(end.position.distance(goal.position) < 1e-9);
    }

    #[test]
    fn one_circle_within_five_percent_of_the_known_map_optimum() {
        let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, 0.0, 0.0));
        let circle = Circle::new(DVec2::new(60.0, 1.0), 8.0);
        let clearance = 2.0;
        let grid = grid_with(&[circle], clearance);
        let mut search = HybridAStar::new();
        let config = HybridConfig { node_limit: 50_000, ..HybridConfig::default() };
        let path = search.plan(&grid, start, goal, 5.0, 0.0, &config).unwrap();
        let optimum = TangentGraph::new()
            .plan(start, goal, 5.0, &[Circle::new(circle.center, circle.radius + clearance)])
            .unwrap()
            .length();
        assert!(path.length() <= optimum * 1.05, "{} vs {optimum}", path.length());
        // The grid's inflation is at least the clearance: no shorter than the optimum
        // by more than the grid can explain.
        assert!(path.length() >= optimum * 0.98, "{} vs {optimum}", path.length());
        for s in path.segments() {
            if let Segment::Arc(a) = s {
                assert!((a.circle.radius - 5.0).abs() < 1e-9);
            }
        }
    }
}
