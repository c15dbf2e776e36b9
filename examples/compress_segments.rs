//! Migration of stored results to the gzip tables a run now writes: every
//! training `segments.csv` (2026-12-17), `library.csv` and peer `params.json`
//! (2026-12-24) of a results folder becomes `<name>.gz`, byte for byte what a
//! run writes (`skid::harness::gzip`), and SHA256SUMS follows. A file whose
//! hash does not match SHA256SUMS is left alone and named. `whole/` (the
//! small `skid segment` tables) stays plain. Safe to run twice.
//! Run: `cargo run --release --example compress_segments -- [RESULTS_DIR]`.

use std::path::{Path, PathBuf};

use skid::harness::{gzip, hashes, Layout};

fn main() -> anyhow::Result<()> {
    let results = PathBuf::from(std::env::args().nth(1).unwrap_or("results".into()));
    let lock = Layout::new(&results, None).sums_lock();
    if let Some(dir) = lock.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let sums = hashes::read_sums(&results)?;
    let (mut done, mut before, mut after) = (0, 0u64, 0u64);
    for plain in found(&results, &NAMES)? {
        let name = hashes::relative(&results, &plain);
        if sums.get(&name) != Some(&hashes::hash_file(&plain)?) {
            eprintln!("left alone, does not match SHA256SUMS: {name}");
            continue;
        }
        let bytes = std::fs::read(&plain)?;
        let gz = PathBuf::from(format!("{}.gz", plain.display()));
        let packed = gzip::compress(&bytes);
        skid::harness::atomic::write_atomic(&gz, &packed)?;
        hashes::record(&results, &lock, std::slice::from_ref(&gz))?;
        std::fs::remove_file(&plain)?;
        hashes::forget(&results, &lock, &[plain])?;
        (done, before, after) = (
            done + 1,
            before + bytes.len() as u64,
            after + packed.len() as u64,
        );
    }
    println!(
        "{done} files ({}) compressed: {:.1} MB -> {:.1} MB",
        NAMES.join(", "),
        before as f64 / 1e6,
        after as f64 / 1e6
    );
    Ok(())
}

/// The plain names a run now writes gzip-compressed.
const NAMES: [&str; 3] = ["segments.csv", "library.csv", "params.json"];

/// Every file named one of `names` under `dir` outside `whole/`, sorted.
fn found(dir: &Path, names: &[&str]) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() && path.file_name().is_some_and(|n| n != "whole") {
            out.extend(found(&path, names)?);
        } else if path
            .file_name()
            .is_some_and(|n| names.iter().any(|m| n == *m))
        {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}
