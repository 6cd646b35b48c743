//! A sweep killed with SIGKILL part-way leaves no file under its final name, and
//! `--resume` finishes it byte-identical to an uninterrupted run, with a timing row
//! for every episode.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn runner(out: &Path, extra: &[&str]) -> Command {
    runner_on("interrupt.toml", out, extra)
}

fn runner_on(file: &str, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_runner"));
    c.arg(data(file)).args(["--no-progress", "--out"]).arg(out).args(extra);
    c
}

fn read(file: &Path) -> String {
    std::fs::read_to_string(file).unwrap()
}

/// The (cell, planner, seed) of every timing row: the run-to-run numbers aside.
fn timing_keys(file: &Path) -> Vec<String> {
    read(file).lines().map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",")).collect()
}

#[test]
fn killed_sweep_resumes_to_the_same_result() {
    kill_and_resume("interrupt.toml", 8000);
}

/// The same among moving obstacles (the `obstacle_speed` column, the predictive
/// planner's tracks): resumed byte-identical.
#[test]
fn killed_moving_sweep_resumes_to_the_same_result() {
    kill_and_resume("interrupt_moving.toml", 4000);
}

fn kill_and_resume(file: &str, total: usize) {
    let root = tempfile::tempdir().unwrap();
    let (killed, whole) = (root.path().join("killed"), root.path().join("whole"));
    let partial = killed.join(".episodes.partial.csv");

    let mut child = runner_on(file, &killed, &["--threads", "1"]).stderr(Stdio::null()).spawn().unwrap();
    // Kill once at least one batch of rows is on disk, well before the end.
    let started = Instant::now();
    loop {
        let rows = std::fs::read_to_string(&partial).map_or(0, |t| t.lines().count());
        if rows > 10 {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no rows appeared");
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be killed");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!killed.join("episodes.csv").exists(), "a file under its final name after a kill");
    assert!(!killed.join("summary.csv").exists());
    let rows_before = std::fs::read_to_string(&partial).unwrap().lines().count() - 1;
    assert!(rows_before < total, "killed after the end");

    let out = runner_on(file, &killed, &["--resume"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming after"));
    assert!(!partial.exists());
    assert!(runner_on(file, &whole, &[]).status().unwrap().success());
    for file in ["episodes.csv", "summary.csv", "manifest.json"] {
        assert_eq!(read(&killed.join(file)), read(&whole.join(file)), "{file} differs");
    }
    assert_eq!(timing_keys(&killed.join("timing.csv")), timing_keys(&whole.join("timing.csv")));
    println!("{file}: killed after {rows_before} of {total} episodes; resumed to an identical result");
}

#[test]
fn resume_refuses_a_changed_experiment() {
    let root = tempfile::tempdir().unwrap();
    let out_dir = root.path().join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    // A partial run of a different experiment text.
    std::fs::write(out_dir.join(".episodes.partial.resume"), "0000000000000000").unwrap();
    std::fs::write(out_dir.join(".episodes.partial.csv"), "").unwrap();
    let out = runner(&out_dir, &["--resume"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("changed since the interrupted run"));
    // Nothing to resume at all.
    let empty = root.path().join("empty");
    let out = runner(&empty, &["--resume"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no interrupted run to resume"));
}
