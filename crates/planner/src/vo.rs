//! A reactive velocity-obstacle baseline (Fiorini and Shiller, "Motion planning in
//! dynamic environments using velocity obstacles", IJRR 1998), adapted to a vehicle of
//! constant speed and bounded turn rate (design §9.7).
//!
//! Each tick the sensor's hits within the safe distance are grouped into obstacles
//! (neighbouring rays whose hit points lie within [`VoConfig::gap`] of each other), each
//! group becomes a circle (the smallest enclosing circle of its points, inflated by the
//! clearance) with a velocity (ridge least squares on the group's range rates, zero
//! without them), and the groups are remembered for [`VoConfig::remember`] seconds,
//! moved on at their velocities. The vehicle follows the Dubins path to the goal while
//! its next [`VoConfig::horizon`] seconds keep out of every remembered circle where that
//! circle will be; otherwise it steers for one tick at the curvature in `[-1/r, 1/r]`
//! (one of [`CANDIDATES`]) whose next heading is closest to the heading of the Dubins
//! path to the goal among those outside every obstacle's collision cone within the
//! horizon (the latest collision if none is), and returns to a fresh Dubins path as
//! soon as one is clear.

use geometry::{Circle, DVec2, DubinsPath, Path, Pose, direction, min_enclosing_circle, wrap_pi};

use crate::clear_run::curvature_grid;
use crate::describe::{self, Description, FIELD_OF_VIEW, Key, Needs, RAYS, SAFE_DISTANCE};
use crate::error::{ConfigError, ConfigField, check_non_negative, check_positive, check_safe_distance};
use crate::interface::{Begin, Counters, Decision, Observation, Planner};
use crate::velocity::{RateModel, RateSums};

/// Reactive velocity obstacles.
pub(crate) const DESCRIPTION: Description = Description {
    name: "vo",
    summary: "velocity obstacles: each tick, the curvature whose velocity leaves the collision cones",
    keys: &[
        SAFE_DISTANCE,
        RAYS,
        FIELD_OF_VIEW,
        describe::RANGE_RATE,
        describe::CLEARANCE,
        Key { name: "horizon", unit: "s", what: "the collision cones' time horizon" },
        Key { name: "remember", unit: "s", what: "how long an obstacle not seen again is remembered" },
        Key { name: "gap", unit: "m", what: "neighbouring rays' hits closer than this are one obstacle" },
    ],
    needs: Needs { senses: true, knows_map: false, range_rates: true, moving: true },
};

/// Curvatures tried each tick, evenly spaced over `[-1/r, 1/r]`.
pub const CANDIDATES: u32 = 21;

/// The velocity-obstacle baseline's parameters (the `vo` kind's keys; a key a file
/// leaves out takes [`VoConfig::default`]'s value).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct VoConfig {
    /// Hits this close are obstacles, metres.
    pub safe_distance: f64,
    /// Inflation of each obstacle circle, metres.
    pub clearance: f64,
    /// The collision cones' time horizon, seconds.
    pub horizon: f64,
    /// How long an obstacle group not seen again is remembered, seconds.
    pub remember: f64,
    /// Neighbouring rays' hits closer than this belong to one obstacle, metres.
    pub gap: f64,
}

impl Default for VoConfig {
    fn default() -> Self {
        VoConfig { safe_distance: 15.0, clearance: 2.0, horizon: 8.0, remember: 1.0, gap: 3.0 }
    }
}

impl VoConfig {
    /// Checks every field (`safe_distance <= sensor_range`).
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self, sensor_range: f64) -> Result<(), ConfigError> {
        check_positive(ConfigField::SafeDistance, self.safe_distance)?;
        check_non_negative(ConfigField::Clearance, self.clearance)?;
        check_positive(ConfigField::Horizon, self.horizon)?;
        check_non_negative(ConfigField::Remember, self.remember)?;
        check_positive(ConfigField::Gap, self.gap)?;
        check_safe_distance(self.safe_distance, sensor_range)
    }
}

/// One remembered obstacle: a circle where it was at `seen`, moving at `velocity`.
#[derive(Debug, Clone, Copy)]
struct Group {
    circle: Circle,
    velocity: DVec2,
    seen: f64,
}

/// The velocity-obstacle planner's state in one episode.
#[derive(Debug)]
pub struct VoPlanner {
    config: VoConfig,
    turn_radius: f64,
    speed: f64,
    /// The time between the last two ticks, seconds (the step a curvature is held).
    dt: f64,
    last_time: Option<f64>,
    goal: Pose,
    groups: Vec<Group>,
    points: Vec<DVec2>,
    rates: RateSums,
    rate_model: RateModel,
    /// The Dubins path being followed and when it started (`None`: steering).
    following: Option<(Path, f64)>,
    replans: u32,
    detections: u32,
}

impl VoPlanner {
    /// A planner for a vehicle of `speed` m/s and `turn_radius` metres. The config
    /// must have been validated.
    pub fn new(config: VoConfig, turn_radius: f64, speed: f64) -> VoPlanner {
        VoPlanner {
            config,
            turn_radius,
            speed,
            dt: 0.05,
            last_time: None,
            goal: Pose::new(0.0, 0.0, 0.0),
            groups: Vec::new(),
            points: Vec::new(),
            rates: RateSums::default(),
            rate_model: RateModel { noise: 0.0, prior_speed: speed },
            following: None,
            replans: 0,
            detections: 0,
        }
    }

    /// The standard deviation of the sensor's range-rate noise, m/s: the ridge of the
    /// range-rate least squares ([`RateModel`]; 0 until set).
    #[must_use]
    pub fn with_rate_noise(mut self, rate_noise: f64) -> VoPlanner {
        self.rate_model.noise = rate_noise;
        self
    }

    fn dubins(&self, pose: Pose) -> Option<Path> {
        DubinsPath::shortest(pose, self.goal, self.turn_radius).ok().map(|d| d.to_path())
    }

    /// Closes the group being gathered.
    fn close_group(&mut self, now: f64) {
        if self.points.is_empty() {
            return;
        }
        if let Some(c) = min_enclosing_circle(&self.points) {
            let velocity = self.rates.velocity(&self.rate_model);
            let circle = Circle::new(c.center, c.radius + self.config.clearance);
            self.groups.push(Group { circle, velocity, seen: now });
        }
        self.points.clear();
        self.rates = RateSums::default();
    }

    /// The remembered groups at `now`: where each is then.
    fn obstacles(&self, now: f64) -> impl Iterator<Item = (Circle, DVec2)> + '_ {
        self.groups
            .iter()
            .map(move |g| (Circle::new(g.circle.center + g.velocity * (now - g.seen), g.circle.radius), g.velocity))
    }

    /// Whether flying `path` from `from` metres along it, starting `now`, keeps out of
    /// every obstacle for the horizon (sampled every half metre).
    fn path_clear(&self, path: &Path, from: f64, now: f64) -> bool {
        let end = (from + self.speed * self.config.horizon).min(path.length());
        let mut s = from;
        while s <= end {
            let Some(p) = path.pose_at(s) else { break };
            let t = (s - from) / self.speed;
            if self.obstacles(now).any(|(c, u)| (c.center + u * t).distance(p.position) < c.radius) {
                return false;
            }
            s += 0.5;
        }
        true
    }

    /// The first time within the horizon at which moving at `velocity` from `x` meets
    /// an obstacle (infinite if none does).
    fn collision_time(&self, x: DVec2, velocity: DVec2, now: f64) -> f64 {
        let mut first = f64::INFINITY;
        for (c, u) in self.obstacles(now) {
            // |p - w t| = R with p the relative position, w the relative velocity.
            let (p, w) = (c.center - x, velocity - u);
            let (a, b, q) = (w.length_squared(), p.dot(w), p.length_squared() - c.radius * c.radius);
            if q <= 0.0 {
                return 0.0;
            }
            let disc = b * b - a * q;
            if a > 0.0 && b > 0.0 && disc >= 0.0 {
                let t = (b - disc.sqrt()) / a;
                if t <= self.config.horizon {
                    first = first.min(t);
                }
            }
        }
        first
    }
}

impl Planner for VoPlanner {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        self.goal = goal;
        let begin = Begin::dubins(start, goal, self.turn_radius);
        if let Begin::Follow(path) = &begin {
            self.following = Some((path.clone(), 0.0));
        }
        begin
    }

    fn tick(&mut self, o: &Observation<'_>) -> Decision {
        let now = o.time;
        if let Some(last) = self.last_time {
            self.dt = now - last;
        }
        self.last_time = Some(now);
        self.groups.retain(|g| now - g.seen <= self.config.remember);
        let mut last: Option<DVec2> = None;
        for r in o.hits {
            if r.hit.distance > self.config.safe_distance {
                self.close_group(now);
                last = None;
                continue;
            }
            self.detections += 1;
            if last.is_some_and(|q| q.distance(r.hit.point) > self.config.gap) {
                self.close_group(now);
            }
            self.points.push(r.hit.point);
            if let Some(rr) = r.range_rate {
                self.rates.add(direction(o.pose.heading + r.bearing), rr);
            }
            last = Some(r.hit.point);
        }
        self.close_group(now);
        let (x, h) = (o.pose.position, o.pose.heading);
        // Following a Dubins path: keep it while it is clear.
        if let Some((path, start)) = &self.following {
            if self.groups.is_empty() || self.path_clear(path, self.speed * (now - start), now) {
                return Decision::Keep;
            }
            self.following = None;
            self.replans += 1;
        }
        // Steering: back to a Dubins path as soon as one is clear.
        let dubins = self.dubins(o.pose);
        if let Some(path) = &dubins
            && self.path_clear(path, 0.0, now)
        {
            self.following = Some((path.clone(), now));
            return Decision::Follow(path.clone());
        }
        let desired = dubins.and_then(|p| p.pose_at(self.speed * self.dt)).map_or(h, |p| p.heading);
        let k_max = 1.0 / self.turn_radius;
        let mut best: Option<(bool, f64, f64, f64)> = None; // (in a cone, -collision time, deviation, k)
        for k in curvature_grid(k_max, CANDIDATES) {
            let heading = h + k * self.speed * self.dt;
            let velocity = direction(heading) * self.speed;
            let t = self.collision_time(x, velocity, now);
            let deviation = wrap_pi(heading - desired).abs();
            let key = (t.is_finite(), if t.is_finite() { -t } else { 0.0 }, deviation, k);
            if best.is_none_or(|b| (key.0, key.1, key.2) < (b.0, b.1, b.2)) {
                best = Some(key);
            }
        }
        Decision::Steer(best.map_or(0.0, |b| b.3))
    }

    fn counters(&self) -> Counters {
        Counters { replans: self.replans, infeasible_replans: 0, detections: self.detections }
    }
}
