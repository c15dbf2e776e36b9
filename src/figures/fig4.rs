//! Fig. 4 (`fig:results_condition`): per data set, (A) two learned skills, each
//! followed by every skill drawn with an opacity set by the conditioning layer's
//! p(next j | previous i), in one dimension; (B) the layer's S×S matrix (row i =
//! previous skill, column j = next) as a heatmap with a colour bar, and beside it
//! the empirical transition frequencies of the test segmentations (the project's
//! addition, docs/figures.md).

use plotters::prelude::*;

use super::data::JobFiles;
use super::fig3::short;
use super::style::{self, skill_color, Area, Axes, Plot};
use super::{caption, Figure, FigureError, Render, Row, Sources};

pub struct Fig4 {
    rows: Vec<Row>,
    missing: Vec<String>,
}

impl Fig4 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let rows = Row::load_all(Figure::Fig4, sources, true)?;
        let missing = rows
            .iter()
            .filter_map(|r| r.missing_note(sources))
            .collect();
        Ok(Self { rows, missing })
    }
}

/// The two skills used in the most segments of the shown test trajectories
/// (the lower index first among equals), so the examples are skills the model uses.
pub fn most_used(job: &JobFiles, n: usize) -> Vec<usize> {
    let s = job.library.skills();
    let mut count = vec![0usize; s];
    for k in job.trajectories.iter().flat_map(|t| t.skill_sequence()) {
        if k < s {
            count[k] += 1;
        }
    }
    let mut order: Vec<usize> = (0..s).collect();
    order.sort_by_key(|&k| (std::cmp::Reverse(count[k]), k));
    order.truncate(n);
    order
}

/// Skill `first` on steps 0..L, then each skill j on L..2L with opacity
/// p(j | first) / max_j p(j | first), so the likeliest successor is opaque.
fn sequencing_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    job: &JobFiles,
    first: usize,
    y_label: bool,
) -> Plot {
    let lib = &job.library;
    let l = lib.steps;
    // A layer smaller than the library (a damaged file) gives the extra skills p = 0.
    let p: Vec<f64> = (0..lib.skills())
        .map(|j| {
            job.conditioning
                .layer
                .get(first)
                .and_then(|r| r.get(j))
                .copied()
                .unwrap_or(0.0)
        })
        .collect();
    let top = p.iter().copied().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let (lo, hi) = style::extent(
        (0..lib.skills())
            .flat_map(|k| lib.series(k, 0))
            .map(|q| q.1),
    )
    .unwrap_or((0.0, 1.0));
    let title = format!("skill {} then p(next | {}), dim 1", first + 1, first + 1);
    let axes = Axes {
        x: 0.0..(2 * l - 1) as f64,
        y: style::padded(lo, hi, 0.08),
        x_desc: "step",
        y_desc: if y_label { "position" } else { "" },
        title: Some(&title),
        x_ticks: true,
    };
    let mut c = style::chart(area, &axes)?;
    let shift = |v: Vec<(f64, f64)>| {
        v.into_iter()
            .map(|(x, y)| (x + l as f64, y))
            .collect::<Vec<_>>()
    };
    // Least likely first, so the likely successors are drawn on top.
    let mut next: Vec<usize> = (0..lib.skills()).collect();
    next.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    for j in next {
        let alpha = (p[j] / top).clamp(0.0, 1.0);
        style::polyline(
            &mut c,
            &shift(lib.series(j, 0)),
            skill_color(j).mix(alpha).stroke_width(3),
        )?;
    }
    style::polyline(
        &mut c,
        &lib.series(first, 0),
        skill_color(first).stroke_width(4),
    )?;
    c.draw_series(std::iter::once(PathElement::new(
        vec![(l as f64 - 0.5, lo), (l as f64 - 0.5, hi)],
        style::MUTED.mix(0.6).stroke_width(1),
    )))?;
    Ok(())
}

/// A matrix heatmap with its colour bar to the right.
fn matrix_panel<DB: DrawingBackend>(area: &Area<DB>, m: &[Vec<f64>], title: &str) -> Plot {
    let vmax = m
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-9);
    // Square cells: the map's plotting area is as wide as it is high (its label
    // areas take about 92 px across and 110 px down).
    let (w, h) = area.dim_in_pixel();
    let map_w = (h.saturating_sub(110) + 92).min(w.saturating_sub(120));
    let (map, rest) = area.split_horizontally(map_w);
    let (bar, _) = rest.split_horizontally(120);
    style::heatmap(&map, m, vmax, title)?;
    let (_, bar) = bar.split_vertically(30);
    let (bar, _) = bar.split_vertically(bar.dim_in_pixel().1.saturating_sub(64));
    style::colour_bar(&bar, 0.0, vmax, "")
}

fn row_panels<DB: DrawingBackend>(area: &Area<DB>, job: &JobFiles, split: u32) -> Plot {
    let (a, b) = area.split_horizontally(split);
    for (i, (panel, first)) in a
        .split_evenly((1, 2))
        .iter()
        .zip(most_used(job, 2))
        .enumerate()
    {
        sequencing_panel(panel, job, first, i == 0)?;
    }
    let halves = b.split_evenly((1, 2));
    matrix_panel(&halves[0], &job.conditioning.layer, "layer p(j | i)")?;
    matrix_panel(
        &halves[1],
        &job.conditioning.empirical,
        "empirical, test segmentations",
    )
}

impl Render for Fig4 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let (w, h) = root.dim_in_pixel();
        let (heads, rest) = root.split_vertically(56);
        let (body, foot) = rest.split_vertically(h - 56 - style::FOOT);
        let split = (w as f64 * 0.5) as u32;
        style::panel_headings(
            &heads,
            split,
            28,
            [
                "sequencing: opacity ∝ p(next | previous)",
                "conditioning, row i = previous skill, column j = next",
            ],
        )?;
        for (area, row) in body
            .split_evenly((self.rows.len(), 1))
            .iter()
            .zip(&self.rows)
        {
            let (head, panels) = area.split_vertically(34);
            match &row.data {
                Some((r, Some(job))) => {
                    style::heading(
                        &head,
                        row.slot.title,
                        &format!(
                            "{} · {} · example run {}",
                            row.spec,
                            r.profile(),
                            short(&job.id)
                        ),
                        12,
                    )?;
                    row_panels(&panels, job, split)?;
                }
                _ => {
                    style::heading(&head, row.slot.title, "", 12)?;
                    style::not_yet_run(
                        &panels,
                        "not yet run",
                        &format!("skid run experiments/{}.yaml", row.spec),
                    )?;
                }
            }
        }
        style::caption_line(&foot, &caption(&self.rows, true))
    }

    fn missing(&self) -> Vec<String> {
        self.missing.clone()
    }
}
