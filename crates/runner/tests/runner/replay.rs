//! `runner fly` replays any row of the committed results exactly, and draws it: a
//! trace, a figure and an animation.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fly(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_runner")).current_dir(root()).arg("fly").args(args).output().unwrap()
}

/// Every committed experiment's episode rows: (experiment file, header, row).
fn committed_rows() -> Vec<(String, Vec<String>, Vec<String>)> {
    let mut out = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("experiments"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for file in files {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        let mut reader = csv::Reader::from_path(root().join("results").join(&name).join("episodes.csv")).unwrap();
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        for record in reader.records() {
            let row = record.unwrap().iter().map(String::from).collect();
            out.push((format!("experiments/{name}.toml"), header.clone(), row));
        }
    }
    out
}

#[test]
fn thirty_random_rows_replay_with_identical_text() {
    let rows = committed_rows();
    // The last row of every experiment, then a fixed-seed pick (SplitMix64) to 30.
    let mut state: u64 = 0x5EED;
    let mut picks: Vec<usize> =
        (0..rows.len()).filter(|&i| rows.get(i + 1).is_none_or(|next| next.0 != rows[i].0)).collect();
    while picks.len() < 30 {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        picks.push(((z ^ (z >> 31)) % rows.len() as u64) as usize);
    }
    let mut experiments = std::collections::BTreeSet::new();
    for i in picks {
        let (file, header, row) = &rows[i];
        let field = |name: &str| row[header.iter().position(|c| c == name).unwrap()].as_str();
        let out = fly(&[file, "--cell", field("cell"), "--planner", field("planner"), "--seed", field("seed")]);
        assert!(out.status.success(), "{file} row {i}: {}", String::from_utf8_lossy(&out.stderr));
        let printed: Vec<String> = String::from_utf8(out.stdout).unwrap().lines().map(String::from).collect();
        let expected: Vec<String> = header.iter().zip(row).map(|(c, v)| format!("{c}={v}")).collect();
        assert_eq!(printed, expected, "{file} row {i}");
        experiments.insert(file.clone());
    }
    println!("30 committed rows replayed with identical text, from {} experiments", experiments.len());
}

#[test]
fn trace_plot_and_gif_of_a_collision_episode() {
    let dir = tempfile::tempdir().unwrap();
    let (trace, png, gif) = (dir.path().join("t.csv"), dir.path().join("p.png"), dir.path().join("f.gif"));
    let out = fly(&[
        "experiments/fig6.toml",
        "--cell",
        "0",
        "--planner",
        "online",
        "--seed",
        "43",
        "--trace",
        trace.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
        "--frame-dt",
        "1.0",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let value = |name: &str| text.lines().find_map(|l| l.strip_prefix(&format!("{name}="))).unwrap().to_string();
    let flight_time: f64 = value("flight_time").parse().unwrap();
    assert_eq!(value("outcome"), "collision");
    // The trace: a row per tick (20 Hz), then the end pose.
    let mut reader = csv::Reader::from_path(&trace).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header.join(","),
        "t,x,y,heading,hit_distance,detection,track,replan,estimate_x,estimate_y,estimate_r,avoid_r,decision"
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), (flight_time * 20.0).ceil() as usize + 1, "flight time {flight_time}");
    let replans = rows.iter().filter(|r| &r[7] == "1").count();
    assert_eq!(replans.to_string(), value("replans"));
    let detections: u32 = rows.iter().filter_map(|r| r[5].parse::<u32>().ok()).sum();
    assert_eq!(detections.to_string(), value("detections"));
    assert!(rows.iter().all(|r| ["keep", "follow", "turn_left", "turn_right", ""].contains(&&r[12])));
    assert!(png.is_file());
    // The animation: a valid GIF, a frame a second of flight and the held last frame.
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options.read_info(std::fs::File::open(&gif).unwrap()).unwrap();
    let mut frames = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert!(frames >= 20 && frames as f64 >= flight_time, "{frames} frames for {flight_time} s");
    println!("collision episode: {} ticks traced, {frames} GIF frames", rows.len());
}

#[test]
fn the_fig8_collision_of_the_last_turn_bug_is_a_success() {
    // Regression (issue 11): the tie-break read the last tick's last piece, not its
    // last arc; this episode turned into the third circle at t = 60.85 s.
    for planner in ["dynamic, shape known", "dynamic, least squares"] {
        let out = fly(&["experiments/fig8.toml", "--cell", "0", "--planner", planner, "--seed", "18"]);
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.lines().any(|l| l == "outcome=success"), "{planner}: {text}");
    }
}

#[test]
fn bad_episode_choices_exit_2() {
    for (args, needle) in [
        (vec!["experiments/fig8.toml", "--cell", "9"], "--cell 9"),
        (vec!["experiments/fig8.toml", "--seed", "50"], "--seed 50"),
        (vec!["experiments/fig8.toml", "--planner", "nobody"], "no planner named"),
        (vec!["experiments/fig8.toml", "--frame-dt", "0"], "--frame-dt"),
    ] {
        let out = fly(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(needle), "{args:?}");
    }
}

/// The pixels of `frame` (RGBA) close to the obstacle grey, as connected components:
/// each one's pixel coordinates. A thin line across an obstacle (the plan, the ray)
/// counts as the obstacle where it has grey two pixels above and below.
fn grey_components(frame: &[u8], w: usize, h: usize) -> Vec<Vec<(usize, usize)>> {
    let pure = |i: usize| frame[i * 4..i * 4 + 3].iter().all(|c| c.abs_diff(165) <= 6);
    let grey = |i: usize| {
        pure(i)
            || (i >= 3 * w && i + 3 * w < w * h && (1..=3).any(|k| pure(i - k * w)) && (1..=3).any(|k| pure(i + k * w)))
    };
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    for start in 0..w * h {
        if seen[start] || !grey(start) {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut pixels = Vec::new();
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            pixels.push((x, y));
            let mut near = Vec::new();
            if x > 0 {
                near.push(i - 1);
            }
            if x + 1 < w {
                near.push(i + 1);
            }
            if y > 0 {
                near.push(i - w);
            }
            if y + 1 < h {
                near.push(i + w);
            }
            for j in near {
                if !seen[j] && grey(j) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        out.push(pixels);
    }
    out
}

/// Fits `u x^2 + v y^2 + w x + z y = 1` (an axis-aligned ellipse) to the outline of a
/// pixel blob by least squares and returns sqrt(v / u): the ratio of its horizontal to
/// its vertical semi-axis.
fn ellipse_aspect(pixels: &[(usize, usize)]) -> f64 {
    use std::collections::BTreeMap;
    let mut rows: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    let mut cols: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    for &(x, y) in pixels {
        let r = rows.entry(y).or_insert((x, x));
        *r = (r.0.min(x), r.1.max(x));
        let c = cols.entry(x).or_insert((y, y));
        *c = (c.0.min(y), c.1.max(y));
    }
    // Outer pixel edges: a run from x0 to x1 covers [x0, x1 + 1).
    let mut outline: Vec<(f64, f64)> = Vec::new();
    for (&y, &(a, b)) in &rows {
        outline.push((a as f64, y as f64 + 0.5));
        outline.push((b as f64 + 1.0, y as f64 + 0.5));
    }
    for (&x, &(a, b)) in &cols {
        outline.push((x as f64 + 0.5, a as f64));
        outline.push((x as f64 + 0.5, b as f64 + 1.0));
    }
    // Centred, for conditioning.
    let n = outline.len() as f64;
    let (mx, my) = (outline.iter().map(|p| p.0).sum::<f64>() / n, outline.iter().map(|p| p.1).sum::<f64>() / n);
    let mut m = [[0.0f64; 5]; 4];
    for &(x, y) in &outline {
        let row = [(x - mx).powi(2), (y - my).powi(2), x - mx, y - my];
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] += row[i] * row[j];
            }
            m[i][4] += row[i];
        }
    }
    // Gauss-Jordan on the 4 x 4 normal equations.
    for c in 0..4 {
        let p = (c..4).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())).unwrap();
        m.swap(c, p);
        let pivot = m[c];
        for (r, row) in m.iter_mut().enumerate() {
            if r != c {
                let f = row[c] / pivot[c];
                for (x, p) in row.iter_mut().zip(pivot).skip(c) {
                    *x -= f * p;
                }
            }
        }
    }
    let (u, v) = (m[0][4] / m[0][0], m[1][4] / m[1][1]);
    (v / u).sqrt()
}

#[test]
fn the_readme_gif_is_at_equal_scale_small_and_has_a_legend() {
    // The issue: the showcase GIF was 6-7% taller than wide, 3.2 MB, with no legend.
    // The committed one, and one made now by the README's command (so that a change
    // to the drawing is caught before the file is regenerated).
    check_gif(&root().join("results/showcase/fig8_dynamic_seed0.gif"));
    let dir = tempfile::tempdir().unwrap();
    let fresh = dir.path().join("f.gif");
    let out = fly(&[
        "experiments/fig8.toml",
        "--cell",
        "0",
        "--planner",
        "dynamic",
        "--seed",
        "0",
        "--gif",
        fresh.to_str().unwrap(),
        "--frame-dt",
        "0.5",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    check_gif(&fresh);
}

/// At most 1 MB, 10 frames a second, three discs at equal scale and a legend.
fn check_gif(file: &Path) {
    let bytes = std::fs::metadata(file).unwrap().len();
    assert!(bytes <= 1_000_000, "{bytes} bytes");
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(file).unwrap()).unwrap();
    let (w, h) = (decoder.width() as usize, decoder.height() as usize);
    let first = decoder.read_next_frame().unwrap().unwrap().clone();
    assert_eq!((first.width as usize, first.height as usize), (w, h), "the first frame is whole");
    let mut delays = vec![first.delay];
    while let Some(f) = decoder.read_next_frame().unwrap() {
        delays.push(f.delay);
    }
    // About 10 frames a second (delays in hundredths), the last held.
    assert!(delays[..delays.len() - 1].iter().all(|d| *d == 10), "{:?}", &delays[..5]);
    let parts = grey_components(&first.buffer, w, h);
    // Discs fill pi/4 of their box; the legend's sample box fills all of it.
    let (mut discs, mut boxes) = (0, 0);
    for p in parts.iter().filter(|p| p.len() > 200) {
        let n = p.len() as f64;
        let (x0, x1) = (p.iter().map(|q| q.0).min().unwrap(), p.iter().map(|q| q.0).max().unwrap());
        let (y0, y1) = (p.iter().map(|q| q.1).min().unwrap(), p.iter().map(|q| q.1).max().unwrap());
        let fill = n / (((x1 - x0 + 1) * (y1 - y0 + 1)) as f64);
        if fill > 0.97 {
            boxes += 1;
            continue;
        }
        assert!((0.7..0.85).contains(&fill), "a grey part filling {fill} of its box");
        let (bw, bh) = (x1 - x0 + 1, y1 - y0 + 1);
        assert!(bw.abs_diff(bh) <= 1 && bw >= 30, "a disc {bw}x{bh} px");
        // The disc's outline (each row's and column's end pixels, at their outer
        // edges) fitted by an axis-aligned ellipse, u (x - a)^2 + v (y - b)^2 = 1:
        // sqrt(v / u) is the horizontal over the vertical scale, to a fraction of a
        // pixel over the whole outline.
        let aspect = ellipse_aspect(p);
        assert!((aspect - 1.0).abs() < 0.01, "a disc {bw}x{bh} px: x/y scale {aspect}");
        println!("disc {bw}x{bh} px: x/y scale {aspect:.4}");
        discs += 1;
    }
    assert_eq!(discs, 3, "fig8 has three discs");
    assert_eq!(boxes, 1, "the legend's obstacle sample");
    println!("README GIF: {bytes} bytes, {} frames, 3 discs at equal scale, legend present", delays.len());
}
