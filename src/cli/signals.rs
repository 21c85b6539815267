//! SIGINT / SIGTERM for every long command: the first sets the process-wide stop flag
//! (`run::interrupted`, which controllers and study loops poll: the command finishes what it
//! writes at its next boundary), a second one exits at once; either way the process ends with
//! 128 + the signal's number (130 for SIGINT, 143 for SIGTERM), whatever the command.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Once};

/// The signal that asked to stop (0: none yet).
static RECEIVED: AtomicUsize = AtomicUsize::new(0);
static INSTALL: Once = Once::new();

/// Install the handlers (once per process), and route the signals to `stop` as well.
pub fn install(stop: &Arc<AtomicBool>) -> std::io::Result<()> {
    install_process()?;
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(stop))?;
    }
    Ok(())
}

/// Install the handlers that set the process-wide flag (once per process).
pub fn install_process() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut result = Ok(());
    INSTALL.call_once(|| {
        for sig in [SIGINT, SIGTERM] {
            // SAFETY: the handler only touches static atomics and calls `_exit`, both
            // async-signal-safe.
            let r = unsafe {
                signal_hook::low_level::register(sig, move || {
                    if crate::run::interrupt_flag().swap(true, Ordering::SeqCst) {
                        signal_hook::low_level::exit(128 + sig);
                    }
                    RECEIVED.store(sig as usize, Ordering::SeqCst);
                })
            };
            if let Err(e) = r {
                result = Err(e);
                return;
            }
        }
    });
    result
}

/// Has a stop been asked for?
pub fn stopping() -> bool {
    crate::run::interrupted()
}

/// The exit code a stopped command ends with: 128 + the signal (None: no signal came).
pub fn exit_code() -> Option<i32> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        sig => Some(128 + sig as i32),
    }
}
