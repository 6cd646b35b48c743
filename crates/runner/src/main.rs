//! The `runner` command line.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::{Parser, Subcommand};
use geometry::Segment;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use runner::config::Experiment;
use runner::sweep::{self, COLUMNS, Totals};
use runner::{output, report, resume, scene};

#[derive(Parser, Debug)]
#[command(
    name = "runner",
    version,
    about = "Batch experiments for Dubins-path obstacle avoidance: seeded, parallel, reproducible.",
    after_help = "Examples:\n  runner experiments/fig6.toml                 run an experiment into results/fig6/\n  runner experiments/sweep.toml --threads 2 --out /tmp/sweep\n  runner plan experiments/fig8.toml            the known-map path of the scene\n  runner fly experiments/fig6.toml --plot fly.png\n  runner check                                 re-run experiments/ and compare with results/\n  runner experiments/sweep.toml --resume       finish an interrupted run\n\nExit codes: 0 done, 1 a run failed, 2 bad input.",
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
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Prints the known-map path of a scene: `length=<metres>`, then a line per segment.
    Plan {
        /// A scene or experiment file (its unjittered scene and first cell).
        scene: PathBuf,
    },
    /// Re-runs every experiment under a folder and compares each episode with the
    /// committed results: outcome and replan counts exactly, flown and known-map
    /// lengths within 1e-9 relative. Prints a table of what moved and exits 1.
    Check {
        /// Where the experiment files are.
        #[arg(long, default_value = "experiments")]
        experiments: PathBuf,
        /// Where the committed results are (`<results>/<name>/episodes.csv`).
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Flies one episode on a scene and prints its metrics.
    Fly {
        /// A scene or experiment file (its unjittered scene, first cell).
        scene: PathBuf,
        /// The planner to fly, by name (default: the first).
        #[arg(long)]
        planner: Option<String>,
        /// Draw the flight into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
}

/// A failure and its exit code.
struct Failure {
    code: u8,
    error: anyhow::Error,
}

fn bad_input(error: impl Into<anyhow::Error>) -> Failure {
    Failure { code: 2, error: error.into() }
}

fn run_failed(error: impl Into<anyhow::Error>) -> Failure {
    Failure { code: 1, error: error.into() }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Plan { scene }) => plan(scene),
        Some(Command::Fly { scene, planner, plot }) => fly(scene, planner.as_deref(), plot.as_deref()),
        Some(Command::Check { experiments, results, threads }) => check(experiments, results, *threads),
        None => run(&cli),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("runner: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}

fn load(path: &Path) -> Result<Experiment, Failure> {
    Experiment::load(path).map_err(bad_input)
}

fn plan(path: &Path) -> Result<(), Failure> {
    let experiment = load(path)?;
    let world = scene::world(&experiment, experiment.file.seeds.start, false).map_err(bad_input)?;
    let cell = &experiment.cells[0];
    let path = sweep::known_path(&world, experiment.start, experiment.goal, cell)
        .ok_or_else(|| run_failed(anyhow::anyhow!("no known-map path exists for this scene")))?;
    println!("length={}", path.length());
    for s in path.segments() {
        match s {
            Segment::Line(l) => {
                let e = l.end();
                println!("line from=({},{}) to=({},{}) length={}", l.start.x, l.start.y, e.x, e.y, l.length);
            }
            Segment::Arc(a) => {
                let (p, q) = (a.start(), a.end());
                println!(
                    "arc from=({},{}) to=({},{}) center=({},{}) radius={} turn={} sweep={} length={}",
                    p.x,
                    p.y,
                    q.x,
                    q.y,
                    a.circle.center.x,
                    a.circle.center.y,
                    a.circle.radius,
                    a.circle.turn.letter(),
                    a.sweep,
                    a.length()
                );
            }
        }
    }
    Ok(())
}

fn fly(path: &Path, planner: Option<&str>, plot: Option<&Path>) -> Result<(), Failure> {
    let experiment = load(path)?;
    let seed = experiment.file.seeds.start;
    let world = scene::world(&experiment, seed, false).map_err(bad_input)?;
    let cell = &experiment.cells[0];
    let p = match planner {
        None => 0,
        Some(name) => cell.planners.iter().position(|p| p.name == name).ok_or_else(|| {
            let names: Vec<&str> = cell.planners.iter().map(|p| p.name.as_str()).collect();
            bad_input(anyhow::anyhow!("{}: no planner named {name:?} (have: {})", path.display(), names.join(", ")))
        })?,
    };
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(scene::mix(&[
        experiment.file.seed,
        0,
        p as u64,
        seed,
    ]));
    let log = planner::fly(&world, experiment.start, experiment.goal, cell.flight(p), &mut rng).map_err(bad_input)?;
    let m = log.metrics;
    println!("planner={}", cell.planners[p].name);
    println!("outcome={}", log.outcome.name());
    println!("flown_length={}", m.flown_length);
    let known = sweep::known_path(&world, experiment.start, experiment.goal, cell);
    if let Some(k) = &known {
        println!("known_length={}", k.length());
    }
    println!("replans={}", m.replans);
    println!("infeasible_replans={}", m.infeasible_replans);
    println!("detections={}", m.detections);
    println!("min_clearance={}", m.min_clearance);
    println!("flight_time={}", m.flight_time);
    println!("compute_us={:.0}", m.compute_us);
    if let Some(file) = plot {
        let flight = runner::plot::Flight {
            label: cell.planners[p].name.clone(),
            path: log.flown_path(experiment.start.heading),
            estimates: log.estimates().collect(),
            colour: 0,
            note: match log.outcome {
                planner::Outcome::Success => "",
                planner::Outcome::Collision => ", collision",
                planner::Outcome::Timeout => ", timeout",
            },
        };
        let title = format!("{}: one flight", experiment.file.name);
        runner::plot::paths(file, &title, &world, experiment.start, experiment.goal, &[flight], known.as_ref())
            .map_err(run_failed)?;
    }
    Ok(())
}

fn check(experiments: &Path, results: &Path, threads: Option<usize>) -> Result<(), Failure> {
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
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(run_failed)?;
    let mut all = Vec::new();
    let clock = Instant::now();
    for file in &files {
        let experiment = load(file)?;
        let committed = results.join(&experiment.file.name).join("episodes.csv");
        let moved = pool.install(|| runner::check::compare(&experiment, &committed)).map_err(run_failed)?;
        eprintln!(
            "check {}: {} episodes, {}",
            experiment.file.name,
            experiment.episode_count(),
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
    print!("{}", runner::check::table(&all));
    Err(run_failed(anyhow::anyhow!(
        "{} values moved; if the change is meant to move them, run scripts/update-results.sh and commit the results with the reason",
        all.len()
    )))
}

fn run(cli: &Cli) -> Result<(), Failure> {
    let path = cli.experiment.as_ref().expect("clap requires the experiment");
    let experiment = load(path)?;
    let dir = cli.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&experiment.file.name));
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("output folder {} cannot be created", dir.display()))
        .map_err(bad_input)?;
    let probe = dir.join(".runner-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output folder {} cannot be written", dir.display()))
        .map_err(bad_input)?;
    let _ = std::fs::remove_file(&probe);

    let threads = cli.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 {
        return Err(bad_input(anyhow::anyhow!("--threads must be at least 1")));
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(run_failed)?;
    let total = experiment.episode_count();
    let bar = ProgressBar::new(total);
    if cli.no_progress || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {pos}/{len} episodes, {per_sec}, ETA {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(experiment.file.name.clone());

    // A scene that cannot be built is bad input: find out before writing anything.
    scene::world(&experiment, experiment.file.seeds.start, true).map_err(|e| {
        bad_input(anyhow::anyhow!("{}: scene seed {}: {e}", path.display(), experiment.file.seeds.start))
    })?;

    let clock = Instant::now();
    let csv_file = dir.join("episodes.csv");
    let tmp = output::temporary(&csv_file);
    let meta = resume::meta_file(&tmp);
    let (mut totals, done, file, has_header) = if cli.resume {
        let resumed = resume::read(&experiment, &experiment.source, &tmp).map_err(bad_input)?;
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(&tmp)
            .and_then(|f| f.set_len(resumed.valid_bytes).map(|()| f))
            .with_context(|| format!("cannot reopen {}", tmp.display()))
            .map_err(run_failed)?;
        eprintln!("{}: resuming after {} of {} episodes", experiment.file.name, resumed.done, total);
        (resumed.totals, resumed.done, file, resumed.valid_bytes > 0)
    } else {
        std::fs::write(&meta, resume::fingerprint(&experiment.source))
            .with_context(|| format!("cannot write {}", meta.display()))
            .map_err(bad_input)?;
        let file = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot write {}", tmp.display()))
            .map_err(bad_input)?;
        (Totals::new(&experiment), 0, file, false)
    };
    bar.inc(done);
    {
        use std::io::{Seek, SeekFrom};
        let mut file = file;
        file.seek(SeekFrom::End(0)).map_err(run_failed)?;
        let mut writer = csv::Writer::from_writer(std::io::BufWriter::new(file));
        if !has_header {
            writer.write_record(COLUMNS).map_err(run_failed)?;
        }
        pool.install(|| sweep::run(&experiment, done, &mut writer, &mut totals, &|n| bar.inc(n)))
            .map_err(run_failed)?;
        writer.flush().map_err(run_failed)?;
    }
    output::commit(&tmp, &csv_file).map_err(run_failed)?;
    let _ = std::fs::remove_file(&meta);
    bar.finish_and_clear();
    let wall = clock.elapsed().as_secs_f64();
    report::summary(&experiment, &totals, &dir.join("summary.csv")).map_err(run_failed)?;
    report::manifest(&experiment, &totals, threads, wall, &dir.join("manifest.json")).map_err(run_failed)?;
    let figures = pool.install(|| report::figures(&experiment, &totals, &dir)).map_err(run_failed)?;
    eprintln!(
        "{}: {} episodes, {} successes, {} collisions, {} timeouts in {:.2} s ({:.0} episodes/s, {} threads) -> {}{}",
        experiment.file.name,
        totals.episodes,
        totals.successes,
        totals.collisions,
        totals.timeouts,
        wall,
        (totals.episodes - done) as f64 / wall.max(1e-9),
        threads,
        dir.display(),
        if figures.is_empty() { String::new() } else { format!(" (figures: {})", figures.join(", ")) }
    );
    Ok(())
}
