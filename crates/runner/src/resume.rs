//! Resuming an interrupted run: the rows already in the partial `episodes.csv` are
//! kept (a torn last line is cut), checked against the episode order, and counted
//! again, and the run continues from the first missing episode. The result is
//! byte-identical to an uninterrupted run (`compute_us` aside).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use planner::{Metrics, Outcome};

use crate::config::Experiment;
use crate::sweep::{COLUMNS, EpisodeId, Row, Totals, episodes};

/// The fingerprint of an experiment's source text and of this runner's executable
/// (its bytes, so a rebuild with other code counts as another runner): a partial run
/// is resumed only by the same experiment and the same runner.
pub fn fingerprint(source: &str) -> String {
    let exe = std::env::current_exe().and_then(std::fs::read).unwrap_or_else(|_| env!("CARGO_PKG_VERSION").into());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in source.bytes().chain(exe) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Where the fingerprint of the run that wrote `partial` is kept.
pub fn meta_file(partial: &Path) -> PathBuf {
    partial.with_extension("resume")
}

/// What the partial file already holds.
#[derive(Debug)]
pub struct Resumed {
    /// Episodes already written, in order.
    pub done: u64,
    /// Their statistics.
    pub totals: Totals,
    /// The length of the valid prefix of the file, bytes.
    pub valid_bytes: u64,
}

fn parse_f64(s: &str) -> f64 {
    if s.is_empty() { f64::NAN } else { s.parse().unwrap_or(f64::NAN) }
}

/// Reads the partial CSV `partial` of `experiment`.
///
/// # Errors
/// A missing or mismatched fingerprint (the experiment or runner changed), a header
/// or row that does not belong to this experiment's episode order.
pub fn read(experiment: &Experiment, source: &str, partial: &Path) -> anyhow::Result<Resumed> {
    let meta = meta_file(partial);
    let recorded = std::fs::read_to_string(&meta)
        .with_context(|| format!("no interrupted run to resume ({} is missing)", meta.display()))?;
    if recorded.trim() != fingerprint(source) {
        bail!("the experiment file or the runner changed since the interrupted run; run again without --resume");
    }
    let bytes = std::fs::read(partial).with_context(|| format!("cannot read {}", partial.display()))?;
    let valid = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    if valid == 0 {
        // Killed before even the header was written.
        return Ok(Resumed { done: 0, totals: Totals::new(experiment), valid_bytes: 0 });
    }
    let mut reader = csv::Reader::from_reader(&bytes[..valid]);
    let header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
    if header.iter().map(String::as_str).ne(COLUMNS) {
        bail!("{} does not have the episodes.csv header", partial.display());
    }
    let mut totals = Totals::new(experiment);
    let mut order = episodes(experiment);
    let mut done = 0;
    for record in reader.records() {
        let record = record.with_context(|| format!("{}: a damaged row", partial.display()))?;
        let Some(episode) = order.next() else { bail!("{} has more rows than the experiment", partial.display()) };
        totals.add(
            &row(experiment, episode, &record).with_context(|| format!("{}: row {}", partial.display(), done + 1))?,
        );
        done += 1;
    }
    Ok(Resumed { done, totals, valid_bytes: valid as u64 })
}

fn row(experiment: &Experiment, episode: EpisodeId, r: &csv::StringRecord) -> anyhow::Result<Row> {
    let field = |name: &str| -> &str {
        let i = COLUMNS.iter().position(|c| *c == name).expect("a known column");
        r.get(i).unwrap_or("")
    };
    let cell = &experiment.cells[episode.cell];
    let planner = &cell.planners[episode.planner].name;
    if field("cell") != episode.cell.to_string()
        || field("seed") != episode.seed.to_string()
        || field("planner") != planner
    {
        bail!("it is not episode {} (cell {}, seed {}, planner {planner})", episode.id, episode.cell, episode.seed);
    }
    let outcome = match field("outcome") {
        "success" => Outcome::Success,
        "collision" => Outcome::Collision,
        "timeout" => Outcome::Timeout,
        other => bail!("unknown outcome {other:?}"),
    };
    let count = |name: &str| field(name).parse::<u32>().with_context(|| format!("{name} is not a count"));
    Ok(Row {
        episode,
        planner: planner.clone(),
        outcome,
        metrics: Metrics {
            flown_length: parse_f64(field("flown_length")),
            replans: count("replans")?,
            infeasible_replans: count("infeasible_replans")?,
            detections: count("detections")?,
            min_clearance: parse_f64(field("min_clearance")),
            flight_time: parse_f64(field("flight_time")),
            compute_us: parse_f64(field("compute_us")),
        },
        known_length: parse_f64(field("known_length")),
        path_deviation: parse_f64(field("path_deviation")),
        fitted_estimates: count("fitted_estimates")?,
    })
}
