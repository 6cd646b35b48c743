//! Planning around circles that move at constant velocities (design §10.5): the replan
//! of the predictive online planner and the clairvoyant `known` reference of moving
//! scenes.
//!
//! The rule, in the design's terms: each moving estimate (a circle of radius `R` centred at
//! `c` now, moving at `u`) is avoided where the path will pass it. Start by guessing
//! that the path passes obstacle `i` when the plan that ignores the moving estimates
//! comes nearest to it (`τ_i`, seconds from now); plan with
//! the known-map planner around the static avoidance circles and, for each moving
//! estimate, the circle of radius `R + clearance` (at least `r`) centred at
//! `c + u τ_i`; then read off the plan the time at which it comes closest to the
//! estimate moving at `u` (sampled every [`SAMPLE_SPACING`] metres) and move the circle
//! there; repeat up to [`ITERATIONS`] times or until no `τ_i` moves by more than
//! [`SETTLED`] seconds. Then verify the whole plan against the predicted motion with
//! the exact moving check (the sensor crate's `swept_distance`: never above the true
//! distance): every moving estimate must stay at least half its clearance away. If
//! one does not, its inflation is doubled and the search runs again, up to
//! [`WIDENINGS`] times; then there is no plan.
//!
//! Circles that would hold the vehicle where it is now are shrunk to leave it just
//! outside (as the online planner's avoidance rule does), and left out when the
//! vehicle is inside the estimate itself: the verification still sees them. A retry
//! while turning with no plan (every tick) spends less ([`Effort::RETRY`]).

use geometry::{Circle, DVec2, Path, Pose};
use sensor::{Motion, Obstacle, swept_distance};

use crate::flight::Vehicle;
use crate::tangent_graph::{GUARD_MARGIN, TangentGraph, shrunk_avoidance};

/// Passing-time iterations per search.
pub const ITERATIONS: usize = 6;
/// Passing times that move less than this settle the search, seconds.
pub const SETTLED: f64 = 0.05;
/// Times the inflation of a failing estimate is doubled before giving up.
pub const WIDENINGS: usize = 3;
/// Spacing of the samples that find when a plan passes an estimate, metres.
pub const SAMPLE_SPACING: f64 = 0.5;

/// An estimate (or a true obstacle's enclosing circle) moving at a constant velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingCircle {
    /// Where it is at the planning time.
    pub circle: Circle,
    /// m/s.
    pub velocity: DVec2,
}

/// How many passing-time iterations and widenings a search may spend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Effort {
    /// Passing-time iterations per search.
    pub iterations: usize,
    /// Widenings after a failed verification.
    pub widenings: usize,
}

impl Effort {
    /// A new estimate's search: [`ITERATIONS`] and [`WIDENINGS`].
    pub const FULL: Effort = Effort { iterations: ITERATIONS, widenings: WIDENINGS };
    /// A retry while turning with no plan (every tick): two iterations, no widening.
    pub const RETRY: Effort = Effort { iterations: 2, widenings: 0 };
}

/// The smallest distance between the vehicle flying `path` at `speed` from now and
/// the circle `m` moving from now on, metres (never above the truth, within 1e-10 m).
pub fn moving_clearance(path: &Path, speed: f64, m: &MovingCircle) -> f64 {
    moving_clearance_below(path, speed, m, f64::INFINITY)
}

/// [`moving_clearance`], refined only while it may be below `limit` (a value at least
/// `limit` minus the tolerance means "not below `limit`").
pub fn moving_clearance_below(path: &Path, speed: f64, m: &MovingCircle, limit: f64) -> f64 {
    let Ok(obstacle) = Obstacle::circle(m.circle.center, m.circle.radius) else { return f64::INFINITY };
    let Ok(motion) = Motion::linear(m.velocity) else { return f64::INFINITY };
    let mut start = 0.0;
    let mut best = f64::INFINITY;
    for s in path.segments() {
        best = best.min(swept_distance(&obstacle, &motion, s, start / speed, speed, best.min(limit)));
        start += s.length();
    }
    best
}

/// When the vehicle flying `path` at `speed` is nearest to `m`, seconds from now
/// (sampled every [`SAMPLE_SPACING`] metres).
fn passing_time(path: &Path, speed: f64, m: &MovingCircle) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    let mut s = 0.0;
    for seg in path.segments() {
        let n = (seg.length() / SAMPLE_SPACING).ceil().max(1.0) as usize;
        for k in 0..=n {
            let along = seg.length() * k as f64 / n as f64;
            let t = (s + along) / speed;
            let d = seg.point_at(along).distance(m.circle.center + m.velocity * t);
            if d < best.0 {
                best = (d, t);
            }
        }
        s += seg.length();
    }
    best.1
}

/// A plan from `pose` (now) to `goal` around the static avoidance circles `statics`
/// and the `movers` (radii as estimated; `clearance` is added as the rule says), or
/// `None` (see the module doc). `circles` is a scratch buffer.
pub fn plan_moving(
    graph: &mut TangentGraph,
    (pose, goal): (Pose, Pose),
    (vehicle, effort): (Vehicle, Effort),
    statics: &[Circle],
    movers: &[MovingCircle],
    clearance: f64,
    circles: &mut Vec<Circle>,
) -> Option<Path> {
    let (v, r) = (vehicle.speed, vehicle.turn_radius);
    if movers.is_empty() {
        return graph.plan(pose, goal, r, statics).ok();
    }
    let mut inflation: Vec<f64> = vec![clearance; movers.len()];
    // First guess: when the plan that ignores the movers passes each of them (or, with
    // none, when a straight flight would reach it).
    let first = graph.plan(pose, goal, r, statics).ok();
    let mut times: Vec<f64> = movers
        .iter()
        .map(|m| first.as_ref().map_or(m.circle.center.distance(pose.position) / v, |p| passing_time(p, v, m)))
        .collect();
    for _ in 0..=effort.widenings {
        let mut plan = None;
        for _ in 0..effort.iterations.max(1) {
            circles.clear();
            circles.extend_from_slice(statics);
            for ((m, &tau), &inflate) in movers.iter().zip(&times).zip(&inflation) {
                let center = m.circle.center + m.velocity * tau;
                let radius = (m.circle.radius + inflate).max(r);
                if let Some(c) = shrunk_avoidance(center, radius, m.circle.radius, pose.position) {
                    circles.push(c);
                }
            }
            let Ok(path) = graph.plan(pose, goal, r, circles) else { break };
            let mut settled = true;
            for (m, tau) in movers.iter().zip(times.iter_mut()) {
                let t = passing_time(&path, v, m);
                settled &= (t - *tau).abs() <= SETTLED;
                *tau = t;
            }
            plan = Some(path);
            if settled {
                break;
            }
        }
        let path = plan?;
        let mut ok = true;
        for (m, inflate) in movers.iter().zip(inflation.iter_mut()) {
            let needed = 0.5 * clearance.max(GUARD_MARGIN);
            if moving_clearance_below(&path, v, m, needed) < needed - sensor::MOVING_TOLERANCE {
                *inflate = 2.0 * inflate.max(1.0);
                ok = false;
            }
        }
        if ok {
            return Some(path);
        }
    }
    None
}

/// The clairvoyant plan of a moving scene from `start` at time 0: the known-map
/// planner's avoidance circles for the static obstacles (enclosing circles inflated
/// by `clearance`, at least `r`), and every moving obstacle's enclosing circle moving
/// at its velocity at time 0 (a bounce later is not foreseen). Not a proven optimum.
pub fn clairvoyant_plan(
    world: &sensor::World,
    (start, goal): (Pose, Pose),
    vehicle: Vehicle,
    clearance: f64,
) -> Option<Path> {
    let statics: Vec<Circle> = crate::tangent_graph::avoidance_circles(
        world
            .obstacles()
            .iter()
            .enumerate()
            .filter(|(i, _)| world.motion(sensor::ObstacleId(*i as u32)).is_static())
            .map(|(_, o)| o.enclosing_circle()),
        clearance,
        vehicle.turn_radius,
    );
    let movers: Vec<MovingCircle> = world
        .movers()
        .map(|id| MovingCircle {
            circle: world.obstacle(id).enclosing_circle(),
            velocity: world.motion(id).velocity(0.0),
        })
        .collect();
    let mut graph = TangentGraph::new();
    plan_moving(&mut graph, (start, goal), (vehicle, Effort::FULL), &statics, &movers, clearance, &mut Vec::new())
}
