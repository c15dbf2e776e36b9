//! One-off migration (2026-12-17): every stored training `segments.csv` of a
//! results folder becomes `segments.csv.gz`, byte for byte what a run now
//! writes (`skid::harness::gzip`), and SHA256SUMS follows. A file whose hash
//! does not match SHA256SUMS is left alone and named. `whole/segments.csv`
//! (the small `skid segment` table) stays plain. Safe to run twice.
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
    for plain in found(&results)? {
        let name = hashes::relative(&results, &plain);
        if sums.get(&name) != Some(&hashes::hash_file(&plain)?) {
            eprintln!("left alone, does not match SHA256SUMS: {name}");
            continue;
        }
        let bytes = std::fs::read(&plain)?;
        let gz = plain.with_extension("csv.gz");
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
        "{done} segments.csv compressed: {:.1} MB -> {:.1} MB",
        before as f64 / 1e6,
        after as f64 / 1e6
    );
    Ok(())
}

/// Every `segments.csv` under `dir` outside `whole/`, sorted.
fn found(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() && path.file_name().is_some_and(|n| n != "whole") {
            out.extend(found(&path)?);
        } else if path.file_name().is_some_and(|n| n == "segments.csv") {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}
