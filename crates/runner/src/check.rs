//! `runner check`: re-runs committed experiments and compares every episode with the
//! committed `episodes.csv`: outcome and replan counts exactly, flown and known-map
//! lengths within 1e-9 relative.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;

use crate::config::Experiment;
use crate::sweep::{self, COLUMNS, Totals};

/// Relative tolerance on lengths: far above the last-bit noise of a different libm,
/// far below any change a planner edit makes.
pub const LENGTH_TOLERANCE: f64 = 1e-9;

/// Columns compared exactly.
pub const EXACT: [&str; 3] = ["outcome", "replans", "infeasible_replans"];
/// Columns compared within [`LENGTH_TOLERANCE`] relative.
pub const LENGTHS: [&str; 2] = ["flown_length", "known_length"];

/// One difference between the committed and the recomputed results.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Moved {
    /// Experiment name.
    pub experiment: String,
    /// Cell index.
    pub cell: String,
    /// Scene seed.
    pub seed: String,
    /// Planner.
    pub planner: String,
    /// Column.
    pub column: String,
    /// Committed value.
    pub old: String,
    /// Recomputed value.
    pub new: String,
}

/// An episode's identity in a CSV: (cell, seed, planner).
type Key = (String, String, String);
/// A CSV row by column name.
type Row = BTreeMap<String, String>;

fn index(csv_text: &str) -> anyhow::Result<(Vec<String>, BTreeMap<Key, Row>)> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
    let mut rows = BTreeMap::new();
    for record in reader.records() {
        let record = record?;
        let row: Row = header.iter().cloned().zip(record.iter().map(String::from)).collect();
        let key = (row["cell"].clone(), row["seed"].clone(), row["planner"].clone());
        rows.insert(key, row);
    }
    Ok((header, rows))
}

fn same_length(a: &str, b: &str) -> bool {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        // Bit-equal first: covers infinities; NaN is written as an empty field.
        (Ok(x), Ok(y)) => x.to_bits() == y.to_bits() || (x - y).abs() <= LENGTH_TOLERANCE * x.abs().max(y.abs()),
        _ => a == b,
    }
}

/// Re-runs `experiment` (on the current rayon pool) and compares it with
/// `committed` (an `episodes.csv`).
///
/// # Errors
/// A run or parse error.
pub fn compare(experiment: &Experiment, committed: &Path) -> anyhow::Result<Vec<Moved>> {
    let old_text =
        std::fs::read_to_string(committed).with_context(|| format!("cannot read {}", committed.display()))?;
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(COLUMNS)?;
    let mut totals = Totals::new(experiment);
    sweep::run(experiment, 0, &mut writer, &mut totals, &|_| {})?;
    let new_text = String::from_utf8(writer.into_inner().context("csv buffer")?)?;
    let (old_header, old) = index(&old_text)?;
    let (_, new) = index(&new_text)?;
    let name = experiment.file.name.clone();
    let moved = |key: &Key, column: &str, old: &str, new: &str| Moved {
        experiment: name.clone(),
        cell: key.0.clone(),
        seed: key.1.clone(),
        planner: key.2.clone(),
        column: column.to_string(),
        old: old.to_string(),
        new: new.to_string(),
    };
    let mut out = Vec::new();
    if old_header.iter().map(String::as_str).ne(COLUMNS) {
        out.push(moved(&("-".into(), "-".into(), "-".into()), "header", &old_header.join(","), &COLUMNS.join(",")));
    }
    for (key, new_row) in &new {
        let Some(old_row) = old.get(key) else {
            out.push(moved(key, "episode", "(missing)", "(present)"));
            continue;
        };
        for c in EXACT {
            let (a, b) = (old_row.get(c).map_or("", String::as_str), new_row[c].as_str());
            if a != b {
                out.push(moved(key, c, a, b));
            }
        }
        for c in LENGTHS {
            let (a, b) = (old_row.get(c).map_or("", String::as_str), new_row[c].as_str());
            if !same_length(a, b) {
                out.push(moved(key, c, a, b));
            }
        }
    }
    for key in old.keys().filter(|k| !new.contains_key(*k)) {
        out.push(moved(key, "episode", "(present)", "(missing)"));
    }
    Ok(out)
}

/// The moved episodes as an aligned table.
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
