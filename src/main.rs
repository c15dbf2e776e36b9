//! `skid`: the command-line face of the library; all work happens in `skid::cli`.
fn main() {
    skid::malloc::tune();
    if let Err(err) = skid::cli::run() {
        eprintln!("error: {}", skid::harness::diagnose::describe(&err));
        // A run stopped by a signal exits as the shell expects: 128 + signal.
        let code = skid::harness::interrupt::Interrupted::find(&err)
            .map_or(1, |i| skid::harness::interrupt::exit_code(i.signal));
        std::process::exit(code);
    }
}
