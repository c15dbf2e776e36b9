//! The platform matrix (docs/reproducibility.md): short trainings natively and
//! under `qemu-x86_64 -cpu MODEL` (Debian `qemu-user`) for x86-64 CPU models
//! of several vendors and generations. Every output file must be
//! byte-identical across the models inside the guarantee (FMA and AVX2); the
//! binary's run-time feature detection (gemm's kernel, glibc's math variant)
//! and gemm's cache-size query (cpuid) see the emulated CPU.
//!
//! Runs: a short training (4 iterations, evaluated every 2) of the 1-D
//! synthetic data, and one iteration of each paper-size config (the stored
//! `synthetic-1d` job of seed index 0, and the presets of the other data
//! sets): Table I models, batches and schedules, with fewer trajectories so
//! that generating the data is cheap under emulation (the shapes of a
//! training step do not depend on the data set's size), and without the
//! stored job's restart candidates (1000 iterations each).
//!
//! Nehalem (no AVX, no FMA) is the negative control: skid must warn that the
//! machine is outside the guarantee and record another numeric platform.
//!
//! Without `qemu-x86_64` the test prints SKIPPED and passes, unless
//! `SKID_REQUIRE_QEMU=1` (set by `.ci/run`, which installs `qemu-user`).

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use sha2::{Digest, Sha256};

/// Prints past the test harness's capture, so `make test` shows the matrix.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), "platform matrix: {}", format!($($t)*));
    }};
}

/// CPU models with FMA and AVX2: Intel client and server generations, AMD Zen 2.
const GUARANTEED: [&str; 4] = [
    "Haswell",
    "Skylake-Client",
    "EPYC-Rome",
    "Cascadelake-Server",
];
/// No AVX, no FMA: outside the guarantee.
const CONTROL: &str = "Nehalem";
const WARNING: &str = "warning: this machine is outside the numeric platform";

fn skid() -> &'static str {
    env!("CARGO_BIN_EXE_skid")
}

/// `qemu-x86_64`, or why not.
fn qemu() -> Result<PathBuf, String> {
    if !cfg!(target_arch = "x86_64") {
        return Err("the host is not x86-64".into());
    }
    let path =
        std::env::var_os("SKID_QEMU").map_or_else(|| PathBuf::from("qemu-x86_64"), PathBuf::from);
    match Command::new(&path).arg("-version").output() {
        Ok(o) if o.status.success() => Ok(path),
        _ => Err(format!(
            "{} not found (Debian: apt-get install qemu-user; .ci/run installs it)",
            path.display()
        )),
    }
}

/// `qemu-x86_64`, or None after printing SKIPPED (a failure under `SKID_REQUIRE_QEMU=1`).
fn qemu_or_skip() -> Option<PathBuf> {
    match qemu() {
        Ok(q) => Some(q),
        Err(why) if std::env::var("SKID_REQUIRE_QEMU").as_deref() == Ok("1") => {
            panic!("SKID_REQUIRE_QEMU=1 but {why}")
        }
        Err(why) => {
            say!("SKIPPED: {why}");
            None
        }
    }
}

/// The configs of the matrix, as (name, JSON), written by `skid train --print-config`.
fn configs(dir: &Path) -> Vec<(String, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let print = |dataset: &str| -> serde_json::Value {
        let out = Command::new(skid())
            .args(["train", "--dataset", dataset, "--print-config"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let stored_job = fs::read_dir(root.join("results/synthetic-1d"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("job.yaml").exists())
        .map(|p| skid::harness::record::JobRecord::read(&p).unwrap())
        .find(|r| r.seed_index == 0)
        .expect("results/synthetic-1d holds seed index 0");
    let mut all = vec![
        ("short-1d".to_string(), print("synthetic-1d"), 4, 2),
        (
            "synthetic-1d-seed0".to_string(),
            serde_json::to_value(&stored_job.config).unwrap(),
            1,
            1,
        ),
    ];
    for d in ["synthetic-3d", "hri-2d-standin", "teaching-2d-standin"] {
        all.push((d.to_string(), print(d), 1, 1));
    }
    all.into_iter()
        .map(|(name, mut cfg, iterations, eval_every)| {
            let source = cfg["data"]["source"].as_object_mut().unwrap();
            for (key, small) in [
                ("train_per_count", 64),
                ("test_per_count", 8),
                ("train_trajectories", 192),
                ("test_trajectories", 24),
                ("cuts", 20),
                ("test_cuts", 4),
            ] {
                if let Some(v) = source.get_mut(key) {
                    *v = small.into();
                }
            }
            // Restart candidates (1000 iterations each) do not fit one step.
            cfg["train"].as_object_mut().unwrap().remove("restarts");
            cfg["train"]["iterations"] = iterations.into();
            cfg["train"]["eval_every"] = eval_every.into();
            let path = dir.join(format!("{name}.json"));
            fs::write(&path, serde_json::to_vec_pretty(&cfg).unwrap()).unwrap();
            (name, path)
        })
        .collect()
}

/// SHA-256 of every output file of one run, and its stderr.
struct Run {
    hashes: BTreeMap<String, String>,
    stderr: String,
    fingerprint: String,
}

fn train(qemu: &Path, cpu: Option<&str>, config: &Path, out: &Path) -> Run {
    let mut cmd = match cpu {
        Some(model) => {
            let mut c = Command::new(qemu);
            c.args(["-cpu", model]).arg(skid());
            c
        }
        None => Command::new(skid()),
    };
    let o = cmd
        .arg("train")
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{cpu:?} {}: {stderr}", config.display());
    let mut hashes = BTreeMap::new();
    for e in fs::read_dir(out).unwrap().flatten() {
        let bytes = fs::read(e.path()).unwrap();
        let digest: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        hashes.insert(e.file_name().to_string_lossy().into_owned(), digest);
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("summary.json")).unwrap()).unwrap();
    let fingerprint = summary["provenance"]["fingerprint"]
        .as_str()
        .unwrap()
        .to_string();
    Run {
        hashes,
        stderr,
        fingerprint,
    }
}

#[test]
fn outputs_are_bit_identical_across_cpu_models_with_fma() {
    let Some(qemu) = qemu_or_skip() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let configs = configs(tmp.path());
    // Native first: it is part of the matrix only when it is inside the guarantee.
    let native_inside = skid::provenance::NumericPlatform::detect()
        .outside_guarantee()
        .is_none();
    let mut cpus: Vec<Option<&str>> = GUARANTEED.iter().map(|m| Some(*m)).collect();
    cpus.push(Some(CONTROL));
    cpus.insert(0, None);
    let tasks: Vec<(Option<&str>, &(String, PathBuf))> = cpus
        .iter()
        .flat_map(|cpu| configs.iter().map(move |c| (*cpu, c)))
        .collect();
    // Two runs at a time: qemu is slow, the CI machine small.
    let results: Mutex<BTreeMap<(String, String), Run>> = Mutex::default();
    let next = Mutex::new(tasks.into_iter());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let task = next.lock().unwrap().next();
                let Some((cpu, (name, path))) = task else {
                    break;
                };
                let label = cpu.unwrap_or("native").to_string();
                let out = tmp.path().join(format!("{label}-{name}"));
                let run = train(&qemu, cpu, path, &out);
                results.lock().unwrap().insert((label, name.clone()), run);
            });
        }
    });
    let results = results.into_inner().unwrap();
    let mut table = Vec::new();
    for (name, _) in &configs {
        let reference = &results[&(GUARANTEED[0].to_string(), name.clone())];
        let mut row = vec![name.clone()];
        for cpu in cpus.iter().map(|c| c.unwrap_or("native")) {
            let run = &results[&(cpu.to_string(), name.clone())];
            let differing: Vec<&String> = reference
                .hashes
                .iter()
                .filter(|(f, h)| run.hashes.get(*f) != Some(h))
                .map(|(f, _)| f)
                .collect();
            let same = differing.is_empty() && run.hashes.len() == reference.hashes.len();
            row.push(if same {
                "identical".to_string()
            } else {
                format!("differs: {differing:?}")
            });
            if cpu == CONTROL {
                assert!(
                    run.stderr.contains(WARNING),
                    "{cpu} {name}: no platform warning in {}",
                    run.stderr
                );
                assert_ne!(
                    run.fingerprint, reference.fingerprint,
                    "{cpu} {name}: Nehalem must record another numeric platform"
                );
            } else if cpu != "native" || native_inside {
                assert!(
                    !run.stderr.contains(WARNING),
                    "{cpu} {name}: warned inside the guarantee: {}",
                    run.stderr
                );
                assert!(
                    same,
                    "{cpu} {name}: bits differ from {}: {differing:?}",
                    GUARANTEED[0]
                );
                assert_eq!(run.fingerprint, reference.fingerprint, "{cpu} {name}");
            }
        }
        table.push(row);
    }
    let header: Vec<&str> = cpus.iter().map(|c| c.unwrap_or("native")).collect();
    say!("config | {}", header.join(" | "));
    for row in &table {
        say!("{}", row.join(" | "));
    }
    if !native_inside {
        say!("native is outside the guarantee here; compared the emulated models only");
    }
}

/// The eight-step spatial-transformer kernels equal the scalar ones to the bit
/// under every model (`skid bench --check-kernels`, 3,000 random windows), a
/// finer check than the trainings above: with `vgatherdps` in the kernels
/// qemu computed one window of 3,000 differently (docs/performance.md, change 18).
#[test]
fn the_eight_step_kernels_equal_the_scalar_ones_under_every_model() {
    let Some(qemu) = qemu_or_skip() else {
        return;
    };
    for model in GUARANTEED.iter().chain([&CONTROL]) {
        let o = Command::new(&qemu)
            .args(["-cpu", model])
            .arg(skid())
            .args(["bench", "--check-kernels"])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{model}: {stdout}{stderr}");
        let expected = if *model == CONTROL {
            "no AVX2"
        } else {
            "equal the scalar ones on 3000 windows"
        };
        assert!(stdout.contains(expected), "{model}: {stdout}");
        say!("kernels under {model}: {}", stdout.trim());
    }
}

/// The stored records (results/*/job.yaml; most written before the numeric
/// platform existed, which derive it) are of one numeric platform inside the guarantee;
/// on a machine of that platform (this one) `verify --rerun` judges them
/// IDENTICAL or DEFECT. Needs no qemu.
#[test]
fn the_stored_records_derive_to_one_numeric_platform() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("results");
    let mut platforms = BTreeMap::new();
    for spec in fs::read_dir(&root)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
    {
        for job in fs::read_dir(spec.path()).unwrap().flatten() {
            if !job.path().join("job.yaml").exists() {
                continue;
            }
            let rec = skid::harness::record::JobRecord::read(&job.path()).unwrap();
            // Records made since the numeric platform existed carry it; it must
            // be what their other fields derive to, as for the older records.
            if let Some(recorded) = &rec.provenance.numeric {
                let derived = skid::provenance::NumericPlatform::from_legacy(&rec.provenance);
                assert_eq!(*recorded, derived, "{}", job.path().display());
            }
            let p = rec.provenance.numeric_platform();
            platforms.entry(p.id()).or_insert((p, 0)).1 += 1;
        }
    }
    assert_eq!(platforms.len(), 1, "{platforms:#?}");
    let (stored, n) = platforms.into_values().next().unwrap();
    assert!(n >= 130, "{n} records");
    assert_eq!(stored.outside_guarantee(), None, "{stored:?}");
    assert_eq!(stored.libm, skid::provenance::LEGACY_LIBC);
    let here = skid::provenance::NumericPlatform::detect();
    say!(
        "{n} stored records: numeric platform {} ({}); here {}: {}",
        stored.id(),
        serde_json::to_string(&stored).unwrap(),
        here.id(),
        if here == stored {
            "the same".to_string()
        } else {
            here.differences(&stored).join("; ")
        }
    );
}
