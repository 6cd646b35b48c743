//! The flight loop: one episode from a world, start and goal poses, a vehicle, a
//! sensor and a planner, to a [`FlightLog`].
//!
//! The vehicle flies its current path exactly, by arc length (no Euler drift), one
//! sensor tick at a time; its motion is checked for collision as the exact swept lines
//! and arcs, not sample points: each tick's piece ([`Stepping::Ticks`]), or windows of
//! a planned segment checked once whole ([`Stepping::Events`], the default; the same
//! episodes). Per-tick work allocates nothing: the log grows only when what the
//! vehicle flies changes (a new path, a turn, a new steering), and a planner allocates
//! only when it replans.

use std::time::Instant;

use geometry::{Arc, Circle, Line, Path, Pose, Segment, Turn};
use rand::Rng;
use sensor::{RangeSensor, SensorConfig, World};

use crate::error::{ConfigError, ConfigField, check_non_negative, check_positive};
use crate::interface::{Begin, Decision, Observation, PlanEvent, Planner};

mod events;

use events::Deferred;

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

/// How the flight loop checks each tick's motion for collision and clearance.
///
/// Both give the same outcomes, counts, lengths and times; `min_clearance` agrees to
/// round-off (it is the same exact minimum, taken over differently cut pieces).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stepping {
    /// Every tick queries the world for the exact piece it flew and casts every ray
    /// (the reference).
    Ticks,
    /// On a planned path, the next window of a segment (100 ticks of travel, or to the
    /// segment's end) is queried once whole: a window that clears every obstacle by
    /// more than the contact distance cannot collide anywhere, so its ticks are not
    /// queried, and the clearance of what was flown of the segment's clear windows is
    /// one query when the vehicle leaves it (or the episode ends). With the paper's
    /// sensor (one forward ray, no noise or dropout) on a line, one ray cast down the
    /// line tells which ticks can see anything, and those are cast against that one
    /// obstacle only, bit for bit the readings of a full cast. Among moving obstacles
    /// the windows and stretches are checked where the obstacles are as they are flown
    /// (the moving check, whose episode minimum is at most 1e-10 m below the truth,
    /// so that `min_clearance` agrees with [`Stepping::Ticks`] to that), and every tick is
    /// sensed (with the paper's sensor on a line, against that obstacle and the movers
    /// whose motion over the window can reach the ray's corridor). Crowded windows and
    /// free turning or steering are checked, and fans cast, as with [`Stepping::Ticks`].
    #[default]
    Events,
}

crate::named!(Stepping, "stepping", {
    Events => "events",
    Ticks => "ticks",
});

/// Everything an episode needs besides the world, the poses and the planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightSetup {
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The sensor.
    pub sensor: SensorConfig,
    /// Sensor ticks per second; the time step is its inverse.
    pub sensor_rate: f64,
    /// Time limit, seconds; `None`: ten times the straight-line time.
    pub max_time: Option<f64>,
    /// How each tick's motion is checked.
    pub stepping: Stepping,
}

impl FlightSetup {
    /// Checks every field.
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
    /// Ran out of time, or the planner had no first path (`Begin::NoPath`: any
    /// planner).
    Timeout,
}

crate::named!(Outcome, "outcome", {
    Success => "success",
    Collision => "collision",
    Timeout => "timeout",
});

/// The numbers of design §7.5 for one episode: all deterministic (compute time is in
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
    /// The slowest single planner call that changed course (any decision but keep:
    /// a replan, a retry, a turn or a steer) or made the first plan, microseconds.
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
    /// Steer at a planner-chosen curvature.
    Steer,
}

crate::named!(TickDecision, "decision", {
    Keep => "keep",
    Follow => "follow",
    TurnLeft => "turn_left",
    TurnRight => "turn_right",
    Steer => "steer",
});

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

impl Tick {
    /// A tick at `time` and `pose` that sensed and decided nothing.
    pub fn at(time: f64, pose: Pose) -> Tick {
        Tick {
            time,
            pose,
            hit_distance: None,
            detections: 0,
            track: None,
            replan: false,
            estimate: None,
            avoidance_radius: None,
            decision: None,
        }
    }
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
    /// A turn (at the full rate while no plan existed, or steered).
    Turning {
        /// The arc flown.
        arc: Arc,
        /// Heading at its start, radians.
        heading: f64,
    },
    /// Straight flight a planner steered (curvature 0).
    Straight {
        /// The line flown.
        line: Line,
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
    /// Every replan the planner reported, with its avoidance circles and what made it.
    pub replans: Vec<PlanEvent>,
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
                Flown::Straight { line } => out.push(Segment::Line(*line)),
            }
        }
        out
    }

    /// Every estimate circle replanned around, in order.
    pub fn estimates(&self) -> impl Iterator<Item = Circle> + '_ {
        self.replans.iter().filter_map(|r| r.note.map(|n| n.estimate))
    }
}

/// What the vehicle is doing.
enum Mode {
    Follow { path: Path, s: f64 },
    Arc { arc: Arc, heading: f64 },
    Straight { line: Line },
}

/// One episode, step by step, flown by planner `P` (any [`Planner`]; the built-in
/// ones come boxed from [`crate::PlannerChoice`]).
///
/// Each [`Flight::step`] is one sensor tick: the vehicle flies `v / rate` metres of its
/// current path, turn or steering, the motion is checked exactly against the world,
/// and the planner reads the sensor and decides. Stepping by hand lets a caller watch
/// every tick ([`Flight::last_tick`]):
///
/// ```
/// use geometry::{DVec2, Pose};
/// use planner::{Flight, FlightConfig, OnlineConfig, Outcome, PlannerChoice, Vehicle};
/// use sensor::{Obstacle, SensorConfig, World};
///
/// let world = World::new(vec![Obstacle::circle(DVec2::new(40.0, 0.5), 4.0)?]);
/// let config = FlightConfig {
///     vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
///     sensor: SensorConfig::forward(30.0),
///     sensor_rate: 20.0,
///     planner: PlannerChoice::Online(OnlineConfig::default()),
///     max_time: None,
///     stepping: Default::default(),
/// };
/// let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(80.0, 0.0, 0.0));
/// let mut flight = Flight::new(&world, start, goal, config)?;
/// let mut rng = rand::rngs::mock::StepRng::new(0, 1);
/// let mut closest = f64::INFINITY;
/// let outcome = loop {
///     if let Some(outcome) = flight.step(&mut rng) {
///         break outcome;
///     }
///     closest = closest.min(flight.pose().position.distance(DVec2::new(40.0, 0.5)) - 4.0);
/// };
/// assert_eq!(outcome, Outcome::Success);
/// assert!(closest > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Flight<'w, P: Planner> {
    world: &'w World,
    setup: FlightSetup,
    sensor: RangeSensor,
    planner: P,
    pose: Pose,
    time: f64,
    ticks: u64,
    dt: f64,
    max_time: f64,
    mode: Mode,
    flown: Vec<Flown>,
    metrics: Metrics,
    last_turn: Option<Turn>,
    plans: Vec<PlannedPath>,
    timing: Timing,
    tick: Tick,
    done: Option<Outcome>,
    /// Why the planner stopped the flight ([`Decision::Fail`]), if it did.
    failure: Option<String>,
    /// Per-tick buffer, allocated once.
    readings: Vec<sensor::Reading>,
    /// The visible region of the tick, for a planner that reads it (its buffer reused).
    visible: Option<sensor::VisibleRegion>,
    /// The planner's [`Planner::visible_wedges`], asked once at the start.
    wedges: Option<usize>,
    /// What [`Stepping::Events`] knows of the current path's segments.
    deferred: Deferred,
    /// The moving obstacles the forward ray can meet in the window `deferred.near`
    /// (allocated once, reused).
    near_movers: Vec<sensor::ObstacleId>,
}

impl<'w, P: Planner> Flight<'w, P> {
    /// Starts an episode flown by `planner`, which gives the first path.
    ///
    /// # Errors
    /// [`ConfigError`] for an invalid setup or pose.
    pub fn with_planner(
        world: &'w World,
        start: Pose,
        goal: Pose,
        setup: FlightSetup,
        mut planner: P,
    ) -> Result<Flight<'w, P>, ConfigError> {
        setup.validate()?;
        for p in [start, goal] {
            p.validate().map_err(|e| ConfigError::Pose(crate::PlanError::Invalid(e)))?;
        }
        let sensor = RangeSensor::new(setup.sensor)?;
        let v = setup.vehicle;
        let straight_time = start.position.distance(goal.position) / v.speed;
        let max_time = setup.max_time.unwrap_or(10.0 * straight_time.max(1.0 / setup.sensor_rate));
        let clock = Instant::now();
        let begin = planner.begin(start, goal);
        let wedges = planner.visible_wedges();
        let mut failure = None;
        let mut timing = Timing::default();
        timing.add(clock.elapsed().as_secs_f64() * 1e6, true);
        let (path, done) = match begin {
            Begin::Follow(path) => {
                let done = path.is_empty().then_some(Outcome::Success);
                (path, done)
            }
            Begin::NoPath => (Path::new(start.heading, []), Some(Outcome::Timeout)),
            Begin::Fail => {
                failure = Some(planner.failure().unwrap_or_else(|| "the planner could not begin".into()));
                (Path::new(start.heading, []), Some(Outcome::Timeout))
            }
        };
        let metrics = Metrics {
            flown_length: 0.0,
            replans: 0,
            infeasible_replans: 0,
            detections: 0,
            min_clearance: world.clearance_at(0.0, start.position).map_or(f64::INFINITY, |(_, c)| c.max(0.0)),
            flight_time: 0.0,
        };
        let plans = vec![PlannedPath { time: 0.0, path: path.clone() }];
        Ok(Flight {
            world,
            setup,
            sensor,
            planner,
            pose: start,
            time: 0.0,
            ticks: 0,
            dt: 1.0 / setup.sensor_rate,
            max_time,
            mode: Mode::Follow { path, s: 0.0 },
            flown: Vec::new(),
            metrics,
            last_turn: None,
            plans,
            timing,
            tick: Tick::at(0.0, start),
            done,
            failure,
            readings: Vec::with_capacity(setup.sensor.rays as usize),
            visible: None,
            wedges,
            deferred: Deferred::default(),
            near_movers: Vec::new(),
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

    /// The planner, for inspecting its state between ticks.
    pub fn planner(&self) -> &P {
        &self.planner
    }

    /// What the last tick did.
    pub fn last_tick(&self) -> &Tick {
        &self.tick
    }

    /// The sensor readings of the last tick.
    pub fn readings(&self) -> &[sensor::Reading] {
        &self.readings
    }

    /// Why the planner stopped the flight, if it did ([`Decision::Fail`]): the flight
    /// then has no result.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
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
        self.sense_and_decide(rng);
        if self.failure.is_some() {
            // The planner stopped the flight: nothing more is flown.
            return self.done;
        }
        self.fly();
        self.done
    }

    /// Senses (if the planner does), lets the planner decide, and acts on the decision.
    fn sense_and_decide<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let senses = self.planner.senses();
        if senses {
            if !self.sense_along_line() {
                self.sensor.sense_at(self.world, self.time, self.pose, rng, &mut self.readings);
            }
        } else {
            self.readings.clear();
        }
        if let Some(wedges) = self.wedges.filter(|_| senses) {
            let region = self.visible.get_or_insert_with(sensor::VisibleRegion::default);
            let s = &self.setup.sensor;
            self.world.visible_region_at(self.time, self.pose, (s.range, s.field_of_view, wedges), region);
        }
        let before = self.planner.counters();
        let observation = Observation {
            time: self.time,
            pose: self.pose,
            hits: &self.readings,
            turn_flown: self.last_turn,
            visible: self.visible.as_ref(),
        };
        let clock = Instant::now();
        let decision = self.planner.tick(&observation);
        let micros = clock.elapsed().as_secs_f64() * 1e6;
        let planned = !matches!(decision, Decision::Keep);
        self.timing.add(micros, planned);
        let after = self.planner.counters();
        let note = self.planner.note();
        let t = &mut self.tick;
        t.hit_distance = self.readings.iter().map(|r| r.hit.distance).min_by(f64::total_cmp);
        t.detections = after.detections - before.detections;
        t.replan = after.replans > before.replans;
        t.track = note.track;
        t.estimate = note.estimate.filter(|_| planned);
        t.avoidance_radius = note.avoidance_radius.filter(|_| planned);
        t.decision = senses.then_some(match &decision {
            Decision::Keep => TickDecision::Keep,
            Decision::Follow(_) => TickDecision::Follow,
            Decision::Turn(Turn::Left) => TickDecision::TurnLeft,
            Decision::Turn(Turn::Right) => TickDecision::TurnRight,
            Decision::Steer(_) => TickDecision::Steer,
            Decision::Fail => TickDecision::Keep,
        });
        self.act(decision);
    }

    fn act(&mut self, decision: Decision) {
        let r = self.setup.vehicle.turn_radius;
        match decision {
            Decision::Keep => {}
            Decision::Follow(path) => {
                self.plans.push(PlannedPath { time: self.time, path: path.clone() });
                self.switch(Mode::Follow { path, s: 0.0 });
            }
            Decision::Turn(turn) => self.steer_arc(r, turn),
            Decision::Fail => {
                self.failure = Some(self.planner.failure().unwrap_or_else(|| "the planner failed".into()));
                self.done = Some(Outcome::Timeout);
            }
            Decision::Steer(k) => {
                // NaN is no turn; the flight decides here, once for every planner,
                // whether the curvature is a line over all it may yet be flown for.
                let k = if k.is_nan() { 0.0 } else { k.clamp(-1.0 / r, 1.0 / r) };
                let span = self.setup.vehicle.speed * (self.max_time - self.time).max(self.dt);
                if geometry::flies_straight(k, span, self.pose.position.abs().max_element()) {
                    if !matches!(&self.mode, Mode::Straight { .. }) {
                        let line = Line { start: self.pose.position, direction: self.pose.direction(), length: 0.0 };
                        self.switch(Mode::Straight { line });
                    }
                } else {
                    self.steer_arc(1.0 / k.abs(), if k > 0.0 { Turn::Left } else { Turn::Right });
                }
            }
        }
    }

    /// Turns on a circle of `radius` metres, continuing the current arc if it is that
    /// one.
    fn steer_arc(&mut self, radius: f64, turn: Turn) {
        let same = |arc: &Arc| arc.circle.turn == turn && arc.circle.radius.to_bits() == radius.to_bits();
        if !matches!(&self.mode, Mode::Arc { arc, .. } if same(arc)) {
            let arc = Arc::from_pose(self.pose.position, self.pose.direction(), radius, turn, 0.0);
            self.switch(Mode::Arc { arc, heading: self.pose.heading });
        }
    }

    /// Replaces the mode, logging what was flown of the old one.
    fn switch(&mut self, mode: Mode) {
        // What `Stepping::Events` knew was of the old path.
        self.deferred.flush(self.world, self.setup.vehicle.speed, &mut self.metrics.min_clearance);
        self.deferred = Deferred::default();
        match std::mem::replace(&mut self.mode, mode) {
            Mode::Follow { path, s } => {
                if s > 0.0 {
                    self.flown.push(Flown::Planned { path, length: s });
                }
            }
            Mode::Arc { arc, heading } => {
                if arc.sweep > 0.0 {
                    self.flown.push(Flown::Turning { arc, heading });
                }
            }
            Mode::Straight { line } => {
                if line.length > 0.0 {
                    self.flown.push(Flown::Straight { line });
                }
            }
        }
    }

    /// Flies one tick of the current mode: returns the metres advanced and whether the
    /// goal was reached; `check` sees every piece flown, with the metres flown in this
    /// tick before it.
    fn advance(&mut self, step: f64, check: &mut impl FnMut(&Segment, f64)) -> (f64, bool) {
        let events = self.events();
        match &mut self.mode {
            Mode::Follow { path, s } => {
                // Snapped to the end, so that round-off never leaves a sliver of path
                // (and an extra tick) before the goal.
                let finishing = path.length() - *s <= step;
                let end = if finishing { path.length() } else { *s + step };
                let contact = self.setup.vehicle.body_radius + sensor::CONTACT_EPS;
                // The turn flown this tick (`turn_flown`, read off the same spans).
                let mut turn = None;
                // Metres of this tick flown before the span (moving obstacles need the
                // time of each piece).
                let mut before = 0.0;
                let (speed, now) = (self.setup.vehicle.speed, self.time);
                for (i, t0, t1) in path.spans(*s, end) {
                    let segment = path.segments()[i];
                    turn = span_turn(&segment, t0, t1).or(turn);
                    if events {
                        let d = &mut self.deferred;
                        let inside = |w: Option<(usize, f64)>| w.is_some_and(|(j, until)| j == i && t1 <= until);
                        let time = now + before / speed;
                        if !inside(d.clear) && !inside(d.crowded) {
                            d.check_window(self.world, (i, &segment), (t0, time), (speed, step, contact));
                        }
                        if inside(d.clear) {
                            match &mut d.pending {
                                Some((j, _, _, to, _)) if *j == i => *to = t1,
                                _ => {
                                    d.flush(self.world, speed, &mut self.metrics.min_clearance);
                                    d.pending = Some((i, segment, t0, t1, time));
                                }
                            }
                            before += t1 - t0;
                            continue;
                        }
                    }
                    check(&segment.slice(t0, t1), before);
                    before += t1 - t0;
                }
                let advance = (end - *s).max(0.0);
                self.last_turn = turn;
                *s = end;
                self.pose = path.pose_at(*s).unwrap_or(self.pose);
                (advance, finishing)
            }
            Mode::Arc { arc, heading } => {
                let start = arc.length();
                arc.sweep += step / arc.circle.radius;
                let piece = Segment::Arc(*arc).slice(start, arc.length());
                check(&piece, 0.0);
                let d = arc.length();
                self.pose = Pose::from_position(arc.point_at(d), *heading + arc.circle.turn.sign() * arc.sweep);
                self.last_turn = Some(arc.circle.turn);
                (step, false)
            }
            Mode::Straight { line } => {
                let from = line.end();
                line.length += step;
                check(&Segment::Line(Line { start: from, direction: line.direction, length: step }), 0.0);
                self.pose = Pose::from_position(line.end(), self.pose.heading);
                self.last_turn = None;
                (step, false)
            }
        }
    }

    fn fly(&mut self) {
        let v = self.setup.vehicle;
        let step = v.speed * self.dt;
        let (world, body, now) = (self.world, v.body_radius, self.time);
        let mut collided = false;
        let mut clearance = self.metrics.min_clearance;
        // One exact query per piece gives both the clearance and the collision; contact
        // at exactly the body radius counts (design §2.4). Moving obstacles are measured in
        // their frames over the piece's time; one that stays farther than the
        // clearance so far (and the contact distance) changes nothing and is not
        // refined.
        let contact = body + sensor::CONTACT_EPS;
        let mut check = |segment: &Segment, before: f64| {
            let limit = clearance.max(contact);
            if let Some((_, d)) = world.swept_clearance(segment, now + before / v.speed, v.speed, limit) {
                clearance = clearance.min(d);
                collided |= d < contact;
            }
        };
        let (advanced, finished) = self.advance(step, &mut check);
        // (`advance` may have lowered it too, measuring a deferred stretch.)
        self.metrics.min_clearance = self.metrics.min_clearance.min(clearance);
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
        let c = self.planner.counters();
        let metrics = Metrics {
            replans: c.replans,
            infeasible_replans: c.infeasible_replans,
            detections: c.detections,
            flight_time: self.time,
            ..self.metrics
        };
        FlightLog {
            outcome: self.done.unwrap_or(Outcome::Timeout),
            metrics,
            flown: self.flown,
            replans: self.planner.events().to_vec(),
            plans: self.plans,
            end: self.pose,
        }
    }
}

/// The turn the vehicle made while flying `path` from arc length `from` to `to`: the
/// last arc flown in that stretch, even if a straight piece followed it (design
/// §6.7); `None` if it flew only straight.
pub fn turn_flown(path: &Path, from: f64, to: f64) -> Option<Turn> {
    path.spans(from, to).filter_map(|(i, t0, t1)| span_turn(&path.segments()[i], t0, t1)).last()
}

/// The turn of `segment` flown from `t0` to `t1` metres along it: its turn if it is an
/// arc and the stretch has positive length.
fn span_turn(segment: &Segment, t0: f64, t1: f64) -> Option<Turn> {
    segment.turn().filter(|_| segment.slice(t0, t1).length() > 0.0)
}
