//! Moving obstacles: the clairvoyant `known` plan of a crossing encounter keeps at
//! least half its clearance from the moving circle (the exact moving check says so,
//! and the flight through the true world agrees), and the predictive search finds
//! such a plan in every encounter where the direct path collides and the obstacle does
//! not move with the flight (one that comes from behind may need a loop, which the
//! tangent-graph family does not have).

use geometry::{Circle, DVec2, Pose, direction};
use planner::predict::{MovingCircle, clairvoyant_plan, moving_clearance};
use planner::{FlightConfig, Outcome, PlannerChoice, Vehicle, fly};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{Motion, Obstacle, SensorConfig, World};

fn config(planner: PlannerChoice) -> FlightConfig {
    FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
        sensor: SensorConfig::forward(30.0),
        sensor_rate: 20.0,
        planner,
        max_time: None,
        stepping: Default::default(),
    }
}

/// A circle that would meet a vehicle flying straight from (0, 0) to (120, 0) at 2 m/s
/// at a point of the line, arriving from a random direction at a random speed.
fn encounter(rng: &mut ChaCha8Rng) -> (World, DVec2, f64) {
    let radius = rng.random_range(1.0..5.0);
    let meet_x = rng.random_range(30.0..90.0);
    let meet_time = meet_x / 2.0;
    let speed = rng.random_range(0.3..3.0);
    let heading = rng.random_range(0.0..std::f64::consts::TAU);
    let velocity = speed * direction(heading);
    // Where it is at time 0, so that its centre is on the line at the meeting time
    // (give or take a little).
    let miss = rng.random_range(-2.0..2.0);
    let start = DVec2::new(meet_x, miss) - velocity * meet_time;
    let obstacle = Obstacle::circle(start, radius).unwrap();
    let world = World::moving(vec![obstacle], vec![Motion::linear(velocity).unwrap()]).unwrap();
    (world, velocity, radius)
}

#[test]
fn the_clairvoyant_plan_clears_crossing_encounters() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, 0.0, 0.0));
    let clearance = 2.0;
    let (mut direct_collisions, mut planned, mut flown_clear) = (0, 0, 0);
    let (mut oncoming_collisions, mut oncoming_planned) = (0, 0);
    let n = 300;
    for case in 0..n {
        let (world, velocity, radius) = encounter(&mut rng);
        let direct =
            fly(&world, start, goal, config(PlannerChoice::Direct), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
        if direct.outcome != Outcome::Collision {
            continue;
        }
        direct_collisions += 1;
        let kinematics = Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 };
        // Obstacles that move against or across the flight, and those that move with it
        // (from behind: the tangent-graph family has no loop to let them pass).
        let oncoming = velocity.x <= 0.0;
        oncoming_collisions += usize::from(oncoming);
        let Some(path) = clairvoyant_plan(&world, (start, goal), kinematics, clearance) else { continue };
        planned += 1;
        oncoming_planned += usize::from(oncoming);
        let circle = Circle::new(world.obstacle(sensor::ObstacleId(0)).enclosing_circle().center, radius);
        let predicted = moving_clearance(&path, 2.0, &MovingCircle { circle, velocity });
        assert!(predicted >= 0.5 * clearance, "case {case}: the plan passes {predicted} m from the obstacle");
        let known =
            fly(&world, start, goal, config(PlannerChoice::Known { clearance }), &mut ChaCha8Rng::seed_from_u64(1))
                .unwrap();
        assert_eq!(known.outcome, Outcome::Success, "case {case}: {:?}", known.metrics);
        // The flight is the plan: its clearance is the predicted one (linear motion is
        // foreseen exactly), to the moving check's tolerance.
        assert!((known.metrics.min_clearance - predicted).abs() < 1e-6, "case {case}: {known:?}");
        flown_clear += 1;
    }
    println!(
        "{n} crossing encounters: direct collides in {direct_collisions}; the clairvoyant plan exists in {planned} of those \
         (in {oncoming_planned} of the {oncoming_collisions} whose obstacle does not move with the flight) and flies all of them clear"
    );
    assert!(direct_collisions > 50 && oncoming_collisions > 50);
    assert_eq!(oncoming_planned, oncoming_collisions, "an oncoming or crossing obstacle always has a plan");
    assert_eq!(flown_clear, planned);
}

#[test]
fn vo_steers_round_crossing_obstacles_within_its_turn_rate() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, 0.0, 0.0));
    let sensor = SensorConfig {
        rays: 31,
        field_of_view: 2.0 * std::f64::consts::FRAC_PI_3,
        range_rate: true,
        ..SensorConfig::forward(30.0)
    };
    let (mut flown, mut successes) = (0, 0);
    for case in 0..200 {
        let (world, _, _) = encounter(&mut rng);
        let config = FlightConfig { sensor, ..config(PlannerChoice::Vo(planner::VoConfig::default())) };
        let log = fly(&world, start, goal, config, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
        for s in log.flown_path(0.0).segments() {
            if let geometry::Segment::Arc(a) = s {
                assert!(a.circle.radius >= 5.0 * (1.0 - 1e-12), "case {case}: an arc of radius {}", a.circle.radius);
            }
        }
        flown += 1;
        successes += usize::from(log.outcome == Outcome::Success);
    }
    println!("vo with a fan and range rates: {successes} of {flown} crossing encounters flown clear");
    // Measured 2026-12-17: 140 of 200 (fast obstacles from behind among them); a floor
    // below it catches a broken planner.
    assert!(successes * 10 >= flown * 6, "{successes} of {flown}");
}

/// Flies a vehicle straight along (0, 0) → (120, 0) at 2 m/s past `world` (whatever the
/// planner decides: only its estimates are looked at), feeding a predictive online
/// planner a 31-ray fan's hits without range rates, and returns every non-zero
/// velocity it planned with.
fn planned_velocities(world: &World) -> Vec<DVec2> {
    let sensor = sensor::RangeSensor::new(SensorConfig {
        rays: 31,
        field_of_view: 2.0 * std::f64::consts::FRAC_PI_3,
        ..SensorConfig::forward(30.0)
    })
    .unwrap();
    let config = planner::OnlineConfig { prediction: planner::Prediction::ConstantVelocity, ..Default::default() };
    let goal = Pose::new(120.0, 0.0, 0.0);
    let mut online = planner::OnlinePlanner::new(config, 5.0, goal).with_speed(2.0);
    let (mut readings, mut rng, mut seen) = (Vec::new(), ChaCha8Rng::seed_from_u64(3), Vec::new());
    for tick in 0..1200 {
        let t = f64::from(tick) * 0.05;
        let pose = Pose::new(2.0 * t, 0.0, 0.0);
        sensor.sense_at(world, t, pose, &mut rng, &mut readings);
        let hits = readings.iter().map(|r| {
            let rate = r.range_rate.map(|rr| (direction(pose.heading + r.bearing), rr));
            (r.hit.point, r.hit.distance, rate)
        });
        online.tick_with_rates(t, pose, hits, None);
        if online.velocity() != DVec2::ZERO && seen.last() != Some(&online.velocity()) {
            seen.push(online.velocity());
        }
    }
    seen
}

#[test]
fn a_fan_without_range_rates_tracks_a_moving_circle_and_a_polygon_falls_back_to_static() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut tracked, mut flown, mut worst) = (0, 0, 0.0f64);
    for case in 0..100 {
        let (world, velocity, _) = encounter(&mut rng);
        flown += 1;
        let seen = planned_velocities(&world);
        // Centres of exact circle fits lie on the true track: every velocity the
        // planner planned with is the obstacle's.
        for u in &seen {
            worst = worst.max(u.distance(velocity));
            assert!(u.distance(velocity) < 1e-6, "case {case}: planned with {u} for {velocity}");
        }
        tracked += usize::from(!seen.is_empty());
    }
    println!(
        "fan without range rates: a velocity planned with in {tracked} of {flown} encounters, all within {worst:.1e} m/s"
    );
    // Measured 2026-12-17: 100 of 100; a floor below it.
    assert!(tracked * 10 >= flown * 9, "{tracked} of {flown}");

    // A rectangle's hits fit no one moving circle (flat faces; centres that jump as
    // faces come into view): without range rates it is planned around as static, or
    // with a velocity near its own.
    let (mut static_cases, mut near) = (0, 0);
    for _ in 0..40 {
        let (world, velocity, radius) = encounter(&mut rng);
        let centre = world.obstacle(sensor::ObstacleId(0)).enclosing_circle().center;
        let rect = Obstacle::rectangle(centre, 1.6 * radius, 1.2 * radius, rng.random_range(0.0..3.0)).unwrap();
        let world = World::moving(vec![rect], vec![Motion::linear(velocity).unwrap()]).unwrap();
        let seen = planned_velocities(&world);
        static_cases += usize::from(seen.is_empty());
        near += usize::from(!seen.is_empty() && seen.iter().all(|u| u.distance(velocity) < 0.5 * velocity.length()));
    }
    println!("rectangles without range rates: static in {static_cases} of 40, near their velocity in {near}");
    // Measured 2026-12-17: 38 static and 1 near of 40; a floor below it.
    assert!(static_cases + near >= 37, "{static_cases} static, {near} near");
}
