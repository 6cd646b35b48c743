//! `runner check`: re-runs committed experiments and compares their deterministic
//! outputs with the committed ones: every column of `episodes.csv` and
//! `summary.csv`, numbers within [`LENGTH_TOLERANCE`] relative (or
//! [`ABSOLUTE_TOLERANCE`]), everything else exactly.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;

use crate::config::Experiment;
use crate::report;
use crate::sweep::{self, Totals, Writers};

/// Relative tolerance on numbers: far above the last-bit noise of a different libm,
/// far below any change a planner edit makes.
pub const LENGTH_TOLERANCE: f64 = 1e-9;

/// Absolute tolerance below which two numbers are the same whatever their ratio: a
/// standard deviation of values that agree to round-off is itself round-off (fig8's
/// known-map clearances have one of 1.7e-15 m, which summing the same exact minima
/// in other pieces turns into 1.6e-15 m). A picometre, or 1e-12 of a unit count.
pub const ABSOLUTE_TOLERANCE: f64 = 1e-12;

/// One difference between the committed and the recomputed results.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Moved {
    /// Experiment name.
    pub experiment: String,
    /// Cell index.
    pub cell: String,
    /// Scene seed (`-` for a summary row).
    pub seed: String,
    /// Planner.
    pub planner: String,
    /// Column (`summary:<column>` for a summary column).
    pub column: String,
    /// Committed value.
    pub old: String,
    /// Recomputed value.
    pub new: String,
}

/// A CSV's rows by their key columns' values, each row by column name.
type Indexed = (Vec<String>, BTreeMap<Vec<String>, BTreeMap<String, String>>);

fn index(csv_text: &str, key: &[&str]) -> anyhow::Result<Indexed> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
    let mut rows = BTreeMap::new();
    for record in reader.records() {
        let row: BTreeMap<String, String> = header.iter().cloned().zip(record?.iter().map(String::from)).collect();
        let k = key.iter().map(|c| row.get(*c).cloned().unwrap_or_default()).collect();
        rows.insert(k, row);
    }
    Ok((header, rows))
}

fn same_value(a: &str, b: &str) -> bool {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        // Bit-equal first: covers infinities; NaN is written as an empty field.
        (Ok(x), Ok(y)) => {
            x.to_bits() == y.to_bits()
                || (x - y).abs() <= (LENGTH_TOLERANCE * x.abs().max(y.abs())).max(ABSOLUTE_TOLERANCE)
        }
        _ => a == b,
    }
}

/// One CSV file's comparison.
struct Table<'a> {
    experiment: &'a str,
    /// Key columns: cell, then seed (absent in the summary), then planner.
    key: &'a [&'a str],
    /// Prefix of a moved column's name.
    prefix: &'a str,
}

impl Table<'_> {
    fn compare(&self, old_text: &str, new_text: &str, out: &mut Vec<Moved>) -> anyhow::Result<()> {
        let (old_header, old) = index(old_text, self.key)?;
        let (new_header, new) = index(new_text, self.key)?;
        let moved = |key: &[String], column: &str, old: &str, new: &str| {
            let part =
                |name: &str| self.key.iter().position(|k| *k == name).map_or("-".to_string(), |i| key[i].clone());
            Moved {
                experiment: self.experiment.to_string(),
                cell: part("cell"),
                seed: part("seed"),
                planner: part("planner"),
                column: format!("{}{column}", self.prefix),
                old: old.to_string(),
                new: new.to_string(),
            }
        };
        let none = vec!["-".to_string(); self.key.len()];
        if old_header != new_header {
            out.push(moved(&none, "header", &old_header.join(","), &new_header.join(",")));
        }
        for (key, new_row) in &new {
            let Some(old_row) = old.get(key) else {
                out.push(moved(key, "row", "(missing)", "(present)"));
                continue;
            };
            for column in &new_header {
                let (a, b) = (old_row.get(column).map_or("", String::as_str), new_row[column].as_str());
                if !same_value(a, b) {
                    out.push(moved(key, column, a, b));
                }
            }
        }
        for key in old.keys().filter(|k| !new.contains_key(*k)) {
            out.push(moved(key, "row", "(present)", "(missing)"));
        }
        Ok(())
    }
}

/// Re-runs `experiment` (on the current rayon pool) and compares it with the
/// committed results in `dir` (`episodes.csv`, `summary.csv`). With `seeds`, only the
/// first that many scene seeds of every cell are flown (an episode does not depend on
/// how many others there are) and compared with their committed rows; the summary,
/// which pools every seed, is then compared only when no seed was left out.
///
/// # Errors
/// A run or parse error, or a missing committed file.
pub fn compare(experiment: &Experiment, dir: &Path, seeds: Option<u64>) -> anyhow::Result<Vec<Moved>> {
    let read = |name: &str| {
        let file = dir.join(name);
        std::fs::read_to_string(&file).with_context(|| format!("cannot read {}", file.display()))
    };
    let (old_episodes, old_summary) = (read("episodes.csv")?, read("summary.csv")?);
    let range = experiment.file.seeds;
    let sampled = seeds.filter(|n| *n < range.count).map(|n| {
        let mut e = experiment.clone();
        e.file.seeds.count = n;
        e
    });
    let experiment = sampled.as_ref().unwrap_or(experiment);
    let old_episodes = match &sampled {
        Some(e) => kept_seeds(&old_episodes, range.start..range.start + e.file.seeds.count)?,
        None => old_episodes,
    };
    let mut episodes = csv::Writer::from_writer(Vec::new());
    let mut timing = csv::Writer::from_writer(Vec::new());
    let mut totals = Totals::new(experiment);
    sweep::run(
        experiment,
        0..experiment.episode_count(),
        Writers { episodes: &mut episodes, timing: &mut timing },
        &mut totals,
        &|_| {},
    )?;
    let new_episodes = String::from_utf8(episodes.into_inner().context("csv buffer")?)?;
    let new_summary = String::from_utf8(report::summary_csv(experiment, &totals)?)?;
    let name = experiment.file.name.as_str();
    let mut out = Vec::new();
    Table { experiment: name, key: &["cell", "seed", "planner"], prefix: "" }.compare(
        &old_episodes,
        &new_episodes,
        &mut out,
    )?;
    if sampled.is_none() {
        Table { experiment: name, key: &["cell", "planner"], prefix: "summary:" }.compare(
            &old_summary,
            &new_summary,
            &mut out,
        )?;
    }
    Ok(out)
}

/// The rows of an episodes CSV whose scene seed is in `seeds`, header kept.
fn kept_seeds(csv_text: &str, seeds: std::ops::Range<u64>) -> anyhow::Result<String> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers()?.clone();
    let column = header.iter().position(|h| h == "seed").context("episodes.csv has no seed column")?;
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(&header)?;
    for record in reader.records() {
        let record = record?;
        let seed: u64 =
            record.get(column).unwrap_or_default().parse().context("episodes.csv: a seed that is not a number")?;
        if seeds.contains(&seed) {
            out.write_record(&record)?;
        }
    }
    Ok(String::from_utf8(out.into_inner().context("csv buffer")?)?)
}

/// The moved values as an aligned table.
pub fn table(moved: &[Moved]) -> String {
    let head = ["experiment", "cell", "seed", "planner", "column", "old", "new"];
    let rows: Vec<[&str; 7]> = moved
        .iter()
        .map(|m| [&m.experiment, &m.cell, &m.seed, &m.planner, &m.column, &m.old, &m.new].map(String::as_str))
        .collect();
    let mut widths = head.map(str::len);
    for r in &rows {
        for (w, f) in widths.iter_mut().zip(r) {
            *w = (*w).max(f.len());
        }
    }
    let line = |fields: [&str; 7]| {
        fields.iter().zip(widths).map(|(f, w)| format!("{f:<w$}")).collect::<Vec<_>>().join("  ").trim_end().to_string()
    };
    let mut out = line(head);
    out.push('\n');
    for r in rows {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}
