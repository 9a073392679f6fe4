//! `cargo xtask downstream`: a throwaway crate outside the workspace that depends on
//! starris-channel and starris-sdp by path, built and run, so both work as plain dependencies.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};

use crate::sweeps::workspace_root;

/// The throwaway crate's program (a few lines of both crates' public API).
const MAIN_RS: &str = include_str!("../assets/downstream/main.rs");

/// The throwaway crate's manifest: its own workspace, path dependencies only, and the
/// workspace's release profile so that the release build's artifacts can be reused.
fn manifest(root: &Path) -> String {
    let path = |name: &str| root.join("crates").join(name).display().to_string();
    format!(
        "[package]\nname = \"starris-downstream-check\"\nversion = \"0.0.0\"\nedition = \"2024\"\n\
         publish = false\n\n[dependencies]\nstarris-channel = {{ path = {:?} }}\n\
         starris-sdp = {{ path = {:?} }}\n\n[workspace]\n\n[profile.release]\n\
         debug = \"line-tables-only\"\n",
        path("starris-channel"),
        path("starris-sdp"),
    )
}

/// A fresh, empty folder under the system's temporary folder.
fn fresh_folder() -> anyhow::Result<PathBuf> {
    let base = std::env::temp_dir();
    for attempt in 0..100u32 {
        let folder = base.join(format!("starris-downstream-{}-{attempt}", std::process::id()));
        match std::fs::create_dir(&folder) {
            Ok(()) => return Ok(folder),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e).with_context(|| format!("creating {}", folder.display())),
        }
    }
    bail!("no free folder name under {}", base.display())
}

/// Writes the crate into a temporary folder, runs it in release mode and returns its output.
pub(crate) fn downstream() -> anyhow::Result<String> {
    let root = workspace_root();
    let folder = fresh_folder()?;
    let outcome = build_and_run(&root, &folder);
    // The folder is ours alone; a failure to remove it must not hide the check's outcome.
    let _ = std::fs::remove_dir_all(&folder);
    outcome
}

fn build_and_run(root: &Path, folder: &Path) -> anyhow::Result<String> {
    std::fs::create_dir(folder.join("src")).context("creating src/")?;
    std::fs::write(folder.join("Cargo.toml"), manifest(root)).context("writing Cargo.toml")?;
    std::fs::write(folder.join("src/main.rs"), MAIN_RS).context("writing src/main.rs")?;
    // The workspace's lock file pins the same versions (cargo drops the unused entries).
    std::fs::copy(root.join("Cargo.lock"), folder.join("Cargo.lock"))
        .context("copying Cargo.lock")?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), |d| root.join(PathBuf::from(d)));
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args(["run", "--release", "--quiet"])
        .current_dir(folder)
        .env("CARGO_TARGET_DIR", &target)
        .output()
        .context("running cargo run --release in the downstream crate")?;
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    if !output.status.success() {
        bail!(
            "the downstream crate failed ({}):\n{}{}",
            output.status,
            stdout,
            String::from_utf8_lossy(&output.stderr)
        );
    }
    Ok(stdout)
}
