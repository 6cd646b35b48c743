//! Per-tick work allocates nothing: a counting allocator around steady-state ticks.

#![allow(unsafe_code)] // a counting global allocator

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use geometry::{DVec2, Pose};
use planner::{
    BugConfig, BugPlanner, Decision, EstimatorConfig, Flight, FlightConfig, Observation, OnlineConfig, Planner,
    PlannerChoice, Vehicle,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensor::{Obstacle, SensorConfig, World};

struct Counting;

thread_local! {
    // Only this thread's allocations count: other tests run on other threads.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ticks_without_replans_allocate_nothing() {
    // Obstacles beside the route: sensed never (the ray looks ahead), checked every
    // tick by the swept collision and clearance queries.
    let world = World::new(
        (0..20).map(|i| Obstacle::rectangle(DVec2::new(10.0 * i as f64, 15.0), 4.0, 4.0, 0.2).unwrap()).collect(),
    );
    let config = FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.5 },
        sensor: SensorConfig::forward(30.0),
        sensor_rate: 20.0,
        planner: PlannerChoice::Online(OnlineConfig {
            estimator: EstimatorConfig::default(),
            ..OnlineConfig::default()
        }),
        max_time: None,
        stepping: Default::default(),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut flight = Flight::new(&world, Pose::new(0.0, 0.0, 0.0), Pose::new(200.0, 0.0, 0.0), config).unwrap();
    flight.step(&mut rng);
    COUNTING.with(|c| c.set(true));
    let mut ticks = 0;
    while flight.step(&mut rng).is_none() && ticks < 1500 {
        ticks += 1;
    }
    COUNTING.with(|c| c.set(false));
    let allocations = ALLOCATIONS.with(Cell::get);
    assert!(ticks > 1000, "{ticks} ticks");
    assert_eq!(allocations, 0, "{allocations} allocations in {ticks} ticks");
}

#[test]
fn boundary_following_ticks_allocate_nothing() {
    // A wall across the way, 200 m long: bug follows it (steering every tick, with the
    // safety filter over its remembered hits) for hundreds of ticks. The flight's own
    // log grows by a piece every steering tick (amortised), so the planner is asked
    // apart: a second `BugPlanner` fed each tick's pose and readings, its `tick` alone
    // counted once its memory ring and buffers are warm.
    let world = World::new(vec![Obstacle::rectangle(DVec2::new(40.0, 0.0), 2.0, 200.0, 0.0).unwrap()]);
    let sensor = SensorConfig { rays: 31, field_of_view: 2.0943951023931953, ..SensorConfig::forward(30.0) };
    let config = FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
        sensor,
        sensor_rate: 20.0,
        planner: PlannerChoice::Bug(BugConfig::default()),
        max_time: None,
        stepping: Default::default(),
    };
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(80.0, 0.0, 0.0));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut flight = Flight::new(&world, start, goal, config).unwrap();
    let mut bug = BugPlanner::new(BugConfig::default(), 5.0, &sensor);
    let _ = bug.begin(start, goal);
    let (mut steering, mut counted) = (0, 0);
    for tick in 0..1000 {
        assert!(flight.step(&mut rng).is_none(), "the flight ended early");
        let observation = Observation {
            time: f64::from(tick) * 0.05,
            pose: flight.pose(),
            hits: flight.readings(),
            turn_flown: None,
            visible: None,
        };
        COUNTING.with(|c| c.set(tick >= 600));
        let decision = bug.tick(&observation);
        COUNTING.with(|c| c.set(false));
        if tick >= 600 {
            counted += 1;
            steering += usize::from(matches!(decision, Decision::Steer(_)));
        }
    }
    let allocations = ALLOCATIONS.with(Cell::get);
    assert!(steering > 300, "{steering} of {counted} ticks steered");
    assert_eq!(allocations, 0, "{allocations} allocations in {counted} ticks");
}
