//! Claims on a sweep's cases: an exclusive lock on `OUT/claims/<id>.lock` held while the case
//! is computed and written, so that two shards (on any hosts sharing the folder) never compute
//! one case at once. The lock is the file system's (`flock`): the kernel releases it when its
//! holder exits or is killed, so a claim never outlives its process.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;

/// The claims' folder inside a sweep's output folder.
fn claim_path(out: &Path, name: &str) -> PathBuf {
    out.join("claims").join(format!("{name}.lock"))
}

/// A held claim: released when dropped (or when the process ends, however it ends).
pub(crate) struct Claim {
    file: File,
}

impl Drop for Claim {
    fn drop(&mut self) {
        let _ = self.file.unlock();
    }
}

/// What a claim attempt found.
pub(crate) enum Claimed {
    /// This process holds it.
    Held(Claim),
    /// Another process holds it: the holder as it wrote itself (host, pid, since).
    Elsewhere(String),
}

fn open(out: &Path, name: &str) -> anyhow::Result<File> {
    let path = claim_path(out, name);
    if let Some(folder) = path.parent() {
        std::fs::create_dir_all(folder)
            .with_context(|| format!("creating {}", folder.display()))?;
    }
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .with_context(|| format!("opening the claim {}", path.display()))
}

/// Writes who holds the claim into its file, for `starris status`.
fn sign(file: &mut File) -> std::io::Result<()> {
    let host = host_name();
    let since = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let who = format!("host {host}, pid {}, since {}", std::process::id(), utc_time(since));
    file.set_len(0)?;
    file.rewind()?;
    file.write_all(who.as_bytes())
}

/// `seconds` after the Unix epoch as `YYYY-MM-DD hh:mm:ss UTC` (the proleptic Gregorian
/// calendar, from the day count as in Hinnant's `civil_from_days`).
fn utc_time(seconds: u64) -> String {
    let (days, rest) = (seconds / 86_400, seconds % 86_400);
    let z = days + 719_468;
    let era = z / 146_097;
    let day_of_era = z % 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let mp = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = year_of_era + era * 400 + u64::from(month <= 2);
    let (hour, minute, second) = (rest / 3600, rest % 3600 / 60, rest % 60);
    format!("{year:04}-{month:02}-{day:02} {hour:02}:{minute:02}:{second:02} UTC")
}

/// The holder as the claim's file says.
fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let _ = file.rewind().and_then(|()| file.read_to_string(&mut text));
    if text.is_empty() { "another process".to_owned() } else { text }
}

/// This machine's name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`, else `unknown`).
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_owned())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// Claims `name` if no other process holds it; never waits.
pub(crate) fn try_claim(out: &Path, name: &str) -> anyhow::Result<Claimed> {
    let mut file = open(out, name)?;
    match file.try_lock() {
        Ok(()) => {
            sign(&mut file).context("signing a claim")?;
            Ok(Claimed::Held(Claim { file }))
        }
        Err(TryLockError::WouldBlock) => Ok(Claimed::Elsewhere(holder(&mut file))),
        Err(TryLockError::Error(e)) => Err(e).context(format!(
            "locking {} (the sweep folder's file system must support file locks)",
            claim_path(out, name).display()
        )),
    }
}

/// Claims `name`, waiting while another process holds it.
pub(crate) fn wait_claim(out: &Path, name: &str) -> anyhow::Result<Claim> {
    let mut file = open(out, name)?;
    file.lock().with_context(|| format!("locking {}", claim_path(out, name).display()))?;
    sign(&mut file).context("signing a claim")?;
    Ok(Claim { file })
}

/// Who holds the claim on `name`, if anyone (a claim file that was never taken, or whose
/// holder ended, is no claim).
pub(crate) fn holder_of(out: &Path, name: &str) -> Option<String> {
    let path = claim_path(out, name);
    let mut file = File::open(path).ok()?;
    match file.try_lock() {
        Ok(()) => {
            let _ = file.unlock();
            None
        }
        Err(_) => Some(holder(&mut file)),
    }
}

#[cfg(test)]
mod tests {
    use super::utc_time;

    #[test]
    fn utc_times_match_known_dates() {
        assert_eq!(utc_time(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_time(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_time(1_797_940_097), "2026-12-22 11:48:17 UTC");
    }
}
