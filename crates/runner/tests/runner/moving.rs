//! Moving obstacles end to end: 500 straight-line encounters flown by `direct` (one
//! moving circle crossing the path at a random speed and angle), their
//! `min_clearance` and outcome against the closed-form closest approach; `runner fly`
//! prints the same rows.

use std::path::Path;
use std::process::Command;

use runner::config::Experiment;

const ENCOUNTERS: &str = r#"name = "encounters"
description = "one moving circle crossing a straight flight"
seeds = { count = 500 }

[scene]
start = [0.0, 0.0, 0.0]
goal = [100.0, 0.0, 0.0]

[scene.field]
count = 1
region = [[20.0, -40.0], [80.0, 40.0]]
shapes = { circle = 1.0, rectangle = 0.0, convex = 0.0, l_shape = 0.0, u_shape = 0.0 }
size = [1.0, 5.0]
speed = [0.0, 3.0]

[[planners]]
name = "direct"
kind = "direct"
"#;

fn rows(csv: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(csv).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader.records().map(|r| header.iter().cloned().zip(r.unwrap().iter().map(String::from)).collect()).collect()
}

#[test]
fn straight_encounters_match_the_analytic_closest_approach() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("encounters.toml");
    std::fs::write(&file, ENCOUNTERS).unwrap();
    let out = dir.path().join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_runner"))
        .arg(&file)
        .args(["--no-progress", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    let experiment = Experiment::load(&file).unwrap();
    let rows = rows(&out.join("episodes.csv"));
    assert_eq!(rows.len(), 500);
    let (mut collisions, mut near, mut referenced) = (0, 0, 0);
    for row in &rows {
        let seed: u64 = row["seed"].parse().unwrap();
        let world = runner::scene::world(&experiment, &experiment.cells[0], seed, true).unwrap();
        let id = sensor::ObstacleId(0);
        let sensor::Footprint::Circle(c) = world.obstacle(id).footprint() else { panic!("a circle") };
        let u = world.motion(id).velocity(0.0);
        // Relative position p0 + w t over the flight's 50 s.
        let (p0, w, duration) = (-c.center, geometry::DVec2::new(2.0, 0.0) - u, 50.0);
        let t = (-p0.dot(w) / w.length_squared()).clamp(0.0, duration);
        let approach = (p0 + w * t).length() - c.radius;
        let reported: f64 = row["min_clearance"].parse().unwrap();
        let speed: f64 = row["obstacle_speed"].parse().unwrap();
        assert!((speed - u.length()).abs() < 1e-12);
        if approach < 0.0 {
            assert_eq!(row["outcome"], "collision", "seed {seed}: approach {approach}");
            assert!(reported < sensor::CONTACT_EPS, "seed {seed}: {reported}");
            collisions += 1;
        } else {
            assert_eq!(row["outcome"], "success", "seed {seed}: approach {approach}");
            assert!((reported - approach).abs() < 1e-6, "seed {seed}: {reported} against {approach}");
            near += usize::from(approach < 2.0);
        }
        referenced += usize::from(!row["known_length"].is_empty());
    }
    println!(
        "500 encounters: {collisions} collisions, {near} passes within 2 m; a clairvoyant reference in {referenced}"
    );
    assert!(collisions > 20 && near > 20, "the encounters test both outcomes");
    assert!(referenced >= 400, "the clairvoyant reference of a moving scene is found in most encounters");
    // `runner fly` prints the rows.
    for seed in [0, 7, 123] {
        let o = Command::new(env!("CARGO_BIN_EXE_runner"))
            .arg("fly")
            .arg(&file)
            .args(["--seed", &seed.to_string()])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8(o.stdout).unwrap();
        let row = rows.iter().find(|r| r["seed"] == seed.to_string()).unwrap();
        for (k, v) in row {
            assert!(text.lines().any(|l| l == format!("{k}={v}")), "seed {seed}: {k}={v} not in\n{text}");
        }
    }
}

/// Regression (issue 28): at r = 9 m and 4.5 m `vo`'s straight candidate was 1.4e-17
/// 1/m, flown as an arc of radius 7e16 m through its far centre: 114 of these 120
/// episodes had a tick that moved the vehicle more than its step, by up to 2.07 m,
/// and some reported collisions with an obstacle 13 m away. Every tick of every
/// episode must move the vehicle at most `v dt (1 + 1e-9)`.
#[test]
fn vo_never_jumps_at_turning_radii_whose_curvature_grid_rounds() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/moving.toml")).unwrap();
    assert!(text.contains("turn_radius = 5.0\n"));
    let dir = tempfile::tempdir().unwrap();
    let (mut episodes, mut ticks) = (0, 0);
    for r in ["9.0", "4.5"] {
        let file = dir.path().join(format!("moving_r{r}.toml"));
        std::fs::write(&file, text.replace("turn_radius = 5.0\n", &format!("turn_radius = {r}\n"))).unwrap();
        let experiment = Experiment::load(&file).unwrap();
        // Six cells: one of each encounter, at a moving obstacle's speed.
        for cell in [2, 10, 18, 26, 34, 37] {
            let c = &experiment.cells[cell];
            assert!(c.obstacle_speed.is_some_and(|s| s > 0.0), "cell {cell} moves");
            let planner = c.planners.iter().position(|p| p.name == "vo, fan").unwrap();
            let step = c.vehicle.speed / c.sensor_rate;
            for seed in 0..10 {
                let id = runner::sweep::EpisodeId { id: 0, cell, planner, seed };
                let replay = runner::replay::replay(&experiment, id, true, None).unwrap();
                let mut last = experiment.start.position;
                for t in &replay.ticks {
                    let moved = t.pose.position.distance(last);
                    assert!(
                        moved <= step * (1.0 + 1e-9),
                        "r = {r}, cell {cell}, seed {seed}: {moved} m in the tick to t = {}",
                        t.time
                    );
                    last = t.pose.position;
                }
                let end = replay.episode.log.end.position.distance(last);
                assert!(end <= step * (1.0 + 1e-9), "r = {r}, cell {cell}, seed {seed}: {end} m to the end");
                episodes += 1;
                ticks += replay.ticks.len();
            }
        }
    }
    println!("{episodes} vo episodes at r = 9 and 4.5 m, {ticks} ticks: none moves more than v dt (1 + 1e-9)");
}
