//! Where the binary speaks: standard output, standard error, and files written atomically.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

/// Writes `text` to standard output (a closed pipe is not an error worth a panic).
pub(crate) fn stdout(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("writing to standard output"),
    }
}

/// Prints an error message on standard error.
pub(crate) fn error(message: &str) {
    let _ = writeln!(std::io::stderr().lock(), "error: {message}");
}

/// Prints a line on standard error, as it is (progress lines, what a signal stopped).
pub(crate) fn progress_line(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// Reads `bytes` as UTF-8 text; the error gives the byte offset of the first invalid byte.
pub(crate) fn utf8_text(bytes: Vec<u8>) -> anyhow::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        anyhow::anyhow!("not UTF-8 text: the byte at offset {offset} is not valid UTF-8")
    })
}

/// Reads the file `path` (a `what`, for the message) as UTF-8 text.
pub(crate) fn read_text(path: &Path, what: &str) -> anyhow::Result<String> {
    let bytes =
        std::fs::read(path).with_context(|| format!("reading {what} {}", path.display()))?;
    utf8_text(bytes).with_context(|| format!("reading {what} {}", path.display()))
}

/// Refuses a target that exists unless `force`: no command replaces a file without being told.
pub(crate) fn refuse_existing(path: &Path, force: bool) -> anyhow::Result<()> {
    if !force && std::fs::symlink_metadata(path).is_ok() {
        anyhow::bail!("{} exists; pass --force to replace it", path.display());
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically ([`starris::write_atomically`]).
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    starris::write_atomically(path, bytes).with_context(|| format!("writing {}", path.display()))
}
