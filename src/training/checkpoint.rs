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

/// The newest valid checkpoint in `dir` for this config, if any. A corrupt or
/// foreign checkpoint is reported on stderr and skipped.
pub fn load(dir: &Path, config: &RunConfig) -> Result<Option<State>> {
    for name in [CHECKPOINT_FILE, PREVIOUS_FILE] {
        let path = dir.join(name);
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        match decode(&bytes, config) {
            Ok(state) => return Ok(Some(state)),
            Err(e) => eprintln!("warning: ignoring checkpoint {}: {e:#}", path.display()),
        }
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
