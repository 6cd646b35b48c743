//! Resuming an interrupted run: the rows already in the partial `episodes.csv` are
//! kept (a torn last line is cut), checked against the episode order, and counted
//! again; the partial `timing.csv` is cut to the same episodes; and the run continues
//! from the first missing episode. The deterministic files are byte-identical to an
//! uninterrupted run's.

use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::config::Experiment;
use crate::record::EpisodeRecord;
use crate::sweep::{Totals, episodes};

/// A 64-bit hash of `bytes` in the manner of FNV-1a but eight bytes a step (a
/// fingerprint, not a defence: it tells files apart, fast enough for a 20 MB
/// executable at every start), as 16 hex digits.
pub fn fnv(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut words = bytes.chunks_exact(8);
    for w in words.by_ref() {
        h ^= u64::from_le_bytes(w.try_into().expect("chunks of eight"));
        h = h.wrapping_mul(0x0100_0000_01b3).rotate_left(29);
    }
    for b in words.remainder() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h ^= bytes.len() as u64;
    format!("{:016x}", h.wrapping_mul(0x0100_0000_01b3))
}

/// The fingerprint of this runner's executable (its bytes, so a rebuild with other
/// code counts as another runner; the crate version where the executable cannot be
/// read). The executable is read once per process.
pub fn runner_fingerprint() -> String {
    static FINGERPRINT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    FINGERPRINT
        .get_or_init(|| {
            let exe =
                std::env::current_exe().and_then(std::fs::read).unwrap_or_else(|_| env!("CARGO_PKG_VERSION").into());
            fnv(&exe)
        })
        .clone()
}

/// The fingerprint of an experiment's source text and of this runner's executable:
/// a partial run is resumed only by the same experiment and the same runner.
pub fn fingerprint(source: &str) -> String {
    fnv(format!("{}{}", fnv(source.as_bytes()), runner_fingerprint()).as_bytes())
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

/// Reads the partial CSVs `partial` (episodes) and `timing` of the episodes `ids` of
/// `experiment`, written by the run whose resume fingerprint is `expected`.
///
/// # Errors
/// A missing or mismatched fingerprint (the experiment, the shard or the runner
/// changed), a header or row that does not belong to these episodes.
pub fn read(
    experiment: &Experiment,
    ids: Range<u64>,
    expected: &str,
    partial: &Path,
    timing: &Path,
) -> anyhow::Result<Resumed> {
    let meta = meta_file(partial);
    let recorded = std::fs::read_to_string(&meta)
        .with_context(|| format!("no interrupted run to resume ({} is missing)", meta.display()))?;
    if recorded.trim() != expected {
        bail!(
            "the experiment file, the shard or the runner changed since the interrupted run; run again without --resume"
        );
    }
    let bytes = std::fs::read(partial).with_context(|| format!("cannot read {}", partial.display()))?;
    let valid = whole_lines(&bytes);
    let mut totals = Totals::new(experiment);
    let done = count_rows(experiment, ids, &bytes[..valid], partial, &mut totals)?;
    Ok(Resumed { done, totals, valid_bytes: valid as u64, timing_bytes: timing_prefix(timing, done)? })
}

/// Checks that the rows of the episodes CSV `bytes` (read from `file`; a header and
/// whole lines, or nothing) are the first episodes of `ids` in order, adds them to
/// `totals` and returns how many there are.
///
/// # Errors
/// A header other than `episodes.csv`'s, a damaged row, a row that is not the next
/// episode, or more rows than `ids` holds.
pub fn count_rows(
    experiment: &Experiment,
    ids: Range<u64>,
    bytes: &[u8],
    file: &Path,
    totals: &mut Totals,
) -> anyhow::Result<u64> {
    let mut done = 0;
    if bytes.is_empty() {
        return Ok(0);
    }
    let mut reader = csv::Reader::from_reader(bytes);
    let header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
    if header != EpisodeRecord::columns_of(experiment.is_moving()) {
        bail!("{} does not have the episodes.csv header", file.display());
    }
    let mut order = episodes(experiment).skip(ids.start as usize).take(ids.end.saturating_sub(ids.start) as usize);
    for record in reader.deserialize::<EpisodeRecord>() {
        let row = done + 1;
        let record = record.with_context(|| format!("{}: row {row} is damaged", file.display()))?;
        let Some(episode) = order.next() else {
            bail!("{} has more rows than its {} episodes", file.display(), ids.end - ids.start)
        };
        let planner = &experiment.cells[episode.cell].planners[episode.planner].name;
        if record.cell != episode.cell || record.seed != episode.seed || record.planner != *planner {
            bail!(
                "{}: row {row} is not episode {} (cell {}, seed {}, planner {planner})",
                file.display(),
                episode.id,
                episode.cell,
                episode.seed
            );
        }
        totals.add(episode, &record);
        done += 1;
    }
    Ok(done)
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
