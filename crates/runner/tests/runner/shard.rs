//! Shards and merge: `--shard K/N` slices joined by `runner merge` equal a single run
//! byte for byte (whatever each shard's thread count, and after a shard was killed
//! and resumed); a merge with a shard missing, duplicated, foreign, unfinished or
//! truncated exits 2, names the problem and writes nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn runner(args: &[&str], paths: &[&Path]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_runner"));
    c.args(args).args(paths).arg("--no-progress").current_dir(root());
    c
}

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

fn shard(experiment: &str, spec: &str, threads: &str, dir: &Path) {
    ok(runner(&[experiment, "--shard", spec, "--threads", threads, "--out"], &[dir]).output().unwrap());
}

fn merge(out: &Path, shards: &[&Path]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_runner"));
    c.arg("merge").arg("--out").arg(out).args(shards).current_dir(root());
    c.output().unwrap()
}

/// Every file of a whole run but the two that differ from run to run.
fn deterministic_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "timing.csv" && n != "run.json")
        .collect();
    names.sort();
    names
}

fn assert_same_outputs(single: &Path, merged: &Path, figures: bool) {
    let names = deterministic_files(single);
    assert_eq!(names.iter().any(|n| n.ends_with(".png")), figures, "figures in {names:?}");
    assert_eq!(deterministic_files(merged), names);
    for name in &names {
        let (a, b) = (std::fs::read(single.join(name)).unwrap(), std::fs::read(merged.join(name)).unwrap());
        assert!(a == b, "{name} differs between the single run and the merge");
    }
    // timing.csv: the same episodes in the same order (the microseconds differ).
    let keys = |d: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(d.join("timing.csv")).unwrap();
        text.lines().map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",")).collect()
    };
    assert_eq!(keys(single), keys(merged));
}

#[test]
fn three_shards_at_different_thread_counts_merge_to_the_single_run() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let dirs: Vec<PathBuf> = (1..=3).map(|k| t.join(format!("shard-{k}"))).collect();
    for (k, threads) in [(1, "1"), (2, "2"), (3, "3")] {
        shard("experiments/sweep.toml", &format!("{k}/3"), threads, &dirs[k - 1]);
        let files = deterministic_files(&dirs[k - 1]);
        assert_eq!(files, ["episodes.csv", "manifest.json"], "a shard writes no summary or figures");
    }
    ok(runner(&["experiments/sweep.toml", "--out"], &[&t.join("single")]).output().unwrap());
    // Shards given out of order.
    let out = ok(merge(&t.join("merged"), &[&dirs[2], &dirs[0], &dirs[1]]));
    assert_same_outputs(&t.join("single"), &t.join("merged"), true);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.join("merged/run.json")).unwrap()).unwrap();
    let ks: Vec<u64> = run["shards"].as_array().unwrap().iter().map(|s| s["k"].as_u64().unwrap()).collect();
    assert_eq!(ks, [1, 2, 3]);
    assert_eq!(run["shards"][1]["run"]["threads"].as_u64(), Some(2));
    println!("merge: {}", String::from_utf8_lossy(&out.stderr).trim());
}

/// The three shards of `fig7.toml` (small) in `t`, and a fourth folder holding the
/// second shard of another experiment.
fn small_shards(t: &Path) -> (Vec<PathBuf>, PathBuf) {
    let dirs: Vec<PathBuf> = (1..=3).map(|k| t.join(format!("shard-{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        shard("experiments/fig7.toml", &format!("{}/3", k + 1), "1", d);
    }
    let foreign = t.join("foreign");
    shard("experiments/fig6.toml", "2/3", "1", &foreign);
    (dirs, foreign)
}

#[test]
fn a_bad_set_of_shards_exits_2_naming_the_problem_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let (d, foreign) = small_shards(t);
    // A truncated copy of shard 2 (cut mid-row), and an unfinished one.
    let truncated = t.join("truncated");
    std::fs::create_dir_all(&truncated).unwrap();
    for f in ["manifest.json", "timing.csv", "run.json"] {
        std::fs::copy(d[1].join(f), truncated.join(f)).unwrap();
    }
    let episodes = std::fs::read(d[1].join("episodes.csv")).unwrap();
    std::fs::write(truncated.join("episodes.csv"), &episodes[..episodes.len() * 2 / 3]).unwrap();
    let unfinished = t.join("unfinished");
    std::fs::create_dir_all(&unfinished).unwrap();
    std::fs::write(unfinished.join(".episodes.partial.csv"), b"").unwrap();
    let cases: [(&str, Vec<&Path>, &str); 6] = [
        ("missing", vec![&d[0], &d[2]], "shard 2/3 missing"),
        ("duplicated", vec![&d[0], &d[1], &d[1], &d[2]], "shard 2/3 is given twice"),
        ("foreign", vec![&d[0], &foreign, &d[2]], "another experiment file"),
        ("truncated", vec![&d[0], &truncated, &d[2]], "truncated or changed"),
        ("unfinished", vec![&d[0], &unfinished, &d[2]], "did not finish"),
        ("not a shard", vec![&d[0], t, &d[2]], "no manifest.json"),
    ];
    for (what, shards, message) in cases {
        let out_dir = t.join(format!("out-{}", what.replace(' ', "-")));
        let out = merge(&out_dir, &shards);
        let stderr = String::from_utf8_lossy(&out.stderr);
        println!("{what}: {}", stderr.trim());
        assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
        assert!(stderr.contains(message), "{what}: {stderr}");
        assert!(!out_dir.exists(), "{what}: the merge wrote {}", out_dir.display());
    }
    // The output may not be a shard folder.
    let out = merge(&d[1], &[&d[0], &d[1], &d[2]]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is one of the shard folders"));
    assert!(!d[1].join("summary.csv").exists());
    // The named folder is the offending one.
    let out = merge(&t.join("out"), &[&d[0], &truncated, &d[2]]);
    assert!(String::from_utf8_lossy(&out.stderr).contains(&truncated.join("episodes.csv").display().to_string()));
    // And the good set merges.
    ok(merge(&t.join("out"), &[&d[0], &d[1], &d[2]]));
}

#[test]
fn a_killed_shard_resumed_merges_to_the_single_run() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let experiment = "crates/runner/tests/data/interrupt.toml";
    let dirs: Vec<PathBuf> = (1..=3).map(|k| t.join(format!("shard-{k}"))).collect();
    shard(experiment, "1/3", "2", &dirs[0]);
    shard(experiment, "3/3", "2", &dirs[2]);
    let partial = dirs[1].join(".episodes.partial.csv");
    let mut child = runner(&[experiment, "--shard", "2/3", "--threads", "1", "--out"], &[&dirs[1]])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while std::fs::read_to_string(&partial).map_or(0, |t| t.lines().count()) <= 10 {
        assert!(started.elapsed() < Duration::from_secs(60), "no rows appeared");
        assert!(child.try_wait().unwrap().is_none(), "the shard ended before it could be killed");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let rows = std::fs::read_to_string(&partial).unwrap().lines().count() - 1;
    // Unfinished: the merge refuses it.
    assert_eq!(merge(&t.join("merged"), &[&dirs[0], &dirs[1], &dirs[2]]).status.code(), Some(2));
    // Resuming it as another shard is refused; as itself, it finishes.
    let wrong = runner(&[experiment, "--shard", "1/3", "--resume", "--out"], &[&dirs[1]]).output().unwrap();
    assert_eq!(wrong.status.code(), Some(2), "{}", String::from_utf8_lossy(&wrong.stderr));
    let resumed = ok(runner(&[experiment, "--shard", "2/3", "--resume", "--out"], &[&dirs[1]]).output().unwrap());
    assert!(String::from_utf8_lossy(&resumed.stderr).contains("resuming after"));
    ok(merge(&t.join("merged"), &[&dirs[0], &dirs[1], &dirs[2]]));
    ok(runner(&[experiment, "--out"], &[&t.join("single")]).output().unwrap());
    assert_same_outputs(&t.join("single"), &t.join("merged"), false);
    println!("shard 2/3 killed after {rows} of its episodes, resumed, merged: identical to the single run");
}

#[test]
fn bad_shard_arguments_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, message) in [
        (vec!["experiments/fig7.toml", "--shard", "0/3"], "1 <= K <= N"),
        (vec!["experiments/fig7.toml", "--shard", "4/3"], "1 <= K <= N"),
        (vec!["experiments/fig7.toml", "--shard", "two/3"], "1 <= K <= N"),
        (vec!["experiments/fig7.toml", "--shard", "1/100000"], "fewer than 100000 shards"),
    ] {
        let out = runner(&args, &[]).arg("--out").arg(tmp.path().join("x")).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    // A refused --resume (nothing to resume) leaves a finished shard as it was.
    let done = tmp.path().join("done");
    shard("experiments/fig7.toml", "1/3", "1", &done);
    let out = runner(&["experiments/fig7.toml", "--shard", "1/3", "--resume", "--out"], &[&done]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(done.join("manifest.json").exists(), "the refused resume removed the finished shard's manifest");
    // --shard needs --out (a slice never lands in results/).
    let out = runner(&["experiments/fig7.toml", "--shard", "1/3"], &[]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--out"));
}
