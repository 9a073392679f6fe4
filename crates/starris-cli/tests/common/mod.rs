//! Helpers of the CLI's integration tests: run the binary, fresh folders, output as text.

#![allow(dead_code, unreachable_pub)] // Each test file uses a different subset.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `starris` binary with `args` and waits for it.
pub fn starris(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(args)
        .output()
        .expect("the starris binary runs")
}

/// Bytes as text (lossy).
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh folder under the target directory for one test.
pub fn folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
