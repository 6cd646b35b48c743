//! No panics: 10,000 seeded random episodes over random fields and parameters,
//! extreme ones included (turning radius near zero, huge fields, obstacles touching
//! each other, start and goal inside keep-outs or obstacles, obstacles moving up to
//! three times the vehicle's speed), with no NaN in any metric and the time limit
//! always ending the run.

use geometry::{Circle, DVec2, Pose};
use planner::{
    EstimatorConfig, Fit, FlightConfig, Memory, OnlineConfig, Outcome, PlannerChoice, Vehicle, fly_observed,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{FieldMotion, FieldSpec, SensorConfig, ShapeMix, World};

fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (rng.random_range(lo.ln()..hi.ln())).exp()
}

/// A random field over `extent` metres between `start` and `goal`, and its world.
fn random_field(rng: &mut ChaCha8Rng, extent: f64, start: Pose, goal: Pose) -> (FieldSpec, World) {
    let size = log_uniform(rng, 0.05, 20.0);
    let spec = FieldSpec {
        count: rng.random_range(0..30),
        region: (DVec2::new(-0.2 * extent, -0.5 * extent), DVec2::new(1.2 * extent, 0.5 * extent)),
        shapes: ShapeMix {
            circle: rng.random(),
            rectangle: rng.random(),
            convex: rng.random(),
            l_shape: rng.random(),
            u_shape: rng.random(),
        },
        size: (size * 0.5, size),
        rotate: rng.random_bool(0.7),
        // Keep-outs of zero: obstacles may sit on the start or goal; gaps of zero:
        // obstacles may touch.
        keep_out: if rng.random_bool(0.5) {
            vec![Circle::new(start.position, 0.0), Circle::new(goal.position, 0.0)]
        } else {
            vec![Circle::new(start.position, 10.0), Circle::new(goal.position, 10.0)]
        },
        min_gap: if rng.random_bool(0.5) { 0.0 } else { rng.random_range(0.0..5.0) },
        max_attempts: 50,
    };
    let world = spec.generate(rng.random()).unwrap_or_else(|_| World::empty());
    (spec, world)
}

/// A random configuration of the online planner for a sensor of `range` metres.
fn random_online(rng: &mut ChaCha8Rng, range: f64) -> OnlineConfig {
    let r1 = log_uniform(rng, 0.01, 100.0);
    let fits = [Fit::None, Fit::Circumcircle, Fit::LeastSquares];
    OnlineConfig {
        estimator: EstimatorConfig {
            r1,
            growth: rng.random_range(1.0..6.0),
            r_max: r1 * rng.random_range(1.0..20.0),
            fit: fits[rng.random_range(0..3)],
        },
        safe_distance: range * rng.random_range(0.05..=1.0),
        track_timeout: log_uniform(rng, 0.01, 20.0),
        clearance: rng.random_range(0.0..10.0),
        memory: if rng.random_bool(0.5) { Memory::Current } else { Memory::All },
        track_gate: rng.random_bool(0.2).then(|| log_uniform(rng, 0.1, 50.0)),
        prediction: planner::Prediction::None,
    }
}

fn random_episode(rng: &mut ChaCha8Rng) -> (World, Pose, Pose, FlightConfig) {
    let extent = if rng.random_bool(0.1) { log_uniform(rng, 500.0, 5000.0) } else { log_uniform(rng, 20.0, 300.0) };
    let start = Pose::new(0.0, 0.0, rng.random_range(-10.0..10.0));
    let goal = Pose::new(extent, rng.random_range(-extent..extent) * 0.3, rng.random_range(-10.0..10.0));
    let (spec, world) = random_field(rng, extent, start, goal);
    let turn_radius = if rng.random_bool(0.1) { log_uniform(rng, 1e-4, 1e-2) } else { log_uniform(rng, 0.5, 40.0) };
    let range = log_uniform(rng, 1.0, 100.0);
    let online = random_online(rng, range);
    let speed = log_uniform(rng, 0.5, 30.0);
    let sensor_rate = log_uniform(rng, 1.0, 50.0);
    let straight = start.position.distance(goal.position) / speed;
    let config = FlightConfig {
        vehicle: Vehicle {
            speed,
            turn_radius,
            body_radius: if rng.random_bool(0.3) { rng.random_range(0.0..2.0) } else { 0.0 },
        },
        sensor: SensorConfig {
            range,
            rays: 1,
            field_of_view: 0.0,
            noise_std: if rng.random_bool(0.3) { rng.random_range(0.0..1.0) } else { 0.0 },
            dropout: if rng.random_bool(0.3) { rng.random_range(0.0..0.5) } else { 0.0 },
            ..SensorConfig::forward(range)
        },
        sensor_rate,
        planner: if rng.random_bool(0.1) {
            PlannerChoice::Known { clearance: online.clearance }
        } else {
            PlannerChoice::Online(online)
        },
        // The default (ten times the straight-line time), capped to keep the test short.
        max_time: Some((10.0 * straight).min(3000.0 / sensor_rate)),
        stepping: Default::default(),
    };
    let (world, config) =
        if rng.random_bool(0.3) { moving_variant(rng, &spec, &world, config) } else { (world, config) };
    (world, start, goal, config)
}

/// Moving fields (design §2.3): from still to three times the vehicle's speed, linear
/// or bouncing off the region, some with range rates; and now and then the direct
/// planner, vo or the predictive online planner.
fn moving_variant(
    rng: &mut ChaCha8Rng,
    spec: &FieldSpec,
    world: &World,
    config: FlightConfig,
) -> (World, FlightConfig) {
    let motion = FieldMotion {
        speed: (0.0, 3.0 * config.vehicle.speed * rng.random::<f64>()),
        heading: (0.0, std::f64::consts::TAU),
        bounce: rng.random_bool(0.5),
    };
    let motions = motion.motions(spec, world.obstacles(), rng.random()).unwrap();
    let world = World::moving(world.obstacles().to_vec(), motions).unwrap();
    let sensor = SensorConfig { range_rate: rng.random_bool(0.5), range_rate_noise: rng.random(), ..config.sensor };
    let planner = match config.planner {
        _ if rng.random_bool(0.2) => PlannerChoice::Direct,
        PlannerChoice::Online(c) if rng.random_bool(0.2) => PlannerChoice::Vo(planner::VoConfig {
            safe_distance: c.safe_distance,
            clearance: c.clearance,
            ..planner::VoConfig::default()
        }),
        PlannerChoice::Online(c) if rng.random_bool(0.5) => {
            PlannerChoice::Online(OnlineConfig { prediction: planner::Prediction::ConstantVelocity, ..c })
        }
        other => other,
    };
    // Shorter flights: a moving obstacle can keep the paper's planner turning to the
    // limit, and with memory = "all" every track it leaves behind is a circle more
    // to plan around (README, known limitations).
    let max_time = config.max_time.map(|t| t.min(600.0 / config.sensor_rate));
    (world, FlightConfig { sensor, planner, max_time, ..config })
}

#[test]
fn ten_thousand_random_episodes_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let mut outcomes = [0usize; 3];
    let episodes = 10_000;
    for i in 0..episodes {
        let (world, start, goal, config) = random_episode(&mut rng);
        let mut episode_rng = ChaCha8Rng::seed_from_u64(i);
        let (log, timing) = fly_observed(&world, start, goal, config.clone(), &mut episode_rng, |_| {})
            .unwrap_or_else(|e| panic!("episode {i}: {e}"));
        let m = log.metrics;
        for (name, v) in [
            ("flown_length", m.flown_length),
            ("min_clearance", m.min_clearance),
            ("flight_time", m.flight_time),
            ("compute_us", timing.compute_us),
            ("max_replan_us", timing.max_replan_us),
        ] {
            assert!(!v.is_nan(), "episode {i}: {name} is NaN");
        }
        assert!(m.flown_length.is_finite() && m.flight_time.is_finite(), "episode {i}: {m:?}");
        let limit = config.max_time.unwrap() + 1.0 / config.sensor_rate + 1e-9;
        assert!(m.flight_time <= limit, "episode {i}: flew {} s past the limit {limit}", m.flight_time);
        assert!(log.end.position.is_finite());
        outcomes[match log.outcome {
            Outcome::Success => 0,
            Outcome::Collision => 1,
            Outcome::Timeout => 2,
        }] += 1;
    }
    println!(
        "random episodes flown: {episodes} ({} successes, {} collisions, {} timeouts), no panic, no NaN",
        outcomes[0], outcomes[1], outcomes[2]
    );
    assert!(outcomes.iter().all(|&n| n > 0), "every outcome should occur: {outcomes:?}");
}

/// `Stepping::Events` (each planned segment checked once whole, the forward ray cast
/// once per line) flies exactly the episodes `Stepping::Ticks` flies: on 2,000 of the
/// random extreme episodes above (body radii, noise, dropout, every fit, a third among
/// moving obstacles), the same outcome, counts, length, time and end pose bit for bit,
/// and the same minimum clearance to round-off (among moving obstacles to the moving
/// check's tolerance: each value is at most 1e-10 m below the true minimum).
#[test]
fn event_stepping_flies_the_same_episodes_as_ticks() {
    use planner::Stepping;
    let mut rng = ChaCha8Rng::seed_from_u64(78);
    let (mut collisions, mut clearance_gap, mut moving, mut moving_gap) = (0, 0.0f64, 0, 0.0f64);
    for i in 0..2_000 {
        let (world, start, goal, config) = random_episode(&mut rng);
        let fly = |stepping| {
            let config = FlightConfig { stepping, ..config.clone() };
            fly_observed(&world, start, goal, config, &mut ChaCha8Rng::seed_from_u64(i), |_| {}).unwrap().0
        };
        let (ticks, events) = (fly(Stepping::Ticks), fly(Stepping::Events));
        let (a, b) = (ticks.metrics, events.metrics);
        assert_eq!(ticks.outcome, events.outcome, "episode {i}");
        assert_eq!((a.replans, a.infeasible_replans, a.detections), (b.replans, b.infeasible_replans, b.detections));
        assert_eq!(a.flown_length.to_bits(), b.flown_length.to_bits(), "episode {i}");
        assert_eq!(a.flight_time.to_bits(), b.flight_time.to_bits(), "episode {i}");
        assert_eq!(ticks.end, events.end, "episode {i}");
        let gap = (a.min_clearance - b.min_clearance).abs();
        if !world.is_static() {
            moving += 1;
            assert!(
                gap <= (1e-9 * a.min_clearance.abs()).max(2.0 * sensor::MOVING_TOLERANCE),
                "episode {i}: {a:?} vs {b:?}"
            );
            moving_gap = moving_gap.max(gap);
        } else if gap > 0.0 {
            assert!(gap <= (1e-9 * a.min_clearance.abs()).max(1e-12), "episode {i}: {a:?} vs {b:?}");
            clearance_gap = clearance_gap.max(gap / a.min_clearance.abs().max(1e-300));
        }
        collisions += usize::from(ticks.outcome == Outcome::Collision);
    }
    println!(
        "2,000 episodes the same under both steppings ({collisions} collisions); largest relative clearance gap \
         {clearance_gap:.1e} among static obstacles, largest clearance gap {moving_gap:.1e} m in the {moving} among moving ones"
    );
}
