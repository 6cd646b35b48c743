//! The paper's online planner (design §6): detections within the safe distance build
//! an obstacle track, the track makes growing circle estimates, and each estimate
//! that a detection falls outside triggers a replan around it with the known-map
//! planner. With [`Prediction::ConstantVelocity`] (design §10) each track also
//! estimates its obstacle's velocity (from range rates, or from the circles a fan's
//! hits fit tick by tick; static when they fit no one moving obstacle:
//! [`crate::velocity`]), the replan avoids the estimate where the path will pass it
//! ([`crate::predict`]), and a velocity that moves by more than [`VELOCITY_REPLAN`]
//! from the one planned with is planned again. That machinery lives in
//! `predictive.rs`; without prediction it is idle and this file is the algorithm.

use geometry::{Circle, DVec2, Path, Pose, Turn};

use crate::describe::{self, Description, Key, Needs};
use crate::error::{ConfigError, ConfigField, check_non_negative, check_positive, check_safe_distance};
use crate::estimator::{CoreKind, Estimate, EstimatorConfig, Fit, Sighting, TrackPoints, estimate, with_radius};
use crate::interface::{Decision, EventNote, PlanEvent};
use crate::tangent_graph::{GUARD_MARGIN, TangentGraph, shrunk_avoidance};
use crate::velocity::{CentreSums, RateWindow};

mod predictive;

use predictive::Predictive;

/// `R1`.
const R1: Key = Key { name: "r1", unit: "m", what: "the first estimate's radius (fixed: every estimate's)" };
/// The fit of the track's points.
const FIT: Key = Key { name: "fit", unit: "", what: "none, circumcircle or least_squares" };
/// Which estimates a replan avoids.
const MEMORY: Key = Key { name: "memory", unit: "", what: "current or all: which estimates a replan avoids" };
/// `T`.
const TRACK_TIMEOUT: Key =
    Key { name: "track_timeout", unit: "s", what: "T: hits this far apart in time start a new track" };
/// The track gate.
const TRACK_GATE: Key =
    Key { name: "track_gate", unit: "m", what: "hits this far from the track start a new one (off when absent)" };

/// The paper's planner (design §6), and with `prediction` the predictive one.
pub(crate) const ONLINE: Description = Description {
    name: "online",
    summary: "the paper's online planner: tracks, growing circle estimates, Dubins replans",
    keys: &[
        describe::SAFE_DISTANCE,
        describe::RAYS,
        describe::FIELD_OF_VIEW,
        describe::RANGE_RATE,
        R1,
        Key { name: "growth", unit: "", what: "R2 / R1: how an estimate grows when the obstacle is seen again" },
        Key { name: "r_max", unit: "m", what: "the largest estimate" },
        FIT,
        MEMORY,
        TRACK_TIMEOUT,
        describe::CLEARANCE,
        TRACK_GATE,
        Key { name: "prediction", unit: "", what: "none (the paper) or constant_velocity" },
    ],
    needs: Needs { senses: true, knows_map: false, range_rates: true, moving: true },
};

/// The fixed-radius baseline: the online planner with one radius, `r1`.
pub(crate) const FIXED: Description = Description {
    name: "fixed",
    summary: "the online planner with one fixed estimate radius r1 (no growth)",
    keys: &[
        describe::SAFE_DISTANCE,
        describe::RAYS,
        describe::FIELD_OF_VIEW,
        R1,
        FIT,
        MEMORY,
        TRACK_TIMEOUT,
        describe::CLEARANCE,
        TRACK_GATE,
    ],
    needs: Needs { senses: true, knows_map: false, range_rates: false, moving: true },
};

/// The `online` kind's keys as an experiment file writes them: [`OnlineConfig`] with
/// the estimator's keys beside the others; a key a file leaves out takes
/// [`OnlineConfig::default`]'s value.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct OnlineKeys {
    /// `D_safe`, metres.
    pub safe_distance: f64,
    /// `R1`, metres.
    pub r1: f64,
    /// `R2 / R1`.
    pub growth: f64,
    /// `R_max`, metres.
    pub r_max: f64,
    /// The fit of a track's points.
    pub fit: Fit,
    /// Which estimates a replan avoids.
    pub memory: Memory,
    /// `T`, seconds.
    pub track_timeout: f64,
    /// Inflation of each estimate, metres.
    pub clearance: f64,
    /// The track gate, metres (off when absent).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub track_gate: Option<f64>,
    /// Whether obstacles are predicted to move.
    pub prediction: Prediction,
}

impl Default for OnlineKeys {
    fn default() -> Self {
        OnlineConfig::default().into()
    }
}

impl From<OnlineConfig> for OnlineKeys {
    fn from(c: OnlineConfig) -> Self {
        let e = c.estimator;
        OnlineKeys {
            safe_distance: c.safe_distance,
            r1: e.r1,
            growth: e.growth,
            r_max: e.r_max,
            fit: e.fit,
            memory: c.memory,
            track_timeout: c.track_timeout,
            clearance: c.clearance,
            track_gate: c.track_gate,
            prediction: c.prediction,
        }
    }
}

impl From<FixedKeys> for OnlineConfig {
    fn from(k: FixedKeys) -> Self {
        OnlineConfig {
            estimator: EstimatorConfig { fit: k.fit, ..EstimatorConfig::fixed(k.r1) },
            safe_distance: k.safe_distance,
            track_timeout: k.track_timeout,
            clearance: k.clearance,
            memory: k.memory,
            track_gate: k.track_gate,
            prediction: Prediction::None,
        }
    }
}

impl From<OnlineKeys> for OnlineConfig {
    fn from(k: OnlineKeys) -> Self {
        OnlineConfig {
            estimator: EstimatorConfig { r1: k.r1, growth: k.growth, r_max: k.r_max, fit: k.fit },
            safe_distance: k.safe_distance,
            track_timeout: k.track_timeout,
            clearance: k.clearance,
            memory: k.memory,
            track_gate: k.track_gate,
            prediction: k.prediction,
        }
    }
}

/// The `fixed` kind's keys: the online planner's without growth, `R_max` and
/// prediction (every estimate has radius `r1`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct FixedKeys {
    /// `D_safe`, metres.
    pub safe_distance: f64,
    /// Every estimate's radius, metres.
    pub r1: f64,
    /// The core circle rule (the scheduled radius stays `r1`; a circumcircle core is
    /// taken at its fitted size, never below `r - clearance`).
    pub fit: Fit,
    /// Which estimates a replan avoids.
    pub memory: Memory,
    /// `T`, seconds.
    pub track_timeout: f64,
    /// Inflation of each estimate, metres.
    pub clearance: f64,
    /// The track gate, metres (off when absent).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub track_gate: Option<f64>,
}

impl Default for FixedKeys {
    fn default() -> Self {
        let k = OnlineKeys::default();
        FixedKeys {
            safe_distance: k.safe_distance,
            r1: k.r1,
            fit: k.fit,
            memory: k.memory,
            track_timeout: k.track_timeout,
            clearance: k.clearance,
            track_gate: k.track_gate,
        }
    }
}

/// An estimate's centre counts as on the heading line when the sine of its bearing
/// from the heading is below this (design §6.7): there the side it lies on is
/// round-off, and the last tick's turn decides instead.
pub const ON_HEADING_SIN: f64 = 1e-3;

/// Bisection steps of the goal guard: enough to halve any f64 interval to one ulp.
const GUARD_BISECTIONS: usize = 60;

/// Which estimates a replan avoids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Memory {
    /// The current estimate only (the paper).
    Current,
    /// The current estimate and the last estimate of every earlier track.
    All,
}

crate::named!(Memory, "memory", {
    Current => "current",
    All => "all",
});

/// Whether the online planner predicts where obstacles will be (design §10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Prediction {
    /// Obstacles are static (the paper).
    #[default]
    None,
    /// Each track's obstacle moves at a constant velocity, estimated from the range
    /// rates of its detections or from a fan's circle fits ([`crate::velocity`];
    /// [`crate::predict`] plans around it).
    ConstantVelocity,
}

crate::named!(Prediction, "prediction", {
    None => "none",
    ConstantVelocity => "constant_velocity",
});

/// A track whose velocity estimate moves by more than this from the one its estimate
/// was planned with is planned again, m/s.
pub const VELOCITY_REPLAN: f64 = 0.25;

/// The predicted estimate is made from at most this many of the track's latest
/// detections (older ones are moved back by the velocity estimate, whose error grows
/// with their age; and a fan's track would make every replan cost its length).
pub const PREDICTION_WINDOW: usize = 256;

/// The online planner's parameters. Defaults are design §6.1's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineConfig {
    /// The estimator.
    pub estimator: EstimatorConfig,
    /// Safe distance `D_safe`, metres: hits this close are detections.
    pub safe_distance: f64,
    /// Association window `T`, seconds ("UAV flight T").
    pub track_timeout: f64,
    /// Inflation of each estimate into its avoidance circle, metres.
    pub clearance: f64,
    /// Which estimates a replan avoids.
    pub memory: Memory,
    /// Detections farther than this from every point of the active track start a new
    /// track, metres (`None`: off, as in the paper).
    pub track_gate: Option<f64>,
    /// Whether obstacles are predicted to move (`None`: the paper).
    pub prediction: Prediction,
}

impl Default for OnlineConfig {
    fn default() -> Self {
        OnlineConfig {
            estimator: EstimatorConfig::default(),
            safe_distance: 15.0,
            track_timeout: 2.0,
            clearance: 2.0,
            memory: Memory::Current,
            track_gate: None,
            prediction: Prediction::None,
        }
    }
}

impl OnlineConfig {
    /// Checks every field and that `safe_distance <= sensor_range`.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self, sensor_range: f64) -> Result<(), ConfigError> {
        self.estimator.validate()?;
        check_positive(ConfigField::SafeDistance, self.safe_distance)?;
        check_positive(ConfigField::TrackTimeout, self.track_timeout)?;
        check_non_negative(ConfigField::Clearance, self.clearance)?;
        if let Some(g) = self.track_gate {
            check_positive(ConfigField::TrackGate, g)?;
        }
        check_safe_distance(self.safe_distance, sensor_range)
    }
}

/// The detections of one obstacle.
#[derive(Debug, Clone, Default)]
pub struct ObstacleTrack {
    /// Detected points, in order.
    pub points: Vec<DVec2>,
    /// The same points as the estimator reads them (hull and moments, kept up to
    /// date point by point).
    pub shape: TrackPoints,
    /// Time of the last detection, seconds.
    pub last_detection: f64,
    /// Estimates produced so far (`k`).
    pub estimates: u32,
    /// A serial number, from 0, counting tracks in the episode.
    pub id: u32,
    /// With prediction: when each point was detected, seconds.
    pub times: Vec<f64>,
    /// With prediction: the range rates of its latest detections that had one
    /// ([`crate::velocity::RATE_MEMORY`]).
    pub rates: RateWindow,
    /// With prediction: the centres of the circles its hits fitted, tick by tick (a
    /// fan's; [`crate::velocity`]).
    pub centres: CentreSums,
}

/// Why the planner plans.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Plan {
    /// A new estimate: counted as a replan, logged as an event, picks a turn side.
    New,
    /// A retry while turning with no plan (same track and `k`): not counted.
    Retry,
}

/// The online planner's state in one episode.
#[derive(Debug)]
pub struct OnlinePlanner {
    config: OnlineConfig,
    turn_radius: f64,
    goal: Pose,
    graph: TangentGraph,
    track: ObstacleTrack,
    tracks_started: u32,
    current: Option<(Estimate, u32)>,
    remembered: Vec<Estimate>,
    turning: Option<Turn>,
    avoid: Vec<Circle>,
    /// Per estimate of the last plan, the avoidance circle it used (see
    /// [`OnlinePlanner::avoided`]).
    planned: Vec<Circle>,
    replans: u32,
    infeasible: u32,
    detections: u32,
    events: Vec<PlanEvent>,
    /// What `prediction = "constant_velocity"` adds ([`predictive`]); idle without it.
    predictive: Predictive,
}

impl OnlinePlanner {
    /// A planner for one episode towards `goal`, for a vehicle of `turn_radius` metres.
    /// The config must have been validated.
    pub fn new(config: OnlineConfig, turn_radius: f64, goal: Pose) -> OnlinePlanner {
        OnlinePlanner {
            config,
            turn_radius,
            goal,
            graph: TangentGraph::new(),
            track: ObstacleTrack { points: Vec::with_capacity(1024), ..ObstacleTrack::default() },
            tracks_started: 0,
            current: None,
            remembered: Vec::new(),
            turning: None,
            avoid: Vec::new(),
            planned: Vec::new(),
            replans: 0,
            infeasible: 0,
            detections: 0,
            events: Vec::new(),
            predictive: Predictive::default(),
        }
    }

    /// The vehicle's speed, m/s, which the predictive search needs (and the prior
    /// spread of obstacle speeds in the range-rate least squares; the built-in planner
    /// choice sets it; 1 m/s until set).
    #[must_use]
    pub fn with_speed(mut self, speed: f64) -> OnlinePlanner {
        self.predictive.speed = speed;
        self.predictive.rates.prior_speed = speed;
        self
    }

    /// The standard deviations of the sensor's range noise (m) and range-rate noise
    /// (m/s), which the velocity estimate allows for ([`crate::velocity`]: a tick's
    /// circle fit may miss its hits by three times the range noise; the range-rate
    /// noise is the ridge of the range-rate least squares, and rates that misfit one
    /// velocity by more than three times it make a track static; both 0 until set).
    #[must_use]
    pub fn with_noise(mut self, range_noise: f64, rate_noise: f64) -> OnlinePlanner {
        self.predictive.range_noise = range_noise;
        self.predictive.rates.noise = rate_noise;
        self
    }

    /// The velocity estimate of the current estimate's obstacle (zero without
    /// prediction), m/s.
    pub fn velocity(&self) -> DVec2 {
        self.predictive.velocity
    }

    /// The minimum turning radius it plans for, metres.
    pub fn turn_radius(&self) -> f64 {
        self.turn_radius
    }

    /// Replans counted so far (every estimate that triggered a plan, feasible or not).
    pub fn replans(&self) -> u32 {
        self.replans
    }

    /// Replans that found no path.
    pub fn infeasible_replans(&self) -> u32 {
        self.infeasible
    }

    /// Detections so far (hits within the safe distance).
    pub fn detections(&self) -> u32 {
        self.detections
    }

    /// Every replan so far.
    pub fn events(&self) -> &[PlanEvent] {
        &self.events
    }

    /// The active track.
    pub fn track(&self) -> &ObstacleTrack {
        &self.track
    }

    /// The estimate the last plan was made around, and its track.
    pub fn current_estimate(&self) -> Option<(&Estimate, u32)> {
        self.current.as_ref().map(|(e, t)| (e, *t))
    }

    /// The avoidance circles of the last plan, one per estimate it avoided (the
    /// current one first), as used after the inflation rules.
    pub fn avoided_circles(&self) -> &[Circle] {
        &self.planned
    }

    /// The safe distance `D_safe`, metres: hits this close are detections.
    pub fn safe_distance(&self) -> f64 {
        self.config.safe_distance
    }

    /// One sensor tick at time `now` (seconds) and pose `pose`, with the sensor's hits
    /// as (point, distance), in ray order (one at most for the paper's forward ray);
    /// `last_turn` is how the vehicle turned over the last tick (`None`: straight).
    ///
    /// With a fan, every hit within the safe distance is a detection and joins the
    /// track in ray order; one new estimate (and one replan) is made if any of them is
    /// outside the avoidance circles, after all have joined.
    pub fn tick(
        &mut self,
        now: f64,
        pose: Pose,
        hits: impl IntoIterator<Item = (DVec2, f64)>,
        last_turn: Option<Turn>,
    ) -> Decision {
        self.tick_with_rates(now, pose, hits.into_iter().map(|(p, d)| (p, d, None)), last_turn)
    }

    /// [`OnlinePlanner::tick`] with each hit's ray direction and range rate, if the
    /// sensor reports one (read only with [`Prediction::ConstantVelocity`]).
    pub fn tick_with_rates(
        &mut self,
        now: f64,
        pose: Pose,
        hits: impl IntoIterator<Item = (DVec2, f64, Option<(DVec2, f64)>)>,
        last_turn: Option<Turn>,
    ) -> Decision {
        let mut outside = false;
        let safe = self.config.safe_distance;
        self.predictive.tick_fit.clear();
        let detections = self.detections;
        for (p, _, rate) in hits.into_iter().filter(|(_, d, _)| *d <= safe) {
            self.detections += 1;
            self.associate(now, p, rate);
            outside |= !self.avoided(p, now);
        }
        self.fit_tick_centre(now);
        if outside {
            self.track.estimates += 1;
            self.replans += 1;
            return self.replan(now, pose, last_turn, Plan::New);
        }
        if self.detections > detections && self.velocity_moved() {
            self.replans += 1;
            return self.replan(now, pose, last_turn, Plan::New);
        }
        if self.turning.is_some() {
            // Retry with the same track and k from the new pose (not a replan).
            return self.replan(now, pose, last_turn, Plan::Retry);
        }
        Decision::Keep
    }

    fn associate(&mut self, now: f64, p: DVec2, rate: Option<(DVec2, f64)>) {
        let active = !self.track.points.is_empty() && now - self.track.last_detection <= self.config.track_timeout;
        let gated = self.config.track_gate.is_some_and(|g| self.track.points.iter().all(|q| q.distance(p) > g));
        if !active || gated {
            // A moving estimate is not remembered: where it was is no obstacle.
            let still = self.predictive.velocity == DVec2::ZERO;
            if let (Memory::All, Some((e, _)), true) = (self.config.memory, self.current, still)
                && !self.remembered.contains(&e)
            {
                self.remembered.push(e);
            }
            self.track.points.clear();
            self.track.shape.clear();
            self.track.times.clear();
            self.track.rates.clear();
            self.track.centres = CentreSums::default();
            self.predictive.tick_fit.clear();
            self.track.estimates = 0;
            self.track.id = self.tracks_started;
            self.tracks_started += 1;
        }
        self.track.points.push(p);
        self.track.shape.push(p);
        self.track.last_detection = now;
        self.observe_motion(now, p, rate);
    }

    /// Whether `p` is inside the avoidance circle of the current estimate or, with
    /// `memory = "all"`, of a remembered one.
    ///
    /// "Avoidance circle" is the one the last plan used: shrunk if the vehicle was
    /// inside the full inflation then (the path only keeps out of the shrunk one), the
    /// full one if the vehicle was inside the estimate and no plan existed.
    fn avoided(&self, p: DVec2, now: f64) -> bool {
        let pr = &self.predictive;
        let moved = |i: usize| pr.planned_velocity.get(i).map_or(DVec2::ZERO, |u| *u * (now - pr.planned_at));
        self.planned.iter().enumerate().any(|(i, c)| (c.center + moved(i)).distance(p) <= c.radius)
    }

    /// The current track's estimate for a vehicle at `pose`, with the goal guard.
    fn make_estimate(&self, pose: Pose) -> Estimate {
        self.estimate_from(&self.track.shape, pose)
    }

    fn estimate_from(&self, points: &TrackPoints, pose: Pose) -> Estimate {
        let c = &self.config;
        let sighting = Sighting { points, k: self.track.estimates, position: pose.position, heading: pose.direction() };
        let e = estimate(&c.estimator, &sighting, self.turn_radius, c.clearance);
        self.goal_guard(e, &sighting)
    }

    /// If both goal turning circles overlap the avoidance circle, pull the radius back
    /// towards the core's, just enough that one is clear by [`GUARD_MARGIN`], never
    /// below the core's.
    fn goal_guard(&self, e: Estimate, sighting: &Sighting<'_>) -> Estimate {
        let r = self.turn_radius;
        let goal_circles = [Turn::Left, Turn::Right].map(|t| self.goal.turning_circle(r, t).circle());
        let clear = |e: &Estimate| {
            let reach = e.circle.radius + self.config.clearance + r + GUARD_MARGIN;
            goal_circles.iter().any(|g| g.center.distance(e.circle.center) >= reach)
        };
        if clear(&e) {
            return e;
        }
        let at = |radius| with_radius(e.core, e.core_kind, radius, &Sighting { k: e.k, ..*sighting });
        let floor = at(e.core.radius);
        if !clear(&floor) {
            return floor;
        }
        // Bisection for the largest radius that clears a goal circle.
        let (mut lo, mut hi) = (e.core.radius, e.circle.radius);
        for _ in 0..GUARD_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if clear(&at(mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        at(lo)
    }

    /// The avoidance circle of `e` for a vehicle at `x`: inflated by the clearance, or
    /// less so that the vehicle is just outside; `None` if the vehicle is inside the
    /// estimate itself.
    fn avoidance(&self, e: &Estimate, x: DVec2) -> Option<Circle> {
        shrunk_avoidance(e.circle.center, e.circle.radius + self.config.clearance, e.circle.radius, x)
    }

    fn replan(&mut self, now: f64, pose: Pose, last_turn: Option<Turn>, why: Plan) -> Decision {
        let (e, track) = self.replan_estimate(now, pose, why);
        self.current = Some((e, track));
        let plan = self.plan_around(&e, now, pose, why);
        if why == Plan::New {
            if plan.is_none() {
                self.infeasible += 1;
            }
            let fitted = e.core_kind != CoreKind::Enclosing;
            // The moving estimate's predicted velocity (the first circle's, when the
            // planner predicts); the remembered ones are still.
            let mut velocities = self.predictive.planned_velocity.clone();
            if !velocities.is_empty() {
                velocities.resize(self.avoid.len(), DVec2::ZERO);
            }
            self.events.push(PlanEvent {
                time: now,
                pose,
                avoided: self.avoid.clone(),
                velocities,
                found: plan.is_some(),
                note: Some(EventNote { estimate: e.circle, track: Some(track), fitted }),
            });
        }
        match plan {
            Some(path) => {
                self.turning = None;
                Decision::Follow(path)
            }
            None => {
                // A new infeasible estimate picks its side; a retry keeps turning.
                let side = match self.turning {
                    Some(side) if why == Plan::Retry => side,
                    _ => turn_away(pose, e.circle.center, last_turn),
                };
                self.turning = Some(side);
                Decision::Turn(side)
            }
        }
    }

    /// The estimate a replan plans around, and its track. A retry re-makes the
    /// estimate of the same track and k for the new pose; if a new track has started
    /// but made no estimate yet, the estimate being turned away from stays as it is.
    fn replan_estimate(&mut self, now: f64, pose: Pose, why: Plan) -> (Estimate, u32) {
        let predicting = self.config.prediction == Prediction::ConstantVelocity;
        match self.current {
            Some(current) if why == Plan::Retry && self.track.estimates == 0 => {
                // The estimate being turned away from, moved to where it is now.
                let (mut e, t) = current;
                if predicting {
                    e.circle.center += self.predictive.velocity * (now - self.predictive.planned_at);
                }
                (e, t)
            }
            _ if predicting => {
                let (e, u) = self.predicted_estimate(now, pose);
                self.predictive.velocity = u;
                (e, self.track.id)
            }
            _ => (self.make_estimate(pose), self.track.id),
        }
    }

    /// The plan from `pose` around `e` (and, with `memory = "all"`, the remembered
    /// estimates), each as its avoidance circle; `None` if the vehicle is inside one
    /// or no path exists. Among predicted motion, the current estimate moves.
    fn plan_around(&mut self, e: &Estimate, now: f64, pose: Pose, why: Plan) -> Option<Path> {
        let predicting = self.config.prediction == Prediction::ConstantVelocity;
        self.avoid.clear();
        self.planned.clear();
        self.predictive.planned_velocity.clear();
        self.predictive.planned_at = now;
        let mut inside = false;
        let estimates = std::iter::once(e).chain(match self.config.memory {
            Memory::All => self.remembered.as_slice(),
            Memory::Current => &[],
        });
        for est in estimates {
            match self.avoidance(est, pose.position) {
                Some(c) => {
                    self.avoid.push(c);
                    self.planned.push(c);
                }
                None => {
                    inside = true;
                    self.planned.push(Circle::new(est.circle.center, est.circle.radius + self.config.clearance));
                }
            }
        }
        let moving = predicting && self.predictive.velocity != DVec2::ZERO;
        if inside {
            None
        } else if moving {
            self.plan_moving_estimate(e, pose, why)
        } else {
            self.graph.plan(pose, self.goal, self.turn_radius, &self.avoid).ok()
        }
    }
}

/// The side to turn away from an estimate centred at `center`: the side it is not
/// on, or against the last tick's turn when it lies on the heading line.
fn turn_away(pose: Pose, center: DVec2, last_turn: Option<Turn>) -> Turn {
    let h = pose.direction();
    let to = center - pose.position;
    let len = to.length();
    let sin = if len > 0.0 { h.perp_dot(to) / len } else { 0.0 };
    if sin.abs() >= ON_HEADING_SIN {
        if sin > 0.0 { Turn::Right } else { Turn::Left }
    } else {
        match last_turn {
            Some(t) => t.opposite(),
            None => Turn::Left,
        }
    }
}
