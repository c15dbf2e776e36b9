//! Fig. 3 (`fig:results_overview`): per data set, (A) test trajectories, solid,
//! with their reconstructions dashed over a background coloured by the skill of
//! each segment, and (B) the skill library, one panel per dimension, one colour
//! per skill. Examples come from the run with the highest best test LL.

use plotters::prelude::*;

use super::data::{JobFiles, Library, Trajectory};
use super::style::{self, dim_color, font, size, skill_color, Area, Axes, Mark, Plot};
use super::{caption, Figure, FigureError, Render, Row, Sources};

/// Test trajectories shown per data set.
const SHOWN: usize = 4;

pub struct Fig3 {
    rows: Vec<Row>,
    missing: Vec<String>,
}

impl Fig3 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let rows = Row::load_all(Figure::Fig3, sources, true)?;
        let missing = rows
            .iter()
            .filter_map(|r| r.missing_note(sources))
            .collect();
        Ok(Self { rows, missing })
    }
}

/// `n` of the job's trajectories, evenly spread: `segments.csv` is ordered by the
/// number of skills, so the spread shows short and long ones.
pub fn pick(trajectories: &[Trajectory], n: usize) -> Vec<&Trajectory> {
    let m = trajectories.len();
    let n = n.min(m);
    (0..n)
        .map(|i| &trajectories[(2 * i + 1) * m / (2 * n)])
        .collect()
}

/// The value range of trajectories (data and reconstruction) or of a library.
fn value_range(values: impl IntoIterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = style::extent(values).unwrap_or((0.0, 1.0));
    style::padded(lo, hi, 0.08)
}

/// Which axis texts a small panel shows (only the outer panels carry them).
#[derive(Clone, Copy)]
pub struct Labels {
    pub x: bool,
    pub y: bool,
}

/// One test trajectory: every dimension solid, its reconstruction dashed, the
/// segments' skills as background.
pub fn trajectory_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    tr: &Trajectory,
    title: &str,
    labels: Labels,
) -> Plot {
    trajectory_panel_over(area, tr, title, labels, "time step")
}

/// [`trajectory_panel`] with its x axis named `x_name` (e.g. the samples of a
/// recording rather than the T steps of a trajectory).
pub fn trajectory_panel_over<DB: DrawingBackend>(
    area: &Area<DB>,
    tr: &Trajectory,
    title: &str,
    labels: Labels,
    x_name: &str,
) -> Plot {
    let y = value_range(tr.values.iter().chain(&tr.reconstruction).copied());
    let x = 0.0..(tr.steps.saturating_sub(1)) as f64;
    let axes = Axes {
        x,
        y: y.clone(),
        x_desc: if labels.x { x_name } else { "" },
        y_desc: if labels.y { "position" } else { "" },
        title: Some(title),
        x_ticks: true,
    };
    let mut c = style::chart(area, &axes)?;
    style::segment_background(&mut c, &tr.skill, y.clone())?;
    for d in 0..tr.dim {
        let clamp = |v: Vec<(f64, f64)>| {
            v.into_iter()
                .map(|(t, v)| (t, v.clamp(y.start, y.end)))
                .collect::<Vec<_>>()
        };
        style::polyline(
            &mut c,
            &clamp(tr.series(d, false)),
            dim_color(d).stroke_width(2),
        )?;
        style::dashed(&mut c, clamp(tr.series(d, true)), dim_color(d))?;
    }
    Ok(())
}

/// One dimension of the skill library: each skill decoded from its one-hot.
pub fn library_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    lib: &Library,
    d: usize,
    title: &str,
    labels: Labels,
) -> Plot {
    let y = value_range(
        (0..lib.skills())
            .flat_map(|k| lib.series(k, d))
            .map(|p| p.1),
    );
    let axes = Axes {
        x: 0.0..(lib.steps.saturating_sub(1)) as f64,
        y,
        x_desc: if labels.x { "step within skill" } else { "" },
        y_desc: if labels.y { "position" } else { "" },
        title: Some(title),
        x_ticks: true,
    };
    let mut c = style::chart(area, &axes)?;
    for k in 0..lib.skills() {
        style::polyline(&mut c, &lib.series(k, d), skill_color(k).stroke_width(3))?;
    }
    Ok(())
}

/// The legend strip shared by Figs. 3 and 7: skill colours, then line styles.
pub fn key<DB: DrawingBackend>(area: &Area<DB>, skills: usize, dims: usize) -> Plot {
    style::skill_key(area, 16, skills)?;
    let mut entries = vec![
        (Mark::Line(style::TEXT), "data".to_string()),
        (Mark::Dashed(style::TEXT), "reconstruction".to_string()),
    ];
    if dims > 1 {
        entries.extend((0..dims).map(|d| (Mark::Line(dim_color(d)), format!("dim {}", d + 1))));
    }
    let (w, _) = area.dim_in_pixel();
    let right = (w as i32 - legend_width(area, &entries)? - 40).max(0);
    style::legend(area, right, &entries)
}

fn legend_width<DB: DrawingBackend>(
    area: &Area<DB>,
    entries: &[(Mark, String)],
) -> Result<i32, style::DrawError> {
    let mut w = 0;
    for (_, label) in entries {
        w += 42 + area.estimate_text_size(label, &font(size::LABEL))?.0 as i32 + 30;
    }
    Ok(w - 30)
}

/// A short job id for captions.
pub fn short(id: &str) -> &str {
    &id[..id.len().min(8)]
}

fn row_panels<DB: DrawingBackend>(left: &Area<DB>, right: &Area<DB>, job: &JobFiles) -> Plot {
    let shown = pick(&job.trajectories, SHOWN);
    for (i, (panel, tr)) in left.split_evenly((1, SHOWN)).iter().zip(&shown).enumerate() {
        let n = tr.segments();
        let title = format!(
            "test #{} · {n} segment{}",
            tr.test_index,
            if n == 1 { "" } else { "s" }
        );
        trajectory_panel(panel, tr, &title, Labels { x: true, y: i == 0 })?;
    }
    let dims = job.dim();
    for (d, panel) in right.split_evenly((1, dims)).iter().enumerate() {
        library_panel(
            panel,
            &job.library,
            d,
            &format!("dim {}", d + 1),
            Labels { x: true, y: d == 0 },
        )?;
    }
    Ok(())
}

impl Render for Fig3 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let (w, h) = root.dim_in_pixel();
        let (top, rest) = root.split_vertically(52);
        let (heads, rest) = rest.split_vertically(44);
        let (body, foot) = rest.split_vertically(h - 52 - 44 - style::FOOT);
        let jobs: Vec<&JobFiles> = self
            .rows
            .iter()
            .filter_map(|r| r.data.as_ref().and_then(|d| d.1.as_ref()))
            .collect();
        let skills = jobs.iter().map(|j| j.library.skills()).max().unwrap_or(0);
        let dims = jobs.iter().map(|j| j.dim()).max().unwrap_or(1);
        key(&top, skills, dims)?;
        let split = (w as f64 * 0.6) as u32;
        style::panel_headings(
            &heads,
            split,
            26,
            [
                "test trajectories and their segmentation",
                "skill library, one panel per dimension",
            ],
        )?;
        let n = self.rows.len();
        for (area, row) in body.split_evenly((n, 1)).iter().zip(&self.rows) {
            let (head, panels) = area.split_vertically(34);
            let (left, right) = panels.split_horizontally(split);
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
                    row_panels(&left, &right, job)?;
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
