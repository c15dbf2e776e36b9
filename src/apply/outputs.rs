//! The files `skid segment` writes (docs/apply.md, "Outputs"). Skills are
//! numbered from 1 here, as on every figure's colour key; every file is
//! written to a temporary name and renamed.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

use super::compose::{Jump, Path as ComposedPath};
use super::score::Scores;
use super::segment::Segmented;
use crate::data::resample::Recording;
use crate::figures::{apply as plots, data::Trajectory};
use crate::harness::atomic::write_atomic;

/// Demonstrations drawn in `segments.png`; the caption counts the rest.
pub const SHOWN: usize = 6;

/// `segments.csv`: one row per segment, times in the file's units.
pub fn segments_csv(segmented: &[Segmented]) -> String {
    let mut s = String::from("demo,segment,start,end,skill,log_likelihood,window\n");
    for d in segmented {
        for (i, g) in d.segments.iter().enumerate() {
            let _ = writeln!(
                s,
                "{},{i},{},{},{},{},{}",
                d.id,
                g.start,
                g.end,
                g.skill + 1,
                g.log_lik,
                g.window
            );
        }
    }
    s
}

/// `labels.csv`: the skill of every input sample.
pub fn labels_csv(recs: &[Recording], segmented: &[Segmented]) -> String {
    let mut s = String::from("demo,t,skill\n");
    for (r, d) in recs.iter().zip(segmented) {
        for (t, k) in r.times.iter().zip(d.labels()) {
            let _ = writeln!(s, "{},{t},{}", d.id, k + 1);
        }
    }
    s
}

/// `metrics.json`: the scores, the mapping keyed by learned skill (from 1).
#[derive(Serialize)]
struct MetricsFile<'a> {
    #[serde(flatten)]
    scores: &'a Scores,
    matched_true_skill: Vec<(usize, Option<usize>)>,
}

pub fn metrics_json(scores: &Scores) -> Result<String> {
    let file = MetricsFile {
        scores,
        matched_true_skill: scores
            .mapping
            .iter()
            .enumerate()
            .map(|(k, m)| (k + 1, *m))
            .collect(),
    };
    Ok(serde_json::to_string_pretty(&file)?)
}

/// A demonstration as the figures' trajectory type, in samples.
fn as_trajectory(i: usize, r: &Recording, d: &Segmented) -> Trajectory {
    Trajectory {
        test_index: i,
        steps: r.times.len(),
        dim: r.dim,
        values: r.values.clone(),
        reconstruction: d.reconstruction.clone(),
        skill: d.labels(),
        segment: d.sample_segment.clone(),
    }
}

/// `segments.png`: the first [`SHOWN`] demonstrations.
pub fn segments_png(
    path: &Path,
    recs: &[Recording],
    segmented: &[Segmented],
    skills: usize,
    caption: &str,
) -> Result<()> {
    let shown: Vec<(String, Trajectory)> = recs
        .iter()
        .zip(segmented)
        .take(SHOWN)
        .enumerate()
        .map(|(i, (r, d))| {
            let (t0, t1) = (r.times[0], r.times[r.times.len() - 1]);
            let title = format!(
                "{} · {} segments · {} window{} · t = {t0}–{t1}",
                d.id,
                d.segments.len(),
                d.windows,
                if d.windows == 1 { "" } else { "s" }
            );
            (title, as_trajectory(i, r, d))
        })
        .collect();
    let mut caption = caption.to_string();
    if recs.len() > SHOWN {
        let _ = write!(
            caption,
            " · {} more demonstrations in segments.csv",
            recs.len() - SHOWN
        );
    }
    plots::segments_png(path, &shown, skills, &caption)
        .with_context(|| format!("drawing {}", path.display()))
}

/// Writes `bytes` to `dir/name` atomically.
pub fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    let path = dir.join(name);
    write_atomic(&path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// `path.csv`: one row per sample, `t`, one column per dimension, the skill
/// (from 1) and its position in the sequence.
pub fn path_csv(path: &ComposedPath, skills: &[usize], names: &[String]) -> String {
    let mut s = format!("t,{},skill,slot\n", names.join(","));
    for (j, (&t, &slot)) in path.times.iter().zip(&path.slot).enumerate() {
        let _ = write!(s, "{t}");
        for v in &path.values[j * path.dim..(j + 1) * path.dim] {
            let _ = write!(s, ",{v}");
        }
        let _ = writeln!(s, ",{},{slot}", skills[slot] + 1);
    }
    s
}

/// `<stem>-jumps.csv`: the gap between each skill and the next (skills from 1).
pub fn jumps_csv(jumps: &[Jump]) -> String {
    let mut s = String::from("slot,from,to,distance,probability,unlikely\n");
    for j in jumps {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            j.slot,
            j.from + 1,
            j.to + 1,
            j.distance,
            j.probability,
            j.unlikely
        );
    }
    s
}

/// `--png` of `skid compose`.
pub fn path_png(
    png: &Path,
    path: &ComposedPath,
    skills: &[usize],
    library_size: usize,
    caption: &str,
) -> Result<()> {
    let plot = plots::PathPlot {
        values: &path.values,
        dim: path.dim,
        slot: &path.slot,
        sequence: skills,
    };
    plots::path_png(png, &plot, library_size, caption)
        .with_context(|| format!("drawing {}", png.display()))
}

/// `library.png` of `skid library`.
pub fn library_png(png: &Path, library: &[Vec<f32>], dim: usize, caption: &str) -> Result<()> {
    let lib = crate::figures::data::Library {
        steps: library.first().map_or(0, |s| s.len() / dim),
        dim,
        values: library
            .iter()
            .map(|s| s.iter().map(|&v| v as f64).collect())
            .collect(),
    };
    plots::library_png(png, &lib, caption).with_context(|| format!("drawing {}", png.display()))
}
