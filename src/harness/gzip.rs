//! Gzip for the long tables of a run (`segments.csv.gz`), so `results/` stays
//! well under its size limit (docs/harness.md, "Compressed segments").
//!
//! The stream is a pure function of the bytes: no file name, modification
//! time 0, operating-system byte 255, level 9, flate2's Rust back end
//! (miniz_oxide, integer code). So a rerun writes the same bytes on any
//! machine and `skid verify --rerun` can compare hashes.
use std::io::{self, Read, Write};
use std::path::Path;

use flate2::{read::GzDecoder, write::GzEncoder, Compression, GzBuilder};

/// The gzip stream of `bytes`, the same on every machine.
pub fn compress(bytes: &[u8]) -> Vec<u8> {
    let mut enc: GzEncoder<Vec<u8>> = GzBuilder::new()
        .mtime(0)
        .operating_system(255)
        .write(Vec::new(), Compression::best());
    enc.write_all(bytes).expect("writing to a Vec cannot fail");
    enc.finish().expect("writing to a Vec cannot fail")
}

/// The bytes a gzip stream holds.
pub fn decompress(gz: &[u8]) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    GzDecoder::new(gz).read_to_end(&mut out)?;
    Ok(out)
}

/// True for a path ending in `.gz`.
pub fn is_gzip(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "gz")
}

/// The contents of `path`, decompressed if its name ends in `.gz`.
pub fn read(path: &Path) -> io::Result<Vec<u8>> {
    let bytes = std::fs::read(path)?;
    if is_gzip(path) {
        decompress(&bytes).map_err(|e| {
            io::Error::new(
                e.kind(),
                format!("{}: not a gzip file: {e}", path.display()),
            )
        })
    } else {
        Ok(bytes)
    }
}

/// `dir/name.gz` if it exists, else `dir/name`: job folders written before
/// segments were compressed keep working.
pub fn either(dir: &Path, name: &str) -> std::path::PathBuf {
    let gz = dir.join(format!("{name}.gz"));
    if gz.is_file() {
        gz
    } else {
        dir.join(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_a_fixed_header() {
        let text = b"trajectory,step,value\n0,0,1.5\n0,1,-2.25\n".repeat(50);
        let gz = compress(&text);
        assert!(gz.len() < text.len() / 5, "{} of {}", gz.len(), text.len());
        // Magic, deflate, no flags, mtime 0, max compression, OS unknown.
        assert_eq!(gz[..10], [0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 2, 255]);
        assert_eq!(decompress(&gz).unwrap(), text);
        assert_eq!(compress(&text), gz, "the stream depends on the bytes only");
    }

    #[test]
    fn read_decompresses_by_name_and_finds_either_file() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.csv"), "x\n1\n").unwrap();
        assert_eq!(either(dir.path(), "a.csv"), dir.path().join("a.csv"));
        std::fs::write(dir.path().join("a.csv.gz"), compress(b"x\n2\n")).unwrap();
        let p = either(dir.path(), "a.csv");
        assert_eq!(p, dir.path().join("a.csv.gz"));
        assert_eq!(read(&p).unwrap(), b"x\n2\n");
        std::fs::write(dir.path().join("b.csv.gz"), "plain").unwrap();
        let e = read(&dir.path().join("b.csv.gz")).unwrap_err().to_string();
        assert!(e.contains("b.csv.gz: not a gzip file"), "{e}");
    }
}
