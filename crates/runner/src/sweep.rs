//! Running an experiment: episodes in a fixed order with stable ids, in parallel on
//! rayon, written in id order through one streaming writer per output file.

use std::io::Write;

use geometry::{Path, Pose, Segment};
use planner::{Flight, FlightConfig, FlightLog, Outcome, Planner, Timing, fly_observed};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use sensor::World;

use crate::config::{Cell, Experiment};
use crate::keys::{METRICS, Metric, Over};
use crate::record::{EpisodeRecord, Num, TimingRecord};
use crate::scene::{mix, world};
use crate::stats::Running;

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

/// The episode's own generator (sensor noise and dropout): from the experiment seed
/// and the episode's cell, planner and scene seed, so that it is the same whatever
/// order or thread the episode runs in.
pub fn episode_rng(experiment: &Experiment, episode: EpisodeId) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(mix(&[experiment.file.seed, episode.cell as u64, episode.planner as u64, episode.seed]))
}

/// One flown episode: its CSV rows and its log.
#[derive(Debug, Clone)]
pub struct Episode {
    /// The `episodes.csv` row.
    pub record: EpisodeRecord,
    /// The `timing.csv` row.
    pub timing: TimingRecord,
    /// Everything the flight recorded.
    pub log: FlightLog,
    /// The known-map reference path, if one exists.
    pub reference: Option<Path>,
}

/// The known-map reference path of a scene for a cell: true obstacles' enclosing
/// circles inflated by the cell's clearance.
/// When obstacles move, the clairvoyant plan (`planner::predict::clairvoyant_plan`:
/// the true shapes and velocities at time 0; not a proven optimum).
pub fn known_path(world: &World, start: Pose, goal: Pose, cell: &Cell) -> Option<Path> {
    planner::reference_path(world, (start, goal), &cell.vehicle, cell.reference_clearance())
}

/// The mean distance from the flown path, sampled every 0.5 m, to `reference`.
pub fn path_deviation(log: &FlightLog, start_heading: f64, reference: &Path) -> f64 {
    let flown = log.flown_path(start_heading);
    let mut sum = 0.0;
    let mut n = 0usize;
    for pose in flown.sample(0.5) {
        let q = pose.position;
        let mut d = f64::INFINITY;
        for s in reference.segments() {
            // An arc is no nearer than its circle: skip the exact (atan2) distance when
            // that bound cannot win. The minimum is the same number either way.
            if let Segment::Arc(a) = s
                && a.circle_distance(q) >= d
            {
                continue;
            }
            d = d.min(s.distance_to_point(q));
        }
        sum += d;
        n += 1;
    }
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

fn record(
    experiment: &Experiment,
    episode: EpisodeId,
    world: &World,
    log: &FlightLog,
    reference: Option<&Path>,
    start_heading: f64,
) -> EpisodeRecord {
    let cell = &experiment.cells[episode.cell];
    let p = &cell.planners[episode.planner];
    let estimator = p.estimator();
    let safe = Num(p.safe_distance().unwrap_or(f64::NAN));
    let known_length = reference.map_or(f64::NAN, Path::length);
    let m = log.metrics;
    EpisodeRecord {
        experiment: experiment.file.name.clone(),
        cell: episode.cell,
        seed: episode.seed,
        planner: p.name.clone(),
        turn_radius: Num(cell.vehicle.turn_radius),
        safe_distance: safe,
        sensor_range: Num(cell.sensor.range),
        r1: Num(estimator.map_or(f64::NAN, |e| e.r1)),
        growth: Num(estimator.map_or(f64::NAN, |e| e.growth)),
        outcome: log.outcome,
        flown_length: Num(m.flown_length),
        known_length: Num(known_length),
        length_ratio: Num(m.flown_length / known_length),
        replans: m.replans,
        infeasible_replans: m.infeasible_replans,
        detections: m.detections,
        min_clearance: Num(m.min_clearance),
        flight_time: Num(m.flight_time),
        path_deviation: Num(reference.map_or(f64::NAN, |r| path_deviation(log, start_heading, r))),
        sweep: cell.sweep.clone(),
        fitted_estimates: log.replans.iter().filter(|r| r.note.is_some_and(|n| n.fitted)).count() as u32,
        obstacle_speed: experiment.is_moving().then(|| Num(world.max_speed())),
    }
}

/// Flies `episode` of the experiment on `world` (its variant, or the scene as
/// written), calling `observe` after every tick.
///
/// # Errors
/// A flight configuration the planner refuses (the loader validated it, so this is a
/// defect, reported rather than panicking), or a planner that stopped the flight
/// ([`planner::Decision::Fail`]: a Python planner that raised).
pub fn fly_episode<'w>(
    experiment: &Experiment,
    episode: EpisodeId,
    world: &'w World,
    observe: impl FnMut(&Flight<'w, Box<dyn Planner + 'w>>),
) -> Result<Episode, String> {
    let cell = &experiment.cells[episode.cell];
    let (start, goal) = experiment.poses(episode.seed).map_err(|e| e.to_string())?;
    let mut rng = episode_rng(experiment, episode);
    let (log, timing): (FlightLog, Timing) = fly_observed(
        world,
        start,
        goal,
        FlightConfig { stepping: experiment.stepping, ..cell.flight(episode.planner) },
        &mut rng,
        observe,
    )
    .map_err(|e| e.to_string())?;
    let reference = known_path(world, start, goal, cell);
    let record = record(experiment, episode, world, &log, reference.as_ref(), start.heading);
    let timing = TimingRecord {
        cell: episode.cell,
        planner: record.planner.clone(),
        seed: episode.seed,
        compute_us: timing.compute_us.round() as u64,
        max_replan_us: timing.max_replan_us.round() as u64,
    };
    Ok(Episode { record, timing, log, reference })
}

/// Flies one episode of a sweep, on its jittered scene variant.
///
/// # Errors
/// A scene variant that cannot be built (an impossible field or jitter), or an error
/// of [`fly_episode`].
pub fn run_episode(experiment: &Experiment, episode: EpisodeId) -> Result<Episode, String> {
    let at = || {
        format!("episode {} (cell {}, planner {}, seed {})", episode.id, episode.cell, episode.planner, episode.seed)
    };
    let cell = &experiment.cells[episode.cell];
    let world = world(experiment, cell, episode.seed, true).map_err(|e| format!("{}: scene: {e}", at()))?;
    fly_episode(experiment, episode, &world, |_| {}).map_err(|e| format!("{}: {e}", at()))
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
    stats: [Running; METRICS],
}

impl Group {
    fn add(&mut self, r: &EpisodeRecord) {
        self.count += 1;
        match r.outcome {
            Outcome::Success => self.successes += 1,
            Outcome::Collision => self.collisions += 1,
            Outcome::Timeout => {}
        }
        for (i, m) in <Metric as planner::Named>::ALL.iter().enumerate() {
            if m.info().over == Over::All || r.outcome == Outcome::Success {
                self.stats[i].push(r.metric(*m));
            }
        }
    }

    /// The running statistic of a metric (`None` for those without a column).
    pub fn metric(&self, m: Metric) -> Option<&Running> {
        let i = <Metric as planner::Named>::ALL.iter().position(|x| *x == m)?;
        m.is_column().then(|| &self.stats[i])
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

    /// Counts one row of episode `episode`.
    pub fn add(&mut self, episode: EpisodeId, record: &EpisodeRecord) {
        self.groups[episode.cell][episode.planner].add(record);
        self.episodes += 1;
        match record.outcome {
            Outcome::Success => self.successes += 1,
            Outcome::Collision => self.collisions += 1,
            Outcome::Timeout => self.timeouts += 1,
        }
    }
}

/// The two streams a run writes: `episodes.csv` and `timing.csv`.
pub struct Writers<'a, W: Write> {
    /// `episodes.csv`.
    pub episodes: &'a mut csv::Writer<W>,
    /// `timing.csv`.
    pub timing: &'a mut csv::Writer<W>,
}

/// Runs the episodes with ids in `ids` (a range of the fixed order) on the current
/// rayon pool, writing rows in id order and calling `progress` once per finished
/// episode.
///
/// # Errors
/// The first episode that fails (the episodes before it are written), or a write
/// error.
pub fn run<W: Write>(
    experiment: &Experiment,
    ids: std::ops::Range<u64>,
    out: Writers<'_, W>,
    totals: &mut Totals,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<()> {
    let mut batch: Vec<EpisodeId> = Vec::with_capacity(BATCH);
    let mut all =
        episodes(experiment).skip(ids.start as usize).take(ids.end.saturating_sub(ids.start) as usize).peekable();
    while all.peek().is_some() {
        batch.clear();
        batch.extend(all.by_ref().take(BATCH));
        let done: Vec<Result<Episode, String>> = batch
            .par_iter()
            .map(|&e| {
                let r = run_episode(experiment, e);
                progress(1);
                r
            })
            .collect();
        // The episodes before the first that failed are kept (rows stay in id order),
        // so that a run a failure stopped resumes from there.
        let mut failure = None;
        let done: Vec<Episode> = done.into_iter().map_while(|r| r.map_err(|e| failure = Some(e)).ok()).collect();
        // Timing first, the whole batch flushed: an interrupted run then has at least
        // as many timing rows as episode rows, and `--resume` cuts the timing file to
        // the episodes it keeps.
        for episode in &done {
            out.timing.serialize(&episode.timing)?;
        }
        out.timing.flush()?;
        for (id, episode) in batch.iter().zip(&done) {
            out.episodes.serialize(&episode.record)?;
            totals.add(*id, &episode.record);
        }
        out.episodes.flush()?;
        if let Some(e) = failure {
            return Err(anyhow::anyhow!(e));
        }
    }
    Ok(())
}
