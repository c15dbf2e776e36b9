//! One-off migration of a results folder to the smaller table formats
//! (docs/harness.md, "Compressed segments"):
//!
//! - every job's `segments.csv.gz` and `library.csv.gz` (phase folders too)
//!   rewritten with four significant digits (`skid::training::digits`), which
//!   is byte for byte what a rerun writes now;
//! - every spec's collected `curves.csv` replaced by `curves.csv.gz`.
//!
//! SHA256SUMS follows each file. Idempotent: a second run changes nothing.
//! Run: `cargo run --release --example shrink_results -- [RESULTS]` (default `results`).

use std::fs;
use std::path::PathBuf;

use anyhow::Context;
use skid::harness::run::Layout;
use skid::harness::{gzip, hashes};
use skid::training::digits::round_columns;

/// The drawn tables and their value columns.
const TABLES: [(&str, &[&str]); 2] = [
    ("segments.csv.gz", &["value", "reconstruction"]),
    ("library.csv.gz", &["value"]),
];

fn main() -> anyhow::Result<()> {
    let results = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "results".into()));
    let layout = Layout::new(&results, None);
    let lock = layout.sums_lock();
    let (mut rewritten, mut before, mut after) = (Vec::new(), 0u64, 0u64);
    // Every hashed file under `results` (the tables are CSV, gzip or not).
    for path in hashes::covered_files(&results)? {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let Some((_, columns)) = TABLES.iter().find(|(n, _)| *n == name) else {
            continue;
        };
        let old = fs::read(&path)?;
        let text = String::from_utf8(gzip::decompress(&old)?)?;
        let new = gzip::compress(round_columns(&text, columns)?.as_bytes());
        (before, after) = (before + old.len() as u64, after + new.len() as u64);
        if new != old {
            skid::harness::atomic::write_atomic(&path, &new)?;
            rewritten.push(path);
        }
    }
    hashes::record(&results, &lock, &rewritten).context("updating SHA256SUMS")?;
    println!(
        "{} drawn tables rewritten: {before} -> {after} bytes",
        rewritten.len()
    );
    let mut curves = 0;
    for spec in fs::read_dir(&results)? {
        let plain = spec?.path().join(skid::tables::PLAIN_CURVES_FILE);
        if !plain.is_file() {
            continue;
        }
        let gz = plain.with_file_name(skid::tables::CURVES_FILE);
        skid::harness::atomic::write_atomic(&gz, &gzip::compress(&fs::read(&plain)?))?;
        hashes::record(&results, &lock, std::slice::from_ref(&gz))?;
        hashes::forget(&results, &lock, std::slice::from_ref(&plain))?;
        fs::remove_file(&plain)?;
        curves += 1;
    }
    println!("{curves} curves.csv compressed to curves.csv.gz");
    Ok(())
}
