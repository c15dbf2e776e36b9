//! Where a result came from: the code (git commit, rustc, crate versions) and
//! the machine (CPU model and flags), plus the numeric platform.
//!
//! [`NumericPlatform`] holds what decides the bits of a result and nothing
//! else: the build target, gemm's matrix kernel and depth blocking, the C
//! library's math functions and the variant this CPU selects, the compiler
//! and the numeric crates' versions. Two runs of one config on equal numeric
//! platforms must be bit-identical, so a difference there is a defect; the CPU
//! model and the cache sizes are not part of it (docs/reproducibility.md says
//! why, from gemm-common 0.15.5's `cache::kernel_params`).
//!
//! [`Platform`] is the older machine fingerprint (it includes cache sizes); it
//! stays in `job.yaml` as a machine fact, and records written before the
//! numeric platform existed get theirs derived from it and the recorded CPU
//! flags ([`Provenance::numeric_platform`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The machine fingerprint of records before [`NumericPlatform`]: SIMD level,
/// cache sizes, compiler and crates. Kept as a machine fact in `job.yaml`.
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
    /// What decides the bits (absent in records written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub numeric: Option<NumericPlatform>,
    /// [`NumericPlatform::id`] of `numeric`; in older records, SHA-256 (first
    /// 16 hex digits) of the canonical `platform`.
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

    /// A short hash of this machine fingerprint (the `fingerprint` of records before [`NumericPlatform`]).
    pub fn fingerprint(&self) -> String {
        let json = serde_json::to_string(self).expect("a Platform serialises");
        let digest = Sha256::digest(json.as_bytes());
        digest[..8].iter().map(|b| format!("{b:02x}")).collect()
    }
}

impl Provenance {
    pub fn detect() -> Self {
        let platform = Platform::detect();
        let numeric = NumericPlatform::detect();
        let (cpu_model, cpu_flags) = cpu_info();
        Self {
            crate_version: env!("CARGO_PKG_VERSION").into(),
            git_commit: env!("SKID_GIT_COMMIT").into(),
            rustc: env!("SKID_RUSTC_VERSION").into(),
            target: env!("SKID_TARGET").into(),
            cpu_model,
            cpu_flags,
            fingerprint: numeric.id(),
            numeric: Some(numeric),
            platform,
        }
    }

    /// The numeric platform of this record: the stored one, or for a record
    /// written before it existed, the one derived from the recorded machine
    /// facts ([`NumericPlatform::from_legacy`]).
    pub fn numeric_platform(&self) -> NumericPlatform {
        self.numeric
            .clone()
            .unwrap_or_else(|| NumericPlatform::from_legacy(self))
    }
}

/// The C library of records written before [`NumericPlatform`] existed: they
/// did not record it, and all of them (results/, 135 jobs) were made in the
/// project's Debian 12 image, whose glibc is 2.36 (docs/reproducibility.md).
pub const LEGACY_LIBC: &str = "glibc 2.36";

/// The platform class the bit-identity guarantee covers (docs/reproducibility.md):
/// x86-64 Linux with FMA and AVX2, so that gemm runs its `fma` kernel and glibc
/// its `fma` math variants, with gemm's depth block at 512.
pub const GUARANTEED: (&str, &str, &str, usize) = ("x86_64-unknown-linux-gnu", "fma", "fma", 512);

/// gemm's f32 micro-tile on x86-64 (`fma` kernel: 3 × 8 rows, 4 columns), for its blocking.
const GEMM_F32_MR: usize = 24;
const GEMM_F32_NR: usize = 4;
/// A product depth larger than any block, so `kc` shows gemm's block size.
const DEEP: usize = 1 << 20;

/// What decides the bits of a result, and nothing else.
///
/// Not in it: the CPU model, the cache sizes and the AVX-512 flags. gemm 0.15
/// without its `nightly` feature never runs an AVX-512 kernel, and the cache
/// sizes enter gemm's blocking, but only the depth block `kc` changes the order
/// of a sum (row and column blocks `mc`, `nc` do not), and `kc` is recorded.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NumericPlatform {
    /// Target triple of the build (`x86_64-unknown-linux-gnu`).
    pub target: String,
    /// The f32 kernel gemm dispatches to at run time: `fma`, `avx`, `sse` or
    /// `scalar` on x86-64 (gemm-common 0.15.5 `gemm_def!`), `neon` on aarch64.
    pub gemm_kernel: String,
    /// gemm's depth block for a deep f32 product (`cache::kernel_params`, from
    /// the L1 data cache's size, ways and line); products of depth ≤ 512, or
    /// with both sides ≤ 64, use `min(depth, 512)` whatever the caches.
    pub gemm_kc: usize,
    /// The C library whose `expf`, `logf`, `powf`, `tanhf` std's float methods call.
    pub libm: String,
    /// The variant of those functions glibc's ifunc picks on this CPU:
    /// `fma` (FMA and AVX2), `fma4`, `avx` or `sse2`; `-` off x86-64.
    pub libm_variant: String,
    pub rustc: String,
    /// Versions of the crates whose code does the arithmetic (from Cargo.lock).
    pub crates: BTreeMap<String, String>,
}

impl NumericPlatform {
    pub fn detect() -> Self {
        Self {
            target: env!("SKID_TARGET").into(),
            gemm_kernel: gemm_kernel().into(),
            gemm_kc: gemm_common::cache::kernel_params(
                DEEP,
                DEEP,
                DEEP,
                GEMM_F32_MR,
                GEMM_F32_NR,
                std::mem::size_of::<f32>(),
            )
            .kc,
            libm: libm_version(),
            libm_variant: libm_variant().into(),
            rustc: env!("SKID_RUSTC_VERSION").into(),
            crates: numeric_crates(),
        }
    }

    /// The numeric platform of a record written before this type existed,
    /// from what it did record: the target, the CPU flags (gemm's kernel and
    /// glibc's variant follow from `fma`, `avx2`, `avx`, `sse2`), the L1 data
    /// cache's size (x86 L1 data caches have 64 sets of 64-byte lines, so
    /// size / 4 KiB ways: 32K → 8, 48K → 12), the compiler and the crates. The
    /// C library was not recorded: [`LEGACY_LIBC`].
    pub fn from_legacy(p: &Provenance) -> Self {
        let has = |flag: &str| p.cpu_flags.iter().any(|f| f == flag);
        let x86 = p.platform.arch == "x86_64";
        let gemm_kernel = match () {
            _ if !x86 && p.platform.arch == "aarch64" => "neon",
            _ if !x86 => "scalar",
            _ if has("fma") => "fma",
            _ if has("avx") => "avx",
            _ if has("sse2") => "sse",
            _ => "scalar",
        };
        let libm_variant = match () {
            _ if !x86 => "-",
            _ if has("fma") && has("avx2") => "fma",
            _ if has("fma4") => "fma4",
            _ if has("avx") => "avx",
            _ => "sse2",
        };
        let l1d = p.platform.caches.get("L1d").and_then(|s| kib(s));
        Self {
            target: p.target.clone(),
            gemm_kernel: gemm_kernel.into(),
            gemm_kc: l1d.map_or(0, |bytes| gemm_kc(bytes, bytes / 4096, 64)),
            libm: LEGACY_LIBC.into(),
            libm_variant: libm_variant.into(),
            rustc: p.platform.rustc.clone(),
            crates: p.platform.crates.clone(),
        }
    }

    /// A short hash (16 hex digits) of the canonical platform: equal ids, equal bits.
    pub fn id(&self) -> String {
        let json = serde_json::to_string(self).expect("a NumericPlatform serialises");
        let digest = Sha256::digest(json.as_bytes());
        digest[..8].iter().map(|b| format!("{b:02x}")).collect()
    }

    /// `field: here vs other` for every field that differs.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let fields = |p: &Self| match serde_json::to_value(p) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => unreachable!("a NumericPlatform serialises to an object"),
        };
        let (a, b) = (fields(self), fields(other));
        a.iter()
            .filter(|(k, v)| b.get(*k) != Some(v))
            .map(|(k, v)| {
                format!(
                    "{k}: {v} vs {}",
                    b.get(k).unwrap_or(&serde_json::Value::Null)
                )
            })
            .collect()
    }

    /// Why this platform lies outside the class the guarantee covers, or `None`.
    pub fn outside_guarantee(&self) -> Option<String> {
        let (target, kernel, variant, kc) = GUARANTEED;
        let mut why = Vec::new();
        if self.target != target {
            why.push(format!("target {} (not {target})", self.target));
        }
        if self.gemm_kernel != kernel {
            why.push(format!(
                "gemm kernel `{}` (not `{kernel}`: the CPU lacks FMA)",
                self.gemm_kernel
            ));
        }
        if self.libm_variant != variant {
            why.push(format!(
                "C-library math variant `{}` (not `{variant}`: the CPU lacks FMA or AVX2)",
                self.libm_variant
            ));
        }
        if self.gemm_kc != kc {
            why.push(format!(
                "gemm depth block {} (not {kc}: an unusual L1 data cache)",
                self.gemm_kc
            ));
        }
        (!why.is_empty()).then(|| why.join(", "))
    }
}

/// A warning for stderr when this machine is outside the guaranteed class:
/// its results will not be bit-identical to the stored ones.
pub fn platform_warning() -> Option<String> {
    NumericPlatform::detect().outside_guarantee().map(|why| {
        format!(
            "warning: this machine is outside the numeric platform the stored results are \
             bit-identical on: {why}. Runs here work but their bits differ; compare them with \
             `skid verify --distribution` (docs/reproducibility.md)"
        )
    })
}

/// gemm-common 0.15.5 `cache::kernel_params`'s depth block `kc` for f32 with
/// the `fma` micro-tile and a deep product, from an L1 data cache of `bytes`,
/// `ways` and `line` bytes (the same arithmetic, for records that predate `gemm_kc`).
fn gemm_kc(bytes: usize, ways: usize, line: usize) -> usize {
    let (bytes, line, ways) = (bytes.max(32 * 1024), line.max(64), ways.max(2));
    let sizeof = std::mem::size_of::<f32>();
    let sets = bytes / (line * ways);
    let gcd = gcd(GEMM_F32_MR * sizeof, line * sets);
    let kc_0 = line * sets / gcd;
    let c_lhs = GEMM_F32_MR * sizeof / gcd;
    let c_rhs = GEMM_F32_NR * kc_0 * sizeof / (line * sets);
    let multiplier = ways / (c_lhs + c_rhs);
    let auto_kc = (kc_0 * multiplier.next_power_of_two()).clamp(512, DEEP);
    DEEP.div_ceil(DEEP.div_ceil(auto_kc))
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `48K` → 49152.
fn kib(size: &str) -> Option<usize> {
    size.strip_suffix('K')?
        .parse::<usize>()
        .ok()
        .map(|k| k * 1024)
}

/// gemm-common 0.15.5 `gemm_def!`'s choice (its `nightly` feature is off, so no AVX-512).
#[cfg(target_arch = "x86_64")]
fn gemm_kernel() -> &'static str {
    if is_x86_feature_detected!("fma") {
        "fma"
    } else if is_x86_feature_detected!("avx") {
        "avx"
    } else if is_x86_feature_detected!("sse") && is_x86_feature_detected!("sse2") {
        "sse"
    } else {
        "scalar"
    }
}

#[cfg(target_arch = "aarch64")]
fn gemm_kernel() -> &'static str {
    if std::arch::is_aarch64_feature_detected!("neon") {
        "neon"
    } else {
        "scalar"
    }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
fn gemm_kernel() -> &'static str {
    "scalar"
}

/// glibc's ifunc choice for its x86-64 math (sysdeps/x86_64/fpu/multiarch:
/// `ifunc-fma.h`, `ifunc-fma4.h`, `ifunc-avx-fma4.h`): FMA with AVX2 first.
#[cfg(target_arch = "x86_64")]
fn libm_variant() -> &'static str {
    // Leaf 0x8000_0001 ECX bit 16 is FMA4 (cpuid exists on every x86-64 CPU).
    let fma4 = std::arch::x86_64::__cpuid(0x8000_0001).ecx & (1 << 16) != 0;
    if is_x86_feature_detected!("fma") && is_x86_feature_detected!("avx2") {
        "fma"
    } else if fma4 && is_x86_feature_detected!("avx") {
        "fma4"
    } else if is_x86_feature_detected!("avx") {
        "avx"
    } else {
        "sse2"
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn libm_variant() -> &'static str {
    "-"
}

/// `glibc 2.36` from the C library loaded at run time; the target's C library elsewhere.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn libm_version() -> String {
    extern "C" {
        fn gnu_get_libc_version() -> *const std::ffi::c_char;
    }
    // SAFETY: glibc returns a pointer to a static NUL-terminated string.
    let v = unsafe { std::ffi::CStr::from_ptr(gnu_get_libc_version()) };
    format!("glibc {}", v.to_string_lossy())
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn libm_version() -> String {
    format!("{} {}", std::env::consts::OS, env!("SKID_TARGET"))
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
    fn the_platform_is_detected_and_the_fingerprint_is_the_numeric_platform() {
        let p = Provenance::detect();
        assert_eq!(p.platform, Platform::detect());
        let numeric = p
            .numeric
            .clone()
            .expect("new records carry the numeric platform");
        assert_eq!(numeric, NumericPlatform::detect());
        assert_eq!(p.fingerprint, numeric.id());
        assert_eq!(p.fingerprint.len(), 16);
        assert_eq!(p.numeric_platform(), numeric);
        assert!(!numeric.rustc.is_empty() && !numeric.gemm_kernel.is_empty());
        let mut other = p.platform.clone();
        other.caches.insert("L2".into(), "1024K".into());
        assert_ne!(
            other.fingerprint(),
            p.platform.fingerprint(),
            "caches enter the machine fingerprint"
        );
    }

    /// The arithmetic copied for old records equals gemm's own on this machine's L1 data cache.
    #[test]
    fn the_copied_blocking_matches_gemm_on_this_machine() {
        let l1 = gemm_common::cache::CACHE_INFO[0];
        assert_eq!(
            gemm_kc(l1.cache_bytes, l1.associativity, l1.cache_line_bytes),
            NumericPlatform::detect().gemm_kc,
            "{l1:?}"
        );
    }

    /// Known answers worked by hand from gemm-common 0.15.5 `kernel_params`:
    /// 64 sets, gcd(96, 4096) = 32, kc_0 = 128, 3 lhs ways; 8 or 12 ways give
    /// 128 · 2 or 128 · 4 → 512 (the floor), 16 ways 128 · 8 = 1024.
    #[test]
    fn the_depth_block_depends_only_on_unusual_l1_caches() {
        assert_eq!(gemm_kc(32 * 1024, 8, 64), 512);
        assert_eq!(gemm_kc(48 * 1024, 12, 64), 512);
        assert_eq!(gemm_kc(64 * 1024, 16, 64), 1024);
        assert_eq!(kib("48K"), Some(48 * 1024));
        assert_eq!(kib("2048"), None);
    }

    /// The stored records (results/*/job.yaml) have this provenance minus most
    /// flags; their numeric platform is derived from the flags and the L1d size.
    fn legacy(flags: &[&str], l1d: &str) -> Provenance {
        let mut p = Provenance::detect();
        p.numeric = None;
        p.target = "x86_64-unknown-linux-gnu".into();
        p.platform.arch = "x86_64".into();
        p.cpu_flags = flags.iter().map(|f| f.to_string()).collect();
        p.platform.caches = [
            ("L1d".to_string(), l1d.to_string()),
            ("L2".into(), "2048K".into()),
        ]
        .into();
        p
    }

    #[test]
    fn old_records_get_their_numeric_platform_from_flags_and_l1() {
        let avx512 = legacy(&["sse2", "avx", "fma", "avx2", "avx512f"], "48K").numeric_platform();
        assert_eq!(
            (
                avx512.gemm_kernel.as_str(),
                avx512.libm_variant.as_str(),
                avx512.gemm_kc
            ),
            ("fma", "fma", 512)
        );
        assert_eq!(avx512.libm, LEGACY_LIBC);
        assert_eq!(avx512.outside_guarantee(), None);
        let haswell = legacy(&["sse2", "avx", "fma", "avx2"], "32K").numeric_platform();
        assert_eq!(
            haswell, avx512,
            "AVX-512 and the L1 size (32K vs 48K) do not decide the bits"
        );
        let nehalem = legacy(&["sse2", "sse4_2"], "32K").numeric_platform();
        assert_eq!(
            (nehalem.gemm_kernel.as_str(), nehalem.libm_variant.as_str()),
            ("sse", "sse2")
        );
        let why = nehalem
            .outside_guarantee()
            .expect("no FMA is outside the guarantee");
        assert!(why.contains("lacks FMA"), "{why}");
        let diff = nehalem.differences(&avx512);
        assert_eq!(diff.len(), 2, "{diff:?}");
        assert!(
            diff[0].starts_with("gemm_kernel: \"sse\" vs \"fma\""),
            "{diff:?}"
        );
        assert_ne!(nehalem.id(), avx512.id());
    }
}
