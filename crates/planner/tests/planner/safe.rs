//! The `safe` planner's guarantee: in a static world, with the visible region and an
//! exact sensor, it never collides, and every path it commits is truly free (checked
//! against the true world at each commitment). The broken variant that accepts its
//! loiters unchecked must fail the same check. And what leaving a loiter circled in
//! vain gains: more flights reach the goal than with the variant that never does.
//!
//! CI flies `EPISODES` episodes; the full 10,000 are `cargo test --release -p planner
//! --test planner safe -- --ignored` (their result is in the README).

use geometry::{Circle, DVec2, Pose};
use planner::describe::Problem;
use planner::{Flight, FlightSetup, Outcome, SafeKeys, SafePlanner, Stepping, Vehicle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{FieldSpec, SensorConfig, ShapeMix, World};

/// Episodes in the CI run.
const EPISODES: u64 = 150;

/// A random static scene: a mixed field (U pockets and thin walls included) between a
/// start and a goal 80 m apart, the start's launch disc clear.
fn scene(rng: &mut ChaCha8Rng, r: f64, launch: f64) -> (World, Pose, Pose) {
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(80.0, rng.random_range(-10.0..10.0), 0.0));
    let spec = FieldSpec {
        count: rng.random_range(0..40),
        region: (DVec2::new(5.0, -25.0), DVec2::new(75.0, 25.0)),
        shapes: ShapeMix { circle: 1.0, rectangle: 1.0, convex: 1.0, l_shape: 1.0, u_shape: 1.0 },
        size: (0.5, rng.random_range(1.0..5.0)),
        rotate: true,
        keep_out: vec![Circle::new(start.position, launch), Circle::new(goal.position, r + 2.0)],
        min_gap: rng.random_range(0.0..3.0),
        max_attempts: 200,
    };
    let mut obstacles = spec.generate(rng.random()).map(|w| w.obstacles().to_vec()).unwrap_or_default();
    // Thin walls, 0.1 m thick.
    for _ in 0..rng.random_range(0..3) {
        let c = DVec2::new(rng.random_range(20.0..70.0), rng.random_range(-20.0..20.0));
        if c.length() > launch + 6.0 {
            obstacles.push(
                sensor::Obstacle::rectangle(c, 0.1, rng.random_range(3.0..12.0), rng.random_range(0.0..3.2)).unwrap(),
            );
        }
    }
    (World::new(obstacles), start, goal)
}

/// Whether `path` keeps more than `margin` from every obstacle of `world`.
fn truly_free(world: &World, path: &geometry::Path, margin: f64) -> bool {
    path.segments().iter().all(|s| world.segment_clearance(s).is_none_or(|(_, c)| c > margin))
}

/// The planner as built, or one of the variants the tests compare it with.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Variant {
    Safe,
    /// Deliberately broken: every loiter accepted unchecked.
    UncheckedLoiters,
    /// Never leaves a loiter circled in vain.
    NoExploring,
}

/// Flies `episodes` random episodes on every core; returns (collisions, commitments
/// not truly free, successes).
fn fly(episodes: u64, variant: Variant) -> (u64, u64, u64) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get() as u64);
    std::thread::scope(|scope| {
        let parts: Vec<_> = (0..threads)
            .map(|t| scope.spawn(move || fly_seeds((t..episodes).step_by(threads as usize), variant)))
            .collect();
        parts.into_iter().map(|p| p.join().unwrap()).fold((0, 0, 0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2))
    })
}

/// [`fly`] over some seeds.
fn fly_seeds(seeds: impl Iterator<Item = u64>, variant: Variant) -> (u64, u64, u64) {
    let (mut collisions, mut unfree, mut successes) = (0, 0, 0);
    for seed in seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5AFE_0000 + seed);
        let r = if rng.random_bool(0.5) { 3.0 } else { 8.0 };
        let keys = SafeKeys { launch_radius: None, ..SafeKeys::default() };
        let launch = 2.0 * r + keys.clearance + 2.0 * keys.resolution;
        let (world, start, goal) = scene(&mut rng, r, launch);
        if world.containing(goal.position).is_some() {
            continue;
        }
        let vehicle = Vehicle { speed: 2.0, turn_radius: r, body_radius: 0.0 };
        let sensor = SensorConfig { rays: 31, field_of_view: 2.0943951023931953, ..SensorConfig::forward(20.0) };
        let problem = Problem { world: &world, vehicle, sensor, start, goal };
        let planner = match variant {
            Variant::Safe => SafePlanner::new(keys, &problem),
            Variant::UncheckedLoiters => SafePlanner::new(keys, &problem).with_unchecked_loiters(),
            Variant::NoExploring => SafePlanner::new(keys, &problem).without_exploring(),
        };
        let setup =
            FlightSetup { vehicle, sensor, sensor_rate: 10.0, max_time: Some(120.0), stepping: Stepping::Ticks };
        let mut flight = Flight::with_planner(&world, start, goal, setup, planner).unwrap();
        let mut checked_at = f64::NAN;
        let outcome = loop {
            if let Some((path, t0)) = flight.planner().committed()
                && t0 != checked_at
            {
                checked_at = t0;
                unfree += u64::from(!truly_free(&world, path, 0.0));
            }
            if let Some(o) = flight.step(&mut rng) {
                break o;
            }
        };
        collisions += u64::from(outcome == Outcome::Collision);
        successes += u64::from(outcome == Outcome::Success);
    }
    (collisions, unfree, successes)
}

#[test]
fn never_collides_and_commits_only_free_paths() {
    let (collisions, unfree, successes) = fly(EPISODES, Variant::Safe);
    // What leaving a loiter circled in vain gains, on the same episodes.
    let (_, _, staying) = fly(EPISODES, Variant::NoExploring);
    println!("{EPISODES} episodes: {successes} successes ({staying} never leaving a loiter circled in vain)");
    assert_eq!((collisions, unfree), (0, 0), "{successes} successes");
    assert!(successes > EPISODES / 2, "{successes} of {EPISODES}");
    assert!(successes > staying, "{successes} successes exploring, {staying} staying");
}

#[test]
fn the_broken_variant_is_caught() {
    let (collisions, unfree, _) = fly(60, Variant::UncheckedLoiters);
    println!("unchecked loiters, 60 episodes: {collisions} collisions, {unfree} commitments not free");
    assert!(collisions + unfree > 0, "accepting loiters unchecked went unnoticed");
}

#[test]
#[ignore = "10,000 episodes: run by hand (README)"]
fn ten_thousand_episodes() {
    let (collisions, unfree, successes) = fly(10_000, Variant::Safe);
    println!("10,000 episodes: {collisions} collisions, {unfree} commitments not free, {successes} successes");
    assert_eq!((collisions, unfree), (0, 0));
}
