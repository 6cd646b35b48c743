//! The runner as a library: the run a command makes, made without a process.

use std::path::Path;
use std::process::Command;

use runner::config::Experiment;
use runner::run::{RunOptions, run};

#[test]
fn a_library_run_writes_what_the_command_writes() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small.toml");
    let dir = tempfile::tempdir().unwrap();
    let experiment = Experiment::load(&file).unwrap();
    let finished = std::sync::atomic::AtomicU64::new(0);
    let options = RunOptions {
        out: dir.path().join("lib"),
        threads: Some(2),
        resume: false,
        shard: None,
        progress: &|n| {
            finished.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        },
        notice: &|m| panic!("a fresh run has nothing to say: {m}"),
    };
    let done = run(&experiment, &options).unwrap();
    assert_eq!(done.totals.episodes, experiment.episode_count());
    assert_eq!(finished.load(std::sync::atomic::Ordering::Relaxed), experiment.episode_count());
    assert_eq!(done.figures, ["trend.png"]);
    let status = Command::new(env!("CARGO_BIN_EXE_runner"))
        .arg(&file)
        .args(["--no-progress", "--threads", "1", "--out"])
        .arg(dir.path().join("cli"))
        .status()
        .unwrap();
    assert!(status.success());
    for name in ["episodes.csv", "summary.csv", "manifest.json", "trend.png"] {
        let (a, b) = (dir.path().join("lib").join(name), dir.path().join("cli").join(name));
        assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap(), "{name} differs");
    }
    // Bad input is exit code 2, with nothing written.
    let bad = RunOptions { out: dir.path().join("none"), threads: Some(0), ..options };
    let e = run(&experiment, &bad).unwrap_err();
    assert_eq!(e.code, 2, "{:#}", e.error);
    assert!(!dir.path().join("none").exists());
}
