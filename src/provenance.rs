//! Where a result came from: the code (git commit, rustc, crate versions) and
//! the machine (CPU model and flags), plus the numeric-platform fingerprint.
//!
//! Results can differ across CPU models because gemm picks its kernels from
//! the SIMD level and its blocking from the cache sizes. [`Platform`] holds
//! exactly what decides the bits of a result; two runs of one config on equal
//! platforms must be bit-identical, so a difference there is a defect.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// What decides the bits of a result, and nothing else.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Platform {
    pub arch: String,
    pub os: String,
    /// The widest SIMD level the matrix kernels dispatch on (runtime detection).
    pub simd: String,
    /// Data and unified caches, e.g. `L1d: 48K`, from the first CPU.
    pub caches: BTreeMap<String, String>,
    pub rustc: String,
    /// Versions of the crates whose code does the arithmetic (from Cargo.lock).
    pub crates: BTreeMap<String, String>,
}

/// The provenance stored in every job's `job.yaml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub crate_version: String,
    pub git_commit: String,
    pub rustc: String,
    pub target: String,
    pub cpu_model: String,
    pub cpu_flags: Vec<String>,
    pub platform: Platform,
    /// SHA-256 (first 16 hex digits) of the canonical `platform`.
    pub fingerprint: String,
}

impl Platform {
    pub fn detect() -> Self {
        Self {
            arch: std::env::consts::ARCH.into(),
            os: std::env::consts::OS.into(),
            simd: simd_level().into(),
            caches: caches(),
            rustc: env!("SKID_RUSTC_VERSION").into(),
            crates: numeric_crates(),
        }
    }

    /// A short hash of this platform; equal fingerprints mean results must be bit-identical.
    pub fn fingerprint(&self) -> String {
        let json = serde_json::to_string(self).expect("a Platform serialises");
        let digest = Sha256::digest(json.as_bytes());
        digest[..8].iter().map(|b| format!("{b:02x}")).collect()
    }
}

impl Provenance {
    pub fn detect() -> Self {
        let platform = Platform::detect();
        let (cpu_model, cpu_flags) = cpu_info();
        Self {
            crate_version: env!("CARGO_PKG_VERSION").into(),
            git_commit: env!("SKID_GIT_COMMIT").into(),
            rustc: env!("SKID_RUSTC_VERSION").into(),
            target: env!("SKID_TARGET").into(),
            cpu_model,
            cpu_flags,
            fingerprint: platform.fingerprint(),
            platform,
        }
    }
}

fn numeric_crates() -> BTreeMap<String, String> {
    env!("SKID_NUMERIC_CRATES")
        .split(',')
        .filter_map(|p| p.split_once('='))
        .map(|(n, v)| (n.to_string(), v.to_string()))
        .fold(BTreeMap::new(), |mut m, (n, v)| {
            m.entry(n)
                .and_modify(|old: &mut String| *old = format!("{old}+{v}"))
                .or_insert(v);
            m
        })
}

#[cfg(target_arch = "x86_64")]
fn simd_level() -> &'static str {
    if is_x86_feature_detected!("avx512f") {
        "avx512f"
    } else if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        "avx2+fma"
    } else if is_x86_feature_detected!("avx") {
        "avx"
    } else if is_x86_feature_detected!("sse4.1") {
        "sse4.1"
    } else {
        "sse2"
    }
}

#[cfg(target_arch = "aarch64")]
fn simd_level() -> &'static str {
    if std::arch::is_aarch64_feature_detected!("sve") {
        "sve"
    } else {
        "neon"
    }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
fn simd_level() -> &'static str {
    "scalar"
}

/// The caches of CPU 0 from sysfs (Linux), e.g. `L2: 2048K`; empty elsewhere.
fn caches() -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let base = std::path::Path::new("/sys/devices/system/cpu/cpu0/cache");
    let Ok(entries) = std::fs::read_dir(base) else {
        return out;
    };
    for entry in entries.flatten() {
        let read = |f: &str| {
            std::fs::read_to_string(entry.path().join(f))
                .map(|s| s.trim().to_string())
                .ok()
        };
        let (Some(level), Some(kind), Some(size)) = (read("level"), read("type"), read("size"))
        else {
            continue;
        };
        let suffix = match kind.as_str() {
            "Data" => "d",
            "Instruction" => continue, // code caches do not change arithmetic
            _ => "",
        };
        out.insert(format!("L{level}{suffix}"), size);
    }
    out
}

/// CPU model name and flags from /proc/cpuinfo (Linux); the arch elsewhere.
fn cpu_info() -> (String, Vec<String>) {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |name: &str| {
        info.lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == name))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    };
    let model = field("model name")
        .or_else(|| field("CPU part"))
        .unwrap_or_else(|| std::env::consts::ARCH.into());
    let flags = field("flags")
        .or_else(|| field("Features"))
        .unwrap_or_default();
    (model, flags.split_whitespace().map(String::from).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_platform_is_detected_and_its_fingerprint_is_stable() {
        let p = Provenance::detect();
        assert_eq!(p.platform, Platform::detect());
        assert_eq!(p.fingerprint.len(), 16);
        assert_eq!(p.fingerprint, p.platform.fingerprint());
        assert!(!p.rustc.is_empty() && !p.platform.simd.is_empty());
        let mut other = p.platform.clone();
        other.caches.insert("L2".into(), "1024K".into());
        assert_ne!(
            other.fingerprint(),
            p.fingerprint,
            "cache sizes enter the fingerprint"
        );
    }
}
