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

use crate::error::{ConfigError, PlanError, check_non_negative, check_positive};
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
        check_positive("speed", self.vehicle.speed)?;
        check_positive("turn_radius", self.vehicle.turn_radius)?;
        check_non_negative("body_radius", self.vehicle.body_radius)?;
        check_positive("sensor_rate", self.sensor_rate)?;
        self.sensor.validate()?;
        if let Some(t) = self.max_time {
            check_positive("max_time", t)?;
        }
        match &self.planner {
            PlannerChoice::Online(c) => c.validate(self.sensor.range)?,
            PlannerChoice::Known { clearance } => check_non_negative("clearance", *clearance)?,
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

impl Outcome {
    /// The CSV name: `success`, `collision`, `timeout`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
        }
    }
}

/// The numbers of SPEC §5 for one episode.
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
    /// Planner compute time, microseconds (the one non-deterministic number).
    pub compute_us: f64,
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
    /// [`ConfigError`] for an invalid config; an invalid pose is reported as a
    /// [`ConfigError::Inconsistent`].
    pub fn new(world: &'w World, start: Pose, goal: Pose, config: FlightConfig) -> Result<Flight<'w>, ConfigError> {
        config.validate()?;
        let sensor = RangeSensor::new(config.sensor)?;
        let v = config.vehicle;
        let straight_time = start.position.distance(goal.position) / v.speed;
        let max_time = config.max_time.unwrap_or(10.0 * straight_time.max(1.0 / config.sensor_rate));
        let bad_pose = |e: PlanError| ConfigError::Inconsistent { rule: format!("start or goal pose: {e}") };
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
        let compute_us = clock.elapsed().as_secs_f64() * 1e6;
        let metrics = Metrics {
            flown_length: 0.0,
            // A known-map planner with no path: one plan, infeasible.
            replans: u32::from(done.is_some()),
            infeasible_replans: u32::from(done.is_some()),
            detections: 0,
            min_clearance: world.clearance(start.position).map_or(f64::INFINITY, |(_, c)| c.max(0.0)),
            flight_time: 0.0,
            compute_us,
        };
        let done = done.or_else(|| (path.is_empty()).then_some(Outcome::Success));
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
        if let Some(planner) = &mut self.planner {
            self.sensor.sense(self.world, self.pose, rng, &mut self.readings);
            self.hits.clear();
            self.hits.extend(self.readings.iter().map(|r| (r.hit.point, r.hit.distance)));
            let clock = Instant::now();
            let decision = planner.tick(self.time, self.pose, &self.hits, self.last_turn);
            self.metrics.compute_us += clock.elapsed().as_secs_f64() * 1e6;
            match decision {
                Decision::Keep => {}
                Decision::Follow(path) => self.switch(Mode::Follow { path, s: 0.0 }),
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
        self.fly();
        self.done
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
                let mut turn = None;
                for (piece, _) in path.pieces(*s, end) {
                    check(&piece);
                    turn = piece.turn();
                }
                let advance = (end - *s).max(0.0);
                *s = end;
                self.last_turn = turn;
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
            end: self.pose,
        }
    }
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
    let mut flight = Flight::new(world, start, goal, config)?;
    while flight.step(rng).is_none() {}
    Ok(flight.into_log())
}
