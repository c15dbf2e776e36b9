//! Fig. 7 (`fig:additional_evals`), 1-D synthetic data: (A) for each library size
//! S, the learned library above two test trajectories with reconstruction (dashed)
//! and segmentation; (B) the same for each phase of the continuous-learning run;
//! (C) train and test log-likelihood bands per S; (D) the bands of the
//! continuous-learning runs, dashed lines where skills were added.
//!
//! Continuous learning (spec `continuous`) is read through the contract of
//! docs/figures.md: a `shown_skills` column in `curve.csv`, and per-phase
//! outputs in `phase-<k>/` of a job folder. Without them B shows the job's
//! final outputs and D has no phase lines.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::data::{f64s, JobFiles, SpecResults};
use super::fig3::{key, library_panel, pick, short, trajectory_panel, Labels};
use super::fig5::{ll_panel, ll_range};
use super::style::{self, font, size, Area, Band, Mark, Plot};
use super::{Figure, FigureError, Render, Sources, STUDIES};

/// The column of the S-sweep spec.
const SKILLS: &str = "model.skills";
/// The curve column the continuous-learning trainer is to write.
const SHOWN: &str = "shown_skills";

/// One column of A or B: its title, an example job, and (for A) its bands.
struct Column {
    title: String,
    job: JobFiles,
    bands: Option<(Band, Band)>,
}

struct Study {
    spec: String,
    results: Option<SpecResults>,
    columns: Vec<Column>,
}

pub struct Fig7 {
    sweep: Study,
    continuous: Study,
    /// Bands of the continuous runs and the iterations where skills were added.
    phases: Option<(Band, Band, Vec<f64>)>,
    missing: Vec<String>,
}

impl Fig7 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let [sweep_slot, cont_slot] = &STUDIES;
        let (s, c) = (sources.load(sweep_slot)?, sources.load(cont_slot)?);
        if s.is_none() && c.is_none() {
            let spec = sources.spec(sweep_slot);
            return Err(FigureError::NoResults {
                figure: Figure::Fig7,
                command: sources.make_command(&spec),
                spec: format!("{spec}`, `{}", sources.spec(cont_slot)),
                results: sources.results.clone(),
            });
        }
        let sweep = Study {
            spec: sources.spec(sweep_slot),
            columns: s
                .as_ref()
                .map(sweep_columns)
                .transpose()?
                .unwrap_or_default(),
            results: s,
        };
        let continuous = Study {
            spec: sources.spec(cont_slot),
            columns: c
                .as_ref()
                .map(phase_columns)
                .transpose()?
                .unwrap_or_default(),
            results: c,
        };
        let phases = match &continuous.results {
            Some(r) => Some((r.band("train_ll")?, r.band("test_ll")?, phase_changes(r))),
            None => None,
        };
        let missing = [&sweep, &continuous]
            .iter()
            .filter(|st| st.results.is_none())
            .map(|st| {
                format!(
                    "{} not yet run: make it with {}",
                    st.spec,
                    sources.make_command(&st.spec)
                )
            })
            .collect();
        Ok(Self {
            sweep,
            continuous,
            phases,
            missing,
        })
    }
}

/// One column per S (or one, if the spec does not sweep S), each with the run of
/// highest best test LL among that S's runs and the bands over them.
fn sweep_columns(r: &SpecResults) -> Result<Vec<Column>, FigureError> {
    let column = |sub: &SpecResults, s: Option<i64>| -> Result<Column, FigureError> {
        let job = sub.job(&sub.best_job()?)?;
        let s = s.unwrap_or(job.library.skills() as i64);
        Ok(Column {
            title: format!("S = {s} · {} runs", sub.n_runs()),
            bands: Some((sub.band("train_ll")?, sub.band("test_ll")?)),
            job,
        })
    };
    match r.sweep_values(SKILLS) {
        Some(values) if !values.is_empty() => values
            .iter()
            .map(|&s| column(&r.subset(SKILLS, s)?, Some(s)))
            .collect(),
        _ => Ok(vec![column(r, None)?]),
    }
}

/// One column per `phase-<k>/` folder of the best continuous run, or one with its final outputs.
fn phase_columns(r: &SpecResults) -> Result<Vec<Column>, FigureError> {
    let best = r.best_job()?;
    let dir = r.dir.join(&best);
    let phases = phase_dirs(&dir);
    let shown = shown_per_phase(r);
    if phases.is_empty() {
        return Ok(vec![Column {
            title: format!("end of training · run {} (no phase outputs)", short(&best)),
            job: r.job(&best)?,
            bands: None,
        }]);
    }
    phases
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let job = JobFiles::load(p)?;
            let name = p
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().replace('-', " "));
            // The narrow panel has room for one count: shown if known, else used.
            let count = shown.get(k).map_or_else(
                || format!("{} used", used_skills(&job)),
                |n| format!("{n} skills shown"),
            );
            Ok(Column {
                title: format!("{name}: {count}"),
                job,
                bands: None,
            })
        })
        .collect()
}

fn phase_dirs(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<(u64, std::path::PathBuf)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let k = name.strip_prefix("phase-")?.parse().ok()?;
            e.path().is_dir().then(|| (k, e.path()))
        })
        .collect();
    v.sort();
    v.into_iter().map(|(_, p)| p).collect()
}

fn used_skills(job: &JobFiles) -> usize {
    let mut used: Vec<usize> = job
        .trajectories
        .iter()
        .flat_map(|t| t.skill_sequence())
        .collect();
    used.sort_unstable();
    used.dedup();
    used.len()
}

/// The number of skills shown in each phase, in order: the distinct values of `shown_skills`.
fn shown_per_phase(r: &SpecResults) -> Vec<u64> {
    let mut v: Vec<u64> = f64s(&r.curves, SHOWN)
        .unwrap_or_default()
        .into_iter()
        .filter(|x| x.is_finite())
        .map(|x| x as u64)
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Iterations at which `shown_skills` grows, in any run (empty without the column).
fn phase_changes(r: &SpecResults) -> Vec<f64> {
    let (Ok(it), Ok(shown)) = (f64s(&r.curves, "iteration"), f64s(&r.curves, SHOWN)) else {
        return vec![];
    };
    let mut at: Vec<f64> = (1..it.len())
        .filter(|&i| it[i] > it[i - 1] && shown[i] > shown[i - 1])
        .map(|i| it[i - 1])
        .collect();
    at.sort_by(f64::total_cmp);
    at.dedup();
    at
}

/// Library above two test trajectories, one column per setting.
fn example_columns<DB: DrawingBackend>(
    area: &Area<DB>,
    columns: &[Column],
    rows: (u32, u32),
) -> Plot {
    for (i, (cell, col)) in area
        .split_evenly((1, columns.len().max(1)))
        .iter()
        .zip(columns)
        .enumerate()
    {
        let (lib, rest) = cell.split_vertically(rows.0);
        let (a, b) = rest.split_vertically(rows.1);
        library_panel(
            &lib,
            &col.job.library,
            0,
            &col.title,
            Labels { x: true, y: i == 0 },
        )?;
        for (panel, tr) in [a, b].iter().zip(pick(&col.job.trajectories, 2)) {
            trajectory_panel(
                panel,
                tr,
                &format!("test #{}", tr.test_index),
                Labels { x: true, y: i == 0 },
            )?;
        }
    }
    Ok(())
}

fn sweep_bands<DB: DrawingBackend>(area: &Area<DB>, columns: &[Column]) -> Plot {
    let all: Vec<&Band> = columns
        .iter()
        .filter_map(|c| c.bands.as_ref())
        .flat_map(|(a, b)| [a, b])
        .collect();
    let y = ll_range(&all);
    for (i, (cell, col)) in area
        .split_evenly((1, columns.len().max(1)))
        .iter()
        .zip(columns)
        .enumerate()
    {
        if let Some((train, test)) = &col.bands {
            ll_panel(
                cell,
                Some(col.title.split(" · ").next().unwrap_or_default()),
                (train, test),
                y.clone(),
                i == 0,
            )?;
        }
    }
    Ok(())
}

fn phase_bands<DB: DrawingBackend>(
    area: &Area<DB>,
    (train, test, changes): &(Band, Band, Vec<f64>),
) -> Plot {
    let y = ll_range(&[train, test]);
    let title = if changes.is_empty() {
        "no `shown_skills` column: phase changes unknown"
    } else {
        "dashed: skills added"
    };
    let mut c = ll_panel(area, Some(title), (train, test), y.clone(), true)?;
    for &x in changes {
        style::dashed(&mut c, vec![(x, y.start), (x, y.end)], style::TEXT)?;
    }
    Ok(())
}

fn block_head<DB: DrawingBackend>(area: &Area<DB>, letter: &str, title: &str) -> Plot {
    style::panel_letter(area, letter)?;
    style::text(
        area,
        title,
        (52, 26),
        font(size::ROW),
        (HPos::Left, VPos::Center),
    )
}

fn study_note(st: &Study) -> String {
    match &st.results {
        Some(r) => format!("{}: {}", st.spec, r.profile()),
        None => format!("{}: not yet run", st.spec),
    }
}

impl Render for Fig7 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let (w, h) = root.dim_in_pixel();
        let (top, rest) = root.split_vertically(52);
        let (body, foot) = rest.split_vertically(h - 52 - style::FOOT);
        let skills = self
            .sweep
            .columns
            .iter()
            .chain(&self.continuous.columns)
            .map(|c| c.job.library.skills())
            .max()
            .unwrap_or(0);
        key(&top, skills, 1)?;
        let (left, right) = body.split_horizontally((w as f64 * 0.62) as u32);
        let bh = body.dim_in_pixel().1;
        let examples = (bh as f64 * 0.62) as u32;
        let rows = ((examples - 56) * 2 / 5, (examples - 56) * 3 / 10);
        let blocks = [
            (
                &left,
                &self.sweep,
                ["A", "C"],
                [
                    "library size S: library and test samples",
                    "log-likelihood per S",
                ],
            ),
            (
                &right,
                &self.continuous,
                ["B", "D"],
                [
                    "continuous learning, per phase",
                    "log-likelihood, continuous learning",
                ],
            ),
        ];
        for (i, (area, st, letters, titles)) in blocks.into_iter().enumerate() {
            let (ex, bands) = area.split_vertically(examples);
            let (ex_head, ex_body) = ex.split_vertically(56);
            let (band_head, band_body) = bands.split_vertically(56);
            block_head(&ex_head, letters[0], titles[0])?;
            block_head(&band_head, letters[1], titles[1])?;
            if i == 0 {
                let left =
                    52 + band_head.estimate_text_size(titles[1], &font(size::ROW))?.0 as i32 + 40;
                style::legend(
                    &band_head,
                    left,
                    &[
                        (Mark::Line(style::TRAIN), "train".into()),
                        (Mark::Line(style::TEST), "test".into()),
                        (Mark::Swatch(style::MUTED, 0.45), "50 %".into()),
                        (Mark::Swatch(style::MUTED, 0.2), "90 % of runs".into()),
                    ],
                )?;
            }
            if st.results.is_none() {
                let hint = format!("skid run experiments/{}.yaml", st.spec);
                style::not_yet_run(&ex_body, "not yet run", &hint)?;
                style::not_yet_run(&band_body, "not yet run", &hint)?;
                continue;
            }
            example_columns(&ex_body, &st.columns, rows)?;
            if i == 0 {
                sweep_bands(&band_body, &st.columns)?;
            } else if let Some(p) = &self.phases {
                phase_bands(&band_body, p)?;
            }
        }
        let line = format!("Drawn from {} · {} · 1-D synthetic data · examples: the run with the highest best test LL per setting", study_note(&self.sweep), study_note(&self.continuous));
        style::caption_line(&foot, &line)
    }

    fn missing(&self) -> Vec<String> {
        self.missing.clone()
    }
}
