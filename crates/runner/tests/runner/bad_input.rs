//! Bad input, table-driven: each case gives a message naming the file (and the line
//! and key where there is one), exit code 2, and no output file.

use std::path::Path;
use std::process::Command;

const BASE: &str = r#"name = "t"
seeds = { count = 2 }

[scene]
start = [0.0, 0.0, 0.0]
goal = [60.0, 0.0, 0.0]

[[scene.obstacles]]
shape = "circle"
center = [30.0, 3.0]
radius = 4.0
"#;

/// Two planners, the second with a bad `fit`: the error must point at the second.
const TWO_PLANNERS: &str = "[[planners]]\nname = \"a\"\nfit = \"none\"\n\n[[planners]]\nname = \"b\"\nfit = \"magic\"";

/// A small random field, keys may follow.
const FIELD: &str = "[scene.field]\ncount = 3\nregion = [[10.0, -20.0], [50.0, 20.0]]\nsize = [1.0, 2.0]\n";

/// (name, file text, what the message must contain, whether it must give a line).
type Case = (&'static str, String, &'static str, bool);

/// `BASE` with `extra` after it.
fn with(extra: &str) -> String {
    format!("{BASE}\n{extra}\n")
}

/// Every case.
fn cases() -> Vec<Case> {
    let mut cases = sweep_and_plot_cases();
    cases.extend(value_cases());
    cases.extend(scene_cases());
    cases.extend(motion_and_planner_cases());
    cases.extend(foreign_key_cases());
    cases
}

/// Sweeps, figures, kinds and references.
fn sweep_and_plot_cases() -> Vec<Case> {
    let sweep = "[[sweep]]\nname = \"s\"\nturn_radius = [3.0, 5.0]";
    vec![
        ("bad fit in the second planner", with(TWO_PLANNERS), "planners[1].fit", true),
        (
            "unknown sweep key",
            with("[[sweep]]\nname = \"s\"\nturn_radiu = [3.0]"),
            "unknown sweep key \"turn_radiu\"",
            true,
        ),
        ("swept fit name", with("[[sweep]]\nname = \"s\"\nfit = [\"none\", \"magik\"]"), "unknown fit \"magik\"", true),
        (
            "unknown plot metric",
            with(&format!("{sweep}\n[[plots]]\nkind = \"trend\"\nfile = \"t.png\"\ny = \"flown_lenght\"")),
            "unknown metric \"flown_lenght\": expected one of flown_length",
            true,
        ),
        (
            "unknown plot key",
            with(&format!("{sweep}\n[[plots]]\nkind = \"trend\"\nfile = \"t.png\"\nx = \"turn_radiu\"")),
            "plots[0].x",
            true,
        ),
        (
            "plot key not swept",
            with(&format!("{sweep}\n[[plots]]\nkind = \"trend\"\nfile = \"t.png\"\nx = \"safe_distance\"")),
            "safe_distance is not a swept number",
            true,
        ),
        (
            "plot of an unknown planner",
            with(&format!("{sweep}\n[[plots]]\nkind = \"paths\"\nfile = \"p.png\"\nplanners = [\"nobody\"]")),
            "no planner named \"nobody\"",
            true,
        ),
        (
            "a key of another figure kind",
            with(&format!("{sweep}\n[[plots]]\nkind = \"trend\"\nfile = \"t.png\"\npanels = true")),
            "field `plots[0].panels`: a trend figure has no `panels`",
            true,
        ),
        (
            "a zoom that is no window",
            with("[[plots]]\nkind = \"paths\"\nfile = \"p.png\"\nzoom = [[10.0, 0.0], [5.0, 5.0]]"),
            "is not a window",
            true,
        ),
        (
            "reference ratio without references",
            with(&format!("{sweep}\n[[plots]]\nkind = \"trend\"\nfile = \"t.png\"\ny = \"reference_ratio\"")),
            "reference_ratio needs the experiment's `references`",
            true,
        ),
        (
            "a band of a planner without clearance",
            with("[[planners]]\nkind = \"direct\"\n\n[[plots]]\nkind = \"paths\"\nfile = \"p.png\"\nband = true"),
            "keeps none",
            true,
        ),
        ("unknown planner kind", with("[[planners]]\nkind = \"magic\""), "unknown planner kind \"magic\"", true),
        (
            "a Python planner on the command line",
            with("[[planners]]\nkind = \"python\"\nclass = \"mine\""),
            "planners[0].kind`: kind \"python\" is a planner written in Python: it flies from Python",
            true,
        ),
        ("bug with one ray", with("[[planners]]\nkind = \"bug\""), "at least 2 for bug", true),
        (
            "grid with a zero cell",
            with("[[planners]]\nkind = \"grid\"\nresolution = 0.0"),
            "planners[0].resolution",
            true,
        ),
        (
            "field_count without a field",
            with("[[sweep]]\nname = \"s\"\nfield_count = [3.0]"),
            "needs a [scene.field]",
            true,
        ),
        (
            "unknown reference",
            BASE.replace("seeds = { count = 2 }", "seeds = { count = 2 }\nreferences = [\"nobody\"]"),
            "no planner named \"nobody\"",
            true,
        ),
    ]
}

/// Values out of range or of the wrong type.
fn value_cases() -> Vec<Case> {
    vec![
        ("malformed toml", "name = \"t\nseeds = 3\n".into(), "", true),
        ("unknown field", with("[vehicle]\nwingspan = 3.0"), "wingspan", true),
        ("wrong type", with("[vehicle]\nspeed = \"fast\""), "vehicle.speed", true),
        ("zero turn radius", with("[vehicle]\nturn_radius = 0.0"), "vehicle.turn_radius", true),
        ("negative speed", with("[vehicle]\nspeed = -2.0"), "vehicle.speed", true),
        ("negative body radius", with("[vehicle]\nbody_radius = -0.5"), "body_radius", true),
        ("nan safe distance", with("[[planners]]\nsafe_distance = nan"), "safe_distance", true),
        ("infinite sensor range", with("[sensor]\nrange = inf"), "sensor", true),
        ("zero sensor rate", with("[sensor]\nrate = 0.0"), "sensor.rate", true),
        ("dropout of one", with("[sensor]\ndropout = 1.0"), "dropout", true),
        ("negative obstacle radius", BASE.replace("radius = 4.0", "radius = -4.0"), "scene.obstacles[0]", true),
        ("safe distance above range", with("[[planners]]\nsafe_distance = 40.0"), "must not exceed sensor_range", true),
        ("growth below one", with("[[planners]]\ngrowth = 0.5"), "growth", true),
        ("negative clearance", with("[[planners]]\nclearance = -1.0"), "clearance", true),
        ("zero track timeout", with("[[planners]]\ntrack_timeout = 0.0"), "track_timeout", true),
        ("unknown fit", with("[[planners]]\nfit = \"magic\""), "fit", true),
        ("unknown memory", with("[[planners]]\nmemory = \"some\""), "memory", true),
        ("zero max time", with("max_time = 0.0"), "max_time", false),
        ("empty sweep list", with("[[sweep]]\nname = \"a\"\nturn_radius = []"), "the sweep list is empty", true),
        (
            "swept negative radius",
            with("[[sweep]]\nname = \"a\"\nturn_radius = [3.0, -1.0]"),
            "sweep[0].turn_radius",
            true,
        ),
        ("empty seed range", BASE.replace("count = 2", "count = 0"), "seed range is empty", true),
    ]
}

/// Poses, obstacles and fields.
fn scene_cases() -> Vec<Case> {
    vec![
        (
            "start inside an obstacle",
            BASE.replace("center = [30.0, 3.0]", "center = [0.0, 1.0]"),
            "start pose is inside",
            true,
        ),
        (
            "goal inside an obstacle",
            BASE.replace("center = [30.0, 3.0]", "center = [59.0, 0.0]"),
            "goal pose is inside",
            true,
        ),
        (
            // 0.5 m from the obstacle's edge (centre (0, 4.5), radius 4), body 0.8 m.
            "start within the body radius",
            BASE.replace("center = [30.0, 3.0]", "center = [0.0, 4.5]") + "\n[vehicle]\nbody_radius = 0.8\n",
            "the start pose is 0.5 m from this obstacle at time 0, within the vehicle's body radius of 0.8 m",
            true,
        ),
        (
            "goal within a swept body radius",
            BASE.replace("center = [30.0, 3.0]", "center = [60.0, -4.7]")
                + "\n[[sweep]]\nname = \"b\"\nbody_radius = [0.0, 1.0]\n",
            "goal pose is 0.7 m from this obstacle at time 0 in cell 1 (sweep \"b\": body_radius = 1)",
            true,
        ),
        (
            "encounter's obstacle over the start at time 0",
            BASE.replace("center = [30.0, 3.0]", "center = [30.0, 3.0]\nvelocity = [1.0, 0.0]\nat = 28.0")
                + "\n[[sweep]]\nname = \"v\"\nobstacle_speed = [0.0, 1.1]\n",
            "the start pose is inside this obstacle at time 0 in cell 1",
            true,
        ),
        (
            "field kept out by less than the body",
            with(&format!("{FIELD}keep_out = 0.5\n[vehicle]\nbody_radius = 0.6")),
            "scene.field.keep_out",
            true,
        ),
        ("jitter scale of 1.5", with("[scene.jitter]\nscale = 1.5"), "scene.jitter.scale", true),
        (
            "field that cannot be placed",
            with(
                "[scene.field]\ncount = 400\nregion = [[10.0, -5.0], [50.0, 5.0]]\nsize = [2.0, 3.0]\nmin_gap = 1.0\nmax_attempts = 20",
            ),
            "could not place obstacle",
            false,
        ),
        ("too many episodes", BASE.replace("count = 2", "count = 1000000000000"), "above the limit of 50000000", true),
        (
            "too many obstacles",
            with("[scene.field]\ncount = 10000000\nregion = [[10.0, -5.0], [50.0, 5.0]]\nsize = [2.0, 3.0]"),
            "above the limit of 20000",
            true,
        ),
        (
            "too many cells",
            with(&format!("[[sweep]]\nname = \"a\"\nturn_radius = [{}]\nsafe_distance = [{}]", list(400), list(400))),
            "above the limit of 100000",
            true,
        ),
    ]
}

/// Obstacle motion, range rates and planner keys.
fn motion_and_planner_cases() -> Vec<Case> {
    vec![
        ("non-finite velocity", with("velocity = [nan, 0.0]"), "scene.obstacles[0].velocity", true),
        ("unknown motion", with("velocity = [1.0, 0.0]\nmotion = \"wobble\""), "unknown motion \"wobble\"", true),
        ("bounce without a region", with("velocity = [1.0, 0.0]\nmotion = \"bounce\""), "needs region", true),
        ("motion without a velocity", with("motion = \"linear\""), "needs a velocity", true),
        ("negative field speed", with(&format!("{FIELD}speed = [-1.0, 2.0]")), "scene.field.speed", true),
        ("reversed field speed", with(&format!("{FIELD}speed = [3.0, 1.0]")), "min must not exceed max", true),
        ("field heading without speed", with(&format!("{FIELD}heading = [0.0, 1.0]")), "needs speed", true),
        ("unknown field motion", with(&format!("{FIELD}speed = [1.0, 2.0]\nmotion = \"zigzag\"")), "zigzag", true),
        (
            "grid reference on a moving scene",
            with("velocity = [1.0, 0.0]\n\n[[planners]]\nkind = \"known_grid\""),
            "moving obstacles",
            true,
        ),
        ("range rate a planner cannot use", with("[sensor]\nrange_rate = true"), "cannot use range rates", true),
        (
            "planner range rate without prediction",
            with("[[planners]]\nkind = \"online\"\nrange_rate = true"),
            "planners[0].range_rate",
            true,
        ),
        ("unknown prediction", with("[[planners]]\nprediction = \"psychic\""), "psychic", true),
        (
            "prediction on bug",
            with("[[planners]]\nkind = \"bug\"\nprediction = \"none\""),
            "prediction is a key of kind \"online\", not of kind \"bug\"",
            true,
        ),
        ("negative range-rate noise", with("[sensor]\nrange_rate_noise = -1.0"), "sensor", true),
        ("negative vo horizon", with("[[planners]]\nkind = \"vo\"\nhorizon = -1.0"), "planners[0].horizon", true),
        (
            "a key of no kind",
            with("[[planners]]\nkind = \"online\"\n\n[planners.params]\nnear = 3.0"),
            "planners[0].params`: params is not a key of any planner kind, not of kind \"online\", which takes: name",
            true,
        ),
        (
            "a planner value of the wrong type",
            with("[[planners]]\nkind = \"bug\"\nstandoff = \"wide\""),
            "planners[0].standoff`: invalid type: string \"wide\", expected f64",
            true,
        ),
        (
            "an obstacle value of the wrong type",
            with("[[scene.obstacles]]\nshape = \"circle\"\ncenter = [1.0, 2.0]\nradius = \"big\""),
            "scene.obstacles[1].radius`: invalid type: string \"big\", expected f64",
            true,
        ),
        (
            "a key of another shape",
            with("[[scene.obstacles]]\nshape = \"circle\"\ncenter = [1.0, 2.0]\nradius = 1.0\nwidth = 3.0"),
            "scene.obstacles[1].width`: unknown field `width`, expected `center` or `radius`, or a motion key",
            true,
        ),
        ("an unknown shape", with("[[scene.obstacles]]\nshape = \"hexagon\""), "unknown shape \"hexagon\"", true),
        (
            "forest_density without a forest",
            with("[[sweep]]\nname = \"s\"\nforest_density = [0.01]"),
            "forest_density needs a [scene.forest]",
            true,
        ),
        (
            "a negative forest density",
            with("[scene.forest]\ndensity = -0.1\nradius = [0.3, 1.0]\nregion = [[10.0, -5.0], [50.0, 5.0]]"),
            "scene.forest`: density must be in [0, ∞) trees per m², got -0.1",
            true,
        ),
        (
            "a forest too dense",
            with("[scene.forest]\ndensity = 100.0\nradius = [0.3, 1.0]\nregion = [[10.0, -5.0], [50.0, 5.0]]"),
            "mean tree count",
            true,
        ),
        (
            "a forest keep-out below the body radius",
            with(
                "[vehicle]\nbody_radius = 1.0\n\n[scene.forest]\ndensity = 0.01\nradius = [0.3, 1.0]\n\
                 region = [[10.0, -5.0], [50.0, 5.0]]\nkeep_out = 0.5",
            ),
            "scene.forest.keep_out`: is 0.5 m, below the vehicle's body radius of 1 m",
            true,
        ),
        ("name with a slash", BASE.replace("name = \"t\"", "name = \"../t\""), "plain, non-empty folder name", true),
    ]
}

/// A value of the right type for each planner key, so that only its kind is wrong.
fn sample_value(key: &str) -> &'static str {
    match key {
        "safe_distance" => "10.0",
        "rays" => "31",
        "field_of_view" => "2.0",
        "range_rate" => "true",
        "r1" => "2.0",
        "growth" => "2.0",
        "r_max" => "20.0",
        "fit" => "\"none\"",
        "memory" => "\"current\"",
        "track_timeout" => "2.0",
        "clearance" => "1.0",
        "track_gate" => "5.0",
        "prediction" => "\"none\"",
        "standoff" => "4.0",
        "resolution" => "0.5",
        "node_limit" => "1000",
        "horizon" => "8.0",
        "remember" => "1.0",
        "gap" => "3.0",
        "launch_radius" => "10.0",
        "visibility" => "true",
        "replan_ticks" => "4",
        other => panic!("planner key {other:?} has no sample value here: add one"),
    }
}

/// For each planner kind, one key of each other kind that it does not take (written
/// on a line of its own, after `kind`): refused naming the key, its line and its kind.
fn foreign_key_cases() -> Vec<Case> {
    let kinds = planner::describe::DESCRIPTIONS;
    let mut out = Vec::new();
    for k in kinds {
        for other in kinds.iter().filter(|o| o.name != k.name) {
            let Some(key) = other.keys.iter().find(|key| k.key(key.name).is_none()) else { continue };
            let text =
                format!("{BASE}\n[[planners]]\nkind = \"{}\"\n{} = {}\n", k.name, key.name, sample_value(key.name));
            // The key is on the file's last line.
            let line = text.lines().count();
            let needle = format!(".toml:{line}: field `planners[0].{}`: {} is a key of kind", key.name, key.name);
            let name = format!("{} given {}'s key {}", k.name, other.name, key.name);
            out.push((&*Box::leak(name.into_boxed_str()), text, &*Box::leak(needle.into_boxed_str()), true));
        }
    }
    // Every kind has a foreign key to be refused.
    assert!(out.len() >= kinds.len(), "{} cases", out.len());
    out
}

/// The line of the value a case breaks, for the cases whose bad value is a marked
/// one: `magic`, `magik`, `turn_radiu`, `flown_lenght`, the motion keys' bad values.
fn offending_line(text: &str) -> Option<usize> {
    let markers = [
        "\"magic\"",
        "\"magik\"",
        "turn_radiu ",
        "\"turn_radiu\"",
        "\"flown_lenght\"",
        "\"wobble\"",
        "\"zigzag\"",
        "[nan, 0.0]",
        "[-1.0, 2.0]",
        "[3.0, 1.0]",
        "\"psychic\"",
    ];
    text.lines().position(|l| markers.iter().any(|m| l.contains(m))).map(|i| i + 1)
}

fn list(n: usize) -> String {
    (0..n).map(|i| format!("{}.0", 1 + i % 10)).collect::<Vec<_>>().join(", ")
}

fn run(file: &Path, out: &Path) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_runner"))
        .arg(file)
        .arg("--no-progress")
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn every_bad_input_is_named_and_exits_2_with_no_output() {
    let root = tempfile::tempdir().unwrap();
    let cases = cases();
    for (i, (name, text, needle, line)) in cases.iter().enumerate() {
        let file = root.path().join(format!("case{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = root.path().join(format!("out{i}"));
        let (code, err) = run(&file, &out);
        assert_eq!(code, Some(2), "{name}: exit code {code:?}, stderr {err}");
        assert!(err.contains(&format!("case{i}.toml")), "{name}: the file is not named: {err}");
        assert!(err.contains(needle), "{name}: {needle:?} not in {err}");
        if *line {
            assert!(err.contains(&format!("case{i}.toml:")), "{name}: no line number: {err}");
        }
        // Where the offending value is on a line of its own, that line is named.
        if let Some(l) = offending_line(text) {
            assert!(err.contains(&format!("case{i}.toml:{l}:")), "{name}: not line {l}: {err}");
        }
        assert!(!out.join("episodes.csv").exists(), "{name}: an output file was written");
        let stray = std::fs::read_dir(&out).map(|d| d.count()).unwrap_or(0);
        assert!(stray <= 1, "{name}: files left in the output folder");
    }
    // An output folder that cannot be written: under a regular file.
    let blocker = root.path().join("a-file");
    std::fs::write(&blocker, "").unwrap();
    let good = root.path().join("good.toml");
    std::fs::write(&good, BASE).unwrap();
    let (code, err) = run(&good, &blocker.join("out"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("cannot be created"), "{err}");
    // A missing file.
    let (code, err) = run(&root.path().join("missing.toml"), &root.path().join("o"));
    assert_eq!(code, Some(2));
    assert!(err.contains("missing.toml") && err.contains("cannot read"), "{err}");
    println!("bad inputs tried: {} (all exit 2, named, nothing written)", cases.len() + 2);
}
