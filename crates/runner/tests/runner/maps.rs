//! Maps as scenes: the committed scenario's optimal lengths against an octile
//! Dijkstra of this test's own, walls one cell thick never flown through, and a table
//! of malformed map, scenario, image, YAML and GeoJSON files, each refused with exit 2
//! naming the file and its line or feature, nothing written.

use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Octile distances from `start` over the free cells of `rows` (8-connected, a
/// diagonal step only between two free side cells), by Dijkstra: each cost kept as
/// the pair `(a, b)` of straight and diagonal steps, `a + b·√2`.
fn octile_distances(rows: &[Vec<bool>], start: (usize, usize)) -> Vec<Vec<Option<(u64, u64)>>> {
    let (h, w) = (rows.len(), rows[0].len());
    let mut best: Vec<Vec<Option<(u64, u64)>>> = vec![vec![None; w]; h];
    // Max-heap on the negated real cost; ties broken by the pair.
    let value = |(a, b): (u64, u64)| a as f64 + b as f64 * std::f64::consts::SQRT_2;
    let mut heap = BinaryHeap::new();
    heap.push((std::cmp::Reverse(ordered(0.0)), (0u64, 0u64), start));
    best[start.1][start.0] = Some((0, 0));
    while let Some((_, cost, (x, y))) = heap.pop() {
        if best[y][x] != Some(cost) {
            continue;
        }
        for (dx, dy) in [(-1i64, -1i64), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                continue;
            }
            let (nx, ny) = (nx as usize, ny as usize);
            if rows[ny][nx] || (dx != 0 && dy != 0 && (rows[y][nx] || rows[ny][x])) {
                continue;
            }
            let next = if dx != 0 && dy != 0 { (cost.0, cost.1 + 1) } else { (cost.0 + 1, cost.1) };
            if best[ny][nx].is_none_or(|b| value(next) < value(b)) {
                best[ny][nx] = Some(next);
                heap.push((std::cmp::Reverse(ordered(value(next))), next, (nx, ny)));
            }
        }
    }
    best
}

/// An f64 as an orderable integer (costs are non-negative).
fn ordered(x: f64) -> u64 {
    x.to_bits()
}

#[test]
fn the_scenario_lengths_are_the_octile_optima() {
    let maps = repo().join("experiments/maps");
    let text = std::fs::read_to_string(maps.join("streets.map")).unwrap();
    let rows: Vec<Vec<bool>> = text.lines().skip(4).map(|l| l.chars().map(|c| c != '.').collect()).collect();
    assert_eq!((rows.len(), rows[0].len()), (40, 64));
    let scen = std::fs::read_to_string(maps.join("streets.map.scen")).unwrap();
    let mut checked = 0;
    for line in scen.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let n = |i: usize| f[i].parse::<usize>().unwrap();
        let dist = octile_distances(&rows, (n(4), n(5)));
        let (a, b) = dist[n(7)][n(6)].expect("the goal is reachable");
        let length = a as f64 + b as f64 * std::f64::consts::SQRT_2;
        let written: f64 = f[8].parse().unwrap();
        assert!((length - written).abs() < 1e-7, "{line}: octile optimum {length}");
        assert_eq!(n(0), (written / 4.0) as usize, "{line}: bucket");
        checked += 1;
    }
    assert_eq!(checked, 40);
}

fn runner(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_runner")).args(args).output().unwrap()
}

/// An experiment on `map` (written into `dir` as `name`) flying `planner` from `start`
/// to `goal`; returns the outcome of `runner fly`.
fn fly_on(dir: &Path, name: &str, map: &str, scene: &str, planner: &str) -> String {
    std::fs::write(dir.join(name), map).unwrap();
    let exp = format!(
        "name = \"wall\"\nseeds = {{ count = 1 }}\n[scene]\n{scene}\n[scene.map]\nfile = \"{name}\"\ncell = 1.0\n[vehicle]\nspeed = 1.0\nturn_radius = 1.0\n[[planners]]\nkind = \"{planner}\"\n"
    );
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, exp).unwrap();
    let o = runner(&["fly", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    stdout.lines().find_map(|l| l.strip_prefix("outcome=")).unwrap().to_string()
}

#[test]
fn a_wall_one_cell_thick_is_never_flown_through() {
    let dir = tempfile::tempdir().unwrap();
    // A straight wall across the whole map, and a diagonal one whose cells touch only
    // at their corners; the direct planner flies straight at each.
    let straight = format!("type octile\nheight 9\nwidth 20\nmap\n{}", "..........@.........\n".repeat(9));
    let scene = "start = [2.5, 4.5, 0.0]\ngoal = [17.5, 4.5, 0.0]";
    assert_eq!(fly_on(dir.path(), "straight.map", &straight, scene, "direct"), "collision");
    let diagonal: String =
        (0..20).map(|y| (0..20).map(|x| if x == y { '@' } else { '.' }).collect::<String>() + "\n").collect();
    let diagonal = format!("type octile\nheight 20\nwidth 20\nmap\n{diagonal}");
    // Row 0 is the top: the blocked diagonal runs from the top-left to the bottom-right;
    // the flight crosses it at right angles, through a shared corner.
    let scene = "start = [3.0, 3.0, 0.7853981633974483]\ngoal = [17.0, 17.0, 0.7853981633974483]";
    assert_eq!(fly_on(dir.path(), "diagonal.map", &diagonal, scene, "direct"), "collision");
    // With the wall's cell freed in the flight's row the same flight passes.
    let gap: String =
        (0..9).map(|row| if row == 4 { "....................\n" } else { "..........@.........\n" }).collect();
    let gap = format!("type octile\nheight 9\nwidth 20\nmap\n{gap}");
    assert_eq!(
        fly_on(dir.path(), "gap.map", &gap, "start = [2.5, 4.5, 0.0]\ngoal = [17.5, 4.5, 0.0]", "direct"),
        "success"
    );
}

/// A broken map: its files (name, contents), the `[scene.map]` keys, what stderr
/// must say (the file and its line or feature).
struct Case {
    what: &'static str,
    files: Vec<(&'static str, Vec<u8>)>,
    keys: &'static str,
    scene: &'static str,
    says: &'static [&'static str],
}

const POSES: &str = "start = [1.5, 1.5, 0.0]\ngoal = [3.5, 1.5, 0.0]";
const MAP: &str = "type octile\nheight 3\nwidth 5\nmap\n.....\n.....\n.....\n";

fn case(what: &'static str, file: &'static str, text: &str, keys: &'static str, says: &'static [&'static str]) -> Case {
    Case { what, files: vec![(file, text.as_bytes().to_vec())], keys, scene: POSES, says }
}

fn with_scenario(what: &'static str, scen: &str, says: &'static [&'static str]) -> Case {
    Case {
        what,
        files: vec![("m.map", MAP.as_bytes().to_vec()), ("m.scen", scen.as_bytes().to_vec())],
        keys: "file = \"m.map\"\ncell = 1.0\nscenario = \"m.scen\"",
        scene: "",
        says,
    }
}

fn geojson(what: &'static str, text: &str, says: &'static [&'static str]) -> Case {
    let mut c = case(what, "b.geojson", text, "file = \"b.geojson\"", says);
    c.scene = "start = [0.0, 0.0, 0.0]\ngoal = [100.0, 0.0, 0.0]";
    c
}

fn polygon(rings: &str) -> String {
    format!(
        "{{\"type\": \"FeatureCollection\", \"features\": [{{\"type\": \"Feature\", \"properties\": {{}}, \"geometry\": {{\"type\": \"Polygon\", \"coordinates\": {rings}}}}}]}}"
    )
}

/// MovingAI maps and scenarios.
fn grid_cases() -> Vec<Case> {
    let map = "file = \"m.map\"\ncell = 1.0";
    vec![
        case("truncated map", "m.map", "type octile\nheight 3\nwidth 5\nmap\n.....\n", map, &["m.map:5:", "truncated"]),
        case(
            "short row",
            "m.map",
            "type octile\nheight 3\nwidth 5\nmap\n.....\n....\n.....\n",
            map,
            &["m.map:6:", "4 characters"],
        ),
        case(
            "unknown character",
            "m.map",
            "type octile\nheight 3\nwidth 5\nmap\n.....\n..x..\n.....\n",
            map,
            &["m.map:6:", "column 3"],
        ),
        case("bad height", "m.map", "type octile\nheight -3\nwidth 5\nmap\n", map, &["m.map:2:", "height"]),
        case("no map line", "m.map", "type octile\nheight 1\nwidth 5\n.....\n", map, &["m.map:4:", "`map`"]),
        case(
            "start blocked by the map",
            "m.map",
            "type octile\nheight 3\nwidth 5\nmap\n.....\n.@...\n.....\n",
            map,
            &["inside the map's obstacles"],
        ),
        with_scenario("scenario size", "version 1\n0\tm.map\t6\t3\t0\t0\t4\t2\t4.8\n", &["m.scen:2:", "6x3"]),
        with_scenario("scenario field count", "version 1\n0\tm.map\t5\t3\t0\t0\t4\n", &["m.scen:2:", "7 fields"]),
        with_scenario(
            "scenario start outside",
            "version 1\n0\tm.map\t5\t3\t9\t0\t4\t2\t4.8\n",
            &["m.scen:2:", "outside"],
        ),
        with_scenario("scenario without version", "0\tm.map\t5\t3\t0\t0\t4\t2\t4.8\n", &["m.scen:1:", "version"]),
        case("unknown format", "m.txt", "", "file = \"m.txt\"", &["x.toml:", "scene.map.file", "unknown map format"]),
    ]
}

/// Images, map_server YAML and GeoJSON.
fn other_cases() -> Vec<Case> {
    let yaml = "file = \"m.yaml\"";
    let png = std::fs::read(repo().join("experiments/maps/warehouse.png")).unwrap();
    vec![
        Case {
            what: "truncated PNG",
            files: vec![("m.png", png[..png.len() / 2].to_vec())],
            keys: "file = \"m.png\"\ncell = 1.0",
            scene: POSES,
            says: &["m.png", "cannot read the image"],
        },
        Case {
            what: "image without cell",
            files: vec![("m.png", png.clone())],
            keys: "file = \"m.png\"",
            scene: POSES,
            says: &["x.toml:", "scene.map.cell", "required"],
        },
        case(
            "YAML rotated",
            "m.yaml",
            "image: w.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.3]\n",
            yaml,
            &["m.yaml:3:", "rotated"],
        ),
        case(
            "YAML unknown key",
            "m.yaml",
            "image: w.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nscale: 2\n",
            yaml,
            &["m.yaml:4:", "unknown key"],
        ),
        case(
            "YAML image missing",
            "m.yaml",
            "image: nowhere.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\n",
            yaml,
            &["nowhere.png", "cannot read"],
        ),
        case(
            "YAML key of another format",
            "m.yaml",
            "image: w.png\n",
            "file = \"m.yaml\"\ncell = 1.0",
            &["x.toml:", "scene.map.cell", "not a key"],
        ),
        geojson("GeoJSON malformed", "{\"type\": \"FeatureCollection\",\n \"features\": [\n", &["b.geojson", "line 3"]),
        geojson(
            "GeoJSON self-intersecting",
            &polygon("[[[0,10],[40,40],[40,10],[0,30],[0,10]]]"),
            &["b.geojson", "feature 0", "not simple"],
        ),
        geojson(
            "GeoJSON open ring",
            &polygon("[[[0,10],[30,10],[30,40],[0,40]]]"),
            &["b.geojson", "feature 0", "not closed"],
        ),
        geojson(
            "GeoJSON geographic",
            &polygon("[[[13.40,52.52],[13.41,52.52],[13.41,52.53],[13.40,52.52]]]"),
            &["b.geojson", "longitude and latitude", "project"],
        ),
        geojson(
            "GeoJSON hole outside",
            &polygon("[[[10,10],[30,10],[30,40],[10,40],[10,10]],[[50,15],[60,15],[60,20],[50,15]]]"),
            &["b.geojson", "feature 0", "hole 1"],
        ),
        geojson(
            "GeoJSON a point",
            "{\"type\": \"FeatureCollection\", \"features\": [{\"type\": \"Feature\", \"properties\": {}, \"geometry\": {\"type\": \"Point\", \"coordinates\": [5, 5]}}]}",
            &["b.geojson", "feature 0", "Point"],
        ),
    ]
}

#[test]
fn malformed_maps_are_refused_with_their_file_and_line() {
    let cases: Vec<Case> = grid_cases().into_iter().chain(other_cases()).collect();
    assert!(cases.len() >= 15);
    for c in cases {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("w.png"), std::fs::read(repo().join("experiments/maps/warehouse.png")).unwrap())
            .unwrap();
        for (name, bytes) in &c.files {
            std::fs::write(dir.path().join(name), bytes).unwrap();
        }
        let exp = format!(
            "name = \"bad\"\nseeds = {{ count = 1 }}\n[scene]\n{}\n[scene.map]\n{}\n[vehicle]\nturn_radius = 1.0\n[[planners]]\nkind = \"direct\"\n",
            c.scene, c.keys
        );
        let file = dir.path().join("x.toml");
        std::fs::write(&file, exp).unwrap();
        let out = dir.path().join("out");
        let o = runner(&[file.to_str().unwrap(), "--no-progress", "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {stderr}", c.what);
        for s in c.says {
            assert!(stderr.contains(s), "{}: {stderr:?} lacks {s:?}", c.what);
        }
        assert!(!stderr.contains("panicked"), "{}: {stderr}", c.what);
        assert!(!out.exists(), "{}: something was written", c.what);
    }
}
