//! Checkpoints: the whole training [`State`] as JSON, guarded by a SHA-256 of
//! its body and tied to the run's config, written atomically. The previous
//! checkpoint is kept, so a corrupted newest one falls back to it.

use std::path::Path;

use anyhow::{Context, Result};
use sha2::{Digest, Sha256};

use super::State;
use crate::config::RunConfig;

pub const CHECKPOINT_FILE: &str = "checkpoint.json";
const PREVIOUS_FILE: &str = "checkpoint.prev.json";

#[derive(serde::Serialize, serde::Deserialize)]
struct Envelope {
    /// SHA-256 of the canonical JSON of `config` and `state`.
    checksum: String,
    config: RunConfig,
    state: State,
}

fn checksum(config: &RunConfig, state: &State) -> Result<String> {
    let mut h = Sha256::new();
    h.update(serde_json::to_vec(config)?);
    h.update(serde_json::to_vec(state)?);
    Ok(format!("{:x}", h.finalize()))
}

/// Writes `state` as the newest checkpoint in `dir`, keeping the one before it.
pub fn save(dir: &Path, config: &RunConfig, state: &State) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating checkpoint folder {}", dir.display()))?;
    let env = Envelope {
        checksum: checksum(config, state)?,
        config: config.clone(),
        state: state.clone(),
    };
    let newest = dir.join(CHECKPOINT_FILE);
    if newest.exists() {
        std::fs::rename(&newest, dir.join(PREVIOUS_FILE))
            .context("rotating the previous checkpoint")?;
    }
    crate::training::outputs::write_atomic(&newest, &serde_json::to_vec(&env)?)
}

/// The newest valid checkpoint in `dir` for this config, if any. A corrupt
/// (checksum), truncated or foreign checkpoint is skipped, and stderr says so
/// and says where the run goes on from: the previous checkpoint, or scratch.
pub fn load(dir: &Path, config: &RunConfig) -> Result<Option<State>> {
    let mut skipped = false;
    for name in [CHECKPOINT_FILE, PREVIOUS_FILE] {
        let path = dir.join(name);
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        match decode(&bytes, config) {
            Ok(state) => {
                if skipped {
                    eprintln!(
                        "warning: resuming from the previous checkpoint {} (iteration {})",
                        path.display(),
                        state.iteration
                    );
                }
                return Ok(Some(state));
            }
            Err(e) => {
                eprintln!("warning: ignoring checkpoint {}: {e:#}", path.display());
                skipped = true;
            }
        }
    }
    if skipped {
        eprintln!(
            "warning: no valid checkpoint in {}: the job starts from scratch",
            dir.display()
        );
    }
    Ok(None)
}

fn decode(bytes: &[u8], config: &RunConfig) -> Result<State> {
    let env: Envelope = serde_json::from_slice(bytes).context("unreadable (truncated?)")?;
    anyhow::ensure!(&env.config == config, "it belongs to a different config");
    anyhow::ensure!(
        checksum(&env.config, &env.state)? == env.checksum,
        "checksum mismatch (corrupted)"
    );
    Ok(env.state)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::training::Setup;

    /// A tiny synthetic-1d config and its fresh state.
    fn tiny() -> (RunConfig, State) {
        let cfg = crate::training::tiny_config();
        let (_, state) = Setup::new(&cfg).unwrap();
        (cfg, state)
    }

    /// Two checkpoints, at iterations 10 and 20.
    fn two(dir: &Path) -> (RunConfig, State) {
        let (cfg, mut state) = tiny();
        state.iteration = 10;
        save(dir, &cfg, &state).unwrap();
        state.iteration = 20;
        save(dir, &cfg, &state).unwrap();
        (cfg, state)
    }

    fn iteration(dir: &Path, cfg: &RunConfig) -> Option<u64> {
        load(dir, cfg).unwrap().map(|s| s.iteration)
    }

    #[test]
    fn the_newest_valid_checkpoint_is_loaded() {
        let dir = tempfile::tempdir().unwrap();
        let (cfg, _) = two(dir.path());
        assert_eq!(iteration(dir.path(), &cfg), Some(20));
    }

    #[test]
    fn a_truncated_checkpoint_falls_back_to_the_previous_one() {
        let dir = tempfile::tempdir().unwrap();
        let (cfg, _) = two(dir.path());
        let newest = dir.path().join(CHECKPOINT_FILE);
        let bytes = std::fs::read(&newest).unwrap();
        std::fs::write(&newest, &bytes[..bytes.len() * 2 / 3]).unwrap();
        assert_eq!(iteration(dir.path(), &cfg), Some(10));
    }

    #[test]
    fn a_changed_digit_fails_the_checksum_and_falls_back() {
        let dir = tempfile::tempdir().unwrap();
        let (cfg, _) = two(dir.path());
        let newest = dir.path().join(CHECKPOINT_FILE);
        let text = std::fs::read_to_string(&newest).unwrap();
        // The JSON still parses; only the checksum can tell.
        let at = text.find("\"iteration\":20").expect("the iteration field");
        let bad = format!("{}\"iteration\":21{}", &text[..at], &text[at + 14..]);
        assert!(decode(bad.as_bytes(), &cfg)
            .unwrap_err()
            .to_string()
            .contains("checksum mismatch"));
        std::fs::write(&newest, bad).unwrap();
        assert_eq!(iteration(dir.path(), &cfg), Some(10));
    }

    #[test]
    fn with_both_checkpoints_bad_the_run_starts_from_scratch() {
        let dir = tempfile::tempdir().unwrap();
        let (cfg, _) = two(dir.path());
        std::fs::write(dir.path().join(CHECKPOINT_FILE), b"{\"checks").unwrap();
        std::fs::write(dir.path().join(PREVIOUS_FILE), b"").unwrap();
        assert_eq!(iteration(dir.path(), &cfg), None);
    }

    #[test]
    fn a_checkpoint_of_another_config_is_not_used() {
        let dir = tempfile::tempdir().unwrap();
        let (mut cfg, _) = two(dir.path());
        cfg.train.seed += 1;
        assert_eq!(iteration(dir.path(), &cfg), None);
    }
}
