//! The comparison table of an experiment that names `references`: per cell and
//! planner (and pooled over cells), the outcome rates with 95% Wilson intervals, the
//! median and 90th percentile of each successful episode's length ratio to the
//! shortest successful reference flight of the same cell and seed, and the mean
//! replans (`comparison.csv`, deterministic); the distribution of those ratios per
//! planner over all its episodes (`comparison_ratio_ecdf.png`) and of each episode's
//! smallest clearance (`comparison_clearance_ecdf.png`); and the planner's compute per
//! plan (`comparison_timing.csv` and `comparison_timing.png`, which differ from run to
//! run and are written only when the run's `timing.csv` is there).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use planner::Outcome;

use crate::config::Experiment;
use crate::record::{EpisodeRecord, Num, TimingRecord};
use crate::report::wilson;

/// One row's accumulators.
#[derive(Debug, Default, Clone)]
struct Row {
    count: u64,
    outcomes: [u64; 3],
    ratios: Vec<f64>,
    replans: u64,
    compute_us: u64,
    plans: u64,
    max_replan_us: u64,
}

/// An outcome's place in a `[success, collision, timeout]` count.
pub fn outcome_index(o: Outcome) -> usize {
    match o {
        Outcome::Success => 0,
        Outcome::Collision => 1,
        Outcome::Timeout => 2,
    }
}

/// The `q` quantile (0..=1) of sorted values, by linear interpolation.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let at = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo as f64)
}

/// Writes `comparison.csv`, the two ECDFs and (when `dir` holds the run's
/// `timing.csv`) `comparison_timing.csv` and its figure, from the rows of the run's
/// `episodes.csv` and its `timing.csv` in `dir`.
/// Nothing happens for an experiment without references.
///
/// # Errors
/// A file that cannot be read or written.
pub fn write(experiment: &Experiment, dir: &Path, records: &[EpisodeRecord]) -> anyhow::Result<()> {
    if experiment.file.references.is_empty() {
        return Ok(());
    }
    let read = |name: &str| csv::Reader::from_path(dir.join(name)).with_context(|| format!("cannot read {name}"));
    // timing.csv is not committed: a results folder from a clone has none, and its
    // comparison is drawn without the timing table and figure.
    let timed = dir.join("timing.csv").is_file();
    let timing: Vec<TimingRecord> =
        if timed { read("timing.csv")?.deserialize().collect::<Result<_, _>>()? } else { Vec::new() };
    let names = experiment.planner_names();
    let rows = accumulate(experiment, &names, records, &timing);
    if timed {
        timing_figure(experiment, &names, &rows, &dir.join("comparison_timing.png"))?;
    }
    let mut table = csv::Writer::from_writer(Vec::new());
    let mut times = csv::Writer::from_writer(Vec::new());
    table.write_record(HEADER)?;
    times.write_record(["cell", "planner", "mean_us_per_plan", "max_replan_us"])?;
    let mut distributions: Vec<crate::plot::Distribution> = Vec::new();
    for ((cell, p), mut row) in rows {
        let cell_text = cell.map_or("all".to_string(), |c| c.to_string());
        let parameters = cell.map_or(String::new(), |c| {
            experiment.cells[c].set.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(";")
        });
        row.ratios.sort_by(f64::total_cmp);
        if cell.is_none() && row.count > 0 {
            distributions.push(crate::plot::Distribution {
                label: names[p].clone(),
                look: crate::plot::style::planner(&names[p]),
                values: row.ratios.clone(),
                episodes: row.count,
            });
        }
        let mut fields = vec![cell_text.clone(), parameters, names[p].clone(), row.count.to_string()];
        for k in 0..3 {
            let (rate, lo, hi) = wilson(row.outcomes[k], row.count);
            fields.extend([rate, lo, hi].map(|x| Num(x).to_string()));
        }
        fields.push(Num(quantile(&row.ratios, 0.5)).to_string());
        fields.push(Num(quantile(&row.ratios, 0.9)).to_string());
        fields.push(row.ratios.len().to_string());
        fields.push(Num(row.replans as f64 / row.count as f64).to_string());
        table.write_record(&fields)?;
        let mean = row.compute_us as f64 / row.plans.max(1) as f64;
        times.write_record([cell_text, names[p].clone(), format!("{mean:.0}"), row.max_replan_us.to_string()])?;
    }
    crate::output::write(&dir.join("comparison.csv"), &table.into_inner().context("comparison buffer")?)?;
    let drawing = crate::plot::TrendDrawing {
        title: format!(
            "{}: length ratio to the shorter reference, over all episodes (a curve levels off at its success rate)",
            experiment.file.name
        ),
        x_label: "flown / shorter of the reference lengths".into(),
        y_label: "fraction of all episodes: success at or below".into(),
        note: String::new(),
        y_bounds: (Some(0.0), Some(1.0)),
        y_log: false,
        point_counts: true,
    };
    crate::plot::ecdf(&dir.join("comparison_ratio_ecdf.png"), &drawing, &distributions)?;
    clearance_figure(experiment, &names, records, &dir.join("comparison_clearance_ecdf.png"))?;
    if !timed {
        return Ok(());
    }
    crate::output::write(&dir.join("comparison_timing.csv"), &times.into_inner().context("timing buffer")?)
}

/// `comparison_clearance_ecdf.png`: each planner's smallest clearance to any obstacle
/// over every episode (a collision is 0), as an ECDF from 0.
fn clearance_figure(
    experiment: &Experiment,
    names: &[String],
    records: &[EpisodeRecord],
    file: &Path,
) -> anyhow::Result<()> {
    let series: Vec<crate::plot::Distribution> = names
        .iter()
        .map(|name| {
            let mut values: Vec<f64> = records
                .iter()
                .filter(|r| r.planner == *name)
                .map(|r| r.min_clearance.0)
                .filter(|v| v.is_finite())
                .collect();
            values.sort_by(f64::total_cmp);
            let episodes = values.len() as u64;
            crate::plot::Distribution { label: name.clone(), look: crate::plot::style::planner(name), values, episodes }
        })
        .collect();
    let drawing = crate::plot::TrendDrawing {
        title: format!(
            "{}: the smallest clearance each episode kept to any obstacle (every episode)",
            experiment.file.name
        ),
        x_label: "minimum clearance (m)".into(),
        y_label: "fraction of episodes at or below".into(),
        note: String::new(),
        y_bounds: (Some(0.0), Some(1.0)),
        y_log: false,
        point_counts: true,
    };
    let axis = crate::plot::EcdfAxis { start: 0.0, cap: f64::INFINITY, counted: "" };
    crate::plot::ecdf_on(file, &drawing, &series, axis).map(|_| ())
}

/// The swept number with the most values among the cells (the figure's x axis;
/// `None` when no number is swept).
fn widest_key(experiment: &Experiment) -> Option<crate::keys::SweepKey> {
    let mut best: Option<(usize, crate::keys::SweepKey)> = None;
    for cell in &experiment.cells {
        for (key, _) in &cell.set {
            let mut values: Vec<u64> = experiment
                .cells
                .iter()
                .filter_map(|c| c.value(*key).and_then(|v| v.number()))
                .map(f64::to_bits)
                .collect();
            values.sort_unstable();
            values.dedup();
            if values.len() > 1 && best.is_none_or(|(n, _)| values.len() > n) {
                best = Some((values.len(), *key));
            }
        }
    }
    best.map(|(_, k)| k)
}

/// `comparison_timing.png` (git-ignored, as the timing it draws): each planner's mean
/// compute per plan against the swept number with the most values, the other keys
/// pooled, on a log axis (planners differ by orders of magnitude).
fn timing_figure(
    experiment: &Experiment,
    names: &[String],
    rows: &BTreeMap<(Option<usize>, usize), Row>,
    file: &Path,
) -> anyhow::Result<()> {
    let Some(key) = widest_key(experiment) else { return Ok(()) };
    let mut series = Vec::new();
    for (p, name) in names.iter().enumerate() {
        // (x, compute, plans), pooled over the cells with the same x.
        let mut pooled: Vec<(f64, u64, u64)> = Vec::new();
        for ((cell, q), row) in rows {
            let (Some(c), true) = (cell, *q == p) else { continue };
            let Some(x) = experiment.cells[*c].value(key).and_then(|v| v.number()) else { continue };
            match pooled.iter_mut().find(|e| e.0.to_bits() == x.to_bits()) {
                Some(e) => {
                    e.1 += row.compute_us;
                    e.2 += row.plans;
                }
                None => pooled.push((x, row.compute_us, row.plans)),
            }
        }
        pooled.sort_by(|a, b| a.0.total_cmp(&b.0));
        let points = pooled
            .iter()
            .map(|&(x, us, plans)| {
                let ms = us as f64 / 1000.0 / plans.max(1) as f64;
                let value = if ms > 0.0 { ms.log10() } else { f64::NAN };
                crate::plot::Point { x, value, lo: f64::NAN, hi: f64::NAN, n: plans }
            })
            .collect();
        series.push(crate::plot::Series { label: name.clone(), look: crate::plot::style::planner(name), points });
    }
    let drawing = crate::plot::TrendDrawing {
        title: format!("{}: planner time per plan (this run's machine; not committed)", experiment.file.name),
        x_label: key.axis_label(),
        y_label: "ms per plan (log scale)".into(),
        note: "mean over every plan (n: plans), compute only".into(),
        y_bounds: (None, None),
        y_log: true,
        point_counts: false,
    };
    crate::plot::trend(file, &drawing, &series).map(|_| ())
}

/// The shortest successful reference flight of each (cell, seed), metres: what every
/// length ratio of a comparison divides by.
pub fn shortest_references(experiment: &Experiment, records: &[EpisodeRecord]) -> BTreeMap<(usize, u64), f64> {
    let mut best: BTreeMap<(usize, u64), f64> = BTreeMap::new();
    for r in records.iter().filter(|r| experiment.file.references.contains(&r.planner) && r.outcome == Outcome::Success)
    {
        let e = best.entry((r.cell, r.seed)).or_insert(f64::INFINITY);
        *e = e.min(r.flown_length.0);
    }
    best
}

/// `comparison.csv`'s columns.
const HEADER: [&str; 17] = [
    "cell",
    "parameters",
    "planner",
    "count",
    "success",
    "success_lo",
    "success_hi",
    "collision",
    "collision_lo",
    "collision_hi",
    "timeout",
    "timeout_lo",
    "timeout_hi",
    "ratio_median",
    "ratio_p90",
    "ratios",
    "mean_replans",
];

/// Each (cell, planner)'s row, and each planner's pooled one (cell `None`), keyed by
/// the planner's place in the file: outcomes, replans, planner time, and each
/// successful flight's length over the shortest successful reference on its field.
fn accumulate(
    experiment: &Experiment,
    names: &[String],
    records: &[EpisodeRecord],
    timing: &[TimingRecord],
) -> BTreeMap<(Option<usize>, usize), Row> {
    let best = shortest_references(experiment, records);
    let order = |p: &str| names.iter().position(|n| n == p).unwrap_or(usize::MAX);
    // Keyed by (cell, planner order); cell None is the pooled row.
    let mut rows: BTreeMap<(Option<usize>, usize), Row> = BTreeMap::new();
    let untimed = TimingRecord::default();
    for (i, r) in records.iter().enumerate() {
        let t = timing.get(i).unwrap_or(&untimed);
        for cell in [Some(r.cell), None] {
            let row = rows.entry((cell, order(&r.planner))).or_default();
            row.count += 1;
            row.outcomes[outcome_index(r.outcome)] += 1;
            row.replans += u64::from(r.replans);
            row.compute_us += t.compute_us;
            row.plans += u64::from(r.replans) + 1;
            row.max_replan_us = row.max_replan_us.max(t.max_replan_us);
            if let (Outcome::Success, Some(reference)) = (r.outcome, best.get(&(r.cell, r.seed))) {
                row.ratios.push(r.flown_length.0 / reference);
            }
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert!((quantile(&v, 0.5) - 3.0).abs() < 1e-12);
        assert!((quantile(&v, 0.9) - 4.6).abs() < 1e-12);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
