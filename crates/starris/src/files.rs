//! Writing files so that a reader never sees half of one: a temporary file, then a rename.
//!
//! A symbolic link is written through (its final target is replaced, the link kept); a target
//! that exists but is not a regular file (a device such as `/dev/null`, a folder, a pipe) is
//! refused. Temporary files of killed writers (`.<name>.<pid>.tmp` of a process that no longer
//! runs) are removed when the same file is next written.

use std::io::{Error, ErrorKind, Write};
use std::path::{Path, PathBuf};

/// Links followed before giving up (a loop, or a chain nobody means).
const MAX_LINKS: usize = 40;

/// The file a write to `path` replaces: `path` with every symbolic link of its last component
/// followed. Refuses a target that exists and is not a regular file.
pub fn resolve_target(path: &Path) -> std::io::Result<PathBuf> {
    let mut target = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&target) {
            Err(e) if e.kind() == ErrorKind::NotFound => return Ok(target),
            Err(e) => return Err(e),
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = std::fs::read_link(&target)?;
                let folder = target.parent().map(Path::to_path_buf).unwrap_or_default();
                target = folder.join(link);
            }
            Ok(meta) if meta.is_file() => return Ok(target),
            Ok(meta) => {
                let what = if meta.is_dir() { "a folder" } else { "not a regular file" };
                return Err(Error::new(
                    ErrorKind::InvalidInput,
                    format!("{} is {what}; refusing to replace it", target.display()),
                ));
            }
        }
    }
    Err(Error::new(ErrorKind::InvalidInput, format!("{}: too many symbolic links", path.display())))
}

fn folder_and_name(path: &Path) -> std::io::Result<(PathBuf, String)> {
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| Error::new(ErrorKind::InvalidInput, "the path names no file"))?;
    Ok((folder.to_path_buf(), name.to_string_lossy().into_owned()))
}

/// Whether process `pid` still runs (`/proc` where there is one; elsewhere every other process
/// is taken to run, so only this process's own leftovers are removed).
fn is_running(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Removes `.<name>.<pid>.tmp` files in `folder` left by writers that no longer run.
fn remove_stale_temporaries(folder: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = file.strip_prefix(&prefix).and_then(|rest| rest.strip_suffix(".tmp"))
        else {
            continue;
        };
        if pid.parse::<u32>().is_ok_and(|pid| !is_running(pid)) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

fn temporary(folder: &Path, name: &str) -> PathBuf {
    folder.join(format!(".{name}.{}.tmp", std::process::id()))
}

/// Checks, before any long computation, that `path` can be written: resolves links, refuses
/// special files, removes stale temporaries and creates (then removes) the temporary file.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let target = resolve_target(path)?;
    let (folder, name) = folder_and_name(&target)?;
    remove_stale_temporaries(&folder, &name);
    let temp = temporary(&folder, &name);
    std::fs::File::create(&temp)?;
    std::fs::remove_file(&temp)
}

/// Writes `bytes` to `path` through a temporary file in the same folder (`.<name>.<pid>.tmp`)
/// and a rename, so that `path` is either absent, its old content, or complete. See the module
/// docs for links, special files and leftovers.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let target = resolve_target(path)?;
    let (folder, name) = folder_and_name(&target)?;
    remove_stale_temporaries(&folder, &name);
    let temp = temporary(&folder, &name);
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temp, &target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(tag: &str) -> PathBuf {
        let folder =
            std::env::temp_dir().join(format!("starris-files-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&folder);
        std::fs::create_dir_all(&folder).unwrap();
        folder
    }

    #[test]
    fn special_files_and_folders_are_refused() {
        let dir = folder("special");
        let error = write_atomically(&dir, b"x").unwrap_err();
        assert!(error.to_string().contains("is a folder"), "{error}");
        if Path::new("/dev/null").exists() {
            let error = write_atomically(Path::new("/dev/null"), b"x").unwrap_err();
            assert!(error.to_string().contains("not a regular file"), "{error}");
            assert!(check_writable(Path::new("/dev/null")).is_err());
            let meta = std::fs::metadata("/dev/null").unwrap();
            assert!(!meta.is_file(), "/dev/null was replaced");
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[cfg(unix)]
    #[test]
    fn symbolic_links_are_written_through() {
        let dir = folder("links");
        let real = dir.join("real.json");
        std::fs::write(&real, b"old").unwrap();
        let link = dir.join("link.json");
        std::os::unix::fs::symlink("real.json", &link).unwrap();
        write_atomically(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        // A dangling link creates its target.
        let dangling = dir.join("dangling.json");
        std::os::unix::fs::symlink("made.json", &dangling).unwrap();
        write_atomically(&dangling, b"made").unwrap();
        assert_eq!(std::fs::read(dir.join("made.json")).unwrap(), b"made");
        // A loop is refused.
        std::os::unix::fs::symlink("loop-b", dir.join("loop-a")).unwrap();
        std::os::unix::fs::symlink("loop-a", dir.join("loop-b")).unwrap();
        assert!(write_atomically(&dir.join("loop-a"), b"x").is_err());
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn leftovers_of_dead_writers_are_removed() {
        let dir = folder("stale");
        let target = dir.join("out.json");
        // Process ids above the kernel's limit (2^22) never run.
        let dead = dir.join(".out.json.4999999.tmp");
        let other = dir.join(".other.json.4999999.tmp");
        std::fs::write(&dead, b"partial").unwrap();
        std::fs::write(&other, b"partial").unwrap();
        write_atomically(&target, b"done").unwrap();
        assert!(!dead.exists(), "the dead writer's temporary file is still there");
        assert!(other.exists(), "another file's temporary was touched");
        assert_eq!(std::fs::read(&target).unwrap(), b"done");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(".out.json"))
            .collect();
        assert!(leftovers.is_empty());
        check_writable(&dir.join("fresh.json")).unwrap();
        assert!(!dir.join("fresh.json").exists());
        assert!(check_writable(&dir.join("missing-folder").join("x.json")).is_err());
        let _ = std::fs::remove_dir_all(dir);
    }
}
