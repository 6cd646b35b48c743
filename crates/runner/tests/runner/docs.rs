//! The guide against the code: every key the loader takes is in `docs/guide.md`'s
//! table for its TOML table, and every key the guide lists is one the loader takes.
//! The loader's own keys come from its errors (a key it does not know is refused
//! with the keys it expects), so the test reads what the code does, not a second
//! list of it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use runner::config::Experiment;
use runner::registry::Registry;

const BASE: &str = r#"name = "t"
seeds = { count = 2 }

[scene]
start = [0.0, 0.0, 0.0]
goal = [60.0, 0.0, 0.0]
"#;

/// A key no table has.
const UNKNOWN: &str = "zzz_not_a_key";

fn guide() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/guide.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Each `### ` heading of the guide's "Experiment file keys" section and the keys of
/// its table's rows (a row's first cell, in backticks).
fn guide_tables(text: &str) -> BTreeMap<String, BTreeSet<String>> {
    let start = text.find("\n## Experiment file keys").expect("the guide has a key section");
    let section = &text[start + 1..];
    let end = section[3..].find("\n## ").map_or(section.len(), |e| e + 3);
    let mut tables: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut current = None;
    for line in section[..end].lines() {
        if let Some(h) = line.strip_prefix("### ") {
            current = Some(h.trim().to_string());
            tables.entry(h.trim().to_string()).or_default();
        } else if let (Some(t), Some(rest)) = (&current, line.strip_prefix("| `")) {
            let key = rest.split('`').next().unwrap_or_default();
            tables.get_mut(t).expect("inserted at its heading").insert(key.to_string());
        }
    }
    tables
}

/// The keys the loader says it expects when `text` (with an unknown key in one table)
/// is parsed: serde's "expected one of `a`, `b`" (or "expected `a` or `b`"; for an
/// obstacle, followed by "or a motion key: ...") or the sweep keys' "expected one of
/// a, b".
fn expected(text: &str) -> BTreeSet<String> {
    let e = Experiment::parse(Path::new("keys.toml"), text).expect_err("an unknown key is refused");
    let message = e.message;
    let list = message
        .split_once("expected one of ")
        .or_else(|| message.split_once("expected "))
        .unwrap_or_else(|| panic!("no list of keys in {message:?}"))
        .1;
    let list = list.split(" (or name)").next().unwrap_or_default();
    let list = list.replace(", or a motion key: ", ", ").replace(" or ", ", ");
    list.split(", ").map(|k| k.trim_matches(|c: char| c == '`' || c.is_whitespace()).to_string()).collect()
}

/// `BASE` with `UNKNOWN` added in the table that `lines` opens (or at the top).
fn with_unknown(table: &str) -> String {
    let bad = format!("{UNKNOWN} = 1");
    match table {
        "top level" => format!("{bad}\n{BASE}"),
        "[seeds]" => BASE.replace("seeds = { count = 2 }", &format!("seeds = {{ count = 2, {bad} }}")),
        "[scene]" => BASE.replace("[scene]\n", &format!("[scene]\n{bad}\n")),
        other => format!("{BASE}\n{}\n{bad}\n", other),
    }
}

/// The loader's keys of every table the guide documents.
fn loader_tables() -> BTreeMap<String, BTreeSet<String>> {
    let mut out = BTreeMap::new();
    for table in [
        "top level",
        "[seeds]",
        "[scene]",
        "[scene.jitter]",
        "[scene.field]",
        "[scene.forest]",
        "[scene.map]",
        "[vehicle]",
        "[sensor]",
        "[[plots]]",
    ] {
        out.insert(table.to_string(), expected(&with_unknown(table)));
    }
    let shapes = format!("{BASE}\n[scene.field]\ncount = 1\nregion = [[0.0, 0.0], [1.0, 1.0]]\nsize = [1.0, 1.0]\n");
    out.insert("[scene.field.shapes]".into(), expected(&format!("{shapes}\n[scene.field.shapes]\n{UNKNOWN} = 1\n")));
    // Every shape's keys, and `shape` itself (the tag).
    let mut obstacles = BTreeSet::from(["shape".to_string()]);
    for shape in ["circle", "rectangle", "convex_polygon", "polygon", "l_shape", "u_shape"] {
        obstacles.extend(expected(&format!("{BASE}\n[[scene.obstacles]]\nshape = \"{shape}\"\n{UNKNOWN} = 1\n")));
    }
    out.insert("[[scene.obstacles]]".into(), obstacles);
    let mut sweep = expected(&format!("{BASE}\n[[sweep]]\nname = \"s\"\n{UNKNOWN} = [1.0]\n"));
    sweep.insert("name".into());
    out.insert("[[sweep]]".into(), sweep);
    let planners: BTreeSet<String> =
        Registry::new().kinds().flat_map(|k| k.description.key_names()).map(str::to_string).collect();
    out.insert("[[planners]]".into(), planners);
    out
}

#[test]
fn the_guide_lists_every_key_the_loader_takes() {
    let guide = guide_tables(&guide());
    let loader = loader_tables();
    let mut wrong = Vec::new();
    for (table, keys) in &loader {
        let Some(listed) = guide.get(table) else {
            wrong.push(format!("{table}: no `### {table}` table in docs/guide.md"));
            continue;
        };
        for k in keys.difference(listed) {
            wrong.push(format!("{table}: `{k}` is a key the loader takes, missing from the guide"));
        }
        for k in listed.difference(keys) {
            wrong.push(format!("{table}: `{k}` is in the guide, not a key the loader takes"));
        }
    }
    for table in guide.keys().filter(|t| !loader.contains_key(*t)) {
        wrong.push(format!("{table}: a guide table this test does not check against the loader"));
    }
    assert!(wrong.is_empty(), "docs/guide.md and the loader disagree:\n{}", wrong.join("\n"));
    assert!(loader["[[planners]]"].contains("standoff") && loader["[vehicle]"].contains("turn_radius"));
}

/// Every file under `dir` (recursively) whose name ends in one of `exts`.
fn files(dir: &Path, exts: &[&str], out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if name.starts_with('.') || name == "target" {
            continue;
        }
        if path.is_dir() {
            files(&path, exts, out);
        } else if exts.iter().any(|e| name.ends_with(e)) {
            out.push(path);
        }
    }
}

/// Every "design §N" or "design §N.M" the code, scripts, experiments and docs cite is
/// a section of docs/design.md.
#[test]
fn every_design_section_cited_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let design = std::fs::read_to_string(root.join("docs/design.md")).unwrap();
    let sections: BTreeSet<String> = design
        .lines()
        .filter_map(|l| l.strip_prefix("### ").or_else(|| l.strip_prefix("## ")))
        .filter_map(|h| h.split_whitespace().next())
        .map(|n| n.trim_end_matches('.').to_string())
        .collect();
    let mut all = Vec::new();
    for dir in ["crates", "scripts", "experiments", "docs"] {
        files(&root.join(dir), &[".rs", ".py", ".sh", ".toml", ".md"], &mut all);
    }
    all.push(root.join("README.md"));
    let mut missing = Vec::new();
    let mut cited = 0;
    for file in &all {
        let text = std::fs::read_to_string(file).unwrap_or_default();
        for (i, _) in text.match_indices("design §") {
            let number: String =
                text[i + "design §".len()..].chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
            let number = number.trim_end_matches('.');
            if number.is_empty() {
                continue; // "design §" itself, as this test writes it
            }
            cited += 1;
            if !sections.contains(number) {
                missing.push(format!("{}: design §{number}", file.display()));
            }
        }
    }
    assert!(cited > 30, "only {cited} citations found");
    assert!(missing.is_empty(), "cited sections docs/design.md does not have:\n{}", missing.join("\n"));
}
