//! Output files appear whole or not at all: written under a temporary name in the
//! same folder, then renamed.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// The temporary name `file` is written under (same folder, so the rename is
/// atomic; same extension, so encoders that look at it still work).
pub fn temporary(file: &Path) -> PathBuf {
    let name = file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) => (s.to_string(), format!(".{e}")),
        None => (name.clone(), String::new()),
    };
    file.with_file_name(format!(".{stem}.partial{ext}"))
}

/// Renames the finished temporary file over `file`.
///
/// # Errors
/// The rename's error, naming both files.
pub fn commit(tmp: &Path, file: &Path) -> anyhow::Result<()> {
    std::fs::rename(tmp, file).with_context(|| format!("cannot rename {} to {}", tmp.display(), file.display()))
}

/// Writes `contents` to `file` atomically.
///
/// # Errors
/// An I/O error naming the file.
pub fn write(file: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let tmp = temporary(file);
    std::fs::write(&tmp, contents).with_context(|| format!("cannot write {}", tmp.display()))?;
    commit(&tmp, file)
}
