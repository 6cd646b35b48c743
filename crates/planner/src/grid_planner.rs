//! The practitioner's baseline (design §9.5): an occupancy grid built from every
//! ray (free along it, occupied at its hit; unknown counts as free), inflated by the
//! clearance, planned with hybrid A*; a replan when a newly occupied cell's inflation
//! meets the path ahead, and an escape (the search retried after waits that double,
//! from 5 ticks up to 160) when the search finds no path within its node limit: a
//! full-rate turn either way or straight on, whichever flies furthest (up to a full
//! circle) before it enters the inflated grid; checked again every tick, and while the
//! one flown no longer runs clear for a full circle, whichever runs furthest is taken
//! (it may change from tick to tick). Also the raster of the true map that the
//! map-knowing reference `known-grid` searches on ([`crate::KnownPlanner::on_grid`]).

use geometry::{DVec2, Path, Pose, Segment, Turn};
use sensor::{SensorConfig, World};

use crate::clear_run::clear_run;
use crate::describe::{self, Description, FIELD_OF_VIEW, Needs, RAYS, SAFE_DISTANCE};
use crate::error::{ConfigError, ConfigField, check_non_negative, check_positive};
use crate::hybrid_astar::{HybridAStar, HybridConfig};
use crate::interface::{Begin, Counters, Decision, Observation, Planner};
use crate::occupancy::OccupancyGrid;

/// While turning with no plan, the search is retried after this many ticks, the wait
/// doubling after each failure up to [`RETRY_MAX`] (each failed search spends the
/// whole node limit).
const RETRY_FIRST: u32 = 5;
/// The longest wait between retries, ticks.
const RETRY_MAX: u32 = 160;

/// What the vehicle flies while the search finds no path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Escape {
    Turn(Turn),
    Straight,
}

impl Escape {
    fn decision(self) -> Decision {
        match self {
            Escape::Turn(t) => Decision::Turn(t),
            Escape::Straight => Decision::Steer(0.0),
        }
    }
}

/// How far, metres (at most `horizon`), the vehicle flies `escape` from `pose` before
/// it enters a blocked cell of `grid` (sampled every half cell, the last sample at the
/// horizon). From a pose already within the inflation (the search lets a path start
/// there), where every run would be zero, the run is measured to the first occupied
/// cell instead.
fn free_run(grid: &OccupancyGrid, pose: Pose, escape: Escape, turn_radius: f64, horizon: f64) -> f64 {
    let k = match escape {
        Escape::Turn(t) => t.sign() / turn_radius,
        Escape::Straight => 0.0,
    };
    let inside = grid.blocked(pose.position);
    let hit = |p: DVec2| if inside { grid.occupied(p) } else { grid.blocked(p) };
    clear_run(&Segment::constant_curvature(pose, k, horizon), horizon, grid.resolution() * 0.5, hit)
}

/// The occupancy grid planner.
pub(crate) const GRID: Description = Description {
    name: "grid",
    summary: "an occupancy grid from every ray, hybrid A* with Dubins shots, replanned when the path ahead is hit",
    keys: &[SAFE_DISTANCE, RAYS, FIELD_OF_VIEW, describe::CLEARANCE, describe::RESOLUTION, describe::NODE_LIMIT],
    needs: Needs { senses: true, knows_map: false, range_rates: false, moving: true },
};

/// Hybrid A* on the true map, keeping the clearance exactly: the second reference.
pub(crate) const KNOWN_GRID: Description = Description {
    name: "known_grid",
    summary: "hybrid A* for the shortest path keeping the clearance from the true shapes (a reference; static scenes only)",
    keys: &[describe::CLEARANCE, describe::RESOLUTION, describe::LATTICE_NODE_LIMIT],
    needs: Needs { senses: false, knows_map: true, range_rates: false, moving: false },
};

/// The grid planner's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridConfig {
    /// Cell size, metres.
    pub resolution: f64,
    /// Inflation of occupied cells, metres.
    pub clearance: f64,
    /// Hits this close count as detections (for the counters only), metres.
    pub safe_distance: f64,
    /// The search.
    pub search: HybridConfig,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig { resolution: 0.5, clearance: 2.0, safe_distance: 15.0, search: HybridConfig::default() }
    }
}

impl GridConfig {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive(ConfigField::Resolution, self.resolution)?;
        check_non_negative(ConfigField::Clearance, self.clearance)?;
        check_positive(ConfigField::SafeDistance, self.safe_distance)?;
        if self.search.node_limit == 0 {
            return Err(ConfigError::OutOfRange { field: ConfigField::NodeLimit, expected: "at least 1", value: 0.0 });
        }
        Ok(())
    }
}

/// The `grid` kind's keys as an experiment file writes them (a key a file leaves out
/// takes [`GridConfig::default`]'s value).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct GridKeys {
    /// Hits this close count as detections, metres.
    pub safe_distance: f64,
    /// Inflation of occupied cells, metres.
    pub clearance: f64,
    /// Cell size, metres.
    pub resolution: f64,
    /// Poses one search may expand.
    pub node_limit: usize,
}

impl Default for GridKeys {
    fn default() -> Self {
        let c = GridConfig::default();
        GridKeys {
            safe_distance: c.safe_distance,
            clearance: c.clearance,
            resolution: c.resolution,
            node_limit: c.search.node_limit,
        }
    }
}

impl From<GridKeys> for GridConfig {
    fn from(k: GridKeys) -> Self {
        GridConfig {
            resolution: k.resolution,
            clearance: k.clearance,
            safe_distance: k.safe_distance,
            search: HybridConfig { node_limit: k.node_limit, ..HybridConfig::default() },
        }
    }
}

/// The `known_grid` kind's keys: the grid's without the safe distance (it does not
/// sense).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct KnownGridKeys {
    /// Inflation of occupied cells, metres.
    pub clearance: f64,
    /// Cell size, metres.
    pub resolution: f64,
    /// Poses one search may expand; 0 (the default): the lattice's size, the raster's
    /// cells times the headings.
    pub node_limit: usize,
}

impl Default for KnownGridKeys {
    /// The grid planner's clearance and resolution; a node limit of 0, which is the
    /// lattice's size (see [`crate::KnownPlanner::on_grid`]).
    fn default() -> Self {
        let k = GridKeys::default();
        KnownGridKeys { clearance: k.clearance, resolution: k.resolution, node_limit: 0 }
    }
}

impl From<KnownGridKeys> for GridConfig {
    fn from(k: KnownGridKeys) -> Self {
        GridKeys { clearance: k.clearance, resolution: k.resolution, node_limit: k.node_limit, ..GridKeys::default() }
            .into()
    }
}

/// A grid of the config's resolution covering `points` with `margin` metres round
/// them, inflating by `inflation` metres.
fn grid_around(points: impl Iterator<Item = DVec2>, margin: f64, config: &GridConfig, inflation: f64) -> OccupancyGrid {
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    for p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    OccupancyGrid::new(lo - DVec2::splat(margin), hi + DVec2::splat(margin), config.resolution, inflation)
}

/// The path ahead as points every half cell, and how far along the vehicle is.
#[derive(Debug, Default)]
struct Ahead {
    points: Vec<DVec2>,
    at: usize,
}

impl Ahead {
    fn set(&mut self, path: &Path, spacing: f64) {
        self.points.clear();
        self.points.extend(path.sample(spacing).map(|p| p.position));
        self.at = 0;
    }

    /// Moves `at` to the point nearest the vehicle (it only moves forward).
    fn advance(&mut self, position: DVec2) {
        while self.at + 1 < self.points.len()
            && self.points[self.at + 1].distance_squared(position) <= self.points[self.at].distance_squared(position)
        {
            self.at += 1;
        }
    }

    /// Whether any of the next `n` points is blocked.
    fn blocked(&self, grid: &OccupancyGrid, n: usize) -> bool {
        self.points.iter().skip(self.at).take(n).any(|p| grid.blocked(*p))
    }
}

/// The online grid planner for one episode.
#[derive(Debug)]
pub struct GridPlanner {
    config: GridConfig,
    sensor: SensorConfig,
    turn_radius: f64,
    goal: Pose,
    grid: Option<OccupancyGrid>,
    search: HybridAStar,
    ahead: Ahead,
    /// What it flies while no path is found.
    escaping: Option<Escape>,
    /// Ticks until the next retry, and the current wait.
    retry: (u32, u32),
    counters: Counters,
}

impl GridPlanner {
    /// A planner for a vehicle of `turn_radius` metres reading `sensor` (the argument
    /// order of the sensing planners `OnlinePlanner`, `BugPlanner`, `VoPlanner`:
    /// configuration, turning radius, then what else it needs; the map-knowing
    /// `KnownPlanner` takes the world first). The config must have been validated.
    pub fn new(config: GridConfig, turn_radius: f64, sensor: &SensorConfig) -> GridPlanner {
        GridPlanner {
            config,
            sensor: *sensor,
            turn_radius,
            goal: Pose::new(0.0, 0.0, 0.0),
            grid: None,
            search: HybridAStar::new(),
            ahead: Ahead::default(),
            escaping: None,
            retry: (0, RETRY_FIRST),
            counters: Counters::default(),
        }
    }

    /// The grid so far.
    pub fn grid(&self) -> Option<&OccupancyGrid> {
        self.grid.as_ref()
    }

    fn update_grid(&mut self, o: &Observation<'_>) {
        let Some(grid) = &mut self.grid else { return };
        let (safe_distance, detections) = (self.config.safe_distance, &mut self.counters.detections);
        grid.add_readings(o.pose, o.hits, &self.sensor, |r| {
            if r.hit.distance <= safe_distance {
                *detections += 1;
            }
        });
    }

    fn plan(&mut self, pose: Pose) -> Option<Path> {
        let grid = self.grid.as_ref()?;
        let slack = self.config.clearance + grid.resolution() * 2.0;
        let path = self.search.plan(grid, pose, self.goal, self.turn_radius, slack, &self.config.search)?;
        self.ahead.set(&path, grid.resolution() * 0.5);
        Some(path)
    }

    /// Away from the nearest hit (left of the heading: turn right).
    fn away(o: &Observation<'_>) -> Turn {
        match o.hits.iter().min_by(|a, b| a.hit.distance.total_cmp(&b.hit.distance)) {
            Some(r) if r.bearing > 0.0 => Turn::Right,
            _ => Turn::Left,
        }
    }

    /// The escape that flies furthest before the inflated grid (up to a full circle at
    /// the full rate), keeping `current` on a tie, then turning away from the nearest
    /// hit, then the other way, then straight on.
    fn escape(&self, o: &Observation<'_>, current: Option<Escape>) -> Escape {
        let away = Self::away(o);
        let other = if away == Turn::Left { Turn::Right } else { Turn::Left };
        let Some(grid) = &self.grid else { return Escape::Turn(away) };
        let horizon = std::f64::consts::TAU * self.turn_radius;
        let run = |e| free_run(grid, o.pose, e, self.turn_radius, horizon);
        let mut best = current.map(|e| (e, run(e)));
        for e in [Escape::Turn(away), Escape::Turn(other), Escape::Straight] {
            if Some(e) == current {
                continue;
            }
            let r = run(e);
            if best.is_none_or(|(_, b)| r > b) {
                best = Some((e, r));
            }
        }
        best.map_or(Escape::Turn(away), |(e, _)| e)
    }
}

impl Planner for GridPlanner {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        self.goal = goal;
        let margin = self.sensor.range + 4.0 * self.turn_radius + self.config.clearance;
        self.grid =
            Some(grid_around([start.position, goal.position].into_iter(), margin, &self.config, self.config.clearance));
        match self.plan(start) {
            Some(path) => Begin::Follow(path),
            None => Begin::NoPath,
        }
    }

    fn tick(&mut self, o: &Observation<'_>) -> Decision {
        self.update_grid(o);
        self.ahead.advance(o.pose.position);
        let new = self.grid.as_mut().is_some_and(OccupancyGrid::take_new);
        if let Some(current) = self.escaping {
            if self.retry.0 > 0 {
                self.retry.0 -= 1;
                // Fly the escape while it stays clear; change it when it does not.
                let chosen = self.escape(o, Some(current));
                if chosen == current {
                    return Decision::Keep;
                }
                self.escaping = Some(chosen);
                return chosen.decision();
            }
            // Retry from the new pose (not a replan).
            return match self.plan(o.pose) {
                Some(path) => {
                    self.escaping = None;
                    Decision::Follow(path)
                }
                None => {
                    self.retry.1 = (self.retry.1 * 2).min(RETRY_MAX);
                    self.retry.0 = self.retry.1;
                    let chosen = self.escape(o, Some(current));
                    self.escaping = Some(chosen);
                    chosen.decision()
                }
            };
        }
        let Some(grid) = &self.grid else { return Decision::Keep };
        let lookahead =
            ((self.sensor.range + std::f64::consts::TAU * self.turn_radius) / (grid.resolution() * 0.5)) as usize;
        if !(new && self.ahead.blocked(grid, lookahead)) {
            return Decision::Keep;
        }
        self.counters.replans += 1;
        match self.plan(o.pose) {
            Some(path) => Decision::Follow(path),
            None => {
                self.counters.infeasible_replans += 1;
                let chosen = self.escape(o, None);
                self.escaping = Some(chosen);
                self.retry = (RETRY_FIRST, RETRY_FIRST);
                chosen.decision()
            }
        }
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

/// The map-knowing reference's raster of `world`: over start, goal and every
/// obstacle with room to turn round them, the cells every point of which lies within
/// `config.clearance` of an obstacle (the cell's centre closer than the clearance less
/// half the cell's diagonal) are occupied; the grid does not inflate. No path that
/// keeps the clearance enters an occupied cell, so the grid distance round them is a
/// lower bound; the raster also keys the search's closed set. Whether a path keeps
/// the clearance is not read from it: that is decided exactly, on the true shapes
/// ([`World::segment_collision`]).
pub(crate) fn known_raster(
    world: &World,
    config: &GridConfig,
    turn_radius: f64,
    start: Pose,
    goal: Pose,
) -> OccupancyGrid {
    let corners = world.obstacles().iter().flat_map(|o| {
        let (a, b) = o.aabb();
        [a, b]
    });
    let points = [start.position, goal.position].into_iter().chain(corners);
    let mut grid = grid_around(points, 4.0 * turn_radius + config.clearance, config, 0.0);
    let inner = config.clearance - config.resolution * std::f64::consts::FRAC_1_SQRT_2;
    if inner > 0.0 {
        for o in world.obstacles() {
            let (a, b) = o.aabb();
            let reach = DVec2::splat(inner);
            for (c, centre) in grid.cells_meeting(a - reach, b + reach) {
                if o.signed_distance(centre) < inner {
                    grid.mark_occupied_cell(c);
                }
            }
        }
    }
    grid.take_new();
    grid
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // the horizon is returned as given
mod tests {
    use super::*;

    fn grid() -> OccupancyGrid {
        OccupancyGrid::new(DVec2::new(-50.0, -50.0), DVec2::new(50.0, 50.0), 0.5, 2.0)
    }

    #[test]
    fn free_run_reaches_the_horizon_in_open_space_and_stops_short_of_inflation() {
        let mut g = grid();
        let pose = Pose::new(0.0, 0.0, 0.0);
        let horizon = std::f64::consts::TAU * 8.0;
        for e in [Escape::Turn(Turn::Left), Escape::Turn(Turn::Right), Escape::Straight] {
            assert_eq!(free_run(&g, pose, e, 8.0, horizon), horizon, "{e:?}");
        }
        // An obstacle 10 m straight ahead, inflated by 2 m: straight on stops 7.5-8 m
        // out (cells are 0.5 m); the left circle (centre (0, 8)) passes 4.8 m from it.
        g.mark_occupied(DVec2::new(10.0, 0.0));
        let straight = free_run(&g, pose, Escape::Straight, 8.0, horizon);
        assert!((7.0..=8.0).contains(&straight), "{straight}");
        assert_eq!(free_run(&g, pose, Escape::Turn(Turn::Left), 8.0, horizon), horizon);
        // On the right circle (centre (0, -8)) at a quarter turn: (8, -8).
        g.mark_occupied(DVec2::new(8.0, -8.0));
        let right = free_run(&g, pose, Escape::Turn(Turn::Right), 8.0, horizon);
        let quarter = std::f64::consts::FRAC_PI_2 * 8.0;
        assert!(right < quarter && right > quarter - 3.5, "{right} against a quarter turn of {quarter}");
        assert_eq!(free_run(&g, pose, Escape::Turn(Turn::Left), 8.0, horizon), horizon);
        // From inside the inflation (an obstacle 1.6 m to the right, off every path)
        // the runs are measured to the obstacle cells: the left turn meets one on its
        // circle 4 m along ((3.84, 0.98)); straight on and the right turn run clear.
        let mut g = grid();
        g.mark_occupied(DVec2::new(0.0, -1.6));
        g.mark_occupied(DVec2::new(3.84, 0.98));
        assert!(g.blocked(pose.position));
        assert_eq!(free_run(&g, pose, Escape::Straight, 8.0, horizon), horizon);
        assert_eq!(free_run(&g, pose, Escape::Turn(Turn::Right), 8.0, horizon), horizon);
        let left = free_run(&g, pose, Escape::Turn(Turn::Left), 8.0, horizon);
        assert!((3.0..4.0).contains(&left), "{left}");
    }
}
