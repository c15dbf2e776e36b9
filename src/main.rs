//! `skid`: the command-line face of the library; all work happens in `skid::cli`.
fn main() {
    skid::malloc::tune();
    if let Err(err) = skid::cli::run() {
        eprintln!("error: {err:#}");
        std::process::exit(1);
    }
}
