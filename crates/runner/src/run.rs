//! One run of an experiment into a folder, as `runner EXP` makes it, without a
//! process: its episodes (all, or a shard's slice) flown on a thread pool into
//! partial files that become `episodes.csv` and `timing.csv` only when the run is
//! complete, a killed run resumed from what its partial files hold (`resume`), and
//! the summary, manifest, `run.json`, comparison and figures written at the end (a
//! shard writes its manifest and `run.json` only; `runner merge` the rest).
//!
//! Errors carry the exit code the command line gives them: 2 for bad input (nothing
//! is written), 1 for a run that failed.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;

use crate::config::Experiment;
use crate::report::{self, RunInfo};
use crate::shard::{self, ShardSpec};
use crate::sweep::{self, Totals, Writers};
use crate::{output, resume, scene};

/// A failure and its exit code: 2 bad input, 1 a run that failed.
#[derive(Debug)]
pub struct Failure {
    /// The exit code.
    pub code: u8,
    /// What went wrong.
    pub error: anyhow::Error,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:#}", self.error)
    }
}

/// So that `run(...)?` works in a program that returns `anyhow::Result`.
impl std::error::Error for Failure {}

/// Bad input (exit code 2).
pub fn bad_input(error: impl Into<anyhow::Error>) -> Failure {
    Failure { code: 2, error: error.into() }
}

/// A run that failed (exit code 1).
pub fn run_failed(error: impl Into<anyhow::Error>) -> Failure {
    Failure { code: 1, error: error.into() }
}

/// How to run.
pub struct RunOptions<'a> {
    /// The output folder (created if missing).
    pub out: PathBuf,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Finish an interrupted run from its partial files.
    pub resume: bool,
    /// Run only this shard's episodes.
    pub shard: Option<ShardSpec>,
    /// Called with each number of episodes finished (the resumed ones first).
    pub progress: &'a (dyn Fn(u64) + Sync),
    /// Called with what a user would want to know as it happens (a resumed run says
    /// how many episodes it keeps).
    pub notice: &'a (dyn Fn(&str) + Sync),
}

/// What a finished run did.
#[derive(Debug)]
pub struct Finished {
    /// The output folder.
    pub dir: PathBuf,
    /// Its episodes' totals (the resumed ones included).
    pub totals: Totals,
    /// Its wall time, threads, shard and the episodes kept from an interrupted run.
    pub run: RunInfo,
    /// The episode ids it covers.
    pub ids: Range<u64>,
    /// The figures written (none for a shard).
    pub figures: Vec<String>,
}

/// A thread pool of `threads` workers (`None`: all cores).
///
/// # Errors
/// Zero threads (bad input), or a pool that cannot be made.
pub fn pool(threads: Option<usize>) -> Result<(rayon::ThreadPool, usize), Failure> {
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 {
        return Err(bad_input(anyhow::anyhow!("--threads must be at least 1")));
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(run_failed)?;
    Ok((pool, threads))
}

/// The episode ids a run flies: all, or `shard`'s slice.
///
/// # Errors
/// More shards than episodes (bad input).
pub fn ids(experiment: &Experiment, shard: Option<ShardSpec>) -> Result<Range<u64>, Failure> {
    let total = experiment.episode_count();
    match shard {
        None => Ok(0..total),
        Some(s) if s.n > total => Err(bad_input(anyhow::anyhow!(
            "{}: --shard {s}: the experiment has {total} episodes, fewer than {} shards",
            experiment.path.display(),
            s.n
        ))),
        Some(s) => Ok(s.range(total)),
    }
}

/// Builds the first seed's scene of every distinct scene the cells have (field count,
/// obstacle speed and heading are the only ways cells' scenes differ): a scene that
/// cannot be built is bad input, found before anything is written.
///
/// # Errors
/// The first scene that cannot be built.
pub fn check_scenes(experiment: &Experiment) -> Result<(), Failure> {
    let first = experiment.file.seeds.start;
    let mut scenes = std::collections::BTreeSet::new();
    let key = |c: &crate::config::Cell| {
        (c.field_count, c.obstacle_speed.map(f64::to_bits), c.obstacle_heading.map(f64::to_bits))
    };
    for cell in experiment.cells.iter().filter(|c| scenes.insert(key(c))) {
        scene::world(experiment, cell, first, true)
            .map_err(|e| bad_input(anyhow::anyhow!("{}: scene seed {first}: {e}", experiment.path.display())))?;
    }
    Ok(())
}

/// Runs `experiment` as `options` say, into `options.out`.
///
/// # Errors
/// Bad input (an unbuildable scene, an output folder that cannot be written, a
/// refused `resume`) before anything is written; a failed episode or write after.
pub fn run(experiment: &Experiment, options: &RunOptions<'_>) -> Result<Finished, Failure> {
    let ids = ids(experiment, options.shard)?;
    let (pool, threads) = pool(options.threads)?;
    check_scenes(experiment)?;
    let dir = output_dir(&options.out)?;
    let (csv_file, timing_file) = (dir.join("episodes.csv"), dir.join("timing.csv"));
    let episodes = output::temporary(&csv_file);
    let partials = Partials { meta: resume::meta_file(&episodes), timing: output::temporary(&timing_file), episodes };
    let clock = Instant::now();
    let (mut totals, done, [episodes_out, timing_out]) = open_partials(experiment, options, ids.clone(), &partials)?;
    if options.shard.is_some() {
        // A shard folder holds a manifest only once the shard has finished (removed
        // only now, so that a refused `resume` leaves a finished shard as it was).
        match std::fs::remove_file(dir.join("manifest.json")) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(run_failed(e)),
            _ => {}
        }
    }
    (options.progress)(done);
    {
        // A header only into a file that has none yet (a resumed one keeps its own).
        let mut episodes = writer(episodes_out, done == 0 && !has_content(&partials.episodes));
        let mut timing = writer(timing_out, done == 0 && !has_content(&partials.timing));
        let out = Writers { episodes: &mut episodes, timing: &mut timing };
        let rest = ids.start + done..ids.end;
        pool.install(|| sweep::run(experiment, rest, out, &mut totals, options.progress)).map_err(run_failed)?;
        if totals.episodes == 0 {
            return Err(run_failed(anyhow::anyhow!("no episodes were run")));
        }
        episodes.flush().map_err(run_failed)?;
        timing.flush().map_err(run_failed)?;
    }
    output::commit(&partials.episodes, &csv_file).map_err(run_failed)?;
    output::commit(&partials.timing, &timing_file).map_err(run_failed)?;
    let _ = std::fs::remove_file(&partials.meta);
    let run = RunInfo {
        wall_time_s: clock.elapsed().as_secs_f64(),
        episodes_flown: totals.episodes - done,
        resumed: done,
        threads,
        shards: options.shard.map_or(serde_json::Value::Null, |s| serde_json::json!({ "k": s.k, "n": s.n })),
    };
    let figures = match options.shard {
        None => finish(experiment, &totals, &dir, &run, &pool)?,
        Some(s) => {
            report::run_json(experiment, &run, &dir.join("run.json")).map_err(run_failed)?;
            shard::write_manifest(experiment, s, &dir).map_err(run_failed)?;
            Vec::new()
        }
    };
    Ok(Finished { dir, totals, run, ids, figures })
}

/// Writes the summary, the manifest, `run.json`, the comparison and the figures into
/// `dir`; returns the figures' file names.
///
/// # Errors
/// A write that fails.
pub fn finish(
    experiment: &Experiment,
    totals: &Totals,
    dir: &Path,
    run: &RunInfo,
    pool: &rayon::ThreadPool,
) -> Result<Vec<String>, Failure> {
    report::summary(experiment, totals, &dir.join("summary.csv")).map_err(run_failed)?;
    report::manifest(experiment, totals, &dir.join("manifest.json")).map_err(run_failed)?;
    report::run_json(experiment, run, &dir.join("run.json")).map_err(run_failed)?;
    // episodes.csv read once, for the comparison and the figures.
    let records = crate::figures::read_episodes(dir).map_err(run_failed)?;
    crate::comparison::write(experiment, dir, &records).map_err(run_failed)?;
    let figures = pool.install(|| crate::figures::draw(experiment, dir, &records)).map_err(run_failed)?;
    Ok(figures.into_iter().map(|f| f.file).collect())
}

/// The output folder, created and probed for writing.
fn output_dir(dir: &Path) -> Result<PathBuf, Failure> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("output folder {} cannot be created", dir.display()))
        .map_err(bad_input)?;
    let probe = dir.join(".runner-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output folder {} cannot be written", dir.display()))
        .map_err(bad_input)?;
    let _ = std::fs::remove_file(&probe);
    Ok(dir.to_path_buf())
}

/// The partial output files of a run and where they go when it finishes.
struct Partials {
    episodes: PathBuf,
    timing: PathBuf,
    meta: PathBuf,
}

/// A partial file opened for appending, cut to `keep` bytes.
fn reopen(file: &Path, keep: u64) -> Result<std::fs::File, Failure> {
    use std::io::{Seek, SeekFrom};
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(file)
        .and_then(|f| f.set_len(keep).map(|()| f))
        .with_context(|| format!("cannot reopen {}", file.display()))
        .map_err(run_failed)?;
    f.seek(SeekFrom::End(0)).map_err(run_failed)?;
    Ok(f)
}

/// Opens the partial files (fresh, or kept from an interrupted run): the totals so
/// far, the episodes done, and the two files positioned for appending.
fn open_partials(
    experiment: &Experiment,
    options: &RunOptions<'_>,
    ids: Range<u64>,
    p: &Partials,
) -> Result<(Totals, u64, [std::fs::File; 2]), Failure> {
    let key = shard::resume_fingerprint(experiment, options.shard);
    if options.resume {
        let resumed = resume::read(experiment, ids.clone(), &key, &p.episodes, &p.timing).map_err(bad_input)?;
        let files = [reopen(&p.episodes, resumed.valid_bytes)?, reopen(&p.timing, resumed.timing_bytes)?];
        let total = ids.end - ids.start;
        (options.notice)(&format!("{}: resuming after {} of {total} episodes", experiment.file.name, resumed.done));
        return Ok((resumed.totals, resumed.done, files));
    }
    std::fs::write(&p.meta, key).with_context(|| format!("cannot write {}", p.meta.display())).map_err(bad_input)?;
    let create =
        |f: &Path| std::fs::File::create(f).with_context(|| format!("cannot write {}", f.display())).map_err(bad_input);
    Ok((Totals::new(experiment), 0, [create(&p.episodes)?, create(&p.timing)?]))
}

fn writer(file: std::fs::File, with_header: bool) -> csv::Writer<std::io::BufWriter<std::fs::File>> {
    csv::WriterBuilder::new().has_headers(with_header).from_writer(std::io::BufWriter::new(file))
}

/// Whether a partial file already holds bytes (a resumed run cut before its header).
fn has_content(file: &Path) -> bool {
    std::fs::metadata(file).is_ok_and(|m| m.len() > 0)
}
