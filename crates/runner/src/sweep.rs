//! Running an experiment: episodes in a fixed order with stable ids, in parallel on
//! rayon, written in id order through one streaming writer.

use std::io::Write;

use geometry::{Path, Pose};
use planner::{FlightLog, Metrics, Outcome, TangentGraph, avoidance_circles, fly};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use sensor::World;

use crate::config::{Cell, Experiment};
use crate::scene::{mix, world};
use crate::stats::Running;

/// The columns of `episodes.csv`, SPEC §5's first, then ours.
pub const COLUMNS: [&str; 22] = [
    "experiment",
    "cell",
    "seed",
    "planner",
    "turn_radius",
    "safe_distance",
    "sensor_range",
    "r1",
    "growth",
    "outcome",
    "flown_length",
    "known_length",
    "length_ratio",
    "replans",
    "infeasible_replans",
    "detections",
    "min_clearance",
    "flight_time",
    "compute_us",
    "path_deviation",
    "sweep",
    "fitted_estimates",
];

/// Episodes computed in parallel between two writes; bounds memory.
pub const BATCH: usize = 512;

/// Where an episode sits in the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeId {
    /// Position in the fixed order.
    pub id: u64,
    /// Cell index.
    pub cell: usize,
    /// Planner index within the cell.
    pub planner: usize,
    /// Scene seed.
    pub seed: u64,
}

/// Every episode id in order: cells, then planners, then seeds.
pub fn episodes(experiment: &Experiment) -> impl Iterator<Item = EpisodeId> + '_ {
    let seeds = experiment.file.seeds;
    experiment
        .cells
        .iter()
        .enumerate()
        .flat_map(move |(c, cell)| {
            (0..cell.planners.len()).flat_map(move |p| (0..seeds.count).map(move |s| (c, p, seeds.start + s)))
        })
        .enumerate()
        .map(|(id, (cell, planner, seed))| EpisodeId { id: id as u64, cell, planner, seed })
}

/// One finished episode, as it goes into the CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Which episode.
    pub episode: EpisodeId,
    /// Planner label.
    pub planner: String,
    /// How it ended.
    pub outcome: Outcome,
    /// The flight's metrics.
    pub metrics: Metrics,
    /// Metres (NaN when the known-map planner finds no path).
    pub known_length: f64,
    /// Metres (NaN without a known path).
    pub path_deviation: f64,
    /// Estimates whose core was a circle fit (circumcircle or least squares) rather
    /// than the enclosing circle.
    pub fitted_estimates: u32,
}

impl Row {
    /// Flown over known-map length.
    pub fn length_ratio(&self) -> f64 {
        self.metrics.flown_length / self.known_length
    }
}

/// Formats a number for the CSV: shortest round-trip digits, empty for NaN.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x}")
    }
}

/// The CSV fields of a row.
pub fn record(experiment: &Experiment, row: &Row) -> Vec<String> {
    let cell = &experiment.cells[row.episode.cell];
    let p = &cell.planners[row.episode.planner];
    let online = matches!(p.kind, crate::config::PlannerKind::Online | crate::config::PlannerKind::Fixed);
    let opt = |x: f64| if online { num(x) } else { String::new() };
    vec![
        experiment.file.name.clone(),
        row.episode.cell.to_string(),
        row.episode.seed.to_string(),
        row.planner.clone(),
        num(cell.vehicle.turn_radius),
        opt(p.online.safe_distance),
        num(cell.sensor.range),
        opt(p.online.estimator.r1),
        opt(p.online.estimator.growth),
        row.outcome.name().to_string(),
        num(row.metrics.flown_length),
        num(row.known_length),
        num(row.length_ratio()),
        row.metrics.replans.to_string(),
        row.metrics.infeasible_replans.to_string(),
        row.metrics.detections.to_string(),
        num(row.metrics.min_clearance),
        num(row.metrics.flight_time),
        format!("{:.0}", row.metrics.compute_us),
        num(row.path_deviation),
        cell.sweep.clone(),
        row.fitted_estimates.to_string(),
    ]
}

/// The known-map reference path of a scene for a cell: true obstacles' enclosing
/// circles inflated by the cell's clearance.
pub fn known_path(world: &World, start: Pose, goal: Pose, cell: &Cell) -> Option<Path> {
    let r = cell.vehicle.turn_radius;
    let circles =
        avoidance_circles(world.obstacles().iter().map(|o| o.enclosing_circle()), cell.reference_clearance(), r);
    TangentGraph::new().plan(start, goal, r, &circles).ok()
}

/// The mean distance from the flown path, sampled every 0.5 m, to `reference`.
pub fn path_deviation(log: &FlightLog, start_heading: f64, reference: &Path) -> f64 {
    let flown = log.flown_path(start_heading);
    let mut sum = 0.0;
    let mut n = 0usize;
    for pose in flown.sample(0.5) {
        let d = reference.segments().iter().map(|s| s.distance_to_point(pose.position)).fold(f64::INFINITY, f64::min);
        sum += d;
        n += 1;
    }
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// Flies one episode.
///
/// # Errors
/// A scene variant that cannot be built (an impossible field or jitter).
pub fn run_episode(experiment: &Experiment, episode: EpisodeId) -> Result<(Row, FlightLog), String> {
    let at = || {
        format!("episode {} (cell {}, planner {}, seed {})", episode.id, episode.cell, episode.planner, episode.seed)
    };
    let world = world(experiment, episode.seed, true).map_err(|e| format!("{}: scene: {e}", at()))?;
    let cell = &experiment.cells[episode.cell];
    let (start, goal) = (experiment.start, experiment.goal);
    let mut rng = ChaCha8Rng::seed_from_u64(mix(&[
        experiment.file.seed,
        episode.cell as u64,
        episode.planner as u64,
        episode.seed,
    ]));
    let log = fly(&world, start, goal, cell.flight(episode.planner), &mut rng).map_err(|e| format!("{}: {e}", at()))?;
    let reference = known_path(&world, start, goal, cell);
    let known_length = reference.as_ref().map_or(f64::NAN, Path::length);
    let path_deviation = reference.as_ref().map_or(f64::NAN, |r| path_deviation(&log, start.heading, r));
    let row = Row {
        episode,
        planner: cell.planners[episode.planner].name.clone(),
        outcome: log.outcome,
        metrics: log.metrics,
        known_length,
        path_deviation,
        fitted_estimates: log.replans.iter().filter(|r| r.estimate.core_kind != planner::CoreKind::Enclosing).count()
            as u32,
    };
    Ok((row, log))
}

/// Accumulated statistics of one (cell, planner).
#[derive(Debug, Clone, Default)]
pub struct Group {
    /// Episodes.
    pub count: u64,
    /// Successes.
    pub successes: u64,
    /// Collisions.
    pub collisions: u64,
    /// Over successful episodes.
    pub flown_length: Running,
    /// Over successful episodes.
    pub length_ratio: Running,
    /// Over successful episodes.
    pub path_deviation: Running,
    /// Over all episodes.
    pub replans: Running,
    /// Over all episodes.
    pub min_clearance: Running,
    /// Over all episodes.
    pub fitted_estimates: Running,
}

impl Group {
    fn add(&mut self, row: &Row) {
        self.count += 1;
        match row.outcome {
            Outcome::Success => {
                self.successes += 1;
                self.flown_length.push(row.metrics.flown_length);
                self.length_ratio.push(row.length_ratio());
                self.path_deviation.push(row.path_deviation);
            }
            Outcome::Collision => self.collisions += 1,
            Outcome::Timeout => {}
        }
        self.replans.push(f64::from(row.metrics.replans));
        self.min_clearance.push(row.metrics.min_clearance);
        self.fitted_estimates.push(f64::from(row.fitted_estimates));
    }

    /// The running statistic of a metric by its CSV name.
    pub fn metric(&self, name: &str) -> Option<&Running> {
        Some(match name {
            "flown_length" => &self.flown_length,
            "length_ratio" => &self.length_ratio,
            "path_deviation" => &self.path_deviation,
            "replans" => &self.replans,
            "min_clearance" => &self.min_clearance,
            "fitted_estimates" => &self.fitted_estimates,
            _ => return None,
        })
    }

    /// Success rate.
    pub fn success_rate(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.successes as f64 / self.count as f64 }
    }
}

/// What a run produced besides the CSV rows.
#[derive(Debug, Clone, Default)]
pub struct Totals {
    /// Per (cell, planner), indexed `[cell][planner]`.
    pub groups: Vec<Vec<Group>>,
    /// Episodes run.
    pub episodes: u64,
    /// Outcome counts.
    pub successes: u64,
    /// Collisions.
    pub collisions: u64,
    /// Timeouts.
    pub timeouts: u64,
}

impl Totals {
    /// Empty totals shaped for `experiment`.
    pub fn new(experiment: &Experiment) -> Totals {
        let groups = experiment.cells.iter().map(|c| vec![Group::default(); c.planners.len()]).collect();
        Totals { groups, ..Totals::default() }
    }

    /// Counts one row.
    pub fn add(&mut self, row: &Row) {
        self.groups[row.episode.cell][row.episode.planner].add(row);
        self.episodes += 1;
        match row.outcome {
            Outcome::Success => self.successes += 1,
            Outcome::Collision => self.collisions += 1,
            Outcome::Timeout => self.timeouts += 1,
        }
    }
}

/// Runs every episode with id at least `skip` on the current rayon pool, writing rows
/// in id order to `out` and calling `progress` once per finished episode.
///
/// # Errors
/// The first episode that fails, or a write error.
pub fn run(
    experiment: &Experiment,
    skip: u64,
    out: &mut csv::Writer<impl Write>,
    totals: &mut Totals,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<()> {
    let mut ids: Vec<EpisodeId> = Vec::with_capacity(BATCH);
    let mut all = episodes(experiment).skip(skip as usize).peekable();
    while all.peek().is_some() {
        ids.clear();
        ids.extend(all.by_ref().take(BATCH));
        let rows: Vec<Result<Row, String>> = ids
            .par_iter()
            .map(|&e| {
                let r = run_episode(experiment, e).map(|(row, _)| row);
                progress(1);
                r
            })
            .collect();
        for row in rows {
            let row = row.map_err(|e| anyhow::anyhow!(e))?;
            out.write_record(record(experiment, &row))?;
            totals.add(&row);
        }
        out.flush()?;
    }
    Ok(())
}
