//! What runs one job. The harness only needs "train this config into this
//! folder, resuming from this checkpoint folder"; [`Trainer`] does it with
//! `crate::training::train`, and the tests use a fast deterministic fake.

use std::path::Path;

use crate::config::RunConfig;
pub use crate::training::Progress;

/// Runs one job's config to completion.
pub trait Executor: Sync {
    /// Writes the final outputs into `out_dir`. If `checkpoint_dir` holds a
    /// checkpoint, resumes from it; the outputs must be byte-identical to a run
    /// that was never interrupted.
    fn execute(
        &self,
        cfg: &RunConfig,
        out_dir: &Path,
        checkpoint_dir: &Path,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> anyhow::Result<()>;
}

/// The real trainer, checkpointing every `checkpoint_every` iterations.
#[derive(Clone, Copy, Debug)]
pub struct Trainer {
    pub checkpoint_every: u64,
}

impl Executor for Trainer {
    fn execute(
        &self,
        cfg: &RunConfig,
        out_dir: &Path,
        checkpoint_dir: &Path,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> anyhow::Result<()> {
        let opts = crate::training::RunOptions {
            out_dir,
            checkpoint_dir: Some(checkpoint_dir),
            checkpoint_every: self.checkpoint_every,
            progress: Some(progress),
        };
        crate::training::train(cfg, &opts)
    }
}

#[cfg(test)]
pub mod fake {
    //! A stand-in trainer: its "parameters" are a SHA-256 chain seeded by the
    //! job id, so outputs depend on every config field, checkpoints are real,
    //! and a resumed run must reproduce the uninterrupted bytes.

    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    use anyhow::{bail, Context};
    use sha2::{Digest, Sha256};

    use super::*;
    use crate::harness::atomic::write_atomic;
    use crate::harness::interrupt::Interrupted;
    use crate::harness::plan::{hex, job_id};

    /// The fake "diverges" for this S, to test that one failed job does not stop the others.
    pub const FAILING_SKILLS: usize = 7;

    #[derive(Debug, Default)]
    pub struct Fake {
        pub checkpoint_every: u64,
        /// Fail once this iteration is reached (after its checkpoint), like a killed process.
        pub crash_at: Option<u64>,
        /// Stop as the real trainer does on a signal: checkpoint, then [`Interrupted`].
        pub interrupt_at: Option<u64>,
        pub delay: Duration,
        pub calls: AtomicUsize,
        /// Jobs running now, and the most that ever ran at once.
        pub running: AtomicUsize,
        pub max_running: AtomicUsize,
    }

    #[derive(serde::Serialize, serde::Deserialize)]
    struct Checkpoint {
        iteration: u64,
        state: String,
        curve: Vec<(u64, f64)>,
    }

    fn step(state: &[u8], it: u64) -> Vec<u8> {
        Sha256::new()
            .chain_update(state)
            .chain_update(it.to_le_bytes())
            .finalize()
            .to_vec()
    }

    fn unhex(s: &str) -> Vec<u8> {
        (0..s.len() / 2)
            .map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).expect("hex"))
            .collect()
    }

    fn score(state: &[u8]) -> f64 {
        -f64::from(u16::from_le_bytes([state[0], state[1]])) / 64.0
    }

    impl Executor for Fake {
        fn execute(
            &self,
            cfg: &RunConfig,
            out: &Path,
            ckpt: &Path,
            progress: &(dyn Fn(Progress) + Sync),
        ) -> anyhow::Result<()> {
            self.calls.fetch_add(1, Ordering::SeqCst);
            let now = self.running.fetch_add(1, Ordering::SeqCst) + 1;
            self.max_running.fetch_max(now, Ordering::SeqCst);
            // Like the real trainer: the job's work runs in its own 1-thread pool.
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
            let result = pool.install(|| self.train(cfg, out, ckpt, progress));
            self.running.fetch_sub(1, Ordering::SeqCst);
            result
        }
    }

    impl Fake {
        fn train(
            &self,
            cfg: &RunConfig,
            out: &Path,
            ckpt: &Path,
            progress: &(dyn Fn(Progress) + Sync),
        ) -> anyhow::Result<()> {
            if cfg.model.skills == FAILING_SKILLS {
                bail!("fake trainer: S = {FAILING_SKILLS} diverged at iteration 1");
            }
            let file = ckpt.join("fake.json");
            let mut c = match std::fs::read(&file) {
                Ok(bytes) => {
                    serde_json::from_slice(&bytes).context("reading the fake checkpoint")?
                }
                Err(_) => Checkpoint {
                    iteration: 0,
                    state: hex(&Sha256::digest(job_id(cfg))),
                    curve: Vec::new(),
                },
            };
            let mut state = unhex(&c.state);
            let t = &cfg.train;
            while c.iteration < t.iterations {
                c.iteration += 1;
                state = step(&state, c.iteration);
                if c.iteration % t.eval_every == 0 || c.iteration == t.iterations {
                    c.curve.push((c.iteration, score(&state)));
                }
                if self.checkpoint_every > 0 && c.iteration % self.checkpoint_every == 0 {
                    c.state = hex(&state);
                    write_atomic(&file, &serde_json::to_vec(&c)?)?;
                }
                if self.interrupt_at == Some(c.iteration) {
                    c.state = hex(&state);
                    write_atomic(&file, &serde_json::to_vec(&c)?)?;
                    return Err(Interrupted {
                        signal: libc::SIGTERM,
                        iteration: c.iteration,
                    }
                    .into());
                }
                if self.crash_at == Some(c.iteration) {
                    bail!("fake trainer: simulated crash at iteration {}", c.iteration);
                }
                progress(Progress {
                    iteration: c.iteration,
                    total: t.iterations,
                    test_ll: c.curve.last().map(|r| r.1),
                });
                std::thread::sleep(self.delay);
            }
            write_outputs(out, &c.curve, &state)
        }
    }

    fn write_outputs(out: &Path, curve: &[(u64, f64)], state: &[u8]) -> anyhow::Result<()> {
        let mut csv = String::from("iteration,train_ll,test_ll\n");
        for (it, v) in curve {
            csv.push_str(&format!("{it},{},{v}\n", v * 0.5));
        }
        write_atomic(&out.join("curve.csv"), csv.as_bytes())?;
        let best =
            curve
                .iter()
                .copied()
                .fold((0, f64::NEG_INFINITY), |b, r| if r.1 > b.1 { r } else { b });
        let last = *curve.last().expect("the curve has the final iteration");
        let summary = serde_json::json!({
            "final": { "iteration": last.0, "test_ll": last.1, "missed_skills": state[2] % 3 },
            "best": { "iteration": best.0, "test_ll": best.1, "missed_skills": state[3] % 3 },
        });
        write_atomic(
            &out.join("summary.json"),
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        write_atomic(&out.join("params.safetensors"), state)?;
        write_atomic(
            &out.join("segments.csv"),
            format!("trajectory,start,end\n0,0,{}\n", state[4]).as_bytes(),
        )?;
        write_atomic(
            &out.join("library.csv"),
            format!("skill,start,end\n0,{},{}\n", state[5], state[6]).as_bytes(),
        )?;
        Ok(())
    }
}
