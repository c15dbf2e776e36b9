//! Merging results folders from several machines (shards) into one: each
//! finished job folder of the plan is copied in if it is not there yet, after
//! its files are checked against the source folder's SHA256SUMS.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use crate::harness::atomic::{copy_dir, temp_sibling};
use crate::harness::hashes;
use crate::harness::run::Layout;
use crate::harness::Plan;

#[derive(Debug, Default)]
pub struct MergeReport {
    /// Job folders copied in.
    pub copied: Vec<String>,
    /// Jobs present in both folders whose CSV or JSON files differ (the local copy is kept).
    pub conflicts: Vec<(String, PathBuf)>,
}

/// Copies the plan's finished jobs from each of `sources` into `layout.results`.
pub fn merge_from(
    plan: &Plan,
    layout: &Layout,
    sources: &[PathBuf],
) -> anyhow::Result<MergeReport> {
    let mut report = MergeReport::default();
    for source in sources {
        let sums = hashes::read_sums(source)
            .with_context(|| format!("reading the SHA256SUMS of {}", source.display()))?;
        for job in &plan.jobs {
            let from = source.join(&job.spec).join(&job.id);
            if !from.is_dir() {
                continue;
            }
            check_against(source, &from, &sums)?;
            let to = layout.job_dir(job);
            if to.exists() {
                if differs(&from, &to)? {
                    report.conflicts.push((job.id.clone(), from));
                }
                continue;
            }
            fs::create_dir_all(layout.spec_dir(&job.spec))?;
            let staging = temp_sibling(&to);
            copy_dir(&from, &staging).with_context(|| format!("copying {}", from.display()))?;
            fs::rename(&staging, &to)
                .with_context(|| format!("moving {} into place", to.display()))?;
            hashes::record(
                &layout.results,
                &layout.sums_lock(),
                &hashes::covered_files(&to)?,
            )?;
            report.copied.push(job.id.clone());
        }
    }
    Ok(report)
}

/// A job folder to merge must match its own folder's SHA256SUMS.
fn check_against(
    source: &Path,
    job_dir: &Path,
    sums: &std::collections::BTreeMap<String, String>,
) -> anyhow::Result<()> {
    for f in hashes::covered_files(job_dir)? {
        let name = f
            .strip_prefix(source)
            .unwrap_or(&f)
            .components()
            .map(|c| c.as_os_str().to_string_lossy())
            .collect::<Vec<_>>()
            .join("/");
        match sums.get(&name) {
            Some(d) if *d == hashes::hash_file(&f)? => {}
            Some(_) => bail!(
                "{} differs from its SHA256SUMS; not merging it",
                f.display()
            ),
            None => bail!(
                "{} is not listed in {}; not merging it",
                f.display(),
                source.join(hashes::SUMS_FILE).display()
            ),
        }
    }
    Ok(())
}

fn differs(a: &Path, b: &Path) -> anyhow::Result<bool> {
    let (fa, fb) = (hashes::covered_files(a)?, hashes::covered_files(b)?);
    let names = |v: &[PathBuf], root: &Path| {
        v.iter()
            .map(|p| p.strip_prefix(root).map(Path::to_path_buf).ok())
            .collect::<Vec<_>>()
    };
    if names(&fa, a) != names(&fb, b) {
        return Ok(true);
    }
    for (x, y) in fa.iter().zip(&fb) {
        if fs::read(x)? != fs::read(y)? {
            return Ok(true);
        }
    }
    Ok(false)
}
