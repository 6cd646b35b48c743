//! Everything written after the episodes but the figures: `summary.csv`,
//! `manifest.json` (both deterministic) and `run.json` (what differs from run to run).

use std::path::Path;

use anyhow::Context;
use planner::Named;

use crate::config::{Cell, Experiment};
use crate::keys::Metric;
use crate::record::Num;
use crate::sweep::Totals;

/// The legend of a cell among `cells`: the keys whose values differ between them.
pub fn cell_label(cell: &Cell, cells: &[&Cell]) -> String {
    let varying: Vec<String> = cell
        .set
        .iter()
        .filter(|(k, v)| cells.iter().any(|c| !c.value(*k).is_some_and(|x| x.same(v))))
        .map(|(k, v)| k.legend(v))
        .collect();
    if varying.is_empty() { cell.sweep.clone() } else { varying.join(", ") }
}

/// The `summary.csv` bytes: one row per cell and planner.
///
/// # Errors
/// A CSV error.
pub fn summary_csv(experiment: &Experiment, totals: &Totals) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "experiment",
        "cell",
        "sweep",
        "parameters",
        "planner",
        "turn_radius",
        "safe_distance",
        "count",
        "successes",
        "success_rate",
        "collisions",
    ]
    .map(String::from)
    .to_vec();
    for m in Metric::SUMMARY {
        for s in ["mean", "std", "ci95"] {
            header.push(format!("{m}_{s}"));
        }
    }
    w.write_record(&header)?;
    for (c, cell) in experiment.cells.iter().enumerate() {
        // The parameters by key name, so that the column reads the same whatever
        // order the sweep gives its keys in.
        let mut set: Vec<(&str, String)> = cell.set.iter().map(|(k, v)| (k.name(), v.to_string())).collect();
        set.sort();
        let parameters = set.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(";");
        for (p, planner) in cell.planners.iter().enumerate() {
            let g = &totals.groups[c][p];
            let mut row = vec![
                experiment.file.name.clone(),
                c.to_string(),
                cell.sweep.clone(),
                parameters.clone(),
                planner.name.clone(),
                Num(cell.vehicle.turn_radius).to_string(),
                Num(planner.safe_distance().unwrap_or(f64::NAN)).to_string(),
                g.count.to_string(),
                g.successes.to_string(),
                Num(g.success_rate()).to_string(),
                g.collisions.to_string(),
            ];
            for m in Metric::SUMMARY {
                let r = g.metric(m).copied().unwrap_or_default();
                row.extend([r.mean(), r.std(), r.ci95()].map(|x| Num(x).to_string()));
            }
            w.write_record(&row)?;
        }
    }
    w.into_inner().context("summary buffer")
}

/// Writes `summary.csv`.
///
/// # Errors
/// An I/O error.
pub fn summary(experiment: &Experiment, totals: &Totals, file: &Path) -> anyhow::Result<()> {
    crate::output::write(file, &summary_csv(experiment, totals)?)
}

fn cell_json(cell: &Cell) -> serde_json::Value {
    let set: serde_json::Map<String, serde_json::Value> =
        cell.set.iter().map(|(k, v)| (k.name().to_string(), serde_json::json!(v))).collect();
    let planners: Vec<serde_json::Value> = cell
        .planners
        .iter()
        .map(
            |p| serde_json::json!({ "name": p.name, "kind": p.description().name, "clearance": p.number("clearance") }),
        )
        .collect();
    serde_json::json!({
        "sweep": cell.sweep,
        "set": set,
        "sensor_rate": cell.sensor_rate,
        "max_time": cell.max_time,
        "planners": planners,
    })
}

/// Writes `manifest.json`: the resolved configuration, the cells, the seeds, the
/// outcome counts and the runner version. Deterministic: a rerun writes the same
/// bytes (timing, threads, host and revision are in `run.json`).
///
/// # Errors
/// An I/O error.
pub fn manifest(experiment: &Experiment, totals: &Totals, file: &Path) -> anyhow::Result<()> {
    // The planners as resolved: each one's name, kind and every key of its kind
    // (defaults written out), not only the keys the file gives.
    let mut config = serde_json::to_value(&experiment.file)?;
    config["scene"]["obstacles"] = serde_json::to_value(&experiment.obstacle_files)?;
    config["planners"] =
        serde_json::to_value(experiment.planners.iter().map(|p| p.resolved_table()).collect::<Vec<_>>())?;
    let source = experiment.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let value = serde_json::json!({
        "experiment": experiment.file.name,
        "source": source,
        "version": env!("CARGO_PKG_VERSION"),
        "seed": experiment.file.seed,
        "seeds": { "start": experiment.file.seeds.start, "count": experiment.file.seeds.count },
        "episodes": totals.episodes,
        "successes": totals.successes,
        "collisions": totals.collisions,
        "timeouts": totals.timeouts,
        "config": config,
        "cells": experiment.cells.iter().map(cell_json).collect::<Vec<_>>(),
    });
    let mut text = serde_json::to_string_pretty(&value)?;
    text.push('\n');
    crate::output::write(file, text.as_bytes())
}

/// What one run did, for `run.json`.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// Wall time of the episodes, seconds.
    pub wall_time_s: f64,
    /// Episodes this run flew (less than the total after `--resume`).
    pub episodes_flown: u64,
    /// Episodes kept from an interrupted run.
    pub resumed: u64,
    /// Worker threads.
    pub threads: usize,
    /// The shard this run was (`{"k", "n"}`), the shards a merge joined (one entry per
    /// shard: its folder, K and `run.json`), or null for a whole run.
    pub shards: serde_json::Value,
}

/// The git revision of the checkout holding `dir`, if git knows it.
fn git_revision(dir: &Path) -> Option<String> {
    let out = std::process::Command::new("git").arg("-C").arg(dir).args(["rev-parse", "HEAD"]).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn host() -> Option<String> {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname").ok().or_else(|| std::env::var("HOSTNAME").ok())?;
    Some(name.trim().to_string()).filter(|n| !n.is_empty())
}

/// Writes `run.json`: wall time, episodes per second, threads, host, git revision,
/// shards.
///
/// # Errors
/// An I/O error.
pub fn run_json(experiment: &Experiment, run: &RunInfo, file: &Path) -> anyhow::Result<()> {
    let dir = experiment.path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let value = serde_json::json!({
        "experiment": experiment.file.name,
        "wall_time_s": run.wall_time_s,
        "episodes_flown": run.episodes_flown,
        "episodes_resumed": run.resumed,
        "episodes_per_s": if run.wall_time_s > 0.0 { run.episodes_flown as f64 / run.wall_time_s } else { 0.0 },
        "threads": run.threads,
        "host": host(),
        "git_revision": git_revision(dir),
        "shards": run.shards,
    });
    crate::output::write(file, serde_json::to_string_pretty(&value)?.as_bytes())
}

/// A success rate and its 95% Wilson score interval (sensible at 0 and 1, where the
/// normal approximation collapses to a point).
pub fn wilson(successes: u64, count: u64) -> (f64, f64, f64) {
    if count == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let (n, z) = (count as f64, 1.96f64);
    let p = successes as f64 / n;
    let denominator = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denominator;
    (p, (centre - half).max(0.0), (centre + half).min(1.0))
}
