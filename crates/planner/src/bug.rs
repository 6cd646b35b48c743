//! The literature's baseline (design §9.6): boundary following for a constant-speed
//! vehicle with bounded turn rate, the Bug/TangentBug family adapted to Dubins
//! kinematics after Matveev, Hoy and Savkin's sliding-mode boundary-following law.
//!
//! Rules, in the design's terms (needs a fan sensor):
//! 1. *To goal:* fly the obstacle-free Dubins path to the goal. A hit within
//!    `safe_distance` that lies within `standoff` of that path starts boundary
//!    following, remembering the distance to the goal there. The vehicle turns towards
//!    the side of the fan that sees more free range (a ray that hits nothing counts its
//!    full range; a tie goes towards the goal's side, then left) and keeps the obstacle
//!    on the other side.
//! 2. *Follow:* `d` is the nearest hit of the rays on the obstacle's side (and within
//!    `fov/8` of the heading). The curvature is
//!    `k = s · k_max · sat((ḋ + sat_{v/2}(χ (d - standoff))) / v)` (`s = +1` with the
//!    obstacle on the left, `k_max = 1/r`, `χ = 0.5 /s`, the distance term saturated
//!    at half the speed so that far from the boundary it closes in at 30 degrees rather
//!    than turning at the full rate; `ḋ` from consecutive ticks): it turns
//!    towards the boundary when moving away from it or too far, away when closing in
//!    or too near. A hit straight ahead nearer than `standoff + 2r` turns away at the
//!    full rate; no hit on that side turns towards it at the full rate (round a corner).
//! 3. *Leave:* when closer to the goal than where following began and the Dubins path
//!    from the current pose to the goal keeps `standoff` from every remembered hit
//!    within `sensor_range`, fly that path (rule 1).
//!
//! 4. *Safety filter:* a curvature from rule 2 whose arc over the next `r + standoff`
//!    metres passes within `standoff / 2` of a remembered hit is replaced by the one of
//!    21 curvatures in `[-1/r, 1/r]` whose arc runs clear furthest, if one runs further
//!    (on a tie the nearest to the law's, then the one turning away from the boundary:
//!    `beats`). The hits are bucketed in cells of `standoff / 2` so that an arc
//!    sample looks at nine cells, and the curvatures are flown outwards from the law's,
//!    stopping once no further one can win.
//!
//! Each start of following and each leave counts as a replan; hits within
//! `safe_distance` are its detections.

use geometry::{DVec2, DubinsPath, Path, Pose, Segment};

use crate::clear_run::{NearPoints, clear_run, curvature_grid};
use crate::describe::{Description, FIELD_OF_VIEW, Key, Needs, RAYS, SAFE_DISTANCE};
use crate::error::{ConfigError, ConfigField, check_positive, check_safe_distance};
use crate::interface::{Begin, Counters, Decision, Observation, Planner};

/// Sliding-surface gain `χ`, 1/s: how fast the distance error is driven to zero.
const CHI: f64 = 0.5;
/// Hits remembered for the leave test (a ring buffer).
const MEMORY: usize = 2048;
/// The leave test runs every this many ticks.
const LEAVE_EVERY: u32 = 4;
/// Progress required to leave, metres closer to the goal than where following began.
const PROGRESS: f64 = 0.5;
/// Curvatures the safety filter tries, evenly over `[-1/r, 1/r]`.
const CANDIDATES: u32 = 21;

/// Boundary following.
pub(crate) const DESCRIPTION: Description = Description {
    name: "bug",
    summary: "boundary following at a bounded turn rate, with a safety filter (needs a fan)",
    keys: &[
        SAFE_DISTANCE,
        RAYS,
        FIELD_OF_VIEW,
        Key { name: "standoff", unit: "m", what: "the distance held to the boundary" },
    ],
    needs: Needs { senses: true, knows_map: false, range_rates: false, moving: true },
};

/// The boundary follower's parameters (the `bug` kind's keys; a key a file leaves out
/// takes [`BugConfig::default`]'s value).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(default, deny_unknown_fields))]
pub struct BugConfig {
    /// Hits this close are detections and can start following, metres.
    pub safe_distance: f64,
    /// Distance held to the boundary, metres.
    pub standoff: f64,
}

impl Default for BugConfig {
    fn default() -> Self {
        BugConfig { safe_distance: 15.0, standoff: 4.0 }
    }
}

impl BugConfig {
    /// Checks the ranges, the fan (`rays > 1`) and `safe_distance <= sensor_range`.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field.
    pub fn validate(&self, rays: u32, sensor_range: f64) -> Result<(), ConfigError> {
        check_positive(ConfigField::SafeDistance, self.safe_distance)?;
        check_positive(ConfigField::Standoff, self.standoff)?;
        if rays < 2 {
            return Err(ConfigError::OutOfRange {
                field: ConfigField::Rays,
                expected: "at least 2 for bug (it follows a boundary with a fan)",
                value: f64::from(rays),
            });
        }
        check_safe_distance(self.safe_distance, sensor_range)
    }
}

#[derive(Debug, Clone, Copy)]
enum Mode {
    ToGoal,
    Follow { side: f64, goal_distance: f64 },
}

/// The boundary follower for one episode.
#[derive(Debug)]
pub struct BugPlanner {
    config: BugConfig,
    turn_radius: f64,
    sensor_range: f64,
    field_of_view: f64,
    rays: u32,
    goal: Pose,
    path: Path,
    mode: Mode,
    memory: Vec<DVec2>,
    next: usize,
    /// The remembered hits near the vehicle, bucketed (buffers reused every tick).
    near: NearPoints,
    last: Option<(f64, DVec2, f64)>,
    ticks: u32,
    counters: Counters,
}

impl BugPlanner {
    /// A follower for a vehicle of `turn_radius` metres with a fan of `rays` rays over
    /// `field_of_view` radians and `sensor_range` metres. The config must have been
    /// validated.
    pub fn new(config: BugConfig, turn_radius: f64, sensor: &sensor::SensorConfig) -> BugPlanner {
        BugPlanner {
            config,
            turn_radius,
            sensor_range: sensor.range,
            field_of_view: sensor.field_of_view,
            rays: sensor.rays,
            goal: Pose::new(0.0, 0.0, 0.0),
            path: Path::default(),
            mode: Mode::ToGoal,
            memory: Vec::with_capacity(MEMORY),
            next: 0,
            near: NearPoints::default(),
            last: None,
            ticks: 0,
            counters: Counters::default(),
        }
    }

    fn remember(&mut self, p: DVec2) {
        if self.memory.len() < MEMORY {
            self.memory.push(p);
        } else {
            self.memory[self.next] = p;
            self.next = (self.next + 1) % MEMORY;
        }
    }

    /// The obstacle's side (`+1`: keep it on the left) when following starts: opposite
    /// the side of the fan with more free range.
    fn obstacle_side(&self, o: &Observation<'_>) -> f64 {
        let half = f64::from(self.rays / 2);
        let free = |sign: f64| {
            let (count, sum) = o
                .hits
                .iter()
                .filter(|r| r.bearing * sign > 0.0)
                .fold((0.0, 0.0), |(n, total), r| (n + 1.0, total + r.hit.distance));
            sum + (half - count).max(0.0) * self.sensor_range
        };
        let (left, right) = (free(1.0), free(-1.0));
        let turn_left = if (left - right).abs() > 1e-9 * (left + right) {
            left > right
        } else {
            o.pose.direction().perp_dot(self.goal.position - o.pose.position) >= 0.0
        };
        if turn_left { -1.0 } else { 1.0 }
    }

    fn distance_to_path(segments: &[Segment], p: DVec2) -> f64 {
        segments.iter().map(|s| s.distance_to_point(p)).fold(f64::INFINITY, f64::min)
    }

    /// The Dubins path to the goal, if it keeps the standoff from every remembered hit
    /// within sensor range (checked on its three segments; a `Path` is made only for a
    /// path that is flown).
    fn clear_path(&self, pose: Pose) -> Option<DubinsPath> {
        let dubins = DubinsPath::shortest(pose, self.goal, self.turn_radius).ok()?;
        let standoff = self.config.standoff;
        // A hit outside every piece's box grown by the standoff (and a micrometre,
        // so that round-off in the box or the distance cannot matter) is further than
        // the standoff from the path: the exact distance is asked only inside.
        let grow = DVec2::splat(standoff + 1e-6);
        let boxes = dubins.segments().map(|s| {
            let (lo, hi) = s.aabb();
            (lo - grow, hi + grow)
        });
        let inside = |p: &DVec2| boxes.iter().any(|(lo, hi)| p.cmpge(*lo).all() && p.cmple(*hi).all());
        let mut near = self.memory.iter().filter(|p| p.distance(pose.position) <= self.sensor_range && inside(p));
        near.all(|p| Self::distance_to_path(dubins.segments(), *p) >= standoff).then_some(dubins)
    }

    /// `k`, or if its arc runs within `standoff / 2` of a remembered hit in the next
    /// `r + standoff` metres, the candidate curvature whose arc runs clear furthest
    /// (rule 4; `side` as in [`Mode::Follow`]: ties turn away from the boundary).
    fn safe_curvature(&mut self, pose: Pose, k: f64, side: f64) -> f64 {
        let margin = 0.5 * self.config.standoff;
        let horizon = self.turn_radius + self.config.standoff;
        let reach = horizon + margin;
        // Cells as wide as the margin: an arc sample looks at the 3 x 3 cells round it.
        self.near.rebuild(pose.position, reach, margin, &self.memory);
        if self.near.is_empty() {
            return k;
        }
        let run = |k: f64| clear_arc(pose, k, &self.near, margin, horizon);
        let nominal = run(k);
        if nominal >= horizon {
            return k;
        }
        let k_max = 1.0 / self.turn_radius;
        let mut grid = [0.0; CANDIDATES as usize];
        for (slot, c) in grid.iter_mut().zip(curvature_grid(k_max, CANDIDATES)) {
            *slot = c;
        }
        // Flown outwards from `k`, nearest first: once some arc runs the whole
        // horizon (no arc runs further), every arc further from `k` than the best is
        // left unflown, as it cannot win.
        let near_k = |c: f64| (c - k).abs();
        let split = grid.partition_point(|&c| c < k);
        let (mut left, mut right) = (split, split);
        let mut best = (k, nominal);
        loop {
            let next_left = left.checked_sub(1).map(|i| (i, near_k(grid[i])));
            let next_right = (right < grid.len()).then(|| (right, near_k(grid[right])));
            let (i, nearness) = match (next_left, next_right) {
                (Some(l), Some(r)) => {
                    if l.1 <= r.1 {
                        l
                    } else {
                        r
                    }
                }
                (Some(l), None) => l,
                (None, Some(r)) => r,
                (None, None) => break,
            };
            if best.1 >= horizon && nearness > near_k(best.0) {
                break;
            }
            if i < left {
                left = i;
            } else {
                right = i + 1;
            }
            let c = grid[i];
            let r = run(c);
            if beats((c, r), best, k, side) {
                best = (c, r);
            }
        }
        best.0
    }

    fn follow(&mut self, o: &Observation<'_>, side: f64) -> f64 {
        let k_max = 1.0 / self.turn_radius;
        let ahead = self.field_of_view / 8.0;
        let front =
            o.hits.iter().filter(|r| r.bearing.abs() <= ahead).map(|r| r.hit.distance).fold(f64::INFINITY, f64::min);
        if front < self.config.standoff + 2.0 * self.turn_radius {
            return -side * k_max;
        }
        let d =
            o.hits.iter().filter(|r| r.bearing * side >= -ahead).map(|r| r.hit.distance).fold(f64::INFINITY, f64::min);
        let previous = self.last.replace((o.time, o.pose.position, d));
        if !d.is_finite() {
            return side * k_max;
        }
        let Some((t0, p0, d0)) = previous.filter(|(t, _, d)| o.time > *t && d.is_finite()) else { return 0.0 };
        let dt = o.time - t0;
        let speed = (o.pose.position.distance(p0) / dt).max(1e-9);
        // The distance term saturated at half the speed, so that far from the boundary
        // the vehicle closes in at 30 degrees rather than turning at the full rate.
        let pull = (CHI * (d - self.config.standoff)).clamp(-0.5 * speed, 0.5 * speed);
        let e = (d - d0) / dt + pull;
        side * k_max * (e / speed).clamp(-1.0, 1.0)
    }
}

/// Whether the candidate `(c, run)` beats `best` for the safety filter: the longer
/// clear run, then the curvature nearer the law's `k`, then between the two equally
/// near (`k - d` and `k + d`) the one turning away from the boundary (`side` as in
/// [`Mode::Follow`]), and if both or neither do, the larger or the smaller
/// curvature. A strict order, so the winner does not depend on the order candidates
/// are flown in; it is the winner of the filter's first form, which took them from
/// `-1/r` up and kept a later one only when longer, nearer, or equally near and
/// turning away.
fn beats((c, run): (f64, f64), (b, best_run): (f64, f64), k: f64, side: f64) -> bool {
    use std::cmp::Ordering::{Equal, Greater, Less};
    match run.total_cmp(&best_run) {
        Greater => true,
        Less => false,
        Equal => match (c - k).abs().total_cmp(&(b - k).abs()) {
            Less => true,
            Greater => false,
            Equal => match (c * side < 0.0, b * side < 0.0) {
                (true, false) => true,
                (false, true) => false,
                (true, true) => c > b,
                (false, false) => c < b,
            },
        },
    }
}

/// How far, metres (at most `horizon`), the arc of curvature `k` from `pose` runs
/// before it comes within `margin` of one of `points` (sampled every `margin / 2`, at
/// most 0.5 m, the last sample at the horizon). `points` must have been built with
/// cells of at least `margin`.
fn clear_arc(pose: Pose, k: f64, points: &NearPoints, margin: f64, horizon: f64) -> f64 {
    let near = |p: DVec2| points.any_within(p, margin);
    clear_run(&Segment::constant_curvature(pose, k, horizon), horizon, (0.5 * margin).min(0.5), near)
}

impl Planner for BugPlanner {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        self.goal = goal;
        let begin = Begin::dubins(start, goal, self.turn_radius);
        if let Begin::Follow(path) = &begin {
            self.path = path.clone();
        }
        begin
    }

    fn tick(&mut self, o: &Observation<'_>) -> Decision {
        self.ticks += 1;
        let safe = self.config.safe_distance;
        for r in o.hits {
            self.remember(r.hit.point);
            if r.hit.distance <= safe {
                self.counters.detections += 1;
            }
        }
        let (goal_distance, side) = match self.mode {
            Mode::ToGoal => {
                let on_path = o.hits.iter().find(|r| {
                    r.hit.distance <= safe
                        && Self::distance_to_path(self.path.segments(), r.hit.point) < self.config.standoff
                });
                if on_path.is_none() {
                    return Decision::Keep;
                }
                let side = self.obstacle_side(o);
                let goal_distance = o.pose.position.distance(self.goal.position);
                self.mode = Mode::Follow { side, goal_distance };
                self.last = None;
                self.counters.replans += 1;
                (goal_distance, side)
            }
            Mode::Follow { side, goal_distance } => (goal_distance, side),
        };
        let closer = o.pose.position.distance(self.goal.position) < goal_distance - PROGRESS;
        if closer
            && self.ticks.is_multiple_of(LEAVE_EVERY)
            && let Some(dubins) = self.clear_path(o.pose)
        {
            self.mode = Mode::ToGoal;
            self.counters.replans += 1;
            self.path = dubins.to_path();
            return Decision::Follow(self.path.clone());
        }
        let k = self.follow(o, side);
        Decision::Steer(self.safe_curvature(o.pose, k, side))
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // the horizon is returned as given
mod tests {
    use super::*;

    #[test]
    fn clear_arc_stops_short_of_a_point_and_the_filter_turns_clear_of_it() {
        let pose = Pose::new(0.0, 0.0, 0.0);
        let clear_arc = |pose: Pose, k: f64, points: &[DVec2], margin: f64, horizon: f64| {
            let mut near = NearPoints::default();
            near.rebuild(pose.position, horizon + margin, margin, points);
            clear_arc(pose, k, &near, margin, horizon)
        };
        let point = [DVec2::new(5.0, 0.0)];
        // Straight on: within 1 m of the point from x = 4 on (sampled every 0.5 m).
        let straight = clear_arc(pose, 0.0, &point, 1.0, 10.0);
        assert!((3.5..=4.0).contains(&straight), "{straight}");
        // A full-rate left turn at r = 3 (centre (0, 3)) passes 1.24 m from it.
        assert_eq!(clear_arc(pose, 1.0 / 3.0, &point, 1.0, 10.0), 10.0);
        // Off the axis, the sides differ: (3, 3) lies on the left turn's circle (a
        // quarter turn, 4.7 m along) and 3.7 m off the right one's.
        let left_point = [DVec2::new(3.0, 3.0)];
        let left = clear_arc(pose, 1.0 / 3.0, &left_point, 1.0, 10.0);
        assert!((3.5..4.7).contains(&left), "{left}");
        assert_eq!(clear_arc(pose, -1.0 / 3.0, &left_point, 1.0, 10.0), 10.0);
        assert_eq!(clear_arc(pose, 0.0, &[], 1.0, 10.0), 10.0);

        let sensor = sensor::SensorConfig { rays: 31, ..sensor::SensorConfig::forward(30.0) };
        let mut bug = BugPlanner::new(BugConfig { safe_distance: 15.0, standoff: 2.0 }, 3.0, &sensor);
        // Nothing remembered: the law's curvature stands.
        assert_eq!(bug.safe_curvature(pose, 0.0, 1.0), 0.0);
        // A remembered hit 3 m ahead: straight on is replaced by a curvature that runs
        // clear of it for the next r + standoff = 5 m; the two equally near ones tie,
        // and the one turning away from the boundary (on the left: turn right) wins.
        bug.remember(DVec2::new(3.0, 0.0));
        let k = bug.safe_curvature(pose, 0.0, 1.0);
        assert!((-1.0 / 3.0 - 1e-12..0.0).contains(&k), "{k}");
        assert_eq!(clear_arc(pose, k, &[DVec2::new(3.0, 0.0)], 1.0, 5.0), 5.0, "{k}");
        assert_eq!(bug.safe_curvature(pose, 0.0, -1.0), -k);
        // A hit ahead and to the left: the filter turns right whatever the boundary.
        bug.remember(DVec2::new(3.0, 2.0));
        assert!(bug.safe_curvature(pose, 0.0, -1.0) < 0.0);
    }

    /// The safety filter as first written: every remembered hit within reach scanned
    /// at every arc sample, the curvatures flown from `-1/r` up, a later one kept
    /// when it runs further, or as far and nearer the law's, or equally near and
    /// turning away from the boundary.
    fn first_form(bug: &BugPlanner, pose: Pose, k: f64, side: f64) -> f64 {
        let margin = 0.5 * bug.config.standoff;
        let horizon = bug.turn_radius + bug.config.standoff;
        let reach = horizon + margin;
        let near: Vec<DVec2> =
            bug.memory.iter().copied().filter(|p| p.distance_squared(pose.position) <= reach * reach).collect();
        if near.is_empty() {
            return k;
        }
        let run = |c: f64| {
            let blocked = |p: DVec2| near.iter().any(|q| q.distance_squared(p) < margin * margin);
            clear_run(&Segment::constant_curvature(pose, c, horizon), horizon, (0.5 * margin).min(0.5), blocked)
        };
        let nominal = run(k);
        if nominal >= horizon {
            return k;
        }
        let mut best = (k, nominal);
        for c in curvature_grid(1.0 / bug.turn_radius, CANDIDATES) {
            let r = run(c);
            let better = match r.total_cmp(&best.1) {
                std::cmp::Ordering::Greater => true,
                std::cmp::Ordering::Equal => match (c - k).abs().total_cmp(&(best.0 - k).abs()) {
                    std::cmp::Ordering::Less => true,
                    std::cmp::Ordering::Equal => c * side < 0.0,
                    std::cmp::Ordering::Greater => false,
                },
                std::cmp::Ordering::Less => false,
            };
            if better {
                best = (c, r);
            }
        }
        best.0
    }

    // The bucketed, outward filter chooses what its first form chose, bit for bit:
    // random hits round random poses, laws' curvatures on and off the grid (ties
    // between equally near candidates included), both sides.
    #[test]
    fn the_filter_chooses_as_its_first_form_did() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(26);
        let sensor = sensor::SensorConfig { rays: 31, ..sensor::SensorConfig::forward(30.0) };
        let mut replaced = 0;
        for round in 0..400 {
            let r = [3.0, 8.0, rng.random_range(1.0..10.0)][round % 3];
            let standoff = rng.random_range(1.0..5.0);
            let mut bug = BugPlanner::new(BugConfig { safe_distance: 15.0, standoff }, r, &sensor);
            let pose =
                Pose::new(rng.random_range(-100.0..100.0), rng.random_range(-100.0..100.0), rng.random_range(0.0..6.3));
            // A few clusters of hits (obstacle boundaries) and some loose ones.
            for _ in 0..rng.random_range(1..6) {
                let centre = pose.position + DVec2::new(rng.random_range(-15.0..15.0), rng.random_range(-15.0..15.0));
                let size = rng.random_range(0.5..4.0);
                for _ in 0..rng.random_range(1..80) {
                    let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                    bug.remember(centre + DVec2::from_angle(a) * size);
                }
            }
            for _ in 0..20 {
                let k_max = 1.0 / r;
                let k = match rng.random_range(0..3) {
                    0 => 0.0,
                    1 => curvature_grid(k_max, CANDIDATES).nth(rng.random_range(0..CANDIDATES as usize)).unwrap(),
                    // Halfway between two grid curvatures: two candidates equally near.
                    _ => k_max * (2.0 * (f64::from(rng.random_range(0..20u32)) + 0.5) / 20.0 - 1.0),
                };
                for side in [1.0, -1.0] {
                    let expected = first_form(&bug, pose, k, side);
                    let got = bug.safe_curvature(pose, k, side);
                    assert_eq!(got.to_bits(), expected.to_bits(), "round {round}: k {k}, side {side}");
                    replaced += usize::from(got != k);
                }
            }
        }
        // The filter replaced the law's curvature often enough for the test to mean something.
        assert!(replaced > 1_000, "{replaced}");
    }
}
