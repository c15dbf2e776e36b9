//! `skid collect`: every finished job of a spec read into Polars and written as
//! two tables the figure code reads, and nothing else:
//!
//! - `results/<spec>/runs.csv`: one row per job: `job_id`, `seed_index`,
//!   `seed`, one column per sweep path (e.g. `model.skills`), then every
//!   scalar of `summary.json` flattened with dots (`final.test_ll`, `best.test_ll`, ...);
//! - `results/<spec>/curves.csv.gz`: one row per job × eval step: the same job
//!   columns, then the columns of the job's `curve.csv` (gzip, as the
//!   segments are: the largest collected table, docs/harness.md).
//!
//! Rows are sorted stably by the sweep columns, then `seed_index` (then
//! `iteration`). [`bands`] gives the median and quantile bands of Fig. 5,
//! [`summary`] the median [IQR] rows of docs/reproduction.md (`skid summarize`).

mod bands;
mod columns;
mod merge;
pub mod summary;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use polars::prelude::*;
use serde_json::Value as J;

use crate::harness::atomic::write_atomic;
use crate::harness::hashes;
use crate::harness::run::Layout;
use crate::harness::status::Unfinished;
use crate::harness::{Job, Plan};
pub use bands::{bands, BAND_QUANTILES};
use columns::{flatten, json_column};
pub use merge::{merge_from, MergeReport};

/// Every scalar of a `summary.json` as (dotted key, value), without `config` and `provenance`.
pub fn flatten_json(v: &J, out: &mut Vec<(String, J)>) {
    flatten("", v, out);
}

pub const RUNS_FILE: &str = "runs.csv";
pub const CURVES_FILE: &str = "curves.csv.gz";
/// The name `curves.csv` had before it was compressed; [`write_tables`] removes it.
pub const PLAIN_CURVES_FILE: &str = "curves.csv";

/// The two tables of a spec, and the planned jobs that are not finished.
pub struct Tables {
    pub runs: DataFrame,
    pub curves: DataFrame,
    /// Ids of planned jobs without a finished folder (left out of the tables).
    pub missing: Vec<String>,
    /// The same jobs, each with why it is not finished (failed, interrupted, ...).
    pub unfinished: Vec<(String, Unfinished)>,
}

/// The columns that identify a job, with this job's values.
fn job_keys(job: &Job) -> Vec<(String, J)> {
    let mut keys = vec![
        ("job_id".to_string(), J::from(job.id.clone())),
        ("seed_index".into(), J::from(job.seed_index)),
        ("seed".into(), J::from(job.config.train.seed)),
    ];
    keys.extend(job.point.iter().cloned());
    keys
}

/// Reads the finished jobs of `plan` from `results` into the two tables.
pub fn collect(plan: &Plan, layout: &Layout) -> anyhow::Result<Tables> {
    let (done, missing): (Vec<&Job>, Vec<&Job>) =
        plan.jobs.iter().partition(|j| layout.job_dir(j).exists());
    let unfinished = missing
        .iter()
        .map(|j| {
            Ok((
                j.id.clone(),
                Unfinished::of(&layout.work_dir(j), &layout.lock_file(j))?,
            ))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    if done.is_empty() {
        bail!(
            "no finished job of `{}` in {}: run `skid run` first ({} planned: {})",
            plan.spec,
            layout.spec_dir(&plan.spec).display(),
            plan.jobs.len(),
            count_kinds(&unfinished)
        );
    }
    refuse_corrupt(plan, &done, layout)?;
    let sort_keys: Vec<String> = plan.jobs[0]
        .point
        .iter()
        .map(|(p, _)| p.clone())
        .chain(["seed_index".to_string()])
        .collect();
    let runs = sorted(runs_table(&done, layout)?, &sort_keys)?;
    let mut curve_keys = sort_keys.clone();
    let curves = curves_table(&done, layout)?;
    if curves.schema().contains("iteration") {
        curve_keys.push("iteration".into());
    }
    let curves = sorted(curves, &curve_keys)?;
    Ok(Tables {
        runs,
        curves,
        missing: missing.iter().map(|j| j.id.clone()).collect(),
        unfinished,
    })
}

/// "2 failed, 1 interrupted": how many unfinished jobs of each kind.
pub fn count_kinds(unfinished: &[(String, Unfinished)]) -> String {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for (_, u) in unfinished {
        match counts.iter_mut().find(|(k, _)| *k == u.kind()) {
            Some((_, n)) => *n += 1,
            None => counts.push((u.kind(), 1)),
        }
    }
    counts
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Fails, naming every file, if a finished job's CSV or JSON does not match
/// SHA256SUMS: a truncated file must never become a row of a table.
fn refuse_corrupt(plan: &Plan, done: &[&Job], layout: &Layout) -> anyhow::Result<()> {
    let mut bad = Vec::new();
    for job in done {
        let dir = layout.job_dir(job);
        for (name, what) in hashes::mismatches(&layout.results, &dir)
            .with_context(|| format!("checking {} against SHA256SUMS", dir.display()))?
        {
            bad.push(format!("  {}: {what}", layout.results.join(name).display()));
        }
    }
    if bad.is_empty() {
        return Ok(());
    }
    bail!(
        "{} stored file(s) of `{}` do not match {}; nothing was collected:\n{}\n\
         restore the files, or delete their job folders and run `skid run` again to redo those jobs",
        bad.len(),
        plan.spec,
        layout.results.join(hashes::SUMS_FILE).display(),
        bad.join("\n")
    )
}

fn sorted(df: DataFrame, by: &[String]) -> PolarsResult<DataFrame> {
    df.sort(by, SortMultipleOptions::new().with_maintain_order(true))
}

/// Builds a frame from named JSON value columns (one value per row).
fn frame(names: &[String], values: Vec<Vec<Option<J>>>, height: usize) -> PolarsResult<DataFrame> {
    let columns = names
        .iter()
        .zip(values)
        .map(|(n, v)| json_column(n, &v))
        .collect::<PolarsResult<Vec<_>>>()?;
    DataFrame::new(height, columns)
}

fn runs_table(jobs: &[&Job], layout: &Layout) -> anyhow::Result<DataFrame> {
    let mut rows: Vec<Vec<(String, J)>> = Vec::new();
    for job in jobs {
        let path = layout.job_dir(job).join("summary.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let summary: J =
            serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        let mut row = job_keys(job);
        flatten("", &summary, &mut row);
        rows.push(row);
    }
    let mut names: Vec<String> = Vec::new();
    for (name, _) in rows.iter().flatten() {
        if !names.contains(name) {
            names.push(name.clone());
        }
    }
    let values = names
        .iter()
        .map(|n| {
            rows.iter()
                .map(|r| r.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone()))
                .collect()
        })
        .collect();
    Ok(frame(&names, values, rows.len())?)
}

fn curves_table(jobs: &[&Job], layout: &Layout) -> anyhow::Result<DataFrame> {
    let mut frames = Vec::new();
    for job in jobs {
        let path = layout.job_dir(job).join("curve.csv");
        frames.push((read_curve(&path)?, path));
    }
    let heights: Vec<usize> = frames.iter().map(|(df, _)| df.height()).collect();
    let curves = stack(frames)?;
    let keys: Vec<Vec<(String, J)>> = jobs.iter().map(|j| job_keys(j)).collect();
    let names: Vec<String> = keys[0].iter().map(|(n, _)| n.clone()).collect();
    let values = (0..names.len())
        .map(|c| {
            keys.iter()
                .zip(&heights)
                .flat_map(|(k, &h)| std::iter::repeat_n(Some(k[c].1.clone()), h))
                .collect()
        })
        .collect();
    let mut table = frame(&names, values, curves.height())?;
    table.hstack_mut(curves.columns())?;
    Ok(table)
}

/// Stacks the curves of all jobs under the job columns. A column that is an
/// integer in one job and a float (or empty) in another becomes a float column.
fn stack(frames: Vec<(DataFrame, PathBuf)>) -> anyhow::Result<DataFrame> {
    let names = frames[0].0.get_column_names_owned();
    let mut widest: Vec<DataType> = frames[0].0.dtypes();
    for (df, path) in &frames {
        if df.get_column_names_owned() != names {
            bail!("{} has the columns {:?}, but the first job's curve has {:?}; collect jobs of one trainer version", path.display(), df.get_column_names(), names);
        }
        for (w, d) in widest.iter_mut().zip(df.dtypes()) {
            if *w != d {
                *w = if w.is_primitive_numeric() && d.is_primitive_numeric() {
                    DataType::Float64
                } else {
                    DataType::String
                };
            }
        }
    }
    let mut out: Option<DataFrame> = None;
    for (df, _) in frames {
        let cast = df
            .columns()
            .iter()
            .zip(&widest)
            .map(|(c, w)| c.cast(w))
            .collect::<PolarsResult<Vec<_>>>()?;
        let df = DataFrame::new(df.height(), cast)?;
        match &mut out {
            None => out = Some(df),
            Some(o) => {
                o.vstack_mut_owned(df)?;
            }
        }
    }
    Ok(out.expect("at least one finished job"))
}

/// Reads one `curve.csv`: integer columns as Int64, other numeric or empty
/// columns as Float64 (an evaluation that was not made is an empty cell).
pub fn read_curve(path: &Path) -> anyhow::Result<DataFrame> {
    let df = read_csv(path)?;
    let mut columns = Vec::new();
    for c in df.columns() {
        let cast = if c.dtype().is_integer() {
            c.cast(&DataType::Int64)?
        } else if c.dtype().is_primitive_numeric() || c.null_count() == c.len() {
            c.cast(&DataType::Float64)?
        } else {
            c.clone()
        };
        columns.push(cast);
    }
    Ok(DataFrame::new(df.height(), columns)?)
}

/// Reads a CSV file with a header, inferring column types from every row;
/// a name ending in `.gz` is decompressed first (`segments.csv.gz`).
pub fn read_csv(path: &Path) -> anyhow::Result<DataFrame> {
    let read = || -> anyhow::Result<DataFrame> {
        let bytes = crate::harness::gzip::read(path)?;
        Ok(CsvReadOptions::default()
            .with_has_header(true)
            .with_infer_schema_length(None)
            .into_reader_with_file_handle(std::io::Cursor::new(bytes))
            .finish()?)
    };
    read().with_context(|| format!("reading {}", path.display()))
}

/// The bytes of `df` as CSV (header, `,`, shortest round-trip floats).
pub fn csv_bytes(df: &DataFrame) -> PolarsResult<Vec<u8>> {
    let mut out = Vec::new();
    CsvWriter::new(&mut out)
        .include_header(true)
        .finish(&mut df.clone())?;
    Ok(out)
}

/// Writes `runs.csv` and `curves.csv.gz` atomically and adds them to
/// SHA256SUMS; a `curves.csv` of an older collect is removed from both.
pub fn write_tables(tables: &Tables, spec: &str, layout: &Layout) -> anyhow::Result<Vec<PathBuf>> {
    let dir = layout.spec_dir(spec);
    let paths = vec![dir.join(RUNS_FILE), dir.join(CURVES_FILE)];
    let bytes = [
        csv_bytes(&tables.runs)?,
        crate::harness::gzip::compress(&csv_bytes(&tables.curves)?),
    ];
    for (path, bytes) in paths.iter().zip(bytes) {
        write_atomic(path, &bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    let sums = layout.sums_lock();
    hashes::record(&layout.results, &sums, &paths).context("updating SHA256SUMS")?;
    let plain = dir.join(PLAIN_CURVES_FILE);
    if plain.exists() {
        hashes::forget(&layout.results, &sums, std::slice::from_ref(&plain))
            .context("updating SHA256SUMS")?;
        std::fs::remove_file(&plain).with_context(|| format!("removing {}", plain.display()))?;
    }
    Ok(paths)
}

#[cfg(test)]
mod tests;
