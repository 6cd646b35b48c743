//! A planner written outside the crate and flown by the flight loop: "swerve", which
//! flies the obstacle-free Dubins path, steers away at the full rate while its ray sees
//! something close, and re-aims at the goal once the ray has been clear for a second.
//!
//! Run: `cargo run -p planner --example custom_planner` (it prints the episode's
//! metrics); `cargo test -p planner --example custom_planner` runs its test.

use geometry::{DVec2, DubinsPath, Pose};
use planner::{Begin, Counters, Decision, Flight, FlightSetup, Observation, Planner, Vehicle, fly_planner};
use rand::SeedableRng;
use sensor::{Obstacle, SensorConfig, World};

/// The planner's state for one episode.
struct Swerve {
    turn_radius: f64,
    goal: Pose,
    /// Hits closer than this make it swerve, metres.
    near: f64,
    /// When the ray was last blocked, seconds.
    last_blocked: Option<f64>,
    counters: Counters,
}

impl Planner for Swerve {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        self.goal = goal;
        match DubinsPath::shortest(start, goal, self.turn_radius) {
            Ok(p) => Begin::Follow(p.to_path()),
            Err(_) => Begin::NoPath,
        }
    }

    fn tick(&mut self, o: &Observation<'_>) -> Decision {
        let close = o.hits.iter().find(|r| r.hit.distance <= self.near);
        if let Some(r) = close {
            self.counters.detections += 1;
            self.last_blocked = Some(o.time);
            // Away from the side the obstacle's surface faces: the hit normal.
            let side = o.pose.direction().perp_dot(r.hit.normal);
            let k = if side >= 0.0 { 1.0 } else { -1.0 } / self.turn_radius;
            return Decision::Steer(k);
        }
        match self.last_blocked {
            Some(t) if o.time - t >= 1.0 => {
                self.last_blocked = None;
                self.counters.replans += 1;
                match DubinsPath::shortest(o.pose, self.goal, self.turn_radius) {
                    Ok(p) => Decision::Follow(p.to_path()),
                    Err(_) => {
                        self.counters.infeasible_replans += 1;
                        Decision::Keep
                    }
                }
            }
            _ => Decision::Keep,
        }
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

fn fly_swerve(world: &World) -> planner::FlightLog {
    let setup = FlightSetup {
        vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
        sensor: SensorConfig::forward(30.0),
        sensor_rate: 20.0,
        max_time: None,
        stepping: Default::default(),
    };
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, 0.0, 0.0));
    let swerve = Swerve { turn_radius: 5.0, goal, near: 12.0, last_blocked: None, counters: Counters::default() };
    let flight = Flight::with_planner(world, start, goal, setup, swerve).expect("a valid setup");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    fly_planner(flight, &mut rng, |_| {}).expect("the flight flies").0
}

fn main() {
    let world = World::new(vec![Obstacle::circle(DVec2::new(60.0, 1.0), 6.0).expect("a valid circle")]);
    let log = fly_swerve(&world);
    let m = log.metrics;
    println!("outcome={}", log.outcome);
    println!("flown_length={}", m.flown_length);
    println!("replans={}", m.replans);
    println!("detections={}", m.detections);
    println!("min_clearance={}", m.min_clearance);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swerve_goes_round_one_circle_at_bounded_curvature() {
        let world = World::new(vec![Obstacle::circle(DVec2::new(60.0, 1.0), 6.0).unwrap()]);
        let log = fly_swerve(&world);
        assert_eq!(log.outcome, planner::Outcome::Success, "{:?}", log.metrics);
        assert!(log.metrics.detections > 0 && log.metrics.replans > 0, "{:?}", log.metrics);
        // Every piece it flew turns no tighter than the vehicle can.
        let flown = log.flown_path(0.0);
        for s in flown.segments() {
            if let geometry::Segment::Arc(a) = s {
                assert!(a.circle.radius >= 5.0 - 1e-9, "an arc of radius {}", a.circle.radius);
            }
        }
    }
}
