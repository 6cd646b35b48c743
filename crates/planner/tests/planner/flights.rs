//! Whole flights: the paper's scenes, the invariants of every replan, the Fig 5 claim
//! for round obstacles, the Fig 6(b) collision, and determinism.

use geometry::{DVec2, Pose, Turn};
use planner::{
    EstimatorConfig, Fit, Flight, FlightConfig, FlightLog, GUARD_MARGIN, OnlineConfig, Outcome, PlannerChoice, Vehicle,
    fly,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensor::{Obstacle, SensorConfig, World};

fn config(turn_radius: f64, safe_distance: f64, estimator: EstimatorConfig) -> FlightConfig {
    FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius, body_radius: 0.0 },
        sensor: SensorConfig::forward(30.0),
        sensor_rate: 20.0,
        planner: PlannerChoice::Online(OnlineConfig { safe_distance, estimator, ..OnlineConfig::default() }),
        max_time: None,
        stepping: Default::default(),
    }
}

fn start() -> Pose {
    Pose::new(0.0, 0.0, 0.0)
}

fn goal() -> Pose {
    Pose::new(120.0, 0.0, 0.0)
}

/// Flies step by step, asserting the invariants of design §6.4 and §6.5 at every replan:
/// the estimate contains every point of its track; the vehicle is outside every
/// avoidance circle it plans around; the goal guard holds.
fn fly_checked(world: &World, config: FlightConfig) -> FlightLog {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let r = config.vehicle.turn_radius;
    let PlannerChoice::Online(online) = config.planner else { panic!("online only") };
    // The planner itself, not boxed, so that its state can be read between ticks.
    let planner = planner::OnlinePlanner::new(online, r, goal());
    let mut flight = Flight::with_planner(world, start(), goal(), config.setup(), planner).unwrap();
    let mut seen = 0;
    while flight.step(&mut rng).is_none() {
        let planner = flight.planner();
        // A tick replans at most once: a new event's estimate is the current one.
        for event in &planner.events()[seen..] {
            let (e, _) = planner.current_estimate().expect("a replan has an estimate");
            let e = *e;
            assert!(e.contains_all(&planner.track().points), "estimate misses a track point at t = {}", event.time);
            for c in &event.avoided {
                assert!(
                    c.center.distance(event.pose.position) >= c.radius + GUARD_MARGIN * 0.5,
                    "vehicle inside an avoidance circle at t = {}",
                    event.time
                );
            }
            let reach = e.circle.radius + online.clearance + r;
            let clear = [Turn::Left, Turn::Right]
                .iter()
                .any(|t| goal().turning_circle(r, *t).center.distance(e.circle.center) >= reach);
            assert!(clear || e.circle.radius <= e.core.radius + 1e-9, "goal guard broken at t = {}", event.time);
        }
        seen = planner.events().len();
    }
    flight.into_log()
}

fn rectangle_world() -> World {
    World::new(vec![Obstacle::rectangle(DVec2::new(60.0, 2.0), 16.0, 24.0, 0.3).unwrap()])
}

#[test]
fn fig6_like_scene_succeeds_with_a_large_safe_distance() {
    for r in [3.0, 5.0, 8.0] {
        let log = fly_checked(&rectangle_world(), config(r, 15.0, EstimatorConfig::default()));
        assert_eq!(log.outcome, Outcome::Success, "r = {r}: {:?}", log.metrics);
        assert!(log.metrics.replans >= 1);
        assert!(log.metrics.min_clearance > 0.0);
        assert!(log.metrics.flown_length > 120.0);
        let end = log.end;
        assert!(end.position.distance(goal().position) < 1e-6);
    }
}

#[test]
fn fig6b_too_small_safe_distance_collides() {
    // Paper Fig 6(b), r = 5 m: seen 2 m ahead, no turn clears the obstacle; seen 15 m
    // ahead, it is flown around.
    let world = rectangle_world();
    let log =
        fly(&world, start(), goal(), config(5.0, 2.0, EstimatorConfig::default()), &mut ChaCha8Rng::seed_from_u64(1))
            .unwrap();
    assert_eq!(log.outcome, Outcome::Collision, "{:?}", log.metrics);
    assert!(log.metrics.infeasible_replans >= 1);
    assert_eq!(log.metrics.min_clearance, 0.0);
    let log = fly_checked(&world, config(5.0, 15.0, EstimatorConfig::default()));
    assert_eq!(log.outcome, Outcome::Success, "{:?}", log.metrics);
}

// Paper Fig 5: with the shape known to be round, the first estimate made from three
// well-spaced points is the obstacle itself, and no replan on it follows.
#[test]
fn round_obstacle_third_estimate_is_the_obstacle() {
    let (center, radius) = (DVec2::new(60.0, 3.0), 10.0);
    let world = World::new(vec![Obstacle::circle(center, radius).unwrap()]);
    let estimator = EstimatorConfig { fit: Fit::Circumcircle, ..EstimatorConfig::default() };
    let log = fly_checked(&world, config(5.0, 15.0, estimator));
    assert_eq!(log.outcome, Outcome::Success, "{:?}", log.metrics);
    // With `fit = "circumcircle"`, a fitted estimate is a circumcircle.
    let note = |i: usize| log.replans[i].note.expect("the online planner says what it planned around");
    let first = (0..log.replans.len()).find(|&i| note(i).fitted);
    let i = first.expect("a circumcircle estimate is made");
    let e = note(i).estimate;
    assert!(e.center.distance(center) < 1e-6, "{e:?}");
    assert!((e.radius - radius).abs() < 1e-6);
    assert!((i + 1..log.replans.len()).all(|later| note(later).track != note(i).track), "a replan followed it");
}

#[test]
fn same_inputs_same_log() {
    let world = rectangle_world();
    let cfg = config(5.0, 15.0, EstimatorConfig::default());
    let a = fly(&world, start(), goal(), cfg.clone(), &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    let b = fly(&world, start(), goal(), cfg, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    // The log holds nothing non-deterministic (compute time is in Timing).
    assert_eq!(a, b);
}

#[test]
fn known_map_baseline_flies_its_path() {
    let world = rectangle_world();
    let cfg = FlightConfig {
        planner: PlannerChoice::Known { clearance: 2.0 },
        ..config(5.0, 15.0, EstimatorConfig::default())
    };
    let log = fly(&world, start(), goal(), cfg, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert_eq!(log.outcome, Outcome::Success);
    // The known planner flies its first and only plan.
    assert_eq!(log.plans.len(), 1);
    let known = log.plans[0].path.length();
    assert!((log.metrics.flown_length - known).abs() < 1e-9, "{} vs {known}", log.metrics.flown_length);
}

#[test]
fn bad_config_is_rejected() {
    let world = rectangle_world();
    let mut cfg = config(5.0, 15.0, EstimatorConfig::default());
    cfg.planner = PlannerChoice::Online(OnlineConfig { safe_distance: 40.0, ..OnlineConfig::default() });
    assert!(Flight::new(&world, start(), goal(), cfg).is_err(), "safe_distance above sensor_range");
    let mut cfg = config(5.0, 15.0, EstimatorConfig::default());
    cfg.vehicle.speed = 0.0;
    assert!(Flight::new(&world, start(), goal(), cfg).is_err());
}

#[test]
fn a_fan_sensor_feeds_every_ray_to_the_planner() {
    let world = rectangle_world();
    let single = fly_checked(&world, config(5.0, 15.0, EstimatorConfig::default()));
    let mut fan_config = config(5.0, 15.0, EstimatorConfig::default());
    fan_config.sensor = SensorConfig { rays: 7, field_of_view: 1.0, ..SensorConfig::forward(30.0) };
    let fan = fly_checked(&world, fan_config);
    assert_eq!(fan.outcome, Outcome::Success, "{:?}", fan.metrics);
    assert!(
        fan.metrics.detections > single.metrics.detections,
        "{} vs {}",
        fan.metrics.detections,
        single.metrics.detections
    );
}

/// A left arc of 0.07 m ending inside a tick, then straight flight: the situation of
/// fig8, cell 0, "dynamic, shape known", seed 18 at t = 60.85 s.
fn arc_then_line() -> geometry::Path {
    use geometry::{Arc, DirectedCircle, Line, Segment};
    let r = 5.0;
    let circle = DirectedCircle::through(DVec2::ZERO, DVec2::X, r, Turn::Left);
    let arc = Arc::new(circle, DVec2::X, 0.07 / r);
    let end = geometry::Path::new(0.0, [Segment::Arc(arc)]).end_pose().unwrap();
    let line = Line { start: end.position, direction: end.direction(), length: 10.0 };
    geometry::Path::new(0.0, [Segment::Arc(arc), Segment::Line(line)])
}

#[test]
fn last_turn_is_the_last_arc_of_the_tick_not_its_last_piece() {
    // Regression: the step-6 tie-break read "the last tick's turn" from the tick's last
    // piece only. A tick of 0.07 m of left arc then 0.03 m of line read as straight,
    // the tie went left, and the vehicle turned into the obstacle it had just swept
    // its ray onto. Design §6.7: the last arc flown within the tick.
    let path = arc_then_line();
    assert_eq!(planner::turn_flown(&path, 0.0, 0.1), Some(Turn::Left));
    assert_eq!(planner::turn_flown(&path, 0.0, 0.05), Some(Turn::Left));
    assert_eq!(planner::turn_flown(&path, 0.07, 0.1), None, "only straight flight");
    assert_eq!(planner::turn_flown(&path, 0.08, 0.1), None);
}

#[test]
fn a_detection_on_the_heading_line_after_a_left_arc_turns_right() {
    // The same tick, seen by the planner: a hit 1 m straight ahead (no plan can avoid
    // it at r = 5 m), so the planner turns, and with the estimate's centre on the
    // heading line the side is against the turn flown: right.
    let path = arc_then_line();
    let pose = path.pose_at(0.1).unwrap();
    let mut planner = planner::OnlinePlanner::new(OnlineConfig::default(), 5.0, Pose::new(200.0, 0.0, 0.0));
    let hit = pose.position + pose.direction();
    let decision = planner.tick(0.0, pose, [(hit, 1.0)], planner::turn_flown(&path, 0.0, 0.1));
    assert_eq!(decision, planner::Decision::Turn(Turn::Right));
    assert_eq!(planner.infeasible_replans(), 1);
}

#[test]
fn riding_an_inflated_circle_at_exactly_the_body_radius_is_a_collision() {
    // Regression (issue 14): a collision was `distance < body_radius.max(CONTACT_EPS)`,
    // so a path exactly at the body radius (the known-map planner with clearance equal
    // to the body radius hugs its avoidance circle) was decided by round-off: 4 such
    // episodes succeeded and 4 collided in an audit. Design §2.4: contact counts, compared
    // against body_radius + CONTACT_EPS.
    let world = World::new(vec![Obstacle::circle(DVec2::new(60.0, 0.0), 8.0).unwrap()]);
    let flight = |clearance: f64| {
        let cfg = FlightConfig {
            vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 1.0 },
            planner: PlannerChoice::Known { clearance },
            ..config(5.0, 15.0, EstimatorConfig::default())
        };
        fly(&world, start(), goal(), cfg, &mut ChaCha8Rng::seed_from_u64(1)).unwrap()
    };
    let touching = flight(1.0);
    assert_eq!(touching.outcome, Outcome::Collision, "{:?}", touching.metrics);
    assert!((touching.metrics.min_clearance - 1.0).abs() < 1e-9, "{:?}", touching.metrics);
    let clear = flight(1.0 + 1e-6);
    assert_eq!(clear.outcome, Outcome::Success, "{:?}", clear.metrics);
}

/// A planner that gives up after `after` ticks ([`planner::Decision::Fail`]).
struct GivesUp {
    after: u32,
    ticks: u32,
}

impl planner::Planner for GivesUp {
    fn begin(&mut self, start: Pose, goal: Pose) -> planner::Begin {
        if self.after == 0 { planner::Begin::Fail } else { planner::Begin::dubins(start, goal, 5.0) }
    }

    fn tick(&mut self, _: &planner::Observation<'_>) -> planner::Decision {
        self.ticks += 1;
        if self.ticks >= self.after { planner::Decision::Fail } else { planner::Decision::Keep }
    }

    fn counters(&self) -> planner::Counters {
        planner::Counters::default()
    }

    fn failure(&self) -> Option<String> {
        Some(format!("gave up after {} ticks", self.ticks))
    }
}

/// A planner that fails stops the flight where it is, with its reason and no log,
/// whether it fails at a tick or at the start.
#[test]
fn a_planner_that_fails_stops_the_flight_with_its_reason() {
    let world = World::new(Vec::new());
    let setup = config(5.0, 15.0, EstimatorConfig::default()).setup();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut flight =
        planner::Flight::with_planner(&world, start(), goal(), setup, GivesUp { after: 10, ticks: 0 }).unwrap();
    for _ in 0..9 {
        assert_eq!(flight.step(&mut rng), None);
    }
    let before = flight.pose();
    assert_eq!(flight.step(&mut rng), Some(Outcome::Timeout));
    assert_eq!(flight.pose(), before, "nothing is flown after the planner fails");
    assert_eq!(flight.failure(), Some("gave up after 10 ticks"));
    let flight = planner::Flight::with_planner(&world, start(), goal(), setup, GivesUp { after: 3, ticks: 0 }).unwrap();
    let e = planner::fly_planner(flight, &mut rng, |_| {}).unwrap_err();
    assert_eq!(e, planner::ConfigError::PlannerFailed("gave up after 3 ticks".into()));
    let flight = planner::Flight::with_planner(&world, start(), goal(), setup, GivesUp { after: 0, ticks: 0 }).unwrap();
    let e = planner::fly_planner(flight, &mut rng, |_| {}).unwrap_err();
    assert_eq!(e, planner::ConfigError::PlannerFailed("gave up after 0 ticks".into()));
}
