//! The baselines on hand-made scenes they must pass: a wall across the way (both, at
//! r = 3 and 8 m), a gap behind a baffle that a vehicle fits through at r = 3 m but not
//! at r = 8 m, where it must go round (both, at both radii), and a channel with a side
//! gap that needs a 135-degree turn (grid at r = 3 m). Every piece they fly and every
//! path they hand the flight loop turns no tighter than r.

use geometry::{DVec2, Pose, Segment};
use planner::{BugConfig, FlightConfig, FlightLog, GridConfig, HybridConfig, Outcome, PlannerChoice, Vehicle, fly};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensor::{Obstacle, SensorConfig, World};

fn fan() -> SensorConfig {
    SensorConfig { rays: 31, field_of_view: 2.0 * std::f64::consts::FRAC_PI_3, ..SensorConfig::forward(30.0) }
}

fn config(turn_radius: f64, planner: PlannerChoice) -> FlightConfig {
    FlightConfig {
        vehicle: Vehicle { speed: 2.0, turn_radius, body_radius: 0.0 },
        sensor: fan(),
        sensor_rate: 20.0,
        planner,
        max_time: None,
        stepping: Default::default(),
    }
}

fn baselines() -> [(&'static str, PlannerChoice); 2] {
    [("bug", PlannerChoice::Bug(BugConfig::default())), ("grid", PlannerChoice::Grid(GridConfig::default()))]
}

/// No arc flown or planned is tighter than `r`.
fn assert_curvature(name: &str, log: &FlightLog, r: f64) {
    let arcs = log
        .flown_path(0.0)
        .segments()
        .to_vec()
        .into_iter()
        .chain(log.plans.iter().flat_map(|p| p.path.segments().to_vec()));
    for s in arcs {
        if let Segment::Arc(a) = s {
            assert!(a.circle.radius >= r * (1.0 - 1e-12), "{name}: an arc of radius {} < {r}", a.circle.radius);
        }
    }
}

fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Obstacle {
    Obstacle::rectangle(DVec2::new((x0 + x1) / 2.0, (y0 + y1) / 2.0), x1 - x0, y1 - y0, 0.0).unwrap()
}

#[test]
fn every_baseline_goes_round_a_wall() {
    let world = World::new(vec![rectangle(59.0, -15.0, 61.0, 15.0)]);
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, 0.0, 0.0));
    for r in [3.0, 8.0] {
        for (name, choice) in baselines() {
            let log = fly(&world, start, goal, config(r, choice), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
            assert_eq!(log.outcome, Outcome::Success, "{name} at r = {r}: {:?}", log.metrics);
            assert_curvature(name, &log, r);
            println!("wall, r = {r}: {name} flew {:.1} m, {} replans", log.metrics.flown_length, log.metrics.replans);
        }
    }
}

/// A wall 8 m thick across the way (x = 58..66 m, y = ±`half_length`) with a 5 m gap
/// on the start-goal line (|y| < 2.5 m), and 5 m in front of it a 12 m baffle (x =
/// 51..53 m, |y| < 6 m) that hides the gap. Keeping 2 m from everything, the way
/// through comes over the baffle's end, down the 1 m lane left between the baffle's and
/// the wall's clearance, and turns into the gap's 1 m lane: a quarter turn that fits at
/// r = 3 m and not at r = 8 m, where the way is round an end of the wall. Everything
/// that decides it is in plain view of a forward fan: nothing is hidden behind the gap.
fn baffled_gap(half_length: f64) -> (World, Pose, Pose) {
    let world = World::new(vec![
        rectangle(58.0, 2.5, 66.0, half_length),
        rectangle(58.0, -half_length, 66.0, -2.5),
        rectangle(51.0, -6.0, 53.0, 6.0),
    ]);
    (world, Pose::new(0.0, 0.0, 0.0), Pose::new(130.0, 0.0, 0.0))
}

/// Whether the flight crossed the wall (x = 58..66 m) through the gap.
fn through_gap(log: &FlightLog) -> bool {
    log.flown_path(0.0).sample(0.05).any(|p| (58.0..=66.0).contains(&p.position.x) && p.position.y.abs() < 2.5)
}

/// Hybrid A* on the true map, fine enough to stand for the geometry: 0.1 m cells, 144
/// headings, 3 million nodes.
fn fine_reference(clearance: f64) -> PlannerChoice {
    let search = HybridConfig { node_limit: 3_000_000, heading_bins: 144 };
    PlannerChoice::KnownGrid(GridConfig { resolution: 0.1, clearance, search, ..GridConfig::default() })
}

#[test]
fn a_baffled_gap_is_taken_at_r_3_and_flown_round_at_r_8() {
    // The scene's claim, on the true map: through at r = 3 m keeping 2 m; at r = 8 m
    // no way through keeping 2 m (with the wall closed off to ±90 m, so that the
    // search can only go through, it finds nothing in 3 million nodes). Keeping only
    // 1.5 m there is one at r = 8 m: over the baffle's corner at 1.6 m and into the
    // gap at a slant (found once the reference checked clearance on the true shapes;
    // the raster it had inflated by up to 2.35 m hid it).
    let (world, start, goal) = baffled_gap(40.0);
    let log = fly(&world, start, goal, config(3.0, fine_reference(2.0)), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert_eq!(log.outcome, Outcome::Success, "reference at r = 3: {:?}", log.metrics);
    assert!(through_gap(&log) && log.metrics.min_clearance >= 2.0, "reference at r = 3: {:?}", log.metrics);
    println!("baffled gap, r = 3: the reference flew {:.1} m through the gap", log.metrics.flown_length);
    let (closed, start, goal) = baffled_gap(90.0);
    let log = fly(&closed, start, goal, config(8.0, fine_reference(2.0)), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(!through_gap(&log) && log.outcome != Outcome::Success, "reference at r = 8: {:?}", log.metrics);
    println!("baffled gap, r = 8, way round closed: the reference finds no way through keeping 2 m");
    // Both baselines keep 2 m (grid's default clearance; bug's standoff set to match);
    // grid searches up to 60,000 nodes, as in the channel test below.
    let search = HybridConfig { node_limit: 60_000, ..HybridConfig::default() };
    let choices = [
        ("bug", PlannerChoice::Bug(BugConfig { standoff: 2.0, ..BugConfig::default() })),
        ("grid", PlannerChoice::Grid(GridConfig { search, ..GridConfig::default() })),
    ];
    for r in [3.0, 8.0] {
        for (name, choice) in &choices {
            let log = fly(&world, start, goal, config(r, choice.clone()), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
            assert_eq!(log.outcome, Outcome::Success, "{name} at r = {r}: {:?}", log.metrics);
            assert_curvature(name, &log, r);
            let through = through_gap(&log);
            if r > 5.0 {
                assert!(!through, "{name} at r = 8 cannot have passed through the gap");
            } else if *name == "grid" {
                assert!(through, "grid at r = 3 should take the gap ({:.1} m)", log.metrics.flown_length);
            }
            // bug at r = 3 m goes round as well: it leaves a boundary only for the Dubins
            // path to the goal, and its 30-degree approach passes the short baffle's end
            // 3-4 m off, where the wall behind is the nearer boundary (README).
            println!(
                "baffled gap, r = {r}: {name} flew {:.1} m, {} replans, {:.2} m clearance (through the gap: {through})",
                log.metrics.flown_length, log.metrics.replans, log.metrics.min_clearance
            );
        }
    }
    // Measured, not asserted: the same flights from starts moved ±1 m sideways and
    // turned ±0.05 rad (the README's robustness line).
    for (dy, dh) in [-1.0, -0.5, 0.5, 1.0].into_iter().flat_map(|dy| [(dy, -0.05), (dy, 0.05)]) {
        let moved = Pose::new(0.0, dy, dh);
        let mut line = format!("baffled gap, start moved ({dy}, {dh} rad):");
        for r in [3.0, 8.0] {
            for (name, choice) in &choices {
                let log =
                    fly(&world, moved, goal, config(r, choice.clone()), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
                let way = if through_gap(&log) { "through" } else { "round" };
                line += &format!(" {name} r={r} {:?} {way} {:.1} m;", log.outcome, log.metrics.flown_length);
            }
        }
        println!("{line}");
    }
}

/// A channel 12 m wide along +x (walls at y = ±6..8 from x = -10 to 150) with a 7 m gap
/// in its north wall at x = 48..55, and behind the gap a corridor (5 m between its
/// walls) leading away at 135 degrees: to take it the vehicle must turn 135 degrees
/// inside the channel, which needs r (1 - cos 135°) = 1.7 r of width: 5.1 m at
/// r = 3 m, 13.7 m at r = 8 m (the channel leaves 10 m beside a 1 m clearance). The goal is beyond the corridor, heading north.
fn channel() -> (World, Pose, Pose) {
    let dir = DVec2::new(-1.0, 1.0).normalize();
    let normal = dir.perp();
    let mouth = DVec2::new(51.5, 8.0);
    let corridor_wall = |offset: f64| {
        let c = mouth + 12.0 * dir + offset * normal;
        Obstacle::rectangle(c, 24.0, 2.0, 3.0 * std::f64::consts::FRAC_PI_4).unwrap()
    };
    let world = World::new(vec![
        rectangle(-10.0, 6.0, 48.0, 8.0),
        rectangle(55.0, 6.0, 150.0, 8.0),
        rectangle(-10.0, -8.0, 150.0, -6.0),
        corridor_wall(3.5),
        corridor_wall(-3.5),
    ]);
    (world, Pose::new(0.0, 0.0, 0.0), Pose::new(25.0, 50.0, std::f64::consts::FRAC_PI_2))
}

#[test]
fn grid_takes_a_sharp_gap_at_r_3() {
    // At r = 8 m this scene is not a test: the planner goes through the gap heading
    // north-east (the scene does not close that side) and meets the end of a corridor
    // wall it saw too late (README, known limitations). The baffled gap above is the
    // r = 3 / r = 8 test.
    let (world, start, goal) = channel();
    let search = HybridConfig { node_limit: 60_000, ..HybridConfig::default() };
    let choice = PlannerChoice::Grid(GridConfig { clearance: 1.0, search, ..GridConfig::default() });
    let log = fly(&world, start, goal, config(3.0, choice), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert_eq!(log.outcome, Outcome::Success, "r = 3: {:?}", log.metrics);
    let through = log.flown_path(0.0).sample(0.5).all(|p| p.position.x < 100.0);
    assert!(through, "r = 3 should leave the channel by the gap");
    assert_curvature("grid", &log, 3.0);
    println!("channel: grid flew {:.1} m at r = 3 through the gap", log.metrics.flown_length);
}

/// The hybrid A* reference against an exact optimum: on round obstacles whose
/// clearance-inflated discs are at least r wide, the tangent graph is the shortest path
/// keeping the clearance. The reference keeps the clearance on the true shapes, so it
/// can never be shorter, and its search is to come within 1% of it (it searches a
/// lattice of 5° headings and primitives of one length, so not to within round-off).
#[test]
fn known_grid_is_within_one_percent_of_the_exact_optimum_on_round_obstacles() {
    use planner::{Begin, KnownPlanner, Planner, TangentGraph};
    let mut rng = ChaCha8Rng::seed_from_u64(26);
    let (clearance, r) = (2.0, 5.0);
    let mut worst: f64 = 1.0;
    let mut scenes = 0;
    while scenes < 24 {
        use rand::Rng;
        let count = rng.random_range(1..=5);
        let discs: Vec<(DVec2, f64)> = (0..count)
            .map(|_| {
                (DVec2::new(rng.random_range(25.0..95.0), rng.random_range(-12.0..12.0)), rng.random_range(3.0..7.0))
            })
            .collect();
        let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, rng.random_range(-10.0..10.0), 0.0));
        let world = World::new(discs.iter().map(|&(c, radius)| Obstacle::circle(c, radius).unwrap()).collect());
        let inflated: Vec<geometry::Circle> =
            discs.iter().map(|&(c, radius)| geometry::Circle::new(c, radius + clearance)).collect();
        // Scenes where start or goal is within an inflated disc have no path to compare.
        if inflated
            .iter()
            .any(|c| c.center.distance(start.position) <= c.radius || c.center.distance(goal.position) <= c.radius)
        {
            continue;
        }
        let Ok(optimum) = TangentGraph::new().plan(start, goal, r, &inflated) else { continue };
        let config = GridConfig {
            clearance,
            search: HybridConfig { node_limit: 400_000, ..HybridConfig::default() },
            ..GridConfig::default()
        };
        let Begin::Follow(path) = KnownPlanner::on_grid(&world, config, r, start, goal).begin(start, goal) else {
            panic!("scene {scenes}: the reference found no path; the optimum is {:.2} m", optimum.length());
        };
        for s in path.segments() {
            let (_, d) = world.segment_clearance(s).unwrap();
            assert!(d >= clearance, "scene {scenes}: a piece {d} m from an obstacle");
        }
        let ratio = path.length() / optimum.length();
        assert!(ratio >= 1.0 - 1e-9, "scene {scenes}: {} below the optimum {}", path.length(), optimum.length());
        assert!(ratio <= 1.01, "scene {scenes}: {} is {ratio} times the optimum {}", path.length(), optimum.length());
        worst = worst.max(ratio);
        scenes += 1;
    }
    println!("known-grid against the tangent-graph optimum, 24 scenes of 1-5 discs: worst {worst:.5}");
}

/// `known_grid`'s default node limit is the lattice's size, not the replanner's 4,000:
/// in a dense forest (200 trees of 0.3-1 m in 120 x 40 m, r = 4 m) the default finds a
/// path where 4,000 poses do not, and a limit of 0 is refused for `grid` only.
#[test]
fn known_grids_default_node_limit_is_the_lattice() {
    use planner::{Begin, KnownGridKeys, KnownPlanner, Planner};
    use rand::Rng;
    let defaults: GridConfig = KnownGridKeys::default().into();
    assert_eq!(defaults.search.node_limit, 0);
    assert!(PlannerChoice::from(KnownGridKeys::default()).validate(&fan()).is_ok());
    assert!(PlannerChoice::Grid(defaults).validate(&fan()).is_err());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (start, goal) = (Pose::new(-10.0, 0.0, 0.0), Pose::new(130.0, 0.0, 0.0));
    let mut trees = Vec::new();
    while trees.len() < 200 {
        let c = DVec2::new(rng.random_range(0.0..120.0), rng.random_range(-20.0..20.0));
        if c.distance(start.position) > 8.0 && c.distance(goal.position) > 8.0 {
            trees.push(Obstacle::circle(c, rng.random_range(0.3..1.0)).unwrap());
        }
    }
    let world = World::new(trees);
    let plan = |config: GridConfig| KnownPlanner::on_grid(&world, config, 4.0, start, goal).begin(start, goal);
    let Begin::Follow(path) = plan(defaults) else { panic!("the default limit found no path in the forest") };
    for s in path.segments() {
        assert!(world.segment_clearance(s).unwrap().1 >= defaults.clearance);
    }
    let old = GridConfig { search: HybridConfig { node_limit: 4000, ..defaults.search }, ..defaults };
    assert!(matches!(plan(old), Begin::NoPath), "4,000 poses were enough: the scene does not test the default");
    println!(
        "known_grid in a 200-tree forest: {:.1} m with the lattice's limit, none within 4,000 poses",
        path.length()
    );
}
