//! Sweeps past one machine: a shard runs one slice of the episode order, and a merge
//! puts the slices back together into exactly what one machine would have written.
//!
//! Shard `K/N` of an experiment of `T` episodes runs the contiguous block of ids
//! `[(K-1)·T/N, K·T/N)` (integer division): blocks of nearly equal size (they differ
//! by at most one episode), disjoint, covering `0..T` in order, so that merging is
//! concatenation. A shard writes `episodes.csv`, `timing.csv` and a shard
//! `manifest.json` (the experiment's text and fingerprint, the runner's version and
//! fingerprint, K, N, the block, and each CSV's row count, size and hash), plus a
//! `run.json`; no summary and no figures. The manifest is written last, so a shard
//! without one did not finish.
//!
//! [`load`] reads the shard folders, checks that they are the N shards of one
//! experiment run by one runner (none missing, duplicated, foreign, truncated or
//! changed since it finished), and counts their rows in order; the caller then writes
//! the single-machine outputs from it. Nothing is written before every check passed.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};

use crate::config::Experiment;
use crate::resume::{self, fnv};
use crate::sweep::Totals;

/// Shard `k` of `n` (1-based), as given to `--shard K/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSpec {
    /// Which slice, `1..=n`.
    pub k: u64,
    /// How many slices.
    pub n: u64,
}

impl FromStr for ShardSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<ShardSpec, String> {
        let bad = || format!("expected K/N with 1 <= K <= N (e.g. 2/8), got {s:?}");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || k > n {
            return Err(bad());
        }
        Ok(ShardSpec { k, n })
    }
}

impl fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl ShardSpec {
    /// The episode ids of this shard among `total`.
    pub fn range(self, total: u64) -> Range<u64> {
        let at = |k: u64| (u128::from(k) * u128::from(total) / u128::from(self.n)) as u64;
        at(self.k - 1)..at(self.k)
    }
}

/// Rows, size and hash of one CSV a shard wrote.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileDigest {
    /// Data rows (the header aside).
    pub rows: u64,
    /// Bytes.
    pub bytes: u64,
    /// The [`fnv`] hash of the bytes.
    pub fnv: String,
}

impl FileDigest {
    fn of(bytes: &[u8]) -> FileDigest {
        let lines = bytes.iter().filter(|b| **b == b'\n').count() as u64;
        FileDigest { rows: lines.saturating_sub(1), bytes: bytes.len() as u64, fnv: fnv(bytes) }
    }
}

/// The `manifest.json` of a shard.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// The experiment's name.
    pub experiment: String,
    /// The experiment file as the shard was given it.
    pub path: PathBuf,
    /// Its text (the merge runs its summary and figures from it).
    pub source: String,
    /// The [`fnv`] hash of the text.
    pub experiment_fingerprint: String,
    /// The runner's crate version.
    pub runner_version: String,
    /// The [`fnv`] hash of the runner's executable.
    pub runner_fingerprint: String,
    /// Which shard.
    pub shard: ShardSpec,
    /// The first episode id of the block.
    pub first_episode: u64,
    /// One past the last.
    pub end_episode: u64,
    /// Episodes in the whole experiment.
    pub total_episodes: u64,
    /// `episodes.csv` as written.
    pub episodes_csv: FileDigest,
    /// `timing.csv` as written.
    pub timing_csv: FileDigest,
}

/// The resume fingerprint of a shard: the experiment's and runner's, and the slice.
pub fn resume_fingerprint(experiment: &Experiment, shard: Option<ShardSpec>) -> String {
    let base = resume::fingerprint(&experiment.source);
    match shard {
        None => base,
        Some(s) => format!("{base} shard {s}"),
    }
}

/// Writes the shard manifest of a finished shard whose CSVs are in `dir`.
///
/// # Errors
/// An I/O error naming the file.
pub fn write_manifest(experiment: &Experiment, shard: ShardSpec, dir: &Path) -> anyhow::Result<()> {
    let read = |name: &str| std::fs::read(dir.join(name)).with_context(|| format!("cannot read {name}"));
    let total = experiment.episode_count();
    let ids = shard.range(total);
    let manifest = ShardManifest {
        experiment: experiment.file.name.clone(),
        path: experiment.path.clone(),
        source: experiment.source.clone(),
        experiment_fingerprint: fnv(experiment.source.as_bytes()),
        runner_version: env!("CARGO_PKG_VERSION").to_string(),
        runner_fingerprint: resume::runner_fingerprint(),
        shard,
        first_episode: ids.start,
        end_episode: ids.end,
        total_episodes: total,
        episodes_csv: FileDigest::of(&read("episodes.csv")?),
        timing_csv: FileDigest::of(&read("timing.csv")?),
    };
    let mut text = serde_json::to_string_pretty(&manifest)?;
    text.push('\n');
    crate::output::write(&dir.join("manifest.json"), text.as_bytes())
}

/// One shard as the merge read it.
#[derive(Debug)]
pub struct ShardRun {
    /// Its folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: ShardManifest,
    /// Its `run.json`, if it has one.
    pub run: Option<serde_json::Value>,
}

/// The shards of one experiment, checked and counted.
#[derive(Debug)]
pub struct Merged {
    /// The experiment, parsed from the shards' copy of its text.
    pub experiment: Experiment,
    /// The statistics of every row, counted in episode order.
    pub totals: Totals,
    /// The merged `episodes.csv` bytes.
    pub episodes: Vec<u8>,
    /// The merged `timing.csv` bytes.
    pub timing: Vec<u8>,
    /// The shards in order.
    pub shards: Vec<ShardRun>,
}

fn read_manifest(dir: &Path) -> anyhow::Result<ShardManifest> {
    let file = dir.join("manifest.json");
    let text = match std::fs::read_to_string(&file) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let partial = crate::output::temporary(&dir.join("episodes.csv"));
            if partial.exists() {
                bail!(
                    "{}: the shard did not finish (an interrupted run is there: rerun it with --resume)",
                    dir.display()
                );
            }
            bail!("{}: no manifest.json: not a shard folder, or the shard did not run", dir.display());
        }
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", file.display())),
    };
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not a shard manifest (a whole run's, or damaged)", file.display()))
}

/// Reads a shard's CSV `name` and checks it against the manifest's digest.
fn read_checked(dir: &Path, name: &str, digest: &FileDigest, rows: u64) -> anyhow::Result<Vec<u8>> {
    let file = dir.join(name);
    let bytes = std::fs::read(&file).with_context(|| format!("{}: missing", file.display()))?;
    let found = FileDigest::of(&bytes);
    if found != *digest || found.rows != rows {
        bail!(
            "{} is truncated or changed since the shard finished: {} rows in {} bytes (hash {}), its manifest records {} rows in {} bytes (hash {}), the shard holds {rows} episodes",
            file.display(),
            found.rows,
            found.bytes,
            found.fnv,
            digest.rows,
            digest.bytes,
            digest.fnv
        );
    }
    Ok(bytes)
}

/// The bytes of `csv` after its header line.
fn body(csv: &[u8]) -> &[u8] {
    csv.iter().position(|b| *b == b'\n').map_or(&[][..], |i| &csv[i + 1..])
}

/// The header line of `csv`, newline included.
fn header(csv: &[u8]) -> &[u8] {
    &csv[..csv.len() - body(csv).len()]
}

/// Checks that every shard's manifest is `first`'s split of `first`'s experiment by
/// `first`'s runner.
fn check_same(runs: &[ShardRun]) -> anyhow::Result<()> {
    let first = &runs[0];
    let m0 = &first.manifest;
    for r in &runs[1..] {
        let m = &r.manifest;
        let (a, b) = (r.dir.display(), first.dir.display());
        if m.experiment_fingerprint != m0.experiment_fingerprint || m.total_episodes != m0.total_episodes {
            bail!(
                "{a} is a shard of another experiment file than {b} ({:?} fingerprint {} against {:?} fingerprint {})",
                m.experiment,
                m.experiment_fingerprint,
                m0.experiment,
                m0.experiment_fingerprint
            );
        }
        if m.runner_fingerprint != m0.runner_fingerprint {
            bail!(
                "{a} was run by another runner build than {b} (runner {} against {}): rerun the shards with one binary",
                m.runner_fingerprint,
                m0.runner_fingerprint
            );
        }
        if m.shard.n != m0.shard.n {
            bail!("{a} is shard {} and {b} is shard {}: one experiment split two ways", m.shard, m0.shard);
        }
    }
    Ok(())
}

/// Reads and checks the shard folders `dirs` (any order).
///
/// # Errors
/// A folder that is not a finished shard, shards of different experiments, runners or
/// splits, a shard missing or given twice, a CSV truncated or changed since its shard
/// finished, or rows that are not the shard's episodes; each names the folder or file.
pub fn load(dirs: &[PathBuf]) -> anyhow::Result<Merged> {
    if dirs.is_empty() {
        bail!("no shard folders given");
    }
    let mut runs = Vec::with_capacity(dirs.len());
    for dir in dirs {
        let manifest = read_manifest(dir)?;
        let run = std::fs::read_to_string(dir.join("run.json")).ok().and_then(|t| serde_json::from_str(&t).ok());
        runs.push(ShardRun { dir: dir.clone(), manifest, run });
    }
    check_same(&runs)?;
    runs.sort_by_key(|r| r.manifest.shard.k);
    for pair in runs.windows(2) {
        if pair[0].manifest.shard.k == pair[1].manifest.shard.k {
            bail!(
                "shard {} is given twice: {} and {}",
                pair[0].manifest.shard,
                pair[0].dir.display(),
                pair[1].dir.display()
            );
        }
    }
    let n = runs[0].manifest.shard.n;
    let have: Vec<u64> = runs.iter().map(|r| r.manifest.shard.k).collect();
    let missing: Vec<String> = (1..=n).filter(|k| !have.contains(k)).map(|k| format!("{k}/{n}")).collect();
    if !missing.is_empty() {
        bail!(
            "shard {} missing (given: {})",
            missing.join(", "),
            have.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
        );
    }
    let m0 = &runs[0].manifest;
    let experiment = Experiment::parse(&m0.path, &m0.source)
        .map_err(|e| anyhow::anyhow!("{}: the experiment text it holds: {e}", runs[0].dir.display()))?;
    if experiment.episode_count() != m0.total_episodes {
        bail!(
            "{}: the experiment has {} episodes, not {}",
            runs[0].dir.display(),
            experiment.episode_count(),
            m0.total_episodes
        );
    }
    let mut totals = Totals::new(&experiment);
    let (mut episodes, mut timing) = (Vec::new(), Vec::new());
    for r in &runs {
        let m = &r.manifest;
        let ids = m.shard.range(m.total_episodes);
        if (m.first_episode, m.end_episode) != (ids.start, ids.end) {
            bail!(
                "{}: shard {} records episodes {}..{}, not {}..{}",
                r.dir.display(),
                m.shard,
                m.first_episode,
                m.end_episode,
                ids.start,
                ids.end
            );
        }
        let rows = ids.end - ids.start;
        let e = read_checked(&r.dir, "episodes.csv", &m.episodes_csv, rows)?;
        let t = read_checked(&r.dir, "timing.csv", &m.timing_csv, rows)?;
        let counted = resume::count_rows(&experiment, ids, &e, &r.dir.join("episodes.csv"), &mut totals)?;
        if counted != rows {
            bail!("{}: {counted} episode rows, the shard holds {rows}", r.dir.join("episodes.csv").display());
        }
        if episodes.is_empty() {
            episodes.extend_from_slice(header(&e));
            timing.extend_from_slice(header(&t));
        }
        episodes.extend_from_slice(body(&e));
        timing.extend_from_slice(body(&t));
    }
    Ok(Merged { experiment, totals, episodes, timing, shards: runs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_are_disjoint_nearly_equal_and_cover_in_order() {
        for total in [1u64, 2, 7, 100, 3600, 1_000_003] {
            for n in 1..=total.min(13) {
                let mut next = 0;
                let (mut small, mut large) = (u64::MAX, 0);
                for k in 1..=n {
                    let r = ShardSpec { k, n }.range(total);
                    assert_eq!(r.start, next, "total {total}, shard {k}/{n}");
                    next = r.end;
                    small = small.min(r.end - r.start);
                    large = large.max(r.end - r.start);
                }
                assert_eq!(next, total);
                assert!(large - small <= 1 && small >= 1, "total {total}, n {n}: {small}..{large}");
            }
        }
    }

    #[test]
    fn shard_specs_parse_and_refuse() {
        assert_eq!("2/8".parse::<ShardSpec>(), Ok(ShardSpec { k: 2, n: 8 }));
        assert_eq!(ShardSpec { k: 3, n: 3 }.to_string(), "3/3");
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/3", "1/3/4", ""] {
            assert!(bad.parse::<ShardSpec>().is_err(), "{bad:?} parsed");
        }
    }

    #[test]
    fn header_and_body_split_a_csv() {
        assert_eq!(header(b"a,b\n1,2\n3,4\n"), b"a,b\n");
        assert_eq!(body(b"a,b\n1,2\n3,4\n"), b"1,2\n3,4\n");
        assert_eq!(body(b"a,b\n"), b"");
    }
}
