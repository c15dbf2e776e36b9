//! Clean interruption. Ctrl-C (SIGINT), SIGTERM and SIGUSR1 (Slurm's warning
//! before pre-emption, `--signal=USR1@60`) all ask `skid` to stop:
//!
//! - the first one only sets a flag. The training loop polls it between
//!   iterations; each running job writes a checkpoint and returns
//!   [`Interrupted`], the harness marks it interrupted, starts no new job, and
//!   `skid` prints how to resume and exits with 128 + the signal number
//!   (130 for SIGINT, 143 for SIGTERM, 138 for SIGUSR1);
//! - a second one exits at once with that code. Every stored file is still
//!   valid, because every write is a complete temporary file renamed into place
//!   (`harness::atomic`); at worst a hidden `.name.PID.N.tmp` is left behind.
//!
//! The flag is process-wide because signals are; [`install`] is called once by
//! the commands that train (`skid run`, `skid train`).

use std::sync::atomic::{AtomicI32, Ordering};

use signal_hook::consts::signal::{SIGINT, SIGTERM, SIGUSR1};

/// The signals that ask for a clean stop.
pub const SIGNALS: [i32; 3] = [SIGINT, SIGTERM, SIGUSR1];

/// The first stop signal received, 0 for none.
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// Installs the handlers of [`SIGNALS`], and ignores SIGXFSZ so that a write
/// past a file-size limit (`ulimit -f`) fails with an error `skid` can report
/// instead of killing the process.
pub fn install() -> std::io::Result<()> {
    for sig in SIGNALS {
        // SAFETY: the handler only does an atomic swap and `_exit`, both
        // async-signal-safe.
        unsafe { signal_hook::low_level::register(sig, move || on_signal(sig)) }?;
    }
    // SAFETY: setting a signal's disposition to SIG_IGN has no preconditions.
    if unsafe { libc::signal(libc::SIGXFSZ, libc::SIG_IGN) } == libc::SIG_ERR {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

fn on_signal(sig: i32) {
    if RECEIVED.swap(sig, Ordering::SeqCst) != 0 {
        signal_hook::low_level::exit(exit_code(sig));
    }
}

/// The stop signal received so far, if any. One atomic load: cheap enough to
/// poll every iteration.
pub fn requested() -> Option<i32> {
    match RECEIVED.load(Ordering::Relaxed) {
        0 => None,
        sig => Some(sig),
    }
}

/// The conventional exit status of a process stopped by `sig`.
pub fn exit_code(sig: i32) -> i32 {
    128 + sig
}

/// The name of a stop signal, for messages.
pub fn name(sig: i32) -> &'static str {
    match sig {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGUSR1 => "SIGUSR1",
        _ => "a signal",
    }
}

/// A job stopped because a stop signal arrived; its checkpoint holds
/// `iteration` finished iterations (0: it had none to keep).
#[derive(Debug, thiserror::Error, Clone, Copy, PartialEq)]
#[error("interrupted by {} after iteration {iteration}", name(*.signal))]
pub struct Interrupted {
    pub signal: i32,
    pub iteration: u64,
}

impl Interrupted {
    /// The interruption anywhere in an error's chain of causes.
    pub fn find(e: &anyhow::Error) -> Option<Interrupted> {
        e.chain()
            .find_map(|c| c.downcast_ref::<Interrupted>().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn exit_codes_follow_the_shell_convention() {
        assert_eq!(
            SIGNALS.map(exit_code),
            [130, 143, 128 + SIGUSR1],
            "SIGINT, SIGTERM, SIGUSR1"
        );
        assert_eq!(SIGNALS.map(name), ["SIGINT", "SIGTERM", "SIGUSR1"]);
    }

    #[test]
    fn an_interruption_is_found_under_any_number_of_contexts() {
        let cause = Interrupted {
            signal: SIGTERM,
            iteration: 40,
        };
        let e = Err::<(), _>(cause)
            .context("training job abc")
            .context("outer")
            .unwrap_err();
        assert_eq!(Interrupted::find(&e), Some(cause));
        assert!(format!("{e:#}").contains("interrupted by SIGTERM after iteration 40"));
        assert_eq!(Interrupted::find(&anyhow::anyhow!("other")), None);
    }
}
