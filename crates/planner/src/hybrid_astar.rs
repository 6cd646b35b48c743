//! Hybrid A* (Dolgov, Thrun, Montemerlo and Diebel, 2010) for a Dubins vehicle on an
//! occupancy grid: the search expands continuous poses by three motion primitives of
//! one length (an arc at the full rate either way and a straight), prunes a pose when
//! its cell and heading bin were reached more cheaply, is guided by the larger of two
//! lower bounds on the remaining length (Dolgov et al.'s pair): the obstacle-free Dubins
//! distance, and the 8-connected grid distance to the goal round the occupied cells
//! (a Dial's-algorithm sweep of the grid, made only when a quick search on the Dubins
//! bound alone fails), and tries an analytic Dubins shot to the goal pose as it goes. Every path it returns is made of
//! exact arcs of radius `r` and lines, and ends exactly at the goal pose.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::collections::HashMap;

use geometry::{Arc, DVec2, DirectedCircle, DubinsPath, Line, Path, Pose, Segment, Turn};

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

#[derive(Debug, Clone, Copy, PartialEq)]
struct Queued {
    f: f64,
    node: u32,
}

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f; ties by insertion order, so the search is deterministic.
        other.f.total_cmp(&self.f).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The search, with buffers kept between calls.
#[derive(Debug, Default)]
pub struct HybridAStar {
    nodes: Vec<Node>,
    open: BinaryHeap<Queued>,
    closed: HashMap<(i64, i64, u32), f64>,
    expanded: usize,
    /// Grid distance to the goal, in fifths of a cell (`u32::MAX`: unreachable).
    field: Vec<u32>,
    buckets: Vec<Vec<usize>>,
}

/// Grid steps in fifths of a cell: 5 straight, 7 diagonal (5·√2 = 7.07 rounded down,
/// so the distance stays a lower bound).
const STRAIGHT: u32 = 5;
const DIAGONAL: u32 = 7;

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

    /// Dial's algorithm from the goal's cell over the cells not occupied (inflated
    /// cells count as passable, so that the distance is a lower bound).
    fn distance_field(&mut self, grid: &OccupancyGrid, goal: DVec2) {
        let (nx, ny) = grid.dims();
        self.field.clear();
        self.field.resize(nx * ny, u32::MAX);
        let Some(g) = grid.cell(goal) else { return };
        let width = (DIAGONAL + 1) as usize;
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
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (x2, y2) = (x + dx, y + dy);
                    if x2 < 0 || y2 < 0 || x2 >= nx as i64 || y2 >= ny as i64 {
                        continue;
                    }
                    let k = y2 as usize * nx + x2 as usize;
                    let nd = d + if dx != 0 && dy != 0 { DIAGONAL } else { STRAIGHT };
                    if !grid.occupied_cell(k) && nd < self.field[k] {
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
        let res = grid.resolution();
        // Long enough to leave the cell, short enough to thread gaps.
        let step = (res * 1.5 * std::f64::consts::SQRT_2).max(r * 0.2).min(r * std::f64::consts::FRAC_PI_2);
        let bins = f64::from(config.heading_bins.max(8));
        let key = |p: Pose| {
            let h = p.heading.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * bins;
            ((p.position.x / res).floor() as i64, (p.position.y / res).floor() as i64, (h as u32) % bins as u32)
        };
        let dubins =
            |p: Pose| DubinsPath::shortest(p, goal, r).map_or(p.position.distance(goal.position), |d| d.length());
        // First with the Dubins bound alone and a quarter of the nodes: enough in open
        // fields. Only if that fails, the grid distance (a sweep of the whole grid).
        let quick = HybridConfig { node_limit: (config.node_limit / 4).max(1), ..*config };
        if let Some(path) = self.search(&free, (start, goal), (r, step), &quick, &key, &dubins) {
            return Some(path);
        }
        self.distance_field(grid, goal.position);
        let field = std::mem::take(&mut self.field);
        let grid_distance = |p: Pose| match grid.cell(p.position) {
            // Off the grid: unknown, so only the straight line bounds it.
            None => p.position.distance(goal.position),
            Some(c) if field[c] == u32::MAX => f64::INFINITY,
            // Less a cell's diagonal: the pose is anywhere in its cell.
            Some(c) => (f64::from(field[c]) / f64::from(STRAIGHT) - std::f64::consts::SQRT_2).max(0.0) * res,
        };
        let heuristic = |p: Pose| dubins(p).max(grid_distance(p));
        let found = self.search(&free, (start, goal), (r, step), config, &key, &heuristic);
        self.field = field;
        found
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
        self.open.push(Queued { f: heuristic(start), node: 0 });
        while let Some(Queued { node, .. }) = self.open.pop() {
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
                let piece = match turn {
                    None => Segment::Line(Line { start: n.pose.position, direction: n.pose.direction(), length: step }),
                    Some(t) => {
                        let circle = DirectedCircle::through(n.pose.position, n.pose.direction(), r, t);
                        Segment::Arc(Arc::new(circle, n.pose.direction(), step / r))
                    }
                };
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
                self.open.push(Queued { f, node: id });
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
