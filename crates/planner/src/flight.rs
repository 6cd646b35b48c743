//! The flight loop: one episode from a world, start and goal poses, a vehicle, a
//! sensor and a planner, to a [`FlightLog`].
//!
//! The vehicle flies its current path exactly, by arc length (no Euler drift), one
//! sensor tick at a time; each tick's motion is checked for collision as the exact
//! swept lines and arcs, not sample points. Per-tick work allocates nothing: paths and
//! log records are only allocated when the planner replans.

use std::time::Instant;

use geometry::{Arc, Circle, DirectedCircle, Path, Pose, Segment, Turn};
use rand::Rng;
use sensor::{RangeSensor, SensorConfig, World};

use crate::error::{ConfigError, ConfigField, PlanError, check_non_negative, check_positive};
use crate::names::Named;
use crate::online::{Decision, OnlineConfig, OnlinePlanner, ReplanEvent};
use crate::tangent_graph::{TangentGraph, avoidance_circles};

/// The vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Constant speed `v`, m/s.
    pub speed: f64,
    /// Minimum turning radius `r`, metres.
    pub turn_radius: f64,
    /// Collision radius around the vehicle point, metres (0: a point).
    pub body_radius: f64,
}

/// Which planner flies the episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlannerChoice {
    /// The paper's online planner (or, with `growth = 1`, the fixed-radius baseline).
    Online(OnlineConfig),
    /// The known-map planner with the true obstacles' enclosing circles, each
    /// inflated by `clearance`: the upper bound of quality.
    Known {
        /// Inflation of each enclosing circle, metres.
        clearance: f64,
    },
}

/// Everything an episode needs besides the world and the poses.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl FlightConfig {
    /// Checks every field and the rules between them.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive(ConfigField::Speed, self.vehicle.speed)?;
        check_positive(ConfigField::TurnRadius, self.vehicle.turn_radius)?;
        check_non_negative(ConfigField::BodyRadius, self.vehicle.body_radius)?;
        check_positive(ConfigField::SensorRate, self.sensor_rate)?;
        self.sensor.validate()?;
        if let Some(t) = self.max_time {
            check_positive(ConfigField::MaxTime, t)?;
        }
        match &self.planner {
            PlannerChoice::Online(c) => c.validate(self.sensor.range)?,
            PlannerChoice::Known { clearance } => check_non_negative(ConfigField::Clearance, *clearance)?,
        }
        Ok(())
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// Reached the goal pose.
    Success,
    /// Touched an obstacle (or came within the body radius).
    Collision,
    /// Ran out of time (or, for the known-map planner, found no path at all).
    Timeout,
}

impl Named for Outcome {
    const WHAT: &'static str = "outcome";
    const ALL: &'static [Outcome] = &[Outcome::Success, Outcome::Collision, Outcome::Timeout];

    /// The CSV name: `success`, `collision`, `timeout`.
    fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
        }
    }
}

crate::impl_named!(Outcome);

/// The numbers of SPEC §5 for one episode: all deterministic (compute time is in
/// [`Timing`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Distance flown, metres.
    pub flown_length: f64,
    /// Replans (every estimate that triggered a plan).
    pub replans: u32,
    /// Replans that found no path.
    pub infeasible_replans: u32,
    /// Hits within the safe distance.
    pub detections: u32,
    /// Smallest distance from the flown path to any true obstacle, metres (0 on
    /// contact; infinite in an empty world).
    pub min_clearance: f64,
    /// Time flown, seconds.
    pub flight_time: f64,
}

/// The planner's compute time in one episode: the one thing that differs from run to
/// run, so it is kept apart from [`Metrics`] and [`FlightLog`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Timing {
    /// Total planner time, microseconds.
    pub compute_us: f64,
    /// The slowest single planner call that planned (a replan, a retry, or the initial
    /// plan), microseconds.
    pub max_replan_us: f64,
}

impl Timing {
    fn add(&mut self, micros: f64, planned: bool) {
        self.compute_us += micros;
        if planned {
            self.max_replan_us = self.max_replan_us.max(micros);
        }
    }
}

/// What the planner told the flight loop at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TickDecision {
    /// Keep flying the current path or turn.
    Keep,
    /// Follow a new path.
    Follow,
    /// Turn left at the full rate (no plan).
    TurnLeft,
    /// Turn right at the full rate (no plan).
    TurnRight,
}

impl Named for TickDecision {
    const WHAT: &'static str = "decision";
    const ALL: &'static [TickDecision] =
        &[TickDecision::Keep, TickDecision::Follow, TickDecision::TurnLeft, TickDecision::TurnRight];

    /// The trace name: `keep`, `follow`, `turn_left`, `turn_right`.
    fn name(self) -> &'static str {
        match self {
            TickDecision::Keep => "keep",
            TickDecision::Follow => "follow",
            TickDecision::TurnLeft => "turn_left",
            TickDecision::TurnRight => "turn_right",
        }
    }
}

crate::impl_named!(TickDecision);

/// What one tick did, for traces: a plain value the flight overwrites every tick
/// (nothing is allocated for it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// When the sensor was read, seconds.
    pub time: f64,
    /// Where, before the tick's motion.
    pub pose: Pose,
    /// The nearest reported hit, metres.
    pub hit_distance: Option<f64>,
    /// Hits within the safe distance this tick.
    pub detections: u32,
    /// The most recent obstacle track, once there is one.
    pub track: Option<u32>,
    /// Whether this tick made a new estimate and replanned (counted).
    pub replan: bool,
    /// The estimate the planner planned around this tick (a replan or a retry).
    pub estimate: Option<Circle>,
    /// Its avoidance circle's radius, as used, metres.
    pub avoidance_radius: Option<f64>,
    /// What the planner decided (`None`: a planner that does not sense).
    pub decision: Option<TickDecision>,
}

/// A path the planner handed the flight loop.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedPath {
    /// When, seconds.
    pub time: f64,
    /// The path, from the pose at that time to the goal.
    pub path: Path,
}

/// A piece of the flown path: a prefix of a planned path, or a turn in place of one.
#[derive(Debug, Clone, PartialEq)]
pub enum Flown {
    /// The first `length` metres of `path`.
    Planned {
        /// The path as planned.
        path: Path,
        /// How much of it was flown, metres.
        length: f64,
    },
    /// A full-rate turn while no plan existed.
    Turning {
        /// The arc flown.
        arc: Arc,
        /// Heading at its start, radians.
        heading: f64,
    },
}

/// Everything recorded of one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightLog {
    /// How it ended.
    pub outcome: Outcome,
    /// The metrics.
    pub metrics: Metrics,
    /// The flown path, piece by piece.
    pub flown: Vec<Flown>,
    /// Every replan, with its estimate and avoidance circles.
    pub replans: Vec<ReplanEvent>,
    /// The known-map path the known planner flew (the known baseline only).
    pub known_path: Option<Path>,
    /// Every path the planner handed the flight loop, the first one at time 0.
    pub plans: Vec<PlannedPath>,
    /// The final pose.
    pub end: Pose,
}

impl FlightLog {
    /// The flown path as one [`Path`].
    pub fn flown_path(&self, start_heading: f64) -> Path {
        let mut out = Path::new(start_heading, []);
        for piece in &self.flown {
            match piece {
                Flown::Planned { path, length } => path.pieces(0.0, *length).for_each(|(s, _)| out.push(s)),
                Flown::Turning { arc, .. } => out.push(Segment::Arc(*arc)),
            }
        }
        out
    }

    /// Every estimate circle made, in order.
    pub fn estimates(&self) -> impl Iterator<Item = Circle> + '_ {
        self.replans.iter().map(|r| r.estimate.circle)
    }
}

/// What the vehicle is doing.
enum Mode {
    Follow { path: Path, s: f64 },
    Turn { arc: Arc, heading: f64 },
}

/// One episode, step by step.
pub struct Flight<'w> {
    world: &'w World,
    config: FlightConfig,
    sensor: RangeSensor,
    planner: Option<OnlinePlanner>,
    pose: Pose,
    time: f64,
    ticks: u64,
    dt: f64,
    max_time: f64,
    mode: Mode,
    flown: Vec<Flown>,
    metrics: Metrics,
    last_turn: Option<Turn>,
    known_path: Option<Path>,
    plans: Vec<PlannedPath>,
    timing: Timing,
    tick: Tick,
    done: Option<Outcome>,
    /// Per-tick buffers, allocated once.
    readings: Vec<sensor::Reading>,
    hits: Vec<(geometry::DVec2, f64)>,
}

impl<'w> Flight<'w> {
    /// Starts an episode. The initial path is the Dubins shortest path for the online
    /// planner (it knows no obstacle yet) and the known-map path for the known one.
    ///
    /// # Errors
    /// [`ConfigError`] for an invalid config; an invalid pose is reported as
    /// [`ConfigError::Pose`].
    pub fn new(world: &'w World, start: Pose, goal: Pose, config: FlightConfig) -> Result<Flight<'w>, ConfigError> {
        config.validate()?;
        let sensor = RangeSensor::new(config.sensor)?;
        let v = config.vehicle;
        let straight_time = start.position.distance(goal.position) / v.speed;
        let max_time = config.max_time.unwrap_or(10.0 * straight_time.max(1.0 / config.sensor_rate));
        let bad_pose = ConfigError::Pose;
        let clock = Instant::now();
        let (planner, path, known_path, done) = match config.planner {
            PlannerChoice::Online(c) => {
                let path = geometry::DubinsPath::shortest(start, goal, v.turn_radius)
                    .map_err(|e| bad_pose(PlanError::Invalid(e)))?
                    .to_path();
                (Some(OnlinePlanner::new(c, v.turn_radius, goal)), path, None, None)
            }
            PlannerChoice::Known { clearance } => {
                let circles =
                    avoidance_circles(world.obstacles().iter().map(|o| o.enclosing_circle()), clearance, v.turn_radius);
                match TangentGraph::new().plan(start, goal, v.turn_radius, &circles) {
                    Ok(p) => (None, p.clone(), Some(p), None),
                    Err(PlanError::NoPath) => (None, Path::new(start.heading, []), None, Some(Outcome::Timeout)),
                    Err(e) => return Err(bad_pose(e)),
                }
            }
        };
        let mut timing = Timing::default();
        timing.add(clock.elapsed().as_secs_f64() * 1e6, true);
        let metrics = Metrics {
            flown_length: 0.0,
            // A known-map planner with no path: one plan, infeasible.
            replans: u32::from(done.is_some()),
            infeasible_replans: u32::from(done.is_some()),
            detections: 0,
            min_clearance: world.clearance(start.position).map_or(f64::INFINITY, |(_, c)| c.max(0.0)),
            flight_time: 0.0,
        };
        let done = done.or_else(|| (path.is_empty()).then_some(Outcome::Success));
        let plans = vec![PlannedPath { time: 0.0, path: path.clone() }];
        Ok(Flight {
            world,
            config,
            sensor,
            planner,
            pose: start,
            time: 0.0,
            ticks: 0,
            dt: 1.0 / config.sensor_rate,
            max_time,
            mode: Mode::Follow { path, s: 0.0 },
            flown: Vec::new(),
            metrics,
            last_turn: None,
            known_path,
            plans,
            timing,
            tick: Tick {
                time: 0.0,
                pose: start,
                hit_distance: None,
                detections: 0,
                track: None,
                replan: false,
                estimate: None,
                avoidance_radius: None,
                decision: None,
            },
            done,
            readings: Vec::with_capacity(config.sensor.rays as usize),
            hits: Vec::with_capacity(config.sensor.rays as usize),
        })
    }

    /// The current pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The outcome, once the episode has ended.
    pub fn outcome(&self) -> Option<Outcome> {
        self.done
    }

    /// The online planner, for inspecting its state between ticks.
    pub fn online_planner(&self) -> Option<&OnlinePlanner> {
        self.planner.as_ref()
    }

    /// What the last tick did.
    pub fn last_tick(&self) -> &Tick {
        &self.tick
    }

    /// The sensor readings of the last tick.
    pub fn readings(&self) -> &[sensor::Reading] {
        &self.readings
    }

    /// The planner's compute time so far.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// One sensor tick: sense, let the planner decide, fly `dt` seconds. Returns the
    /// outcome once the episode has ended.
    pub fn step<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<Outcome> {
        if self.done.is_some() {
            return self.done;
        }
        if self.time >= self.max_time {
            self.done = Some(Outcome::Timeout);
            return self.done;
        }
        self.tick.time = self.time;
        self.tick.pose = self.pose;
        if self.planner.is_some() {
            self.sense_and_decide(rng);
        }
        self.fly();
        self.done
    }

    /// Senses, lets the online planner decide, and acts on the decision.
    fn sense_and_decide<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let Some(planner) = &mut self.planner else { return };
        self.sensor.sense(self.world, self.pose, rng, &mut self.readings);
        self.hits.clear();
        self.hits.extend(self.readings.iter().map(|r| (r.hit.point, r.hit.distance)));
        let (replans, detections) = (planner.replans(), planner.detections());
        let clock = Instant::now();
        let decision = planner.tick(self.time, self.pose, &self.hits, self.last_turn);
        let micros = clock.elapsed().as_secs_f64() * 1e6;
        let planned = !matches!(decision, Decision::Keep);
        self.timing.add(micros, planned);
        let t = &mut self.tick;
        t.hit_distance = self.hits.iter().map(|h| h.1).min_by(f64::total_cmp);
        t.detections = planner.detections() - detections;
        t.replan = planner.replans() > replans;
        t.track = (!planner.track().points.is_empty()).then_some(planner.track().id);
        t.estimate = planner.current_estimate().filter(|_| planned).map(|(e, _)| e.circle);
        t.avoidance_radius = planner.avoided_circles().first().filter(|_| planned).map(|c| c.radius);
        t.decision = Some(match &decision {
            Decision::Keep => TickDecision::Keep,
            Decision::Follow(_) => TickDecision::Follow,
            Decision::Turn(Turn::Left) => TickDecision::TurnLeft,
            Decision::Turn(Turn::Right) => TickDecision::TurnRight,
        });
        match decision {
            Decision::Keep => {}
            Decision::Follow(path) => {
                self.plans.push(PlannedPath { time: self.time, path: path.clone() });
                self.switch(Mode::Follow { path, s: 0.0 });
            }
            Decision::Turn(turn) => {
                if !matches!(&self.mode, Mode::Turn { arc, .. } if arc.circle.turn == turn) {
                    let circle = DirectedCircle::through(
                        self.pose.position,
                        self.pose.direction(),
                        self.config.vehicle.turn_radius,
                        turn,
                    );
                    let arc = Arc { circle, start_direction: self.pose.direction(), sweep: 0.0 };
                    self.switch(Mode::Turn { arc, heading: self.pose.heading });
                }
            }
        }
    }

    /// Replaces the mode, logging what was flown of the old one.
    fn switch(&mut self, mode: Mode) {
        match std::mem::replace(&mut self.mode, mode) {
            Mode::Follow { path, s } => {
                if s > 0.0 {
                    self.flown.push(Flown::Planned { path, length: s });
                }
            }
            Mode::Turn { arc, heading } => {
                if arc.sweep > 0.0 {
                    self.flown.push(Flown::Turning { arc, heading });
                }
            }
        }
    }

    fn fly(&mut self) {
        let v = self.config.vehicle;
        let step = v.speed * self.dt;
        let (world, body) = (self.world, v.body_radius);
        let mut collided = false;
        let mut clearance = self.metrics.min_clearance;
        // One exact query per piece gives both the clearance and the collision.
        let contact = body.max(sensor::CONTACT_EPS);
        let mut check = |segment: &Segment| {
            if let Some((_, d)) = world.segment_clearance(segment) {
                clearance = clearance.min(d);
                collided |= d < contact;
            }
        };
        let (advanced, finished) = match &mut self.mode {
            Mode::Follow { path, s } => {
                // Snapped to the end, so that round-off never leaves a sliver of path
                // (and an extra tick) before the goal.
                let finishing = path.length() - *s <= step;
                let end = if finishing { path.length() } else { *s + step };
                for (piece, _) in path.pieces(*s, end) {
                    check(&piece);
                }
                let advance = (end - *s).max(0.0);
                self.last_turn = turn_flown(path, *s, end);
                *s = end;
                self.pose = path.pose_at(*s).unwrap_or(self.pose);
                (advance, finishing)
            }
            Mode::Turn { arc, heading } => {
                let start = arc.length();
                arc.sweep += step / arc.circle.radius;
                let piece = Segment::Arc(*arc).slice(start, arc.length());
                check(&piece);
                let d = arc.length();
                self.pose = Pose::from_position(arc.point_at(d), *heading + arc.circle.turn.sign() * arc.sweep);
                self.last_turn = Some(arc.circle.turn);
                (step, false)
            }
        };
        self.metrics.min_clearance = clearance;
        self.metrics.flown_length += advanced;
        // Time from the tick count, not a running sum, so that the association window
        // and the time limit do not drift with round-off; a finishing tick counts the
        // part of it flown. A collision tick counts whole (its motion is checked as a
        // whole, so the contact point is not located).
        self.ticks += 1;
        self.time =
            if finished { (self.ticks - 1) as f64 * self.dt + advanced / v.speed } else { self.ticks as f64 * self.dt };
        if collided {
            self.done = Some(Outcome::Collision);
        } else if finished {
            self.done = Some(Outcome::Success);
        }
        if self.done.is_some() {
            // Put the last piece in the log.
            let end = Mode::Follow { path: Path::default(), s: 0.0 };
            self.switch(end);
        }
    }

    /// The log of the episode so far (complete once it has ended).
    pub fn into_log(mut self) -> FlightLog {
        self.switch(Mode::Follow { path: Path::default(), s: 0.0 });
        let (replans, metrics) = match self.planner {
            Some(p) => {
                let mut m = self.metrics;
                m.replans = p.replans();
                m.infeasible_replans = p.infeasible_replans();
                m.detections = p.detections();
                (p.events().to_vec(), m)
            }
            None => (Vec::new(), self.metrics),
        };
        FlightLog {
            outcome: self.done.unwrap_or(Outcome::Timeout),
            metrics: Metrics { flight_time: self.time, ..metrics },
            flown: self.flown,
            replans,
            known_path: self.known_path,
            plans: self.plans,
            end: self.pose,
        }
    }
}

/// The turn the vehicle made while flying `path` from arc length `from` to `to`: the
/// last arc flown in that stretch, even if a straight piece followed it (SPEC §3.3
/// step 6); `None` if it flew only straight.
pub fn turn_flown(path: &Path, from: f64, to: f64) -> Option<Turn> {
    path.pieces(from, to).filter(|(piece, _)| piece.length() > 0.0).filter_map(|(piece, _)| piece.turn()).last()
}

/// Flies one whole episode.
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

/// Flies one whole episode, calling `observe` after every tick, and returns its log
/// and the planner's compute time.
///
/// # Errors
/// As [`Flight::new`].
pub fn fly_observed<R: Rng + ?Sized>(
    world: &World,
    start: Pose,
    goal: Pose,
    config: FlightConfig,
    rng: &mut R,
    mut observe: impl FnMut(&Flight<'_>),
) -> Result<(FlightLog, Timing), ConfigError> {
    let mut flight = Flight::new(world, start, goal, config)?;
    loop {
        let done = flight.step(rng).is_some();
        observe(&flight);
        if done {
            break;
        }
    }
    let timing = flight.timing();
    Ok((flight.into_log(), timing))
}
