//! Where values are in the file: lines and paths from the spanned TOML tree.

use super::*;

/// Where values are in the file: the spanned TOML tree (`toml::de::DeTable`, whose
/// every key and value is a [`toml::Spanned`]), asked by path or by byte offset.
pub struct Locator<'a> {
    text: &'a str,
    root: Option<Spanned<DeTable<'a>>>,
}

/// One step of a path: a key or an array index.
pub(super) enum Step<'p> {
    Key(&'p str),
    Index(usize),
}

pub(super) fn steps(path: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let mut pieces = part.split('[');
        if let Some(key) = pieces.next().filter(|k| !k.is_empty()) {
            out.push(Step::Key(key));
        }
        for index in pieces {
            if let Ok(i) = index.trim_end_matches(']').parse() {
                out.push(Step::Index(i));
            }
        }
    }
    out
}

impl<'a> Locator<'a> {
    /// The tree of `text` (none if it does not parse; then only offsets are known).
    pub fn new(text: &'a str) -> Locator<'a> {
        Locator { text, root: DeTable::parse(text).ok() }
    }

    /// The 1-based line of byte `offset`.
    pub fn line_at(&self, offset: usize) -> usize {
        self.text[..offset.min(self.text.len())].matches('\n').count() + 1
    }

    /// The line of the value at `path` (`planners[1].fit`), or of its nearest
    /// ancestor written in the file (a key left to its default has no line of its
    /// own: its table's is given).
    pub fn line(&self, path: &str) -> Option<usize> {
        let root = self.root.as_ref()?;
        let mut span = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
        for step in steps(path) {
            let next = match (step, table, array) {
                (Step::Key(k), Some(t), _) => t.get(k),
                (Step::Index(i), _, Some(a)) => a.get(i),
                _ => None,
            };
            let Some(value) = next else { break };
            // An array-of-tables element's span can be empty; keep the last real one.
            if !value.span().is_empty() {
                span = Some(value.span());
            }
            table = value.get_ref().as_table();
            array = value.get_ref().as_array().map(|a| &a[..]);
        }
        span.map(|s| self.line_at(s.start))
    }

    /// The keys written in the table at `path` (`planners[1]`), in file order; none if
    /// there is no such table.
    pub fn keys(&self, path: &str) -> Vec<&str> {
        let Some(root) = self.root.as_ref() else { return Vec::new() };
        let mut value: Option<&DeValue<'_>> = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        for step in steps(path) {
            let next = match (step, table, value) {
                (Step::Key(k), Some(t), _) => t.get(k).map(Spanned::get_ref),
                (Step::Index(i), _, Some(DeValue::Array(a))) => a.get(i).map(Spanned::get_ref),
                _ => None,
            };
            let Some(v) = next else { return Vec::new() };
            value = Some(v);
            table = v.as_table();
        }
        let mut keys: Vec<_> =
            table.map(|t| t.iter().map(|(k, _)| (k.span().start, k.get_ref().as_ref())).collect()).unwrap_or_default();
        keys.sort_unstable();
        keys.into_iter().map(|(_, k)| k).collect()
    }

    /// The path of the value or key at byte `offset`.
    pub fn path_at(&self, offset: usize) -> Option<String> {
        let root = self.root.as_ref()?;
        let mut path = String::new();
        find_in_table(root.get_ref(), offset, &mut path).then_some(path)
    }
}

pub(super) fn find_in_table(table: &DeTable<'_>, offset: usize, path: &mut String) -> bool {
    for (key, value) in table.iter() {
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(key.get_ref());
        if key.span().contains(&offset) || find_in_value(value, offset, path) {
            return true;
        }
        path.truncate(len);
    }
    false
}

pub(super) fn find_in_value(value: &Spanned<DeValue<'_>>, offset: usize, path: &mut String) -> bool {
    match value.get_ref() {
        DeValue::Table(t) => find_in_table(t, offset, path) || value.span().contains(&offset),
        DeValue::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                if find_in_value(v, offset, path) {
                    return true;
                }
                path.truncate(len);
            }
            value.span().contains(&offset)
        }
        _ => value.span().contains(&offset),
    }
}
