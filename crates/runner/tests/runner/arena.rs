//! `runner export planner-arena`: the database holds every cell, planner and episode
//! of the results it is given, with the values of `episodes.csv`; bad results folders
//! are refused with the file and line, and nothing is written. (The Python test
//! `crates/runner/tests/python/test_planner_arena.py` loads it with Planner Arena's
//! own loader.)
#![allow(clippy::float_cmp)] // values are stored and read back exactly

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn export(out: &Path, dirs: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_runner"))
        .args(["export", "planner-arena", "--out"])
        .arg(out)
        .args(dirs)
        .output()
        .unwrap()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The planner configurations' names, in id order.
fn planner_names(db: &rusqlite::Connection) -> Vec<String> {
    let mut query = db.prepare("SELECT name FROM plannerConfigs ORDER BY id").unwrap();
    query.query_map([], |r| r.get(0)).unwrap().map(Result::unwrap).collect()
}

fn count(db: &rusqlite::Connection, sql: &str) -> i64 {
    db.query_row(sql, [], |r| r.get(0)).unwrap()
}

#[test]
fn compare_results_are_every_cell_planner_and_episode() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("compare.db");
    // The committed files only: a clean checkout has no timing.csv.
    let results = dir.path().join("compare");
    std::fs::create_dir(&results).unwrap();
    for f in ["manifest.json", "episodes.csv"] {
        std::fs::copy(repo().join("results/compare").join(f), results.join(f)).unwrap();
    }
    let o = export(&out, &[&results]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("no timing.csv"));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(results.join("manifest.json")).unwrap()).unwrap();
    let mut episodes = csv::Reader::from_path(results.join("episodes.csv")).unwrap();
    let header = episodes.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = episodes.records().map(Result::unwrap).collect();
    let db = rusqlite::Connection::open(&out).unwrap();

    let cells = manifest["cells"].as_array().unwrap().len() as i64;
    assert_eq!(count(&db, "SELECT COUNT(*) FROM experiments WHERE name = 'compare'"), cells);
    assert_eq!(count(&db, "SELECT COUNT(*) FROM runs"), rows.len() as i64);
    for (what, status) in [("successes", 6), ("collisions", 100), ("timeouts", 4)] {
        let n = count(&db, &format!("SELECT COUNT(*) FROM runs WHERE status = {status}"));
        assert_eq!(n, manifest[what].as_i64().unwrap(), "{what}");
    }
    assert_eq!(count(&db, "SELECT COUNT(*) FROM runs WHERE solved"), manifest["successes"].as_i64().unwrap());
    assert_eq!(count(&db, "SELECT COUNT(*) FROM runs WHERE solved != (solution_length IS NOT NULL)"), 0);
    assert_eq!(count(&db, "SELECT COUNT(*) FROM runs WHERE time IS NOT NULL"), 0);

    // The planners in the manifest's order, with their settings.
    let names = planner_names(&db);
    let expected: Vec<&str> =
        manifest["config"]["planners"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, expected);
    let settings: String =
        db.query_row("SELECT settings FROM plannerConfigs WHERE name = 'online+'", [], |r| r.get(0)).unwrap();
    assert!(settings.contains("kind = online") && settings.contains("fit = least_squares"), "{settings}");

    // Every run is its row of episodes.csv: planner, cell parameters and numbers.
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut query = db
        .prepare(
            "SELECT p.name, e.field_count, e.turn_radius, r.seed, r.flown_length, r.replans, r.min_clearance \
             FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id JOIN experiments e ON r.experimentid = e.id \
             ORDER BY r.id",
        )
        .unwrap();
    let runs = query
        .query_map([], |r| {
            Ok((
                r.get::<_, String>(0)?,
                r.get::<_, f64>(1)?,
                r.get::<_, f64>(2)?,
                r.get::<_, i64>(3)?,
                r.get::<_, f64>(4)?,
                r.get::<_, i64>(5)?,
                r.get::<_, Option<f64>>(6)?,
            ))
        })
        .unwrap();
    let cell_set = |c: usize, key: &str| manifest["cells"][c]["set"][key].as_f64().unwrap();
    for (run, row) in runs.map(Result::unwrap).zip(&rows) {
        let cell: usize = row[col("cell")].parse().unwrap();
        assert_eq!(run.0, row[col("planner")]);
        assert_eq!((run.1, run.2), (cell_set(cell, "field_count"), cell_set(cell, "turn_radius")));
        assert_eq!(run.3.to_string(), row[col("seed")]);
        assert_eq!(run.4, row[col("flown_length")].parse::<f64>().unwrap());
        assert_eq!(run.5.to_string(), row[col("replans")]);
        assert_eq!(run.6, row[col("min_clearance")].parse::<f64>().ok());
    }
}

/// A small run's results, copied into a folder of their own to be broken.
fn small_results(into: &Path) -> PathBuf {
    let dir = into.join("small");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_runner"))
        .arg(data)
        .args(["--no-progress", "--threads", "2", "--out"])
        .arg(&dir)
        .status()
        .unwrap();
    assert!(status.success());
    dir
}

fn edit(file: &Path, change: impl Fn(String) -> String) {
    let text = std::fs::read_to_string(file).unwrap();
    let changed = change(text.clone());
    assert_ne!(changed, text, "the edit of {} changed nothing", file.display());
    std::fs::write(file, changed).unwrap();
}

#[test]
fn bad_results_are_refused_with_file_and_line_and_nothing_is_written() {
    let work = tempfile::tempdir().unwrap();
    let good = small_results(work.path());
    type Break = fn(&Path);
    let cases: [(&str, Break, &str); 7] = [
        ("no manifest", |d| std::fs::remove_file(d.join("manifest.json")).unwrap(), "no readable manifest.json"),
        (
            "truncated manifest",
            |d| edit(&d.join("manifest.json"), |t| t[..t.len() / 2].to_string()),
            "manifest.json line",
        ),
        ("no episodes", |d| std::fs::remove_file(d.join("episodes.csv")).unwrap(), "episodes.csv"),
        (
            "unknown planner",
            |d| edit(&d.join("episodes.csv"), |t| t.replacen(",online,", ",nobody,", 1)),
            "episodes.csv line 2: planner \"nobody\"",
        ),
        (
            "cell out of range",
            |d| edit(&d.join("episodes.csv"), |t| t.replacen("small,0,", "small,9,", 1)),
            "episodes.csv line 2: cell 9",
        ),
        (
            "not a number",
            |d| edit(&d.join("episodes.csv"), |t| t.replacen(",success,", ",success,far,", 1)),
            "episodes.csv line 2",
        ),
        (
            "timing row missing",
            |d| edit(&d.join("timing.csv"), |t| t.lines().take(5).map(|l| format!("{l}\n")).collect()),
            "no timing.csv row",
        ),
    ];
    for (what, breaks, message) in cases {
        let broken = work.path().join(what.replace(' ', "-"));
        std::fs::create_dir(&broken).unwrap();
        for f in ["manifest.json", "episodes.csv", "timing.csv", "run.json"] {
            std::fs::copy(good.join(f), broken.join(f)).unwrap();
        }
        breaks(&broken);
        let out = work.path().join(format!("{}.db", what.replace(' ', "-")));
        let o = export(&out, &[&good, &broken]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {stderr}");
        assert!(stderr.contains(message), "{what}: {stderr}");
        assert!(stderr.contains(&*broken.to_string_lossy()), "{what} names the folder: {stderr}");
        assert!(!out.exists(), "{what}: a database was written");
        let leftovers = std::fs::read_dir(work.path()).unwrap().filter_map(Result::ok);
        assert!(leftovers.filter(|e| e.file_name().to_string_lossy().contains(".db")).count() == 0, "{what}");
    }
    // A database that exists is left as it was when the export fails.
    let out = work.path().join("kept.db");
    std::fs::write(&out, b"old").unwrap();
    let o = export(&out, &[&work.path().join("missing")]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
}

#[test]
fn one_name_with_two_settings_is_told_apart_by_experiment() {
    let work = tempfile::tempdir().unwrap();
    let a = small_results(work.path());
    let b = work.path().join("other");
    std::fs::create_dir(&b).unwrap();
    for f in ["episodes.csv", "timing.csv", "run.json"] {
        std::fs::copy(a.join(f), b.join(f)).unwrap();
    }
    // Another experiment whose first planner has another R1.
    let mut manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("manifest.json")).unwrap()).unwrap();
    manifest["experiment"] = "other".into();
    manifest["config"]["planners"][0]["r1"] = 5.5.into();
    std::fs::write(b.join("manifest.json"), manifest.to_string()).unwrap();
    edit(&b.join("episodes.csv"), |t| t.replace("\nsmall,", "\nother,"));
    let out = work.path().join("two.db");
    let o = export(&out, &[&a, &b]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let db = rusqlite::Connection::open(&out).unwrap();
    let names = planner_names(&db);
    // The planner whose settings agree is one configuration for both folders.
    assert_eq!(names, ["online [small]", "fixed", "online [other]"]);
    let runs = count(&db, "SELECT COUNT(*) FROM runs");
    let rows = std::fs::read_to_string(a.join("episodes.csv")).unwrap().lines().count() as i64 - 1;
    assert_eq!(runs, 2 * rows);
    // With timing.csv, each run's time is its compute time, in seconds.
    let mut timing = csv::Reader::from_path(a.join("timing.csv")).unwrap();
    let first = timing.records().next().unwrap().unwrap();
    let time: f64 = db.query_row("SELECT time FROM runs WHERE id = 1", [], |r| r.get(0)).unwrap();
    assert_eq!(time, first[3].parse::<f64>().unwrap() * 1e-6);
    assert!(count(&db, "SELECT COUNT(*) FROM runs WHERE time IS NULL OR max_replan_time IS NULL") == 0);
}
