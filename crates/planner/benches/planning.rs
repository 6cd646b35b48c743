//! Known-map planning at 10, 50 and 200 circles, one online replan, one whole episode
//! on a 10-obstacle field, one on a 20-obstacle field static and moving, and one estimate of a track of 100 to 100,000 noisy points
//! (the cost of a turning tick must not grow with the track).
//!
//! Run: `cargo bench -p planner --bench planning`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use geometry::{Circle, DVec2, Pose};
use planner::{
    EstimatorConfig, Fit, FlightConfig, OnlineConfig, PlannerChoice, Sighting, Stepping, TangentGraph, TrackPoints,
    Vehicle, avoidance_circles, estimate, fly,
};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensor::{FieldMotion, FieldSpec, SensorConfig, ShapeMix, World};

/// A field of `count` obstacles between start (0, 0) and goal (length, 0), about one
/// obstacle per 300 m² of a corridor 60 m wide.
fn field(count: usize, shapes: ShapeMix, seed: u64) -> (World, Pose, Pose) {
    let length = (300.0 * count as f64 / 60.0).max(100.0);
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(length, 0.0, 0.0));
    let spec = FieldSpec { count, shapes, ..field_spec(length, start, goal) };
    (spec.generate(seed).expect("field places"), start, goal)
}

/// The corridor of [`field`], `length` metres long.
fn field_spec(length: f64, start: Pose, goal: Pose) -> FieldSpec {
    FieldSpec {
        count: 0,
        region: (DVec2::new(10.0, -30.0), DVec2::new(length - 10.0, 30.0)),
        shapes: ShapeMix::EVEN,
        size: (1.0, 4.0),
        rotate: true,
        keep_out: vec![Circle::new(start.position, 15.0), Circle::new(goal.position, 15.0)],
        min_gap: 2.0,
        max_attempts: 2000,
    }
}

fn known_map(c: &mut Criterion) {
    let mut group = c.benchmark_group("known_map");
    for count in [10usize, 50, 200] {
        let (world, start, goal) = field(count, ShapeMix::CIRCLES, 3);
        let circles = avoidance_circles(world.obstacles().iter().map(|o| o.enclosing_circle()), 2.0, 5.0);
        let mut planner = TangentGraph::new();
        assert!(planner.plan(start, goal, 5.0, &circles).is_ok());
        group.bench_with_input(BenchmarkId::from_parameter(count), &circles, |b, circles| {
            b.iter(|| planner.plan(black_box(start), black_box(goal), 5.0, circles).map(|p| p.length()))
        });
    }
    group.finish();
}

fn replan(c: &mut Criterion) {
    // One replan around one estimate, as the online planner makes it.
    let mut planner = TangentGraph::new();
    let circles = [Circle::new(DVec2::new(40.0, 3.0), 6.0)];
    let (start, goal) = (Pose::new(25.0, 0.0, 0.1), Pose::new(120.0, 0.0, 0.0));
    c.bench_function("replan/one_estimate", |b| {
        b.iter(|| planner.plan(black_box(start), black_box(goal), 5.0, &circles).map(|p| p.length()))
    });
}

fn episode(c: &mut Criterion) {
    let (world, start, goal) = field(10, ShapeMix::EVEN, 5);
    let config = FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
        sensor: SensorConfig::forward(30.0),
        sensor_rate: 20.0,
        planner: PlannerChoice::Online(OnlineConfig::default()),
        max_time: None,
        stepping: Default::default(),
    };
    c.bench_function("episode/online_10_obstacles", |b| {
        b.iter(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            fly(&world, start, goal, config.clone(), &mut rng).map(|l| l.metrics.flown_length)
        })
    });
}

/// One episode on a 20-obstacle field, the obstacles static and the same obstacles
/// moving at 0.5-1.5 m/s, bouncing in the corridor, under both steppings: the paper's
/// planner, and the direct planner (no sensing: the cost of the swept checks alone;
/// its flight ends at the first contact).
fn moving_episode(c: &mut Criterion) {
    let (world, start, goal) = field(20, ShapeMix::EVEN, 5);
    let spec = FieldSpec { count: 20, ..field_spec(goal.position.x, start, goal) };
    let motion = FieldMotion { speed: (0.5, 1.5), heading: (0.0, std::f64::consts::TAU), bounce: true };
    let motions = motion.motions(&spec, world.obstacles(), 9).expect("motions");
    let moving = World::moving(world.obstacles().to_vec(), motions).expect("a moving world");
    let config = |planner, stepping| FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
        sensor: SensorConfig::forward(30.0),
        sensor_rate: 20.0,
        planner,
        max_time: None,
        stepping,
    };
    let online = PlannerChoice::Online(OnlineConfig::default());
    let direct = PlannerChoice::Direct;
    let mut group = c.benchmark_group("episode_20_obstacles");
    for (name, w, planner, stepping) in [
        ("online_static_events", &world, online.clone(), Stepping::Events),
        ("online_static_ticks", &world, online.clone(), Stepping::Ticks),
        ("online_moving_events", &moving, online.clone(), Stepping::Events),
        ("online_moving_ticks", &moving, online, Stepping::Ticks),
        ("direct_static_events", &world, direct.clone(), Stepping::Events),
        ("direct_static_ticks", &world, direct.clone(), Stepping::Ticks),
        ("direct_moving_events", &moving, direct.clone(), Stepping::Events),
        ("direct_moving_ticks", &moving, direct, Stepping::Ticks),
    ] {
        // Episodes differ in length (the direct flight ends at its first contact):
        // print their ticks, so that costs can be compared per tick.
        let log =
            fly(w, start, goal, config(planner.clone(), stepping), &mut ChaCha8Rng::seed_from_u64(1)).expect("flies");
        eprintln!("{name}: {:?} after {:.0} ticks", log.outcome, log.metrics.flight_time * 20.0);
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut rng = ChaCha8Rng::seed_from_u64(1);
                fly(w, start, goal, config(planner.clone(), stepping), &mut rng).map(|l| l.metrics.flown_length)
            })
        });
    }
    group.finish();
}

/// A track of `n` noisy detections around an obstacle of radius 5 m: a fan sensor's
/// view of it over many laps of circling.
fn long_track(n: usize) -> TrackPoints {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut track = TrackPoints::new();
    for i in 0..n {
        let a = (i as f64 * 0.37) % std::f64::consts::TAU;
        let r = 5.0 + rng.random_range(-1.0..1.0);
        track.push(DVec2::new(40.0 + r * a.cos(), 3.0 + r * a.sin()));
    }
    track
}

fn estimate_long_track(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimate_long_track");
    for n in [100usize, 10_000, 100_000] {
        let track = long_track(n);
        for fit in [Fit::None, Fit::LeastSquares] {
            let config = EstimatorConfig { fit, ..EstimatorConfig::default() };
            let seen = Sighting { points: &track, k: 3, position: DVec2::new(20.0, 0.0), heading: DVec2::X };
            group.bench_with_input(BenchmarkId::new(fit.to_string(), n), &seen, |b, seen| {
                b.iter(|| estimate(&config, black_box(seen), 5.0, 2.0).circle.radius)
            });
        }
    }
    group.finish();
}

criterion_group!(benches, known_map, replan, episode, moving_episode, estimate_long_track);
criterion_main!(benches);
