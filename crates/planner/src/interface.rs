//! The one interface the flight loop drives every planner through (design §8).
//!
//! At the start the loop asks the planner for its first path ([`Planner::begin`]); then,
//! at each sensor tick, it gives it an [`Observation`] (time, pose, the sensor's hits and
//! the turn flown during the last tick) and flies what the planner answers for one tick
//! ([`Decision`]): keep doing what it does, follow a new path, turn at the full rate,
//! steer at a curvature `k` with `|k| <= 1/r`, or stop the flight because it cannot go
//! on ([`Decision::Fail`], [`Begin::Fail`]), which then ends in
//! [`crate::ConfigError::PlannerFailed`] rather than an outcome. The planner reports its counters, the
//! plans it made on the way ([`PlanEvent`]) and, for traces, a note on what it did. The
//! loop knows no planner by name, and this module imports none.

use geometry::{Circle, DVec2, DubinsPath, Path, Pose, Turn};
use sensor::{Reading, VisibleRegion};

/// What the planner sees at one tick.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Seconds since the start (from the tick count, so it does not drift).
    pub time: f64,
    /// The vehicle's pose.
    pub pose: Pose,
    /// The sensor's hits this tick, in ray order (at most one for the paper's ray).
    pub hits: &'a [Reading],
    /// How the vehicle turned during the last tick: the last arc it flew within that
    /// tick, even if a straight piece followed it (`None`: straight only).
    pub turn_flown: Option<Turn>,
    /// The region the sensor sees free this tick, for a planner that asks for it
    /// ([`Planner::visible_wedges`]); `None` otherwise.
    pub visible: Option<&'a VisibleRegion>,
}

/// What the vehicle does next.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// Keep doing what it does: the current path, turn or steering.
    Keep,
    /// Fly this new path from the current pose (its curvature must not exceed 1/r).
    Follow(Path),
    /// Turn at the full rate (curvature 1/r) this way.
    Turn(Turn),
    /// Steer at `curvature` (1/m, positive to the left) for the next tick, and on
    /// while the planner answers [`Decision::Keep`]; the flight loop
    /// clamps it to `[-1/r, 1/r]`.
    Steer(f64),
    /// The planner cannot go on (a planner bridged from another language whose code
    /// raised, say; [`Planner::failure`] says why): the flight ends at this tick,
    /// before flying it ([`crate::Flight::step`] returns at once,
    /// [`crate::Flight::failure`] holds the reason), and [`crate::fly_planner`] returns
    /// [`crate::ConfigError::PlannerFailed`] instead of a log. (A unit variant, so
    /// that a decision stays as cheap to move as before.)
    Fail,
}

/// How an episode begins.
#[derive(Debug, Clone, PartialEq)]
pub enum Begin {
    /// Fly this path from the start pose.
    Follow(Path),
    /// There is no path at all: the episode ends at once (as a timeout).
    NoPath,
    /// The planner cannot begin ([`Decision::Fail`]; [`Planner::failure`] says why).
    Fail,
}

impl Begin {
    /// The obstacle-free Dubins path from `start` to `goal` at turning radius `r`, or
    /// no path (poses the solver refuses): how most sensing planners begin.
    pub fn dubins(start: Pose, goal: Pose, r: f64) -> Begin {
        DubinsPath::shortest(start, goal, r).map_or(Begin::NoPath, |p| Begin::Follow(p.to_path()))
    }
}

/// A planner's counters, for `episodes.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Plans made because of something sensed (feasible or not).
    pub replans: u32,
    /// Those that found no path.
    pub infeasible_replans: u32,
    /// Hits the planner acted on (for the online planner, within the safe distance).
    pub detections: u32,
}

/// What a planner did at the last tick, for traces (all optional).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TickNote {
    /// The obstacle track it is following, if it has tracks.
    pub track: Option<u32>,
    /// The estimate it planned around this tick.
    pub estimate: Option<Circle>,
    /// That estimate's avoidance radius, as used, metres.
    pub avoidance_radius: Option<f64>,
}

/// A plan a planner made during the flight (a replan), for the flight log, plots,
/// traces and replays: what every planner can say of one.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEvent {
    /// When, seconds.
    pub time: f64,
    /// Where the vehicle was.
    pub pose: Pose,
    /// Every circle the plan keeps out of, as used, where it is at the event's time
    /// (empty if it plans otherwise).
    pub avoided: Vec<Circle>,
    /// Per circle of `avoided`, the velocity the plan predicts it moves at, m/s
    /// (zero for one it takes as still; empty if it predicts no motion): at time
    /// `t` the plan expects circle `i` at `avoided[i].center + velocities[i] * (t -
    /// time)`.
    pub velocities: Vec<DVec2>,
    /// Whether a path was found.
    pub found: bool,
    /// What made it replan, if the planner says.
    pub note: Option<EventNote>,
}

/// What made a planner replan: the obstacle estimate it planned around.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventNote {
    /// The estimated obstacle.
    pub estimate: Circle,
    /// The track of sensor hits the estimate came from, if the planner keeps tracks.
    pub track: Option<u32>,
    /// Whether the estimate is a circle fitted to the hits (a circumcircle or a least
    /// squares fit) rather than the smallest circle enclosing them.
    pub fitted: bool,
}

/// An avoidance planner the flight loop can fly.
///
/// A planner is made for one episode (it may keep any state) and must allocate nothing
/// on ticks where it only keeps flying.
///
/// A planner that flies the obstacle-free Dubins path and never replans, flown by
/// [`crate::Flight::with_planner`]:
///
/// ```
/// use geometry::{DubinsPath, Pose};
/// use planner::{Begin, Counters, Decision, Flight, FlightSetup, Observation, Outcome, Planner, Vehicle};
/// use sensor::{SensorConfig, World};
///
/// struct Straight { turn_radius: f64 }
///
/// impl Planner for Straight {
///     fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
///         match DubinsPath::shortest(start, goal, self.turn_radius) {
///             Ok(path) => Begin::Follow(path.to_path()),
///             Err(_) => Begin::NoPath,
///         }
///     }
///     fn tick(&mut self, _: &Observation<'_>) -> Decision {
///         Decision::Keep
///     }
///     fn counters(&self) -> Counters {
///         Counters::default()
///     }
/// }
///
/// let world = World::new(Vec::new());
/// let setup = FlightSetup {
///     vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
///     sensor: SensorConfig::forward(30.0),
///     sensor_rate: 20.0,
///     max_time: None,
///     stepping: Default::default(),
/// };
/// let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(40.0, 20.0, 1.0));
/// let flight = Flight::with_planner(&world, start, goal, setup, Straight { turn_radius: 5.0 })?;
/// let mut rng = rand::rngs::mock::StepRng::new(0, 1);
/// let (log, _) = planner::fly_planner(flight, &mut rng, |_| {})?;
/// assert_eq!(log.outcome, Outcome::Success);
/// let shortest = DubinsPath::shortest(start, goal, 5.0)?.length();
/// assert!((log.metrics.flown_length - shortest).abs() < 0.2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Planner {
    /// The first path, from `start` to `goal`.
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin;

    /// Whether the flight loop should read the sensor for it (a planner that knows the
    /// map does not need to).
    fn senses(&self) -> bool {
        true
    }

    /// Whether it reads the sensor's visible region (design §3.4), and in how many
    /// wedges its field of view is cut: the flight loop, which asks once when the
    /// flight starts, then computes the region every tick ([`Observation::visible`]).
    /// `None` (the default): rays only.
    fn visible_wedges(&self) -> Option<usize> {
        None
    }

    /// One tick: what to fly next.
    fn tick(&mut self, observation: &Observation<'_>) -> Decision;

    /// Its counters so far.
    fn counters(&self) -> Counters;

    /// Why it answered [`Decision::Fail`] or [`Begin::Fail`] (`None`: it never does).
    fn failure(&self) -> Option<String> {
        None
    }

    /// The plans it made so far after the first, in order (for logs and plots; empty
    /// if it reports none).
    fn events(&self) -> &[PlanEvent] {
        &[]
    }

    /// What it did at the last tick (for traces).
    fn note(&self) -> TickNote {
        TickNote::default()
    }
}
