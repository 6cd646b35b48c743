//! The `runner` command line.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::{Parser, Subcommand};
use geometry::Segment;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use runner::config::Experiment;
use runner::report::RunInfo;
use runner::run::{Failure, RunOptions, bad_input, pool, run_failed};
use runner::shard::{self, ShardSpec};
use runner::sweep::{self, EpisodeId, Totals};
use runner::{output, replay, scene};

/// `println!` that fails instead of panicking when standard output is closed (a
/// broken pipe ends the program quietly, as Unix tools do: see [`main`]).
macro_rules! out {
    ($($arg:tt)*) => {
        writeln!(std::io::stdout().lock(), $($arg)*).map_err(run_failed)?
    };
}

#[derive(Parser, Debug)]
#[command(
    name = "runner",
    version,
    about = "Batch experiments for Dubins-path obstacle avoidance: seeded, parallel, reproducible.",
    after_help = "Examples:\n  runner experiments/fig6.toml                 run an experiment into results/fig6/\n  runner experiments/sweep.toml --threads 2 --out /tmp/sweep\n  runner plan experiments/fig8.toml            the known-map path of the scene\n  runner fly experiments/fig6.toml --plot fly.png\n  runner fly experiments/fig8.toml --cell 0 --planner \"dynamic, shape known\" --seed 18 --trace t.csv --gif f.gif\n  runner check                                 re-run experiments/ and compare with results/\n  runner experiments/sweep.toml --resume       finish an interrupted run\n  runner experiments/sweep.toml --shard 2/3 --out /tmp/s/shard-2\n  runner merge --out /tmp/s /tmp/s/shard-1 /tmp/s/shard-2 /tmp/s/shard-3\n  runner export planner-arena results/compare --out compare.db\n  runner report results/compare                one report.html of the folder\n\nExit codes: 0 done, 1 a run failed, 2 bad input.",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    /// The experiment file to run.
    #[arg(required = true)]
    experiment: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder (default: results/<name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar (it is hidden anyway when standard error is not a terminal).
    #[arg(long)]
    no_progress: bool,
    /// Finish an interrupted run: keep the episodes its partial episodes.csv holds
    /// and run the rest (the result is identical to an uninterrupted run).
    #[arg(long)]
    resume: bool,
    /// Run only slice K of N of the episode order (contiguous blocks of nearly equal
    /// size) into --out: episodes.csv, timing.csv and a shard manifest.json, no
    /// summary or figures; `runner merge` joins the slices.
    #[arg(long, value_name = "K/N", requires = "out")]
    shard: Option<ShardSpec>,
    #[command(flatten)]
    stepping: SteppingArg,
    /// Check the experiment (and the shard) and print the episodes it would run;
    /// run nothing and write nothing.
    #[arg(long)]
    dry_run: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Lists the planner kinds: each one's keys (with units) and what it needs.
    Kinds,
    /// Prints the known-map path of a scene: `length=<metres>`, then a line per segment.
    Plan {
        /// A scene or experiment file (its unjittered scene and first cell).
        scene: PathBuf,
    },
    /// Re-runs every experiment under a folder and compares its deterministic outputs
    /// with the committed results (episodes.csv and summary.csv, numbers within 1e-9
    /// relative or 1e-12 absolute). Prints a table of what moved and exits 1.
    Check {
        /// Where the experiment files are.
        #[arg(long, default_value = "experiments")]
        experiments: PathBuf,
        /// Where the committed results are (`<results>/<name>/`).
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Fly only the first N scene seeds of every cell and compare their rows (the
        /// summaries, which pool every seed, are then compared only for experiments
        /// with no more seeds than that). Default: every seed.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        seeds: Option<u64>,
        #[command(flatten)]
        stepping: SteppingArg,
    },
    /// Joins the shard folders of one experiment (`runner EXP --shard K/N`) into
    /// exactly what a single run writes: episodes.csv, summary.csv, manifest.json and
    /// the figures, byte for byte (timing.csv concatenated; run.json records the
    /// shards). A missing, duplicated, foreign or truncated shard is exit 2 with
    /// nothing written.
    Merge {
        /// Output folder.
        #[arg(long, required = true)]
        out: PathBuf,
        /// Worker threads for the figures (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// The shard folders, in any order.
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
    },
    /// Writes one self-contained report.html into a results folder: its summary and
    /// comparison tables (sortable), every figure (embedded: no network needed to
    /// open it) and the command that replays each collision and timeout. With
    /// --redraw, first draws the folder's figures again from its episodes.csv (no
    /// episode is flown but the one each paths figure shows), and rewrites the
    /// summary and manifest from it.
    Report {
        /// The results folder (holding episodes.csv and manifest.json).
        dir: PathBuf,
        /// The experiment file (default: the manifest's source under experiments/).
        #[arg(long)]
        experiment: Option<PathBuf>,
        /// First write summary.csv, manifest.json, the comparison and every figure
        /// again from episodes.csv.
        #[arg(long)]
        redraw: bool,
    },
    /// Exports results folders to another tool's format.
    #[command(subcommand)]
    Export(Export),
    /// Flies one episode and prints one `column=value` line per episodes.csv column.
    /// With --cell or --seed: that episode of the experiment (its scene variant),
    /// exactly as the sweep flew it; without: the scene as written, first cell.
    Fly(FlyArgs),
}

#[derive(Subcommand, Debug)]
enum Export {
    /// An SQLite database in OMPL's benchmark schema, for Planner Arena: one
    /// experiment per cell, one planner configuration per planner, one run per episode
    /// (the guide's "Planner Arena export" says what each column holds).
    PlannerArena {
        /// The database to write (replaced if it exists; nothing is written on an
        /// error).
        #[arg(long, required = true)]
        out: PathBuf,
        /// Results folders (each with manifest.json, episodes.csv and timing.csv).
        #[arg(required = true, value_name = "RESULTS_DIR")]
        results: Vec<PathBuf>,
    },
}

#[derive(clap::Args, Debug)]
struct FlyArgs {
    /// The experiment file.
    experiment: PathBuf,
    /// The cell (index, as in episodes.csv; default 0).
    #[arg(long)]
    cell: Option<usize>,
    /// The planner, by name (default: the first).
    #[arg(long)]
    planner: Option<String>,
    /// The scene seed (default: the first).
    #[arg(long)]
    seed: Option<u64>,
    /// Draw the episode into this PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write one row per tick into this CSV.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Animate the episode into this GIF.
    #[arg(long)]
    gif: Option<PathBuf>,
    /// Seconds of flight between animation frames.
    #[arg(long, default_value_t = 0.25)]
    frame_dt: f64,
    /// Animation frames a second of playback (with --frame-dt 1, a 10 times speed-up).
    #[arg(long, default_value_t = 10.0)]
    fps: f64,
    #[command(flatten)]
    stepping: SteppingArg,
}

/// `--stepping`, shared by a run, `check` and `fly`.
#[derive(clap::Args, Debug, Clone, Copy)]
struct SteppingArg {
    /// How flights check each tick's motion: `events` (default: windows of each
    /// planned segment checked once whole) or `ticks` (every tick's piece; the
    /// reference). Same results.
    #[arg(long = "stepping", value_name = "STEPPING", default_value = "events")]
    value: planner::Stepping,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Kinds) => kinds(),
        Some(Command::Plan { scene }) => plan(scene),
        Some(Command::Fly(args)) => fly(args),
        Some(Command::Check { experiments, results, threads, seeds, stepping }) => {
            check(experiments, results, *threads, *seeds, stepping.value)
        }
        Some(Command::Merge { out, threads, shards }) => merge(out, *threads, shards),
        Some(Command::Report { dir, experiment, redraw }) => report(dir, experiment.as_deref(), *redraw),
        Some(Command::Export(Export::PlannerArena { out, results })) => export_arena(out, results),
        None => run(&cli),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`runner plan ... | head -1`): nothing is left to say to it.
        Err(f) if is_broken_pipe(&f.error) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("runner: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}

/// Whether `error` is, at bottom, a write to a closed pipe.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .any(|e| e.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe))
}

fn export_arena(out: &Path, results: &[PathBuf]) -> Result<(), Failure> {
    let e = runner::arena::export(results, out)?;
    out!(
        "{}: {} experiments (cells), {} planner configurations, {} runs",
        out.display(),
        e.experiments,
        e.planners,
        e.runs
    );
    for dir in &e.untimed {
        out!("{}: no timing.csv (committed results keep none), so its time columns are empty", dir.display());
    }
    Ok(())
}

fn load(path: &Path) -> Result<Experiment, Failure> {
    Experiment::load(path).map_err(bad_input)
}

fn kinds() -> Result<(), Failure> {
    for kind in runner::registry::Registry::new().kinds() {
        let d = kind.description;
        let n = d.needs;
        let needs = [(n.senses, "senses"), (n.knows_map, "knows the map"), (n.range_rates, "reads range rates")]
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, what)| *what)
            .chain((!n.moving).then_some("static scenes only"))
            .collect::<Vec<_>>()
            .join(", ");
        out!("{}: {} ({needs})", d.name, d.summary);
        // Every key the kind's configuration has, with its default.
        let defaults = kind.configure(&toml::Table::new()).map(|c| c.keys).unwrap_or_default();
        for k in planner::describe::COMMON_KEYS.iter().chain(d.keys) {
            let default = defaults.get(k.name).map(|v| format!("default {v}"));
            let notes: Vec<String> =
                (!k.unit.is_empty()).then(|| k.unit.to_string()).into_iter().chain(default).collect();
            let notes = if notes.is_empty() { String::new() } else { format!(" ({})", notes.join(", ")) };
            out!("  {}{notes}: {}", k.name, k.what);
        }
    }
    Ok(())
}

fn plan(path: &Path) -> Result<(), Failure> {
    let experiment = load(path)?;
    let cell = &experiment.cells[0];
    let world = scene::world(&experiment, cell, experiment.file.seeds.start, false).map_err(bad_input)?;
    let (start, goal) = experiment.poses(experiment.file.seeds.start).map_err(bad_input)?;
    let path = sweep::known_path(&world, start, goal, cell)
        .ok_or_else(|| run_failed(anyhow::anyhow!("no known-map path exists for this scene")))?;
    out!("length={}", path.length());
    for s in path.segments() {
        match s {
            Segment::Line(l) => {
                let e = l.end();
                out!("line from=({},{}) to=({},{}) length={}", l.start.x, l.start.y, e.x, e.y, l.length);
            }
            Segment::Arc(a) => {
                let (p, q) = (a.start(), a.end());
                let c = a.circle;
                out!(
                    "arc from=({},{}) to=({},{}) center=({},{}) radius={} turn={} sweep={} length={}",
                    p.x,
                    p.y,
                    q.x,
                    q.y,
                    c.center.x,
                    c.center.y,
                    c.radius,
                    c.turn.letter(),
                    a.sweep,
                    a.length()
                );
            }
        }
    }
    Ok(())
}

/// The episode `runner fly` names, and whether it is the experiment's jittered one.
fn chosen_episode(experiment: &Experiment, args: &FlyArgs) -> Result<(EpisodeId, bool), Failure> {
    let file = args.experiment.display();
    let cell = args.cell.unwrap_or(0);
    if cell >= experiment.cells.len() {
        let n = experiment.cells.len();
        return Err(bad_input(anyhow::anyhow!("{file}: --cell {cell}: the experiment has cells 0..={}", n - 1)));
    }
    let planner = match &args.planner {
        None => 0,
        Some(name) => experiment.planner_index(name).ok_or_else(|| {
            let names = experiment.planner_names().join(", ");
            bad_input(anyhow::anyhow!("{file}: no planner named {name:?} (have: {names})"))
        })?,
    };
    let seeds = experiment.file.seeds;
    let seed = args.seed.unwrap_or(seeds.start);
    if !(seeds.start..seeds.start + seeds.count).contains(&seed) {
        let last = seeds.start + seeds.count - 1;
        return Err(bad_input(anyhow::anyhow!(
            "{file}: --seed {seed}: the experiment has seeds {}..={last}",
            seeds.start
        )));
    }
    let id = sweep::episodes(experiment)
        .find(|e| e.cell == cell && e.planner == planner && e.seed == seed)
        .expect("every cell, planner and seed in range is an episode");
    Ok((id, args.cell.is_some() || args.seed.is_some()))
}

fn fly(args: &FlyArgs) -> Result<(), Failure> {
    let experiment = Experiment { stepping: args.stepping.value, ..load(&args.experiment)? };
    if !(args.frame_dt.is_finite() && args.frame_dt > 0.0) {
        return Err(bad_input(anyhow::anyhow!("--frame-dt must be positive, got {}", args.frame_dt)));
    }
    if !(args.fps.is_finite() && (0.1..=50.0).contains(&args.fps)) {
        return Err(bad_input(anyhow::anyhow!("--fps must be between 0.1 and 50, got {}", args.fps)));
    }
    let (id, jittered) = chosen_episode(&experiment, args)?;
    let frame_dt = args.gif.as_ref().map(|_| args.frame_dt);
    let r = replay::replay(&experiment, id, jittered, frame_dt).map_err(bad_input)?;
    for (column, value) in r.episode.record.fields() {
        out!("{column}={value}");
    }
    if let Some(file) = &args.trace {
        replay::write_trace(file, &r).map_err(run_failed)?;
    }
    if let Some(file) = &args.plot {
        replay::write_plot(file, &experiment, &r).map_err(run_failed)?;
    }
    if let Some(file) = &args.gif {
        replay::write_gif(file, &experiment, &r, args.fps).map_err(run_failed)?;
    }
    Ok(())
}

fn check(
    experiments: &Path,
    results: &Path,
    threads: Option<usize>,
    seeds: Option<u64>,
    stepping: planner::Stepping,
) -> Result<(), Failure> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(experiments)
        .with_context(|| format!("cannot read the experiments folder {}", experiments.display()))
        .map_err(bad_input)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(bad_input(anyhow::anyhow!("no experiment files in {}", experiments.display())));
    }
    let (pool, _) = pool(threads)?;
    let mut all = Vec::new();
    let clock = Instant::now();
    for file in &files {
        let experiment = Experiment { stepping, ..load(file)? };
        let committed = results.join(&experiment.file.name);
        let moved = pool.install(|| runner::check::compare(&experiment, &committed, seeds)).map_err(run_failed)?;
        let flown = seeds.map_or(experiment.episode_count(), |n| {
            experiment.episode_count() / experiment.file.seeds.count.max(1) * n.min(experiment.file.seeds.count)
        });
        eprintln!(
            "check {}: {} episodes, {}",
            experiment.file.name,
            flown,
            if moved.is_empty() { "unchanged".to_string() } else { format!("{} differences", moved.len()) }
        );
        all.extend(moved);
    }
    if all.is_empty() {
        eprintln!(
            "check: {} experiments match {} ({:.1} s)",
            files.len(),
            results.display(),
            clock.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    write!(std::io::stdout().lock(), "{}", runner::check::table(&all)).map_err(run_failed)?;
    Err(run_failed(anyhow::anyhow!(
        "{} values moved; if the change is meant to move them, run scripts/update-results.sh and commit the results with the reason",
        all.len()
    )))
}

fn progress_bar(cli: &Cli, experiment: &Experiment, episodes: u64) -> ProgressBar {
    let bar = ProgressBar::new(episodes);
    if cli.no_progress || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {pos}/{len} episodes, {per_sec}, ETA {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(experiment.file.name.clone());
    bar
}

fn run(cli: &Cli) -> Result<(), Failure> {
    let path = cli.experiment.as_ref().expect("clap requires the experiment");
    let experiment = Experiment { stepping: cli.stepping.value, ..load(path)? };
    if cli.dry_run {
        let ids = runner::run::ids(&experiment, cli.shard)?;
        runner::run::check_scenes(&experiment)?;
        let shard = cli.shard.map_or(String::new(), |s| format!(" shard {s}:"));
        let cells = experiment.cells.len();
        out!(
            "{}:{shard} episodes {}..{} of {} ({cells} {})",
            experiment.file.name,
            ids.start,
            ids.end,
            experiment.episode_count(),
            if cells == 1 { "cell" } else { "cells" }
        );
        if let Some(map) = &experiment.map {
            out!("{}", map.summary());
        }
        return Ok(());
    }
    let total = runner::run::ids(&experiment, cli.shard)?;
    let bar = progress_bar(cli, &experiment, total.end - total.start);
    let options = RunOptions {
        out: cli.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&experiment.file.name)),
        threads: cli.threads,
        resume: cli.resume,
        shard: cli.shard,
        progress: &|n| bar.inc(n),
        notice: &|m| bar.suspend(|| eprintln!("{m}")),
    };
    let done = runner::run::run(&experiment, &options)?;
    bar.finish_and_clear();
    let t = &done.totals;
    match cli.shard {
        None => report_finished(&experiment, t, &done.dir, &done.run, &done.figures),
        Some(s) => eprintln!(
            "{} shard {s}: episodes {}..{}, {} successes, {} collisions, {} timeouts in {:.2} s ({} threads) -> {}",
            experiment.file.name,
            done.ids.start,
            done.ids.end,
            t.successes,
            t.collisions,
            t.timeouts,
            done.run.wall_time_s,
            done.run.threads,
            done.dir.display()
        ),
    }
    Ok(())
}

/// `runner report`: the figures drawn again if asked, then report.html.
fn report(dir: &Path, experiment: Option<&Path>, redraw: bool) -> Result<(), Failure> {
    let file = runner::html::experiment_of(dir, experiment).map_err(bad_input)?;
    let experiment = Experiment::load(&file).map_err(|e| bad_input(anyhow::anyhow!("{e}")))?;
    let episodes = dir.join("episodes.csv");
    let Ok(bytes) = std::fs::read(&episodes) else {
        return Err(bad_input(anyhow::anyhow!("{}: no episodes.csv (is it a results folder?)", dir.display())));
    };
    let records = runner::figures::parse_episodes(&bytes, &episodes).map_err(bad_input)?;
    if redraw {
        // Everything a run writes after its episodes but run.json: the summary, the
        // manifest (it records the figures' configuration), the comparison, figures.
        // The rows must be this experiment's episodes, in order, every one.
        let mut totals = runner::sweep::Totals::new(&experiment);
        let all = experiment.episode_count();
        let counted = runner::resume::count_rows(&experiment, 0..all, &bytes, &episodes, &mut totals)
            .map_err(|e| bad_input(e.context(format!("{} is not this experiment's run", dir.display()))))?;
        if counted != all {
            return Err(bad_input(anyhow::anyhow!(
                "{}: {counted} rows; the experiment has {all} episodes",
                episodes.display()
            )));
        }
        runner::report::summary(&experiment, &totals, &dir.join("summary.csv")).map_err(run_failed)?;
        runner::report::manifest(&experiment, &totals, &dir.join("manifest.json")).map_err(run_failed)?;
        runner::comparison::write(&experiment, dir, &records).map_err(run_failed)?;
        let figures = runner::figures::draw(&experiment, dir, &records).map_err(run_failed)?;
        eprintln!("{}: drew {}", dir.display(), figures.iter().map(|f| f.file.as_str()).collect::<Vec<_>>().join(", "));
    }
    let written = runner::html::write(&experiment, &file, dir, &records).map_err(run_failed)?;
    eprintln!("wrote {}", written.display());
    Ok(())
}

/// Joins shard folders into the single-machine outputs in `out`.
fn merge(out: &Path, threads: Option<usize>, dirs: &[PathBuf]) -> Result<(), Failure> {
    let (pool, threads) = pool(threads)?;
    let clock = Instant::now();
    let same = |a: &Path, b: &Path| a.canonicalize().ok().zip(b.canonicalize().ok()).is_some_and(|(x, y)| x == y);
    if let Some(d) = dirs.iter().find(|d| same(d, out)) {
        return Err(bad_input(anyhow::anyhow!(
            "merge: --out {} is one of the shard folders ({}); the merge would overwrite that shard",
            out.display(),
            d.display()
        )));
    }
    let merged = shard::load(dirs).map_err(|e| bad_input(e.context("merge")))?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("output folder {} cannot be created", out.display()))
        .map_err(bad_input)?;
    output::write(&out.join("episodes.csv"), &merged.episodes).map_err(run_failed)?;
    output::write(&out.join("timing.csv"), &merged.timing).map_err(run_failed)?;
    // The array's wall time if its tasks ran side by side: the slowest shard's.
    let wall = |r: &shard::ShardRun| r.run.as_ref().and_then(|v| v["wall_time_s"].as_f64()).unwrap_or(f64::NAN);
    let shards: Vec<serde_json::Value> = merged
        .shards
        .iter()
        .map(|r| serde_json::json!({ "dir": r.dir, "k": r.manifest.shard.k, "n": r.manifest.shard.n, "run": r.run }))
        .collect();
    let run = RunInfo {
        wall_time_s: merged.shards.iter().map(wall).fold(0.0, f64::max),
        episodes_flown: merged.totals.episodes,
        resumed: 0,
        threads,
        shards: serde_json::Value::Array(shards),
    };
    let figures = runner::run::finish(&merged.experiment, &merged.totals, out, &run, &pool)?;
    report_finished(&merged.experiment, &merged.totals, out, &run, &figures);
    eprintln!("merge: {} shards joined in {:.2} s", merged.shards.len(), clock.elapsed().as_secs_f64());
    Ok(())
}

/// The line a finished run (or merge) ends with.
fn report_finished(experiment: &Experiment, totals: &Totals, dir: &Path, run: &RunInfo, figures: &[String]) {
    eprintln!(
        "{}: {} episodes, {} successes, {} collisions, {} timeouts in {:.2} s ({:.0} episodes/s, {} threads) -> {}{}",
        experiment.file.name,
        totals.episodes,
        totals.successes,
        totals.collisions,
        totals.timeouts,
        run.wall_time_s,
        run.episodes_flown as f64 / run.wall_time_s.max(1e-9),
        run.threads,
        dir.display(),
        if figures.is_empty() { String::new() } else { format!(" (figures: {})", figures.join(", ")) }
    );
}
