//! The built-in planners behind the [`Planner`] interface, chosen by configuration
//! ([`PlannerChoice`]), and the one-call flight ([`fly`]).
//!
//! - [`OnlinePlanner`]: the paper's algorithm (and, with `growth = 1`, the fixed-radius
//!   baseline);
//! - [`KnownPlanner`]: the known-map planner on the true obstacles' enclosing circles,
//!   flown without sensing (the upper bound of quality), or hybrid A* for the
//!   shortest path keeping the clearance from the true shapes; on a moving scene,
//!   the clairvoyant predictive plan;
//! - [`BugPlanner`], [`GridPlanner`], [`crate::VoPlanner`]: the baselines;
//! - [`DirectPlanner`]: the obstacle-free Dubins path, never replanned (the floor).

use geometry::{Path, Pose};
use rand::Rng;
use sensor::{SensorConfig, World};

use crate::bug::{BugConfig, BugPlanner};
use crate::describe::{self, Description, Needs};
use crate::error::{ConfigError, ConfigField, check_non_negative};
use crate::flight::{Flight, FlightLog, FlightSetup, Timing, Vehicle};
use crate::grid_planner::{GridConfig, GridKeys, GridPlanner, KnownGridKeys, known_raster};
use crate::hybrid_astar::{HybridAStar, HybridConfig, MapQueries};
use crate::interface::{Begin, Counters, Decision, Observation, PlanEvent, Planner, TickNote};
use crate::occupancy::OccupancyGrid;
use crate::online::{FixedKeys, OnlineConfig, OnlineKeys, OnlinePlanner};
use crate::tangent_graph::{TangentGraph, avoidance_circles};

/// Which planner flies an episode, and its parameters: a built-in one, or one of a
/// kind from outside the crate ([`PlannerChoice::Custom`]).
#[derive(Debug, Clone, PartialEq)]
pub enum PlannerChoice {
    /// The paper's online planner (or, with `growth = 1`, the fixed-radius baseline).
    Online(OnlineConfig),
    /// The known-map planner with the true obstacles' enclosing circles, each
    /// inflated by `clearance`: the upper bound of quality.
    Known {
        /// Inflation of each enclosing circle, metres.
        clearance: f64,
    },
    /// Boundary following ([`BugPlanner`]).
    Bug(BugConfig),
    /// Occupancy grid and hybrid A* ([`GridPlanner`]).
    Grid(GridConfig),
    /// Hybrid A* on the true map ([`KnownPlanner::on_grid`]): the second reference.
    KnownGrid(GridConfig),
    /// The obstacle-free Dubins path, never replanned ([`DirectPlanner`]): the floor.
    Direct,
    /// Reactive velocity obstacles ([`crate::VoPlanner`]).
    Vo(crate::VoConfig),
    /// A planner of a kind from outside the crate ([`describe::Kind`]).
    Custom(describe::CustomChoice),
}

impl PlannerChoice {
    /// Checks the parameters (`sensor_range` for the rule `safe_distance <= D_sens`).
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self, sensor: &SensorConfig) -> Result<(), ConfigError> {
        match self {
            PlannerChoice::Online(c) => c.validate(sensor.range),
            PlannerChoice::Known { clearance } => check_non_negative(ConfigField::Clearance, *clearance),
            PlannerChoice::Bug(c) => c.validate(sensor.rays, sensor.range),
            PlannerChoice::Grid(c) => c.validate(),
            // A node limit of 0: the lattice's size (`KnownPlanner::on_grid`).
            PlannerChoice::KnownGrid(c) => {
                GridConfig { search: HybridConfig { node_limit: c.search.node_limit.max(1), ..c.search }, ..*c }
                    .validate()
            }
            PlannerChoice::Direct => Ok(()),
            PlannerChoice::Vo(c) => c.validate(sensor.range),
            PlannerChoice::Custom(c) => c.validate(sensor),
        }
    }

    /// The planner for one episode of `problem` (world, vehicle, sensor, start and
    /// goal: the one context every kind is built from). The choice must have been
    /// validated.
    pub fn build<'w>(&self, problem: &describe::Problem<'w>) -> Box<dyn Planner + 'w> {
        let describe::Problem { world, ref vehicle, ref sensor, start, goal } = *problem;
        let r = vehicle.turn_radius;
        match self {
            PlannerChoice::Online(c) => Box::new(
                OnlinePlanner::new(*c, r, goal)
                    .with_speed(vehicle.speed)
                    .with_noise(sensor.noise_std, sensor.range_rate_noise),
            ),
            PlannerChoice::Known { clearance } if !world.is_static() => {
                Box::new(KnownPlanner::moving(world, *clearance, vehicle, (start, goal)))
            }
            PlannerChoice::Known { clearance } => Box::new(KnownPlanner::new(world, *clearance, r)),
            PlannerChoice::Bug(c) => Box::new(BugPlanner::new(*c, r, sensor)),
            PlannerChoice::Grid(c) => Box::new(GridPlanner::new(*c, r, sensor)),
            PlannerChoice::KnownGrid(c) => Box::new(KnownPlanner::on_grid(world, *c, r, start, goal)),
            PlannerChoice::Direct => Box::new(DirectPlanner { turn_radius: r }),
            PlannerChoice::Vo(c) => {
                Box::new(crate::VoPlanner::new(*c, r, vehicle.speed).with_rate_noise(sensor.range_rate_noise))
            }
            PlannerChoice::Custom(c) => c.build(problem),
        }
    }
}

/// The known-map planner: the tangent graph on the true enclosing circles (on a moving
/// scene, the clairvoyant plan).
pub(crate) const KNOWN: Description = Description {
    name: "known",
    summary: "the known-map tangent-graph planner on the true enclosing circles (a reference)",
    keys: &[describe::CLEARANCE],
    needs: Needs { senses: false, knows_map: true, range_rates: false, moving: true },
};

/// The obstacle-free Dubins path, never replanned.
pub(crate) const DIRECT: Description = Description {
    name: "direct",
    summary: "the obstacle-free Dubins path, never replanned (the floor)",
    keys: &[],
    needs: Needs { senses: false, knows_map: false, range_rates: false, moving: true },
};

/// The `known` kind's keys.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct KnownKeys {
    /// Inflation of each enclosing circle, metres.
    pub clearance: f64,
}

impl Default for KnownKeys {
    fn default() -> Self {
        KnownKeys { clearance: OnlineConfig::default().clearance }
    }
}

/// The `direct` kind's keys: none.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(deny_unknown_fields))]
pub struct DirectKeys {}

describe::builtin_kind!(
    /// The `online` kind: the paper's planner, and with `prediction` the predictive one.
    OnlineKind,
    OnlineKeys,
    crate::online::ONLINE
);
describe::builtin_kind!(
    /// The `fixed` kind: the online planner with one estimate radius.
    FixedKind,
    FixedKeys,
    crate::online::FIXED
);
describe::builtin_kind!(
    /// The `known` kind: the tangent graph on the true map (a reference).
    KnownKind,
    KnownKeys,
    KNOWN
);
describe::builtin_kind!(
    /// The `bug` kind: boundary following.
    BugKind,
    BugConfig,
    crate::bug::DESCRIPTION
);
describe::builtin_kind!(
    /// The `grid` kind: an occupancy grid from the rays and hybrid A*.
    GridKind,
    GridKeys,
    crate::grid_planner::GRID
);
describe::builtin_kind!(
    /// The `known_grid` kind: hybrid A* on the true map (a reference).
    KnownGridKind,
    KnownGridKeys,
    crate::grid_planner::KNOWN_GRID
);
describe::builtin_kind!(
    /// The `direct` kind: the obstacle-free Dubins path (the floor).
    DirectKind,
    DirectKeys,
    DIRECT
);
describe::builtin_kind!(
    /// The `vo` kind: velocity obstacles.
    VoKind,
    crate::VoConfig,
    crate::vo::DESCRIPTION
);

impl From<OnlineKeys> for PlannerChoice {
    fn from(k: OnlineKeys) -> Self {
        PlannerChoice::Online(k.into())
    }
}

impl From<FixedKeys> for PlannerChoice {
    fn from(k: FixedKeys) -> Self {
        PlannerChoice::Online(k.into())
    }
}

impl From<KnownKeys> for PlannerChoice {
    fn from(k: KnownKeys) -> Self {
        PlannerChoice::Known { clearance: k.clearance }
    }
}

impl From<BugConfig> for PlannerChoice {
    fn from(c: BugConfig) -> Self {
        PlannerChoice::Bug(c)
    }
}

impl From<GridKeys> for PlannerChoice {
    fn from(k: GridKeys) -> Self {
        PlannerChoice::Grid(k.into())
    }
}

impl From<KnownGridKeys> for PlannerChoice {
    fn from(k: KnownGridKeys) -> Self {
        PlannerChoice::KnownGrid(k.into())
    }
}

impl From<DirectKeys> for PlannerChoice {
    fn from(_: DirectKeys) -> Self {
        PlannerChoice::Direct
    }
}

impl From<crate::VoConfig> for PlannerChoice {
    fn from(c: crate::VoConfig) -> Self {
        PlannerChoice::Vo(c)
    }
}

/// The reference path of an episode, as the `known` planner would fly it: on a static
/// world the tangent-graph path round the true enclosing circles inflated by
/// `clearance` (at least the turning radius), on a moving one the clairvoyant plan.
/// `None` when there is none.
pub fn reference_path(world: &World, (start, goal): (Pose, Pose), vehicle: &Vehicle, clearance: f64) -> Option<Path> {
    let mut known = if world.is_static() {
        KnownPlanner::new(world, clearance, vehicle.turn_radius)
    } else {
        KnownPlanner::moving(world, clearance, vehicle, (start, goal))
    };
    match known.begin(start, goal) {
        Begin::Follow(path) => Some(path),
        Begin::NoPath | Begin::Fail => None,
    }
}

/// Everything an episode needs besides the world and the poses.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightConfig {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The sensor.
    pub sensor: SensorConfig,
    /// Sensor ticks per second; the time step is its inverse.
    pub sensor_rate: f64,
    /// The planner.
    pub planner: PlannerChoice,
    /// Time limit, seconds; `None`: ten times the straight-line time.
    pub max_time: Option<f64>,
    /// How each tick's motion is checked (the default, events, is exact and faster).
    pub stepping: crate::Stepping,
}

impl FlightConfig {
    /// The setup without the planner.
    pub fn setup(&self) -> FlightSetup {
        FlightSetup {
            vehicle: self.vehicle,
            sensor: self.sensor,
            sensor_rate: self.sensor_rate,
            max_time: self.max_time,
            stepping: self.stepping,
        }
    }

    /// Checks every field and the rules between them.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.setup().validate()?;
        self.planner.validate(&self.sensor)
    }
}

impl<'w> Flight<'w, Box<dyn Planner + 'w>> {
    /// Starts an episode flown by `config.planner` (built-in or [`PlannerChoice::Custom`]).
    ///
    /// # Errors
    /// [`ConfigError`] for an invalid config or pose.
    pub fn new(world: &'w World, start: Pose, goal: Pose, config: FlightConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let problem = describe::Problem { world, vehicle: config.vehicle, sensor: config.sensor, start, goal };
        let planner = config.planner.build(&problem);
        Flight::with_planner(world, start, goal, config.setup(), planner)
    }
}

impl<P: Planner + ?Sized> Planner for Box<P> {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        (**self).begin(start, goal)
    }

    fn senses(&self) -> bool {
        (**self).senses()
    }

    fn visible_wedges(&self) -> Option<usize> {
        (**self).visible_wedges()
    }

    fn tick(&mut self, observation: &Observation<'_>) -> Decision {
        (**self).tick(observation)
    }

    fn counters(&self) -> Counters {
        (**self).counters()
    }

    fn events(&self) -> &[PlanEvent] {
        (**self).events()
    }

    fn note(&self) -> TickNote {
        (**self).note()
    }

    fn failure(&self) -> Option<String> {
        (**self).failure()
    }
}

/// What a map-knowing planner plans on.
#[derive(Debug)]
enum KnownMap<'w> {
    /// The tangent graph over the obstacles' avoidance circles.
    Circles(Vec<geometry::Circle>),
    /// A moving scene's clairvoyant plan, made when the planner is built.
    Moving(Option<geometry::Path>),
    /// Hybrid A* on the true map: exact clearance checks, and a raster of the
    /// cells no path enters for the bound and the closed set.
    Grid { world: &'w World, clearance: f64, raster: Box<OccupancyGrid>, search: HybridConfig },
}

/// A planner that knows the map: plans once at the start and flies that path without
/// sensing. [`KnownPlanner::new`] is the tangent-graph reference (the known-map
/// planner on the true obstacles' enclosing circles); [`KnownPlanner::on_grid`] the
/// hybrid A* reference (kind `known_grid`).
#[derive(Debug)]
pub struct KnownPlanner<'w> {
    map: KnownMap<'w>,
    turn_radius: f64,
    found: bool,
}

impl<'w> KnownPlanner<'w> {
    /// For `world`, each obstacle's enclosing circle inflated by `clearance` metres
    /// (and to at least `turn_radius`).
    pub fn new(world: &World, clearance: f64, turn_radius: f64) -> KnownPlanner<'w> {
        let circles = avoidance_circles(world.obstacles().iter().map(|o| o.enclosing_circle()), clearance, turn_radius);
        KnownPlanner { map: KnownMap::Circles(circles), turn_radius, found: true }
    }

    /// For a moving scene: the clairvoyant plan of [`crate::predict::clairvoyant_plan`]
    /// from `start` to `goal` at `speed`, given the true shapes and velocities at
    /// time 0 (a reference, not a proven optimum).
    pub fn moving(world: &World, clearance: f64, vehicle: &Vehicle, (start, goal): (Pose, Pose)) -> KnownPlanner<'w> {
        let path = crate::predict::clairvoyant_plan(world, (start, goal), *vehicle, clearance);
        KnownPlanner { map: KnownMap::Moving(path), turn_radius: vehicle.turn_radius, found: true }
    }

    /// Hybrid A* on `world` ([`HybridAStar::plan_shortest`]): every piece keeps
    /// the config's clearance from the true shapes (an exact query), over a raster
    /// at the config's resolution covering start, goal and every obstacle. A node
    /// limit of 0 is the lattice's size: the raster's cells times the headings, so
    /// that only a field with no path (or one that needs poses beyond the raster)
    /// stops the search, however large the field.
    pub fn on_grid(
        world: &'w World,
        config: GridConfig,
        turn_radius: f64,
        start: Pose,
        goal: Pose,
    ) -> KnownPlanner<'w> {
        let raster = Box::new(known_raster(world, &config, turn_radius, start, goal));
        let mut search = config.search;
        if search.node_limit == 0 {
            let (nx, ny) = raster.dims();
            search.node_limit = nx * ny * search.heading_bins as usize;
        }
        let map = KnownMap::Grid { world, clearance: config.clearance, raster, search };
        KnownPlanner { map, turn_radius, found: true }
    }
}

impl Planner for KnownPlanner<'_> {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        let r = self.turn_radius;
        let path = match &self.map {
            KnownMap::Circles(circles) => TangentGraph::new().plan(start, goal, r, circles).ok(),
            KnownMap::Moving(path) => path.clone(),
            KnownMap::Grid { world, clearance, raster, search } => {
                let free = |s: &geometry::Segment| world.segment_collision(s, *clearance).is_none();
                // Farther than this beyond the clearance, a piece is free by the same test.
                let room = |p| world.clearance(p).map_or(f64::INFINITY, |(_, d)| d - *clearance - sensor::CONTACT_EPS);
                HybridAStar::new().plan_shortest(
                    raster,
                    (start, goal),
                    r,
                    search,
                    &MapQueries { free: &free, room: &room },
                )
            }
        };
        self.found = path.is_some();
        path.map_or(Begin::NoPath, Begin::Follow)
    }

    fn senses(&self) -> bool {
        false
    }

    fn tick(&mut self, _: &Observation<'_>) -> Decision {
        Decision::Keep
    }

    /// One plan, infeasible, when there is no path; none otherwise.
    fn counters(&self) -> Counters {
        let missed = u32::from(!self.found);
        Counters { replans: missed, infeasible_replans: missed, detections: 0 }
    }
}

/// Flies the obstacle-free Dubins path from start to goal and never replans, senses
/// nothing: the floor every planner must beat, and a flight whose geometry can be
/// checked by hand (a straight line when the goal is dead ahead).
#[derive(Debug, Clone, Copy)]
pub struct DirectPlanner {
    /// `r`, metres.
    pub turn_radius: f64,
}

impl Planner for DirectPlanner {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        Begin::dubins(start, goal, self.turn_radius)
    }

    fn senses(&self) -> bool {
        false
    }

    fn tick(&mut self, _: &Observation<'_>) -> Decision {
        Decision::Keep
    }

    fn counters(&self) -> Counters {
        Counters::default()
    }
}

impl Planner for OnlinePlanner {
    /// The Dubins shortest path: it knows no obstacle yet.
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        Begin::dubins(start, goal, self.turn_radius())
    }

    fn tick(&mut self, o: &Observation<'_>) -> Decision {
        let rate = |r: &sensor::Reading| r.range_rate.map(|rr| (geometry::direction(o.pose.heading + r.bearing), rr));
        let hits = o.hits.iter().map(|r| (r.hit.point, r.hit.distance, rate(r)));
        OnlinePlanner::tick_with_rates(self, o.time, o.pose, hits, o.turn_flown)
    }

    fn counters(&self) -> Counters {
        Counters {
            replans: self.replans(),
            infeasible_replans: self.infeasible_replans(),
            detections: self.detections(),
        }
    }

    fn events(&self) -> &[PlanEvent] {
        OnlinePlanner::events(self)
    }

    fn note(&self) -> TickNote {
        let track = self.track();
        TickNote {
            track: (!track.points.is_empty()).then_some(track.id),
            estimate: self.current_estimate().map(|(e, _)| e.circle),
            avoidance_radius: self.avoided_circles().first().map(|c| c.radius),
        }
    }
}

/// Flies one whole episode with `config.planner` (built-in or custom).
///
/// # Errors
/// As [`Flight::new`].
pub fn fly<R: Rng + ?Sized>(
    world: &World,
    start: Pose,
    goal: Pose,
    config: FlightConfig,
    rng: &mut R,
) -> Result<FlightLog, ConfigError> {
    fly_observed(world, start, goal, config, rng, |_| {}).map(|(log, _)| log)
}

/// Flies one whole episode with `config.planner`, calling `observe` after every
/// tick, and returns its log and the planner's compute time.
///
/// # Errors
/// As [`Flight::new`], or [`ConfigError::PlannerFailed`] when the planner stopped the
/// flight.
pub fn fly_observed<'w, R: Rng + ?Sized>(
    world: &'w World,
    start: Pose,
    goal: Pose,
    config: FlightConfig,
    rng: &mut R,
    observe: impl FnMut(&Flight<'w, Box<dyn Planner + 'w>>),
) -> Result<(FlightLog, Timing), ConfigError> {
    fly_planner(Flight::new(world, start, goal, config)?, rng, observe)
}

/// Flies `flight` (any planner) to its end, calling `observe` after every tick.
///
/// # Errors
/// [`ConfigError::PlannerFailed`] when the planner stopped the flight
/// ([`Decision::Fail`], [`Begin::Fail`]).
pub fn fly_planner<'w, P: Planner, R: Rng + ?Sized>(
    mut flight: Flight<'w, P>,
    rng: &mut R,
    mut observe: impl FnMut(&Flight<'w, P>),
) -> Result<(FlightLog, Timing), ConfigError> {
    loop {
        let done = flight.step(rng).is_some();
        observe(&flight);
        if done {
            break;
        }
    }
    if let Some(why) = flight.failure() {
        return Err(ConfigError::PlannerFailed(why.to_string()));
    }
    let timing = flight.timing();
    Ok((flight.into_log(), timing))
}
