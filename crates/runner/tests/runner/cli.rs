//! The command line on real files: outputs, determinism across thread counts, exit
//! codes.

use std::path::{Path, PathBuf};
use std::process::Command;

fn runner() -> Command {
    Command::new(env!("CARGO_BIN_EXE_runner"))
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn run_into(dir: &Path, threads: usize) -> String {
    let status = runner()
        .arg(data("small.toml"))
        .args(["--threads", &threads.to_string(), "--no-progress", "--out"])
        .arg(dir)
        .status()
        .unwrap();
    assert!(status.success());
    std::fs::read_to_string(dir.join("episodes.csv")).unwrap()
}

#[test]
fn header_is_exactly_the_specified_columns() {
    let dir = tempfile::tempdir().unwrap();
    let csv = run_into(dir.path(), 2);
    let spec = "experiment,cell,seed,planner,turn_radius,safe_distance,sensor_range,r1,growth,outcome,flown_length,known_length,length_ratio,replans,infeasible_replans,detections,min_clearance,flight_time";
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with(spec), "{header}");
    // Extra columns follow, path_deviation among them.
    assert!(header[spec.len()..].split(',').any(|c| c == "path_deviation"));
    // 4 cells x 2 planners x 12 seeds.
    assert_eq!(csv.lines().count(), 1 + 96);
    assert!(!header.contains("compute_us"), "timing is not in episodes.csv: {header}");
    let timing = std::fs::read_to_string(dir.path().join("timing.csv")).unwrap();
    assert_eq!(timing.lines().next(), Some("cell,planner,seed,compute_us,max_replan_us"));
    assert_eq!(timing.lines().count(), 1 + 96);
    for f in ["summary.csv", "manifest.json", "run.json", "trend.png"] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn one_and_two_threads_give_identical_episodes() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let one = run_into(a.path(), 1);
    let two = run_into(b.path(), 2);
    assert_eq!(one, two);
    let read = |d: &Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    for f in ["summary.csv", "manifest.json"] {
        assert_eq!(read(a.path(), f), read(b.path(), f), "{f} differs between thread counts");
    }
}

#[test]
fn plan_prints_length_then_segments() {
    let out = runner().arg("plan").arg(data("small.toml")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let length: f64 = lines.next().unwrap().strip_prefix("length=").unwrap().parse().unwrap();
    assert!(length >= 150.0);
    let segments: Vec<&str> = lines.collect();
    assert!(!segments.is_empty() && segments.iter().all(|l| l.starts_with("line ") || l.starts_with("arc ")));
    // The segment lengths add up to the length.
    let sum: f64 = segments.iter().map(|l| l.rsplit("length=").next().unwrap().parse::<f64>().unwrap()).sum();
    assert!((sum - length).abs() < 1e-9);
}

#[test]
fn fly_prints_metrics_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("fly.png");
    let out = runner().arg("fly").arg(data("small.toml")).arg("--plot").arg(&png).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.lines().any(|l| l.starts_with("outcome=")));
    assert!(text.lines().any(|l| l.starts_with("flown_length=")));
    assert!(png.is_file());
}

#[test]
fn bad_input_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"x\"\nseeds = { count = 1 }\n[scene]\nstart = [0, 0, 0]\ngoal = [10, 0, 0]\nbogus = 1\n",
    )
    .unwrap();
    let out = runner().arg(&bad).args(["--out"]).arg(dir.path().join("out")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("bad.toml") && err.contains("bogus"), "{err}");
    assert!(!dir.path().join("out").join("episodes.csv").exists());
}

/// `runner check` over these folders, with `extra` arguments.
fn check_in(experiments: &Path, results: &Path, extra: &[&str]) -> std::process::Output {
    runner()
        .arg("check")
        .arg("--experiments")
        .arg(experiments)
        .arg("--results")
        .arg(results)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn check_passes_on_fresh_results_and_names_a_moved_episode() {
    let root = tempfile::tempdir().unwrap();
    let (experiments, results) = (root.path().join("experiments"), root.path().join("results"));
    std::fs::create_dir_all(&experiments).unwrap();
    std::fs::copy(data("small.toml"), experiments.join("small.toml")).unwrap();
    run_into(&results.join("small"), 2);
    let check = || check_in(&experiments, &results, &[]);
    let out = check();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Move one episode's replan count in the committed results.
    let csv_path = results.join("small").join("episodes.csv");
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[5].split(',').map(String::from).collect();
    let (cell, seed) = (fields[1].clone(), fields[2].clone());
    fields[13] = (fields[13].parse::<u32>().unwrap() + 7).to_string();
    lines[5] = fields.join(",");
    std::fs::write(&csv_path, lines.join("\n") + "\n").unwrap();
    let out = check();
    assert_eq!(out.status.code(), Some(1));
    let table = String::from_utf8(out.stdout).unwrap();
    let moved: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(moved.len(), 1, "{table}");
    let row: Vec<&str> = moved[0].split_whitespace().collect();
    assert_eq!((row[0], row[1], row[2], row[4]), ("small", cell.as_str(), seed.as_str(), "replans"), "{table}");
}

/// `runner check --seeds N` flies only the first N seeds of every cell: a moved value
/// in one of them is caught, one in a later seed is not looked at, and the summary
/// (which pools every seed) is not compared.
#[test]
fn check_with_seeds_compares_the_first_seeds_only() {
    let root = tempfile::tempdir().unwrap();
    let (experiments, results) = (root.path().join("experiments"), root.path().join("results"));
    std::fs::create_dir_all(&experiments).unwrap();
    std::fs::copy(data("small.toml"), experiments.join("small.toml")).unwrap();
    run_into(&results.join("small"), 2);
    let check = |seeds: &str| check_in(&experiments, &results, &["--seeds", seeds]);
    let csv_path = results.join("small").join("episodes.csv");
    let committed = std::fs::read_to_string(&csv_path).unwrap();
    // Adds 7 to the replans of the first row with this seed; returns its cell.
    let move_seed = |seed: &str| {
        let mut lines: Vec<String> = committed.lines().map(String::from).collect();
        let i = lines.iter().position(|l| l.split(',').nth(2) == Some(seed)).unwrap();
        let mut fields: Vec<String> = lines[i].split(',').map(String::from).collect();
        fields[13] = (fields[13].parse::<u32>().unwrap() + 7).to_string();
        lines[i] = fields.join(",");
        std::fs::write(&csv_path, lines.join("\n") + "\n").unwrap();
    };
    let out = check("2");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("small: 16 episodes"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    move_seed("1");
    let out = check("2");
    assert_eq!(out.status.code(), Some(1));
    let table = String::from_utf8(out.stdout).unwrap();
    assert_eq!(table.lines().count(), 2, "{table}");
    assert!(table.lines().nth(1).unwrap().contains("replans"), "{table}");
    // A moved value in seed 5 is outside the first 2, and caught by the whole check.
    move_seed("5");
    assert!(check("2").status.success());
    assert_eq!(check("12").status.code(), Some(1));
}

/// A reader that goes away early (`runner fly ... | head -1`) ends the program quietly
/// with exit 0, as Unix tools do, not with Rust's broken-pipe panic.
#[test]
fn a_closed_standard_output_ends_quietly() {
    let fig6 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/fig6.toml");
    for args in [&["fly"][..], &["plan"][..]] {
        let mut child = runner()
            .args(args)
            .arg(&fig6)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Close the read end before the child has loaded its experiment.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
    }
}

/// `--dry-run` counts one cell as one cell.
#[test]
fn dry_run_says_cell_or_cells() {
    let fig8 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/fig8.toml");
    let one = runner().arg(&fig8).arg("--dry-run").output().unwrap();
    let text = String::from_utf8_lossy(&one.stdout);
    assert!(one.status.success() && text.trim_end().ends_with("(1 cell)"), "{text}");
    let many = runner().arg(data("small.toml")).arg("--dry-run").output().unwrap();
    assert!(String::from_utf8_lossy(&many.stdout).contains("(4 cells)"));
}

/// `runner kinds` lists every kind an experiment file may name, with its keys.
#[test]
fn kinds_lists_every_kind_with_its_keys() {
    let o = runner().arg("kinds").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    let registry = runner::registry::Registry::new();
    for kind in registry.kinds() {
        assert!(text.lines().any(|l| l.starts_with(&format!("{}: ", kind.name()))), "{} not listed", kind.name());
    }
    assert_eq!(planner::describe::DESCRIPTIONS.len(), registry.kinds().count());
    assert!(text.contains("  standoff (m, default 4.0): the distance held to the boundary"), "{text}");
}
