//! A planner written outside the workspace and run from an experiment file by the
//! runner's library API: "swerve", which flies the obstacle-free Dubins path, steers
//! away at the full rate while its ray sees something within `near` metres, and
//! re-aims at the goal once the ray has been clear for a second.
//!
//! The whole of it: the planner (the [`Planner`] trait), its configuration (any serde
//! type that deserialises and serialises: here `near`, a key of the planner's table), its
//! description (name,
//! keys, needs) and build function (the [`Kind`] trait), and one line that registers
//! it: `Registry::new().with::<Swerve>()`.
//!
//! Run: `cargo run --release -p runner --example custom_planner [-- FILE [OUT]]` (by
//! default `crates/runner/examples/swerve.toml` into `/tmp/swerve`: every file of a
//! run, and a summary line per planner). `cargo test --release -p runner --example
//! custom_planner` checks that its rows are the planner flown directly.

use std::path::Path;

use geometry::{DubinsPath, Pose};
use planner::describe::{Description, FIELD_OF_VIEW, Key, Kind, Needs, Problem, RAYS};
use planner::{Begin, Counters, Decision, Observation, Planner};
use runner::config::Experiment;
use runner::registry::Registry;
use serde::{Deserialize, Serialize};

/// Swerve's parameters: its own keys in a planner's table.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
struct SwerveConfig {
    /// Hits closer than this make it swerve, metres.
    near: f64,
}

impl Default for SwerveConfig {
    fn default() -> Self {
        SwerveConfig { near: 12.0 }
    }
}

/// The planner's state for one episode.
struct Swerve {
    config: SwerveConfig,
    turn_radius: f64,
    goal: Pose,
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
        if let Some(r) = o.hits.iter().find(|r| r.hit.distance <= self.config.near) {
            self.counters.detections += 1;
            self.last_blocked = Some(o.time);
            // Away from the side the obstacle's surface faces: the hit normal.
            let side = o.pose.direction().perp_dot(r.hit.normal);
            return Decision::Steer(if side >= 0.0 { 1.0 } else { -1.0 } / self.turn_radius);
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

impl Kind for Swerve {
    type Config = SwerveConfig;
    const DESCRIPTION: Description = Description {
        name: "swerve",
        summary: "the Dubins path, a full-rate turn away from anything within `near`",
        keys: &[RAYS, FIELD_OF_VIEW, Key { name: "near", unit: "m", what: "hits this close make it swerve" }],
        needs: Needs { senses: true, knows_map: false, range_rates: false, moving: true },
    };

    fn validate(config: &SwerveConfig, sensor: &sensor::SensorConfig) -> Result<(), String> {
        if !(config.near > 0.0 && config.near <= sensor.range) {
            return Err(format!("near must be in (0, sensor range = {}], got {}", sensor.range, config.near));
        }
        Ok(())
    }

    fn build<'w>(config: &SwerveConfig, problem: &Problem<'w>) -> Box<dyn Planner + 'w> {
        Box::new(Swerve {
            config: *config,
            turn_radius: problem.vehicle.turn_radius,
            goal: problem.goal,
            last_blocked: None,
            counters: Counters::default(),
        })
    }
}

/// The registry with swerve: the one line that makes it a kind of experiment files.
fn registry() -> Registry {
    Registry::new().with::<Swerve>()
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let default = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/swerve.toml");
    let file = args.first().map_or(default, Into::into);
    let out = Path::new(args.get(1).map_or("/tmp/swerve", String::as_str)).to_path_buf();
    let experiment = Experiment::load_with(&file, &registry())?;
    // The whole run into `out`, as `runner FILE --out OUT` makes it.
    let options = runner::run::RunOptions {
        out: out.clone(),
        threads: None,
        resume: false,
        shard: None,
        progress: &|_| {},
        notice: &|m| eprintln!("{m}"),
    };
    let finished = runner::run::run(&experiment, &options)?;
    for (p, name) in experiment.planner_names().iter().enumerate() {
        let (mut n, mut ok) = (0, 0);
        for cell in &finished.totals.groups {
            n += cell[p].count;
            ok += cell[p].successes;
        }
        println!("{name}: {ok} of {n} episodes reach the goal");
    }
    println!("-> {}", out.join("episodes.csv").display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use planner::{Flight, fly_planner};

    use super::*;

    /// Every row the runner writes for swerve is the planner flown directly, by hand,
    /// on the same scene with the same sensor noise stream.
    #[test]
    fn the_runner_flies_swerve_as_it_flies_itself() {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/swerve.toml");
        let experiment = Experiment::load_with(&file, &registry()).unwrap();
        let mut flown = 0;
        for id in runner::sweep::episodes(&experiment).filter(|e| e.planner == 0) {
            let row = runner::sweep::run_episode(&experiment, id).unwrap().record;
            let cell = &experiment.cells[id.cell];
            let world = runner::scene::world(&experiment, cell, id.seed, true).unwrap();
            let config = cell.flight(id.planner);
            let problem = Problem {
                world: &world,
                vehicle: config.vehicle,
                sensor: config.sensor,
                start: experiment.start,
                goal: experiment.goal,
            };
            let own = Swerve::build(&SwerveConfig { near: 12.0 }, &problem);
            let flight = Flight::with_planner(&world, experiment.start, experiment.goal, config.setup(), own).unwrap();
            let mut rng = runner::sweep::episode_rng(&experiment, id);
            let log = fly_planner(flight, &mut rng, |_| {}).unwrap().0;
            assert_eq!(row.outcome, log.outcome, "seed {}", id.seed);
            assert_eq!(row.flown_length.0.to_bits(), log.metrics.flown_length.to_bits(), "seed {}", id.seed);
            assert_eq!((row.replans, row.detections), (log.metrics.replans, log.metrics.detections));
            assert_eq!(row.min_clearance.0.to_bits(), log.metrics.min_clearance.to_bits());
            // Every piece it flew turns no tighter than the vehicle can.
            for s in log.flown_path(experiment.start.heading).segments() {
                if let geometry::Segment::Arc(a) = s {
                    assert!(
                        a.circle.radius >= config.vehicle.turn_radius - 1e-9,
                        "an arc of radius {}",
                        a.circle.radius
                    );
                }
            }
            flown += 1;
        }
        assert_eq!(flown, 10);
    }

    /// Its keys are checked like a built-in kind's: a foreign one, a misspelt one, a
    /// value of the wrong type and one out of range.
    #[test]
    fn bad_keys_name_their_line() {
        let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/swerve.toml")).unwrap();
        let path = Path::new("swerve.toml");
        let line = text.lines().position(|l| l == "near = 12.0").unwrap() + 1;
        let e = Experiment::parse_with(path, &text.replace("near = 12.0", "nearr = 12.0"), &registry()).unwrap_err();
        assert_eq!((e.field.as_deref(), e.line), (Some("planners[0].nearr"), Some(line)), "{e}");
        assert!(e.message.contains("nearr is not a key of any planner kind, not of kind \"swerve\""), "{e}");
        let e = Experiment::parse_with(path, &text.replace("near = 12.0", "standoff = 2.0"), &registry()).unwrap_err();
        assert_eq!((e.field.as_deref(), e.line), (Some("planners[0].standoff"), Some(line)), "{e}");
        assert!(e.message.contains("standoff is a key of kind \"bug\""), "{e}");
        let e = Experiment::parse_with(path, &text.replace("near = 12.0", "near = \"far\""), &registry()).unwrap_err();
        assert_eq!((e.field.as_deref(), e.line), (Some("planners[0].near"), Some(line)), "{e}");
        assert!(e.message.contains("invalid type: string \"far\", expected f64"), "{e}");
        let e = Experiment::parse_with(path, &text.replace("near = 12.0", "near = 99.0"), &registry()).unwrap_err();
        assert!(e.to_string().contains("near must be in (0, sensor range = 30], got 99"), "{e}");
        // Without the registration the kind is unknown.
        let e = Experiment::parse(path, &text).unwrap_err();
        assert!(e.message.contains("unknown planner kind \"swerve\""), "{e}");
    }
}
