//! Files a task writes: atomically, and listed when it is done.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// Writes `bytes` atomically (see `starris::write_atomically`).
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    starris::write_atomically(path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// Prints the files a task wrote.
pub(crate) fn list(task: &str, written: Vec<PathBuf>) -> anyhow::Result<()> {
    let mut listing = format!("{task} wrote:\n");
    for path in written {
        listing += &format!("  {}\n", path.display());
    }
    use std::io::Write;
    std::io::stdout().write_all(listing.as_bytes()).context("writing to standard output")
}
