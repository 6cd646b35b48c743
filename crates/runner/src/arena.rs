//! `runner export planner-arena`: results folders as an SQLite database in OMPL's
//! benchmark schema, the one Planner Arena (`pip install plannerarena`) reads.
//!
//! What goes where (the guide's "Planner Arena export" tells the user):
//! - `experiments`: one row per cell of every folder, named by the experiment (so
//!   Planner Arena shows one problem per experiment), its swept values as experiment
//!   parameters (one column per swept key, after OMPL's twelve fixed columns);
//! - `plannerConfigs`: one row per planner and settings (its resolved keys, as
//!   `key = value` joined by `; `, OMPL's way);
//! - `runs`: one row per episode, its attributes the `episodes.csv` columns plus
//!   OMPL's `time`, `solved`, `status`, `solution_length` and `solution_clearance`
//!   (the `solution_*` columns and `length_ratio` only for episodes that reached the
//!   goal, NULL otherwise, as the README's tables condition them);
//! - `enums`: the values of `status`; `progress`: empty (no anytime planner).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use planner::Outcome;
use rusqlite::types::Value;
use serde::Deserialize;

use crate::record::{EpisodeRecord, TimingRecord};
use crate::run::{Failure, bad_input, run_failed};

/// The `status` values, as `(value, description)`: OMPL's numbers where the meaning
/// is OMPL's (`Timeout` 4, `Exact solution` 6), and one past OMPL's range for the
/// outcome OMPL has no name for.
pub const STATUS: [(i64, &str); 3] = [(4, "Timeout"), (6, "Exact solution"), (100, "Collision")];

fn status(o: Outcome) -> i64 {
    match o {
        Outcome::Timeout => 4,
        Outcome::Success => 6,
        Outcome::Collision => 100,
    }
}

/// What the export reads of `manifest.json`.
#[derive(Debug, Deserialize)]
struct Manifest {
    experiment: String,
    version: String,
    seed: u64,
    seeds: Seeds,
    config: ManifestConfig,
    cells: Vec<ManifestCell>,
}

#[derive(Debug, Deserialize)]
struct Seeds {
    count: u64,
}

#[derive(Debug, Deserialize)]
struct ManifestConfig {
    #[serde(default)]
    description: Option<String>,
    planners: Vec<serde_json::Map<String, serde_json::Value>>,
}

#[derive(Debug, Deserialize, serde::Serialize)]
struct ManifestCell {
    sweep: String,
    set: BTreeMap<String, serde_json::Value>,
    #[serde(default)]
    max_time: Option<f64>,
}

/// Planner time and slowest replan, seconds, per `(cell, planner, seed)`.
type Timing = HashMap<(usize, String, u64), (f64, f64)>;

/// One results folder, read whole.
struct Results {
    dir: PathBuf,
    manifest: Manifest,
    episodes: Vec<EpisodeRecord>,
    /// Planner time per `(cell, planner, seed)`: total and slowest replan, seconds
    /// (none without `timing.csv`: committed results do not keep it).
    timing: Option<Timing>,
    host: Option<String>,
}

fn read_csv<T: serde::de::DeserializeOwned>(file: &Path) -> anyhow::Result<Vec<T>> {
    let mut reader = csv::Reader::from_path(file).with_context(|| format!("cannot read {}", file.display()))?;
    let mut rows = Vec::new();
    for row in reader.deserialize() {
        rows.push(row.map_err(|e| {
            let line = e.position().map_or(String::new(), |p| format!(" line {}", p.line()));
            anyhow::anyhow!("{}{line}: {e}", file.display())
        })?);
    }
    Ok(rows)
}

impl Results {
    fn read(dir: &Path) -> anyhow::Result<Results> {
        let file = dir.join("manifest.json");
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("{}: not a results folder (no readable manifest.json)", dir.display()))?;
        let manifest: Manifest = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{} line {} column {}: {e}", file.display(), e.line(), e.column()))?;
        if manifest.seeds.count == 0 || manifest.cells.is_empty() {
            bail!("{}: no cells or no seeds", file.display());
        }
        let episodes: Vec<EpisodeRecord> = read_csv(&dir.join("episodes.csv"))?;
        let timing_file = dir.join("timing.csv");
        let timing = if timing_file.exists() {
            let rows: Vec<TimingRecord> = read_csv(&timing_file)?;
            let seconds = |us: u64| us as f64 * 1e-6;
            Some(
                rows.into_iter()
                    .map(|t| ((t.cell, t.planner, t.seed), (seconds(t.compute_us), seconds(t.max_replan_us))))
                    .collect(),
            )
        } else {
            None
        };
        let host = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["host"].as_str().map(String::from));
        let results = Results { dir: dir.to_path_buf(), manifest, episodes, timing, host };
        results.check()?;
        Ok(results)
    }

    /// An episode's planner time and slowest replan, seconds (NaN without
    /// `timing.csv`).
    fn time(&self, e: &EpisodeRecord) -> (f64, f64) {
        self.timing.as_ref().map_or((f64::NAN, f64::NAN), |t| t[&(e.cell, e.planner.clone(), e.seed)])
    }

    /// Every row names a cell and a planner of the manifest, and has its timing when
    /// there is a `timing.csv`.
    fn check(&self) -> anyhow::Result<()> {
        let file = self.dir.join("episodes.csv");
        let planners: Vec<&str> = self.manifest.config.planners.iter().filter_map(|p| p["name"].as_str()).collect();
        for (i, e) in self.episodes.iter().enumerate() {
            let line = i + 2;
            if e.cell >= self.manifest.cells.len() {
                bail!(
                    "{} line {line}: cell {} is not in manifest.json's {} cells",
                    file.display(),
                    e.cell,
                    self.manifest.cells.len()
                );
            }
            if !planners.contains(&e.planner.as_str()) {
                bail!("{} line {line}: planner {:?} is not in manifest.json", file.display(), e.planner);
            }
            if self.timing.as_ref().is_some_and(|t| !t.contains_key(&(e.cell, e.planner.clone(), e.seed))) {
                bail!(
                    "{} line {line}: no timing.csv row for cell {} planner {:?} seed {}",
                    file.display(),
                    e.cell,
                    e.planner,
                    e.seed
                );
            }
        }
        if self.episodes.is_empty() {
            bail!("{}: no episodes", file.display());
        }
        Ok(())
    }
}

/// A planner's OMPL settings text: its resolved keys as `key = value`, sorted, joined
/// by `; `.
fn settings(table: &serde_json::Map<String, serde_json::Value>) -> String {
    let mut keys: Vec<_> = table.iter().filter(|(k, _)| k.as_str() != "name").collect();
    keys.sort_by(|a, b| a.0.cmp(b.0));
    keys.iter()
        .map(|(k, v)| match v {
            serde_json::Value::String(s) => format!("{k} = {s}"),
            other => format!("{k} = {other}"),
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The run attributes, in column order: name and SQL type.
const ATTRIBUTES: [(&str, &str); 19] = [
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("status", "ENUM"),
    ("solution_length", "REAL"),
    ("solution_clearance", "REAL"),
    ("seed", "INTEGER"),
    ("flown_length", "REAL"),
    ("known_length", "REAL"),
    ("length_ratio", "REAL"),
    ("replans", "INTEGER"),
    ("infeasible_replans", "INTEGER"),
    ("detections", "INTEGER"),
    ("min_clearance", "REAL"),
    ("flight_time", "REAL"),
    ("path_deviation", "REAL"),
    ("fitted_estimates", "INTEGER"),
    ("max_replan_time", "REAL"),
    ("obstacle_speed", "REAL"),
    ("sensor_range", "REAL"),
];

fn real(x: f64) -> Value {
    if x.is_finite() { Value::Real(x) } else { Value::Null }
}

fn run_values(e: &EpisodeRecord, (time, max_replan): (f64, f64)) -> Vec<Value> {
    // NaN (no timing.csv) is written as NULL.
    let solved = e.outcome == Outcome::Success;
    let if_solved = |x: f64| if solved { real(x) } else { Value::Null };
    vec![
        real(time),
        Value::Integer(i64::from(solved)),
        Value::Integer(status(e.outcome)),
        if_solved(e.flown_length.0),
        if_solved(e.min_clearance.0),
        Value::Integer(e.seed as i64),
        real(e.flown_length.0),
        real(e.known_length.0),
        if_solved(e.length_ratio.0),
        Value::Integer(i64::from(e.replans)),
        Value::Integer(i64::from(e.infeasible_replans)),
        Value::Integer(i64::from(e.detections)),
        real(e.min_clearance.0),
        real(e.flight_time.0),
        real(e.path_deviation.0),
        Value::Integer(i64::from(e.fitted_estimates)),
        real(max_replan),
        e.obstacle_speed.map_or(Value::Null, |s| real(s.0)),
        real(e.sensor_range.0),
    ]
}

/// The experiment parameters over every folder: each swept key, typed REAL when
/// every value of it is a number, else TEXT; `sweep` first.
fn parameters(all: &[Results]) -> Vec<(String, &'static str)> {
    let mut keys: BTreeMap<String, bool> = BTreeMap::new();
    for r in all {
        for cell in &r.manifest.cells {
            for (k, v) in &cell.set {
                *keys.entry(k.clone()).or_insert(true) &= v.is_number();
            }
        }
    }
    let mut columns = vec![("sweep".to_string(), "TEXT")];
    columns.extend(keys.into_iter().map(|(k, numeric)| (k, if numeric { "REAL" } else { "TEXT" })));
    columns
}

fn create_tables(db: &rusqlite::Connection, parameters: &[(String, &str)]) -> rusqlite::Result<()> {
    let quoted = |cols: &mut dyn Iterator<Item = (&str, &str)>| {
        cols.map(|(name, ty)| format!(", \"{name}\" {ty}")).collect::<String>()
    };
    let params = quoted(&mut parameters.iter().map(|(n, t)| (n.as_str(), *t)));
    let attributes = quoted(&mut ATTRIBUTES.iter().copied());
    db.execute_batch(&format!(
        "CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL, \
         timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024), \
         cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT{params});
         CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
         CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
         CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER{attributes}, \
         FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE, \
         FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
         CREATE TABLE progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time), \
         FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);"
    ))
}

/// What tells folder `i` apart: its experiment's name, or its path when another
/// folder holds the same experiment.
fn label(all: &[Results], i: usize) -> String {
    let name = &all[i].manifest.experiment;
    if all.iter().filter(|r| r.manifest.experiment == *name).count() == 1 {
        name.clone()
    } else {
        all[i].dir.display().to_string()
    }
}

/// The planner configurations of every folder: `(folder, planner name) -> id`. A
/// name that two folders give different settings is told apart by its folder's
/// [`label`]: `name [experiment]`.
fn insert_planners(db: &rusqlite::Connection, all: &[Results]) -> anyhow::Result<HashMap<(usize, String), i64>> {
    let mut by_name: BTreeMap<String, Vec<(usize, String)>> = BTreeMap::new();
    for (i, r) in all.iter().enumerate() {
        for table in &r.manifest.config.planners {
            let name = table.get("name").and_then(|n| n.as_str()).unwrap_or_default().to_string();
            by_name.entry(name).or_default().push((i, settings(table)));
        }
    }
    let mut ids = HashMap::new();
    let mut configs: Vec<(String, String)> = Vec::new();
    for r_index in 0..all.len() {
        for table in &all[r_index].manifest.config.planners {
            let name = table.get("name").and_then(|n| n.as_str()).unwrap_or_default().to_string();
            let text = settings(table);
            let uses = &by_name[&name];
            let shown = if uses.iter().all(|(_, s)| *s == text) {
                name.clone()
            } else {
                format!("{name} [{}]", label(all, r_index))
            };
            let at = match configs.iter().position(|c| *c == (shown.clone(), text.clone())) {
                Some(at) => at,
                None => {
                    db.execute("INSERT INTO plannerConfigs (name, settings) VALUES (?1, ?2)", (&shown, &text))?;
                    configs.push((shown, text));
                    configs.len() - 1
                }
            };
            ids.insert((r_index, name), at as i64 + 1);
        }
    }
    Ok(ids)
}

fn insert_experiments(
    db: &rusqlite::Connection,
    all: &[Results],
    parameters: &[(String, &str)],
) -> anyhow::Result<Vec<Vec<i64>>> {
    let names: String = parameters.iter().map(|(n, _)| format!(", \"{n}\"")).collect();
    // name .. setup, then the parameters.
    let marks: Vec<String> = (1..=11 + parameters.len()).map(|i| format!("?{i}")).collect();
    let sql = format!(
        "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, cpuinfo, \
         date, seed, setup{names}) VALUES ({})",
        marks.join(", ")
    );
    let mut ids = Vec::new();
    for r in all {
        let m = &r.manifest;
        let mut cell_ids = Vec::new();
        for (c, cell) in m.cells.iter().enumerate() {
            let total: f64 = r.episodes.iter().filter(|e| e.cell == c).map(|e| r.time(e).0).sum();
            let setup = serde_json::json!({ "description": m.config.description, "cell": c, "cell_settings": cell });
            let mut values = vec![
                Value::Text(m.experiment.clone()),
                real(total),
                cell.max_time.map_or(Value::Null, real),
                Value::Null,
                Value::Integer(m.seeds.count as i64),
                Value::Text(format!("dubins-avoid {}", m.version)),
                r.host.clone().map_or(Value::Null, Value::Text),
                Value::Null,
                Value::Null,
                Value::Text(m.seed.to_string()),
                Value::Text(setup.to_string()),
                Value::Text(cell.sweep.clone()),
            ];
            for (key, _) in &parameters[1..] {
                values.push(match cell.set.get(key) {
                    Some(serde_json::Value::Number(n)) => n.as_f64().map_or(Value::Null, real),
                    Some(serde_json::Value::String(s)) => Value::Text(s.clone()),
                    _ => Value::Null,
                });
            }
            db.execute(&sql, rusqlite::params_from_iter(values))?;
            cell_ids.push(db.last_insert_rowid());
        }
        ids.push(cell_ids);
    }
    Ok(ids)
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exported {
    /// Rows of `experiments` (cells).
    pub experiments: usize,
    /// Rows of `plannerConfigs`.
    pub planners: usize,
    /// Rows of `runs` (episodes).
    pub runs: usize,
    /// The folders without a `timing.csv` (committed results keep none): their
    /// `time`, `max_replan_time` and `totaltime` are empty.
    pub untimed: Vec<PathBuf>,
}

/// Writes the database of the results folders `dirs` to `out` (atomically: a
/// temporary file renamed into place, so nothing is left on an error).
///
/// # Errors
/// Bad input (exit code 2): a folder that is not a run's results (no
/// `manifest.json` or `episodes.csv`, a malformed file, a `timing.csv` without a row
/// for every episode, a row naming a
/// cell or planner the manifest does not have). A run failure (1): a database that
/// cannot be written.
pub fn export(dirs: &[PathBuf], out: &Path) -> Result<Exported, Failure> {
    let all = dirs.iter().map(|d| Results::read(d)).collect::<anyhow::Result<Vec<_>>>().map_err(bad_input)?;
    let tmp = crate::output::temporary(out);
    let _ = std::fs::remove_file(&tmp);
    let written = write_database(&all, &tmp)
        .with_context(|| format!("cannot write {}", out.display()))
        .and_then(|exported| crate::output::commit(&tmp, out).map(|()| exported));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(run_failed)
}

fn write_database(all: &[Results], file: &Path) -> anyhow::Result<Exported> {
    let mut db = rusqlite::Connection::open(file)?;
    let parameters = parameters(all);
    let tx = db.transaction()?;
    create_tables(&tx, &parameters)?;
    for (value, description) in STATUS {
        tx.execute("INSERT INTO enums (name, value, description) VALUES ('status', ?1, ?2)", (value, description))?;
    }
    let planners = insert_planners(&tx, all)?;
    let experiments = insert_experiments(&tx, all, &parameters)?;
    let names: String = ATTRIBUTES.iter().map(|(n, _)| format!(", \"{n}\"")).collect();
    let marks: String = (0..ATTRIBUTES.len()).map(|i| format!(", ?{}", i + 3)).collect();
    let mut runs = 0;
    {
        let mut insert =
            tx.prepare(&format!("INSERT INTO runs (experimentid, plannerid{names}) VALUES (?1, ?2{marks})"))?;
        for (i, r) in all.iter().enumerate() {
            for e in &r.episodes {
                let mut values =
                    vec![Value::Integer(experiments[i][e.cell]), Value::Integer(planners[&(i, e.planner.clone())])];
                values.extend(run_values(e, r.time(e)));
                insert.execute(rusqlite::params_from_iter(values))?;
                runs += 1;
            }
        }
    }
    let planner_rows: i64 = tx.query_row("SELECT COUNT(*) FROM plannerConfigs", [], |row| row.get(0))?;
    tx.commit()?;
    db.close().map_err(|(_, e)| e)?;
    Ok(Exported {
        experiments: experiments.iter().map(Vec::len).sum(),
        planners: planner_rows as usize,
        runs,
        untimed: all.iter().filter(|r| r.timing.is_none()).map(|r| r.dir.clone()).collect(),
    })
}
