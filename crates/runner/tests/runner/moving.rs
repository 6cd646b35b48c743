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
