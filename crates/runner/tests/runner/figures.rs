//! The figures, checked from their geometry: one colour per planner name in every
//! figure of a run, no legend over data, data inside the frame; and the HTML report.

use std::path::{Path, PathBuf};
use std::process::Command;

use runner::config::Experiment;
use runner::plot::canvas::overlaps;
use runner::plot::style;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// Runs tests/data/figures.toml into a temporary folder.
fn run() -> (tempfile::TempDir, Experiment) {
    let dir = tempfile::tempdir().unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_runner"))
        .arg(data("figures.toml"))
        .args(["--no-progress", "--out"])
        .arg(dir.path())
        .status()
        .unwrap();
    assert!(status.success());
    (dir, Experiment::load(&data("figures.toml")).unwrap())
}

#[test]
fn a_planner_has_one_colour_in_every_figure_and_no_legend_covers_data() {
    let (dir, experiment) = run();
    let records = runner::figures::read_episodes(dir.path()).unwrap();
    let figures = runner::figures::draw(&experiment, dir.path(), &records).unwrap();
    assert_eq!(figures.len(), experiment.plots.len());
    let names = experiment.planner_names();
    let mut seen: Vec<(String, plotters::style::RGBColor, String)> = Vec::new();
    for f in &figures {
        // The planner each drawn legend entry names: the longest name its label starts
        // with, followed by the label's end or punctuation ("online, r = 3 m (…)").
        for (label, colour) in &f.geometry.entries {
            let owner = names
                .iter()
                .filter(|n| {
                    label
                        .strip_prefix(n.as_str())
                        .is_some_and(|rest| rest.is_empty() || rest.starts_with([' ', ':', ',']))
                })
                .max_by_key(|n| n.len());
            let Some(name) = owner else { continue };
            assert_eq!(*colour, style::planner(name).colour, "{name} in {}: {label}", f.file);
            if let Some((_, c, other)) = seen.iter().find(|(n, _, _)| n == name) {
                assert_eq!(c, colour, "{name}: one colour in {other}, another in {}", f.file);
            }
            seen.push((name.clone(), *colour, f.file.clone()));
        }
        let g = &f.geometry;
        assert!(!g.plots.is_empty(), "{}: no plotting area", f.file);
        let legend = g.legend.unwrap_or_else(|| panic!("{}: no legend", f.file));
        for plot in &g.plots {
            assert!(!overlaps(legend, *plot), "{}: the legend {legend:?} overlaps the data area {plot:?}", f.file);
        }
        assert!(!g.marks.is_empty(), "{}: nothing drawn", f.file);
        for &(x, y) in &g.marks {
            let inside = g.plots.iter().any(|p| x >= p[0] - 1 && x <= p[2] + 1 && y >= p[1] - 1 && y <= p[3] + 1);
            assert!(inside, "{}: a mark at ({x}, {y}) is outside every plotting area {:?}", f.file, g.plots);
        }
    }
    // Every planner was named in some figure's legend, the unknown name included.
    for name in ["online", "bug", "my planner", "known-map"] {
        assert!(seen.iter().any(|(n, _, _)| n == name), "{name} was in no figure");
    }
}

#[test]
fn the_report_embeds_every_figure_and_a_replay_per_failure() {
    let (dir, _) = run();
    let out = Command::new(env!("CARGO_BIN_EXE_runner"))
        .args(["report"])
        .arg(dir.path())
        .arg("--experiment")
        .arg(data("figures.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    for png in [
        "success.png",
        "replans.png",
        "ratio.png",
        "outcomes.png",
        "field.png",
        "panels.png",
        "radii.png",
        "heat.png",
        "zoom.png",
        "comparison_ratio_ecdf.png",
    ] {
        assert!(html.contains(&format!("alt=\"{png}\"")), "{png} is not in the report");
    }
    assert!(!html.contains("http://") && !html.contains("https://"), "the report loads something from the network");
    let episodes = std::fs::read_to_string(dir.path().join("episodes.csv")).unwrap();
    let failures = episodes.lines().filter(|l| l.contains(",collision,") || l.contains(",timeout,")).count();
    assert!(failures > 0, "the test experiment should have failures to replay");
    assert_eq!(html.matches("runner fly ").count(), failures);
    // A folder without results is bad input, exit 2, nothing written.
    let empty = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_runner"))
        .arg("report")
        .arg(empty.path())
        .arg("--experiment")
        .arg(data("figures.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!empty.path().join("report.html").exists());
}
