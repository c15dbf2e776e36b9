//! `skid bench`: milliseconds per training iteration on one thread, the FLOPs
//! of one iteration, and the ratio to this core's floor (FLOPs divided by the
//! f32 matmul rate measured through the same gemm path).
//!
//! FLOPs are counted analytically from the sizes: a matmul (m × k)(k × n) costs
//! 2mkn forward and 4mkn backward; elementwise work is counted as one FLOP per
//! element per elementwise op, forward and backward (see [`flops_per_iteration`]).

use std::time::Instant;

use anyhow::Result;
use dfdx::prelude::*;
use serde::Serialize;

use crate::config::RunConfig;
use crate::data::{DataSource, SyntheticConfig};
use crate::training::{Setup, State};

/// One row of the benchmark table.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    pub config: String,
    pub ms_per_iter: f64,
    /// Mean CPU time of the benchmark thread per iteration (robust to other load).
    pub cpu_ms_per_iter: f64,
    pub flops_per_iter: f64,
    /// FLOPs / matmul rate, in ms: the time one iteration would take at full matmul speed.
    pub floor_ms: f64,
    pub ratio_to_floor: f64,
    pub peak_rss_mib: f64,
}

/// The benchmark configs: the two synthetic presets and 2-D sets sized like the
/// HRI and teaching data (4 goals on a square, Table I sizes), batch 64, K = 20.
pub fn configs() -> Result<Vec<(String, RunConfig)>> {
    let mut out = vec![
        (
            "synthetic-1d".to_string(),
            RunConfig::preset("synthetic-1d")?,
        ),
        (
            "synthetic-3d".to_string(),
            RunConfig::preset("synthetic-3d")?,
        ),
    ];
    for (name, n_max, skills, hidden, counts) in [
        ("hri-2d-sized", 4, 6, 64, vec![2, 3, 4]),
        ("teaching-2d-sized", 5, 12, 32, vec![1, 3, 5]),
    ] {
        let mut c = RunConfig::preset("synthetic-1d")?;
        let mut syn = SyntheticConfig::paper(vec![
            vec![-1.0, -1.0],
            vec![1.0, -1.0],
            vec![1.0, 1.0],
            vec![-1.0, 1.0],
        ]);
        syn.skills_per_trajectory = counts;
        c.data.name = name.into();
        c.data.source = DataSource::Synthetic(syn);
        c.model.n_max = n_max;
        c.model.skills = skills;
        c.model.hidden = hidden;
        out.push((name.to_string(), c));
    }
    for (_, c) in &mut out {
        if let Some(s) = c.data.synthetic_mut() {
            s.train_per_count = 2000;
            s.test_per_count = 100;
        }
    }
    Ok(out)
}

/// The configs `skid bench --digest` checks: the benchmark's, and 1-D with the
/// conditional-prior term (`encoder-and-prior`), which adds a branch to the step.
pub fn digest_configs() -> Result<Vec<(String, RunConfig)>> {
    let mut out = configs()?;
    let mut c = out[0].1.clone();
    c.model.conditioning = crate::config::Conditioning::EncoderAndPrior;
    out.push(("synthetic-1d-prior".to_string(), c));
    Ok(out)
}

/// CPU time of the calling thread in ms (Linux; 10 ms resolution), NaN elsewhere.
fn thread_cpu_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    // After the parenthesised command name: field 3 (state) is token 0, so
    // utime (field 14) and stime (field 15) are tokens 11 and 12, in 10 ms ticks.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let tok: Vec<&str> = rest.split_whitespace().collect();
    match (
        tok.get(11).and_then(|v| v.parse::<f64>().ok()),
        tok.get(12).and_then(|v| v.parse::<f64>().ok()),
    ) {
        (Some(u), Some(s)) => (u + s) * 10.0,
        _ => f64::NAN,
    }
}

/// Times `iterations` training steps after `warmup`: the median wall time and
/// the mean thread CPU time per iteration, in ms.
pub fn time_iterations(cfg: &RunConfig, warmup: usize, iterations: usize) -> Result<(f64, f64)> {
    let (mut setup, mut state) = Setup::new(cfg)?;
    let mut batcher = crate::data::Batcher::restore(state.batcher.clone())?;
    let dev = Cpu::default();
    let mut times = Vec::with_capacity(iterations);
    let mut cpu_start = 0.0;
    for i in 0..warmup + iterations {
        if i == warmup {
            cpu_start = thread_cpu_ms();
        }
        let idx = batcher.next_batch().to_vec();
        let t0 = Instant::now();
        one_step(&mut setup, &mut state, &idx, &dev)?;
        if i >= warmup {
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    let cpu = (thread_cpu_ms() - cpu_start) / iterations as f64;
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], cpu))
}

/// SHA-256 (hex) of every parameter's bits and the optimiser's moments after
/// `steps` training steps of `cfg` from its seed, and of the evaluation that follows. Equal digests before and after
/// a change mean the change left training bit-identical (docs/performance.md).
pub fn param_digest(cfg: &RunConfig, steps: usize) -> Result<String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| digest_single_threaded(cfg, steps))
}

fn digest_single_threaded(cfg: &RunConfig, steps: usize) -> Result<String> {
    use sha2::{Digest, Sha256};
    let (mut setup, mut state) = Setup::new(cfg)?;
    let mut batcher = crate::data::Batcher::restore(state.batcher.clone())?;
    let dev = Cpu::default();
    for _ in 0..steps {
        let idx = batcher.next_batch().to_vec();
        one_step(&mut setup, &mut state, &idx, &dev)?;
    }
    let mut h = Sha256::new();
    // The evaluation pass too (Debug prints every float exactly).
    let eval = setup.evaluate(&state);
    let seen = (
        &eval.metrics,
        &eval.segmentations,
        &eval.library,
        &eval.conditioning,
    );
    h.update(format!("{seen:?}").as_bytes());
    let moments = state.optimiser.m.iter().chain(&state.optimiser.v);
    for v in state.params.params.iter().map(|p| &p.data).chain(moments) {
        v.iter().for_each(|x| h.update(x.to_bits().to_le_bytes()));
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

fn one_step(setup: &mut Setup, state: &mut State, idx: &[usize], dev: &Cpu) -> Result<()> {
    setup.model.store = std::mem::take(&mut state.params);
    crate::training::step::train_step(setup, state, idx, dev)?;
    state.params = std::mem::take(&mut setup.model.store);
    state.iteration += 1;
    Ok(())
}

/// Analytic FLOPs of one training iteration (forward and backward).
pub fn flops_per_iteration(cfg: &RunConfig, dim: usize) -> f64 {
    let (m, t) = (&cfg.model, &cfg.train);
    let rows = (t.batch * t.k_samples) as f64;
    let (h, lin, s, n) = (
        m.hidden as f64,
        m.linear as f64,
        m.skills as f64,
        m.n_max as f64,
    );
    let ld = (m.sub_steps * dim) as f64;
    let (e1, e2) = (m.vae_hidden[0] as f64, m.vae_hidden[1] as f64);
    let steps = cfg.data.steps as f64;
    let mm = |r: f64, k: f64, c: f64| 6.0 * r * k * c; // 2rkc forward + 4rkc backward
    let once = mm(t.batch as f64, steps, h);
    let per_iter = mm(rows, h, h)
        + 2.0 * mm(rows, 1.0, h)
        + mm(rows, h, lin)
        + mm(rows, lin, 2.0)
        + mm(rows, ld, e1)
        + mm(rows, e1, e2)
        + mm(rows, e2, s)
        + mm(rows, s, s)
        + mm(rows, s, e2)
        + mm(rows, e2 + s, e1)
        + mm(rows, e1 + s, ld);
    // Elementwise: activations and their derivatives, softmaxes, the spatial
    // transformers (about 10 FLOPs per output value each way) and the likelihoods.
    let elementwise = rows
        * (3.0 * (h + lin + e1 + e2 + e2 + e1)
            + 12.0 * s
            + 20.0 * ld
            + 30.0 * steps * dim as f64
            + 40.0);
    once + n * (per_iter + elementwise)
}

/// The f32 matmul rate in FLOP/s of one thread, through dfdx's gemm path: the
/// best of 30 products of 768 × 768 matrices (about 0.3 s). With the best of 5
/// the floor of one config moved by ±25 % between invocations on a shared
/// machine (docs/performance.md, 2026-12-22 04:14 table); a floor is the
/// fastest the core does, so more tries only tighten it.
pub fn matmul_rate() -> f64 {
    let dev = Cpu::default();
    let n = 768;
    let a: Tensor<(usize, usize), f32, Cpu> = dev.ones_like(&(n, n));
    let b: Tensor<(usize, usize), f32, Cpu> = dev.ones_like(&(n, n));
    let _ = a.clone().matmul(b.clone());
    let mut best = f64::INFINITY;
    for _ in 0..30 {
        let t0 = Instant::now();
        let c = a.clone().matmul(b.clone());
        std::hint::black_box(c);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    2.0 * (n * n * n) as f64 / best
}

/// Peak resident set size of this process, MiB (Linux VmHWM).
pub fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Runs every config on one thread.
pub fn run(iterations: usize, only: Option<&str>) -> Result<Vec<BenchRow>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| {
        let rate = matmul_rate();
        let mut rows = Vec::new();
        for (name, cfg) in configs()? {
            if only.is_some_and(|o| o != name) {
                continue;
            }
            let (ms, cpu_ms) = time_iterations(&cfg, 10, iterations)?;
            let dim = cfg.data.synthetic().map_or(1, |s| s.dim());
            let flops = flops_per_iteration(&cfg, dim);
            let floor_ms = flops / rate * 1e3;
            rows.push(BenchRow {
                config: name,
                ms_per_iter: ms,
                cpu_ms_per_iter: cpu_ms,
                flops_per_iter: flops,
                floor_ms,
                ratio_to_floor: ms / floor_ms,
                peak_rss_mib: peak_rss_mib(),
            });
        }
        eprintln!(
            "matmul rate: {:.1} GFLOP/s (one thread, {}³ f32 through dfdx/gemm)",
            rate / 1e9,
            768
        );
        Ok(rows)
    })
}

/// The table `skid bench` prints.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = format!(
        "{:<20} {:>10} {:>10} {:>12} {:>10} {:>9} {:>10}\n",
        "config", "ms/iter", "cpu ms", "MFLOP/iter", "floor ms", "ratio", "peak MiB"
    );
    for r in rows {
        s += &format!(
            "{:<20} {:>10.2} {:>10.2} {:>12.1} {:>10.3} {:>9.1} {:>10.0}\n",
            r.config,
            r.ms_per_iter,
            r.cpu_ms_per_iter,
            r.flops_per_iter / 1e6,
            r.floor_ms,
            r.ratio_to_floor,
            r.peak_rss_mib
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The numeric platform the digests below were recorded on (x86-64 with
    /// FMA and AVX2, the stored results' platform, docs/reproducibility.md):
    /// gemm's kernel and the C library's math decide the bits.
    const RECORDED_ON: &str = "d19933b636c2e1ed";

    /// `skid bench --digest 5` before the speed work of issue 20 (commit 4742a9b).
    const DIGESTS_5: [(&str, &str); 5] = [
        (
            "synthetic-1d",
            "7b43bd7e895872bd50ea34d86121e2e518a52394c02abd701e34f144eb4e0edb",
        ),
        (
            "synthetic-3d",
            "c20d204a2237e61e8540be8988499a7330c45966436bfb861bf820478d75decb",
        ),
        (
            "hri-2d-sized",
            "9cec24db6ca42ca59e02952e86ae224c4879bb3bedd2e59d70bfd7cc36c1fb26",
        ),
        (
            "teaching-2d-sized",
            "010e686fe1581ffe7e45675f03a5d8fa1cdc356540d02bd93bdc79baf7328e83",
        ),
        (
            "synthetic-1d-prior",
            "acb6cc404154ee1ff0588a4aeb3f05b03e092904b2b0d85fbe92854b23677a9b",
        ),
    ];

    /// Speed work must keep training bit-identical: every parameter, both Adam
    /// moments and the evaluation after 5 steps hash as they did before it.
    #[test]
    fn five_training_steps_are_bit_identical_to_the_recorded_digests() {
        let here = crate::provenance::NumericPlatform::detect().id();
        if here != RECORDED_ON {
            eprintln!("skipped: platform {here}, digests recorded on {RECORDED_ON}");
            return;
        }
        let configs = digest_configs().unwrap();
        assert_eq!(configs.len(), DIGESTS_5.len());
        for ((name, cfg), (want_name, want)) in configs.iter().zip(DIGESTS_5) {
            assert_eq!(name, want_name);
            assert_eq!(param_digest(cfg, 5).unwrap(), want, "{name}");
        }
    }

    #[test]
    fn the_digest_sees_one_more_step() {
        let (_, cfg) = &configs().unwrap()[0];
        assert_ne!(param_digest(cfg, 1).unwrap(), param_digest(cfg, 2).unwrap());
    }
}
