//! `runner report DIR`: one self-contained `report.html` for a results folder. The
//! summary and comparison tables (sortable by any column), every figure (embedded, so
//! the file opens anywhere with no network), and for each collision and timeout the
//! command that flies it again.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use planner::Outcome;

use crate::config::Experiment;

/// The experiment file a results folder was made from: `--experiment` if given, else
/// the manifest's source file name under `experiments/` (from the working folder, then
/// beside the results folder's parent).
///
/// # Errors
/// No manifest, or no experiment file where it is looked for.
pub fn experiment_of(dir: &Path, given: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(p) = given {
        return Ok(p.to_path_buf());
    }
    let manifest = dir.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).with_context(|| format!("cannot read {}", manifest.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", manifest.display()))?;
    let source = value["source"]
        .as_str()
        .with_context(|| format!("{}: no \"source\" field naming the experiment file", manifest.display()))?;
    let mut tried = Vec::new();
    let beside = dir.parent().and_then(Path::parent).map(|p| p.join("experiments").join(source));
    for candidate in std::iter::once(Path::new("experiments").join(source)).chain(beside) {
        if candidate.is_file() {
            return Ok(candidate);
        }
        tried.push(candidate.display().to_string());
    }
    anyhow::bail!(
        "{}: the experiment file {source} is not at {} (give it with --experiment)",
        dir.display(),
        tried.join(" or ")
    )
}

/// Text escaped for HTML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A cell's text as shown: a decimal number with its digits after the sixth decimal
/// cut (and trailing zeros dropped); anything else as it is. The cell keeps the exact
/// value for sorting.
fn shown_number(v: &str) -> String {
    match v.parse::<f64>() {
        Ok(x) if v.contains('.') && x.is_finite() => {
            let text = format!("{x:.6}");
            let text = text.trim_end_matches('0').trim_end_matches('.');
            if text == "-0" { "0".to_string() } else { text.to_string() }
        }
        _ => v.to_string(),
    }
}

/// A CSV file as a sortable HTML table (`None` if the file is not there).
fn table(
    dir: &Path,
    name: &str,
    id: &str,
    keep: impl Fn(&csv::StringRecord) -> bool,
) -> anyhow::Result<Option<String>> {
    let file = dir.join(name);
    if !file.is_file() {
        return Ok(None);
    }
    let mut reader = csv::Reader::from_path(&file).with_context(|| format!("cannot read {}", file.display()))?;
    let header = reader.headers().with_context(|| format!("{}: no header", file.display()))?.clone();
    let mut html = format!("<table class=\"sortable\" id=\"{id}\"><thead><tr>");
    for h in &header {
        let _ = write!(html, "<th title=\"sort by {0}\">{0}</th>", escape(h));
    }
    html.push_str("</tr></thead><tbody>\n");
    for row in reader.records() {
        let row = row.with_context(|| format!("{} does not parse", file.display()))?;
        if !keep(&row) {
            continue;
        }
        html.push_str("<tr>");
        for v in &row {
            let shown = shown_number(v);
            let _ = write!(html, "<td data-v=\"{}\">{}</td>", escape(v), escape(&shown));
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</tbody></table>\n");
    Ok(Some(html))
}

/// The replay commands of every collision and timeout, as a sortable table.
fn failures(file: &Path, records: &[crate::record::EpisodeRecord]) -> (usize, String) {
    let mut html = String::from(
        "<table class=\"sortable\" id=\"failures\"><thead><tr><th>cell</th><th>seed</th><th>planner</th><th>outcome</th><th>flown (m)</th><th>replay</th></tr></thead><tbody>\n",
    );
    let mut n = 0;
    for r in records.iter().filter(|r| r.outcome != Outcome::Success) {
        n += 1;
        let outcome = if r.outcome == Outcome::Collision { "collision" } else { "timeout" };
        let command = format!(
            "runner fly {} --cell {} --seed {} --planner \"{}\" --plot fly.png",
            file.display(),
            r.cell,
            r.seed,
            r.planner
        );
        let _ = write!(
            html,
            "<tr><td data-v=\"{0}\">{0}</td><td data-v=\"{1}\">{1}</td><td>{2}</td><td>{3}</td><td data-v=\"{4}\">{6}</td><td><code>{5}</code></td></tr>",
            r.cell,
            r.seed,
            escape(&r.planner),
            outcome,
            r.flown_length.0,
            escape(&command),
            shown_number(&format!("{:.6}", r.flown_length.0))
        );
        html.push('\n');
    }
    html.push_str("</tbody></table>\n");
    (n, html)
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;font-size:13px;margin:.5em 0 1.5em}th,td{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}\
th{background:#eee;cursor:pointer;position:sticky;top:0}th.asc::after{content:' \\25B2'}th.desc::after{content:' \\25BC'}\
td:nth-child(-n+5){text-align:left}figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}\
figcaption{font-size:13px;color:#555}.wide{overflow-x:auto}code{font-size:12px}";

/// Markdown's inline `code` and **bold** as HTML, the rest escaped.
fn inline(text: &str) -> String {
    let mut out = String::new();
    let (mut code, mut bold) = (false, false);
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if rest.starts_with("**") {
            out.push_str(if bold { "</b>" } else { "<b>" });
            bold = !bold;
            rest = &rest[2..];
            continue;
        }
        if c == '`' {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
        } else {
            out.push_str(&escape(&c.to_string()));
        }
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// The generated blocks of the results page that speak of `experiment` (their marker
/// names the experiments they are read from: `experiments: fig6 fig7;`), as HTML:
/// tables as tables, other lines as paragraphs.
fn page_blocks(page: &str, experiment: &str) -> String {
    let mut html = String::new();
    // Whether the block being read speaks of the experiment.
    let mut current: Option<bool> = None;
    let mut rows: Vec<Vec<String>> = Vec::new();
    let flush = |rows: &mut Vec<Vec<String>>, html: &mut String| {
        if rows.is_empty() {
            return;
        }
        html.push_str("<table>");
        for (i, r) in rows.iter().enumerate() {
            let tag = if i == 0 { "th" } else { "td" };
            html.push_str("<tr>");
            for cell in r {
                let _ = write!(html, "<{tag} style=\"text-align:left;white-space:normal\">{}</{tag}>", inline(cell));
            }
            html.push_str("</tr>");
        }
        html.push_str("</table>\n");
        rows.clear();
    };
    for line in page.lines() {
        if let Some(rest) = line.strip_prefix("<!-- generated: ") {
            let names = rest.split_once("experiments: ").and_then(|(_, r)| r.split_once(';')).map_or("", |(n, _)| n);
            current = Some(names.split_whitespace().any(|n| n == experiment));
            continue;
        }
        if line.starts_with("<!-- end generated") {
            flush(&mut rows, &mut html);
            current = None;
            continue;
        }
        if current != Some(true) {
            continue;
        }
        let t = line.trim();
        if t.starts_with('|') {
            if t.trim_matches(|c| c == '|' || c == '-' || c == ' ' || c == ':').is_empty() {
                continue;
            }
            rows.push(t.trim_matches('|').split(" | ").map(|c| c.trim().to_string()).collect());
        } else {
            flush(&mut rows, &mut html);
            if !t.is_empty() {
                let _ = writeln!(html, "<p>{}</p>", inline(t));
            }
        }
    }
    flush(&mut rows, &mut html);
    html
}

/// Sorts a table by a clicked header: numbers as numbers, text as text, ascending then
/// descending.
const SCRIPT: &str = r#"
function sortTable(th) {
  const table = th.closest('table');
  const col = Array.from(th.parentNode.children).indexOf(th);
  const asc = !th.classList.contains('asc');
  table.querySelectorAll('th').forEach(h => h.classList.remove('asc', 'desc'));
  th.classList.add(asc ? 'asc' : 'desc');
  const body = table.tBodies[0];
  const key = r => { const c = r.children[col]; return c ? (c.dataset.v ?? c.textContent) : ''; };
  const rows = Array.from(body.rows);
  rows.sort((a, b) => {
    const x = key(a), y = key(b);
    const nx = parseFloat(x), ny = parseFloat(y);
    const both = !isNaN(nx) && !isNaN(ny) && String(nx) !== 'NaN';
    const c = both ? nx - ny : x.localeCompare(y);
    return asc ? c : -c;
  });
  rows.forEach(r => body.appendChild(r));
}
document.querySelectorAll('table.sortable th').forEach(th => th.addEventListener('click', () => sortTable(th)));
"#;

/// Writes `dir/report.html` for the experiment whose results `dir` holds, `records`
/// being the rows of its `episodes.csv`.
///
/// # Errors
/// A file that cannot be read or written.
pub fn write(
    experiment: &Experiment,
    experiment_file: &Path,
    dir: &Path,
    records: &[crate::record::EpisodeRecord],
) -> anyhow::Result<PathBuf> {
    // The results page of the checkout the folder (or else the experiment file) is in,
    // if there is one.
    let root_of = |p: &Path| p.parent().and_then(Path::parent).map(|root| root.join("docs/results.md"));
    let page = [root_of(dir), root_of(experiment_file)]
        .into_iter()
        .flatten()
        .find_map(|p| std::fs::read_to_string(p).ok())
        .unwrap_or_default();
    let manifest: serde_json::Value = std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let run: serde_json::Value = std::fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let name = escape(&experiment.file.name);
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}: dubins-avoid report</title><style>{STYLE}</style></head><body>\n"
    );
    let _ = write!(html, "<h1>{name}</h1>\n<p>{}</p>\n", escape(&experiment.file.description));
    let count = |k: &str| manifest[k].as_u64().map_or_else(|| "?".to_string(), |v| v.to_string());
    let _ = write!(
        html,
        "<p><b>{}</b> episodes: <b>{}</b> successes, <b>{}</b> collisions, <b>{}</b> timeouts. Experiment file <code>{}</code>; runner {}.",
        count("episodes"),
        count("successes"),
        count("collisions"),
        count("timeouts"),
        escape(&experiment_file.display().to_string()),
        escape(manifest["version"].as_str().unwrap_or("?"))
    );
    if let Some(t) = run["wall_time_s"].as_f64() {
        let _ = write!(html, " Run: {t:.1} s on {} threads.", run["threads"].as_u64().unwrap_or(0));
    }
    html.push_str("</p>\n<p>Click a column's header to sort by it (again: the other way).</p>\n");
    // The headline: each planner pooled over every cell.
    let pooled = |r: &csv::StringRecord| r.get(0) == Some("all");
    if let Some(t) = table(dir, "comparison.csv", "pooled", pooled)? {
        let _ = write!(
            html,
            "<h2>Each planner over every cell</h2>\n<p>From <code>comparison.csv</code>: outcome rates with 95% Wilson intervals, the median and 90th percentile of the length ratio to the shorter reference (successful episodes), mean replans.</p>\n<div class=\"wide\">{t}</div>\n"
        );
    }
    let claims = page_blocks(&page, &experiment.file.name);
    if !claims.is_empty() {
        let _ = write!(
            html,
            "<h2>What the results page says</h2>\n<p>The tables <code>docs/results.md</code> generates from these results (<code>scripts/results_page.py</code>).</p>\n<div class=\"wide\">{claims}</div>\n"
        );
    }
    html.push_str("<h2>Figures</h2>\n");
    let mut images: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            !name.starts_with('.') && (name.ends_with(".png") || name.ends_with(".gif"))
        })
        .collect();
    // The experiment's figures in its order, then the others (the comparison's ECDF).
    let place = |p: &PathBuf| {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        (experiment.plots.iter().position(|s| s.file == name).unwrap_or(usize::MAX), name)
    };
    images.sort_by_key(place);
    for image in &images {
        let bytes = std::fs::read(image).with_context(|| format!("cannot read {}", image.display()))?;
        let file = image.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let mime = if file.ends_with(".gif") { "image/gif" } else { "image/png" };
        let _ = write!(
            html,
            "<figure><img alt=\"{0}\" src=\"data:{mime};base64,{1}\"><figcaption>{0}</figcaption></figure>",
            escape(&file),
            base64(&bytes)
        );
        html.push('\n');
    }
    for (file, title, id) in [
        (
            "comparison.csv",
            "Comparison (rates with 95% Wilson intervals; ratios to the shorter reference)",
            "comparison",
        ),
        ("comparison_timing.csv", "Planner time per plan (this run's machine)", "timing"),
        ("summary.csv", "Summary per cell and planner", "summary"),
    ] {
        if let Some(t) = table(dir, file, id, |_| true)? {
            let _ = write!(html, "<h2>{title}</h2>\n<p><code>{file}</code></p>\n<div class=\"wide\">{t}</div>\n");
        }
    }
    {
        let (n, t) = failures(experiment_file, records);
        let _ = write!(
            html,
            "<h2>Collisions and timeouts ({n})</h2>\n<p>Each command flies the episode again exactly as the sweep did, and draws it.</p>\n<details{}><summary>{n} episodes</summary><div class=\"wide\">{t}</div></details>\n",
            if n <= 50 { " open" } else { "" }
        );
    }
    let _ = write!(html, "<script>{SCRIPT}</script>\n</body></html>\n");
    let file = dir.join("report.html");
    crate::output::write(&file, html.as_bytes())?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_examples() {
        // RFC 4648, section 10.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }

    #[test]
    fn numbers_are_shown_cut_but_whole_numbers_untouched() {
        assert_eq!(shown_number("100"), "100");
        assert_eq!(shown_number("0.021542999"), "0.021543");
        assert_eq!(shown_number("1.50"), "1.5");
        assert_eq!(shown_number("-0.0000001"), "0");
        assert_eq!(shown_number("online"), "online");
        assert_eq!(shown_number("turn_radius=3;field_count=32"), "turn_radius=3;field_count=32");
    }

    #[test]
    fn the_results_pages_blocks_of_an_experiment_become_tables() {
        let page = "intro\n<!-- generated: python3 scripts/results_page.py (forest); experiments: forest; edit -->\n| a | b |\n|---|---|\n| `x` | **yes** |\n<!-- end generated -->\n<!-- generated: x (traffic); experiments: traffic; y -->\n| c |\n<!-- end generated -->\n";
        let html = page_blocks(page, "forest");
        assert!(html.contains("<th") && html.contains("<code>x</code>") && html.contains("<b>yes</b>"), "{html}");
        assert!(!html.contains(">c<") && !html.contains("intro"), "{html}");
        assert!(page_blocks(page, "fig6").is_empty());
    }

    #[test]
    fn html_is_escaped() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }
}
