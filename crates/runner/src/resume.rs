//! Resuming an interrupted run: the rows already in the partial `episodes.csv` are
//! kept (a torn last line is cut), checked against the episode order, and counted
//! again; the partial `timing.csv` is cut to the same episodes; and the run continues
//! from the first missing episode. The deterministic files are byte-identical to an
//! uninterrupted run's.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::config::Experiment;
use crate::record::EpisodeRecord;
use crate::sweep::{Totals, episodes};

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

/// What the partial files already hold.
#[derive(Debug)]
pub struct Resumed {
    /// Episodes already written, in order.
    pub done: u64,
    /// Their statistics.
    pub totals: Totals,
    /// The length of the valid prefix of the episodes file, bytes.
    pub valid_bytes: u64,
    /// The length of the timing file's prefix that holds the same episodes, bytes.
    pub timing_bytes: u64,
}

/// The length of the prefix of `bytes` that holds whole lines.
fn whole_lines(bytes: &[u8]) -> usize {
    bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1)
}

/// Reads the partial CSVs `partial` (episodes) and `timing` of `experiment`.
///
/// # Errors
/// A missing or mismatched fingerprint (the experiment or runner changed), a header
/// or row that does not belong to this experiment's episode order.
pub fn read(experiment: &Experiment, partial: &Path, timing: &Path) -> anyhow::Result<Resumed> {
    let meta = meta_file(partial);
    let recorded = std::fs::read_to_string(&meta)
        .with_context(|| format!("no interrupted run to resume ({} is missing)", meta.display()))?;
    if recorded.trim() != fingerprint(&experiment.source) {
        bail!("the experiment file or the runner changed since the interrupted run; run again without --resume");
    }
    let bytes = std::fs::read(partial).with_context(|| format!("cannot read {}", partial.display()))?;
    let valid = whole_lines(&bytes);
    let mut totals = Totals::new(experiment);
    let mut done = 0;
    if valid > 0 {
        let mut reader = csv::Reader::from_reader(&bytes[..valid]);
        let header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
        if header != EpisodeRecord::columns() {
            bail!("{} does not have the episodes.csv header", partial.display());
        }
        let mut order = episodes(experiment);
        for record in reader.deserialize::<EpisodeRecord>() {
            let row = done + 1;
            let record = record.with_context(|| format!("{}: row {row} is damaged", partial.display()))?;
            let Some(episode) = order.next() else { bail!("{} has more rows than the experiment", partial.display()) };
            let planner = &experiment.cells[episode.cell].planners[episode.planner].name;
            if record.cell != episode.cell || record.seed != episode.seed || record.planner != *planner {
                bail!(
                    "{}: row {row} is not episode {} (cell {}, seed {}, planner {planner})",
                    partial.display(),
                    episode.id,
                    episode.cell,
                    episode.seed
                );
            }
            totals.add(episode, &record);
            done += 1;
        }
    }
    Ok(Resumed { done, totals, valid_bytes: valid as u64, timing_bytes: timing_prefix(timing, done)? })
}

/// The bytes of `timing` that hold its header and first `rows` rows (the timing rows
/// of an interrupted run are flushed before the episode rows, so they are there).
fn timing_prefix(timing: &Path, rows: u64) -> anyhow::Result<u64> {
    let bytes = match std::fs::read(timing) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound && rows == 0 => return Ok(0),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", timing.display())),
    };
    let bytes = &bytes[..whole_lines(&bytes)];
    if rows == 0 {
        return Ok(0);
    }
    // Header plus `rows` lines (no timing field holds a newline).
    let mut lines = 0;
    for (i, b) in bytes.iter().enumerate() {
        if *b == b'\n' {
            lines += 1;
            if lines == rows + 1 {
                return Ok(i as u64 + 1);
            }
        }
    }
    bail!("{} holds fewer episodes than the episodes file; run again without --resume", timing.display())
}
