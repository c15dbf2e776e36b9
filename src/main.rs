//! `skid`: the command-line face of the library; all work happens in `skid::cli`.
fn main() {
    skid::malloc::tune();
    quiet_on_closed_pipe();
    if let Err(err) = skid::cli::run() {
        eprintln!("error: {}", skid::harness::diagnose::describe(&err));
        // A run stopped by a signal exits as the shell expects: 128 + signal.
        let code = skid::harness::interrupt::Interrupted::find(&err)
            .map_or(1, |i| skid::harness::interrupt::exit_code(i.signal));
        std::process::exit(code);
    }
}

/// `skid library … | head` ends quietly, as Unix tools do, instead of
/// panicking on the closed pipe. Not for `run` and `train`, whose stop on a
/// signal goes through the harness's interrupt handling (a lost terminal must
/// not kill a training job between its checkpoints without a word).
fn quiet_on_closed_pipe() {
    let command = std::env::args().nth(1).unwrap_or_default();
    if !matches!(command.as_str(), "run" | "train") {
        // SAFETY: restores the default action of one signal before any thread starts.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
}
