//! Build-time facts for provenance (`src/provenance.rs`): the git commit, the
//! rustc version, the target, and the versions of the crates whose arithmetic
//! a result depends on (read from Cargo.lock).
use std::path::Path;
use std::process::Command;

/// Crates whose code decides the bits of a result: matrix kernels, RNGs, math, tables.
const NUMERIC_CRATES: [&str; 11] = [
    "dfdx",
    "gemm",
    "gemm-common",
    "gemm-f32",
    "gemm-f64",
    "matrixmultiply",
    "rand",
    "rand_pcg",
    "rand_distr",
    "libm",
    "polars",
];

fn main() {
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let root = Path::new(&root);
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=Cargo.lock");
    watch_git(root);
    println!("cargo:rustc-env=SKID_GIT_COMMIT={}", git_commit(root));
    println!("cargo:rustc-env=SKID_RUSTC_VERSION={}", rustc_version());
    println!(
        "cargo:rustc-env=SKID_TARGET={}",
        std::env::var("TARGET").unwrap_or_default()
    );
    println!(
        "cargo:rustc-env=SKID_NUMERIC_CRATES={}",
        numeric_crates(root)
    );
}

/// Reruns this script when HEAD moves. The git folder is asked of git, not
/// assumed to be `.git/`: in a worktree `.git` is a file, and HEAD lives in
/// `.git/worktrees/<name>/` while the branch refs stay in the common folder.
/// Only paths that exist are watched: a missing one would rerun this script
/// (and rebuild the crate) every time.
fn watch_git(root: &Path) {
    let ask = |flag: &str| -> Option<std::path::PathBuf> {
        let o = Command::new("git")
            .arg("-C")
            .arg(root)
            .args(["rev-parse", flag])
            .output()
            .ok()?;
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).trim().into())
    };
    let (Some(git), Some(common)) = (ask("--absolute-git-dir"), ask("--git-common-dir")) else {
        return;
    };
    let common = if common.is_absolute() {
        common
    } else {
        root.join(common)
    };
    let mut watched = vec![
        git.join("HEAD"),
        git.join("logs/HEAD"),
        common.join("refs/heads"),
        common.join("packed-refs"),
    ];
    // The branch's ref file changes with every commit (the folder above does not).
    if let Ok(head) = std::fs::read_to_string(git.join("HEAD")) {
        if let Some(r) = head.trim().strip_prefix("ref: ") {
            watched.push(common.join(r));
        }
    }
    for path in watched.into_iter().filter(|p| p.exists()) {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn git_commit(root: &Path) -> String {
    let out = Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["rev-parse", "HEAD"])
        .output();
    match out {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        _ => "unknown".into(),
    }
}

fn rustc_version() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    match Command::new(rustc).arg("-V").output() {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        _ => "unknown".into(),
    }
}

/// `name=version` pairs, comma-separated, for the packages in NUMERIC_CRATES.
fn numeric_crates(root: &Path) -> String {
    let lock = std::fs::read_to_string(root.join("Cargo.lock")).unwrap_or_default();
    let mut found = Vec::new();
    let mut name = None;
    for line in lock.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = Some(n.trim_matches('"').to_string());
        } else if let (Some(v), Some(n)) = (line.strip_prefix("version = "), name.take()) {
            if NUMERIC_CRATES.contains(&n.as_str()) {
                found.push(format!("{n}={}", v.trim_matches('"')));
            }
        }
    }
    found.sort();
    found.join(",")
}
