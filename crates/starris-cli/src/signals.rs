//! SIGINT, SIGTERM and SIGHUP: the first stops the optimisation at its next block step (which
//! then says where it was), a second ends the process at once. Files are written atomically and
//! claims are the kernel's locks, so neither leaves anything partial.

use std::sync::atomic::{AtomicBool, Ordering};

/// The exit code of a command stopped by a signal (128 + SIGINT, as a shell reports Ctrl-C).
pub(crate) const STOPPED_EXIT_CODE: u8 = 130;

/// Set by the first signal.
static STOP: AtomicBool = AtomicBool::new(false);

/// The stop flag, with the handler installed (once per process).
pub(crate) fn stop_flag() -> &'static AtomicBool {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(i32::from(STOPPED_EXIT_CODE));
        }
    });
    &STOP
}
