//! Plots of a trained model applied to recordings (`skid segment`, `compose`,
//! `library`), in the look of the paper's figures: segmentations as Fig. 3 A,
//! the library as Fig. 3 B, a composed path as Fig. 8 A.

use std::path::Path;

use plotters::prelude::*;

use super::data::{Library, Trajectory};
use super::fig3::{key, library_panel, trajectory_panel_over, Labels};
use super::fig8::{arrowhead, equal_aspect};
use super::style::{self, dim_color, skill_color, Area, Axes, Chart, DrawError, Plot};
use super::{encode_png, FigureError};
use crate::harness::atomic::write_atomic;

/// Renders `draw` on a `w` × `h` canvas into the PNG file `path` (atomically).
pub fn write_png(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl Fn(&Area<BitMapBackend>) -> Plot,
) -> Result<(), FigureError> {
    style::init_font();
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    let failed = |e: DrawError| FigureError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.0),
    };
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(e.into()))?;
        draw(&root).map_err(failed)?;
        root.present().map_err(|e| failed(e.into()))?;
    }
    let bytes = encode_png(&rgb, w, h).map_err(|e| FigureError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    write_atomic(path, &bytes).map_err(|source| FigureError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Width of the apply plots, and the height of one row of panels.
const WIDTH: u32 = 1600;
const ROW: u32 = 300;

/// `segments.png`: one row per demonstration (data solid, reconstruction dashed,
/// skill colours behind), then a caption naming the rest.
pub fn segments_png(
    path: &Path,
    shown: &[(String, Trajectory)],
    skills: usize,
    caption: &str,
) -> Result<(), FigureError> {
    let h = 52 + ROW * shown.len().max(1) as u32 + style::FOOT;
    write_png(path, (WIDTH, h), |root| {
        let (top, rest) = root.split_vertically(52);
        let (body, foot) = rest.split_vertically(h - 52 - style::FOOT);
        let dims = shown.first().map_or(1, |s| s.1.dim);
        key(&top, skills, dims)?;
        let n = shown.len().max(1);
        for (i, (area, (title, tr))) in body.split_evenly((n, 1)).iter().zip(shown).enumerate() {
            let last = i + 1 == shown.len();
            let labels = Labels { x: last, y: true };
            trajectory_panel_over(area, tr, title, labels, "sample of the recording")?;
        }
        style::caption_line(&foot, caption)
    })
}

/// `library.png`: every skill decoded from its one-hot, one panel per dimension
/// (four to a row).
pub fn library_png(path: &Path, lib: &Library, caption: &str) -> Result<(), FigureError> {
    let cols = lib.dim.clamp(1, 4);
    let rows = lib.dim.div_ceil(cols);
    let h = 52 + ROW * rows as u32 + style::FOOT;
    write_png(path, (WIDTH, h), |root| {
        let (top, rest) = root.split_vertically(52);
        let (body, foot) = rest.split_vertically(h - 52 - style::FOOT);
        style::skill_key(&top, 16, lib.skills())?;
        for (d, area) in body
            .split_evenly((rows, cols))
            .iter()
            .enumerate()
            .take(lib.dim)
        {
            let labels = Labels {
                x: d / cols + 1 == rows,
                y: d % cols == 0,
            };
            library_panel(area, lib, d, &format!("dim {}", d + 1), labels)?;
        }
        style::caption_line(&foot, caption)
    })
}

/// A composed path: `values[j * dim + d]`, sample j belonging to the skill
/// `sequence[slot[j]]`.
pub struct PathPlot<'a> {
    pub values: &'a [f64],
    pub dim: usize,
    pub slot: &'a [usize],
    pub sequence: &'a [usize],
}

impl PathPlot<'_> {
    /// Each slot of the sequence: its skill and its samples.
    fn pieces(&self) -> Vec<(usize, std::ops::Range<usize>)> {
        let mut out = Vec::new();
        let mut start = 0;
        for j in 1..=self.slot.len() {
            if j == self.slot.len() || self.slot[j] != self.slot[start] {
                out.push((self.sequence[self.slot[start]], start..j));
                start = j;
            }
        }
        out
    }
}

/// `path.png`: a planar path as Fig. 8 A (each skill an arrow in its colour);
/// any other dimension count as one curve per dimension over the samples.
pub fn path_png(
    path: &Path,
    p: &PathPlot,
    skills: usize,
    caption: &str,
) -> Result<(), FigureError> {
    let h = if p.dim == 2 {
        900
    } else {
        52 + ROW * 2 + style::FOOT
    };
    write_png(path, (WIDTH, h), |root| {
        let (top, rest) = root.split_vertically(52);
        let (body, foot) = rest.split_vertically(h - 52 - style::FOOT);
        style::skill_key(&top, 16, skills)?;
        if p.dim == 2 {
            planar(&body, p)?;
        } else {
            over_time(&body, p)?;
        }
        style::caption_line(&foot, caption)
    })
}

fn planar<DB: DrawingBackend>(area: &Area<DB>, p: &PathPlot) -> Plot {
    let pts: Vec<(f64, f64)> = p.values.chunks(2).map(|v| (v[0], v[1])).collect();
    let (w, h) = area.dim_in_pixel();
    let (x, y) = equal_aspect(pts.iter().copied(), (w as f64 - 110.0, h as f64 - 110.0));
    let len = 0.03 * (x.end - x.start);
    let mut c: Chart<DB> = style::chart(
        area,
        &Axes {
            x,
            y,
            x_desc: "dim 1",
            y_desc: "dim 2",
            title: None,
            x_ticks: true,
        },
    )?;
    for (k, r) in p.pieces() {
        let piece = &pts[r];
        style::polyline(&mut c, piece, skill_color(k).stroke_width(4))?;
        if let Some(head) = arrowhead(piece, len) {
            c.draw_series(std::iter::once(Polygon::new(head, skill_color(k).filled())))?;
        }
    }
    Ok(())
}

fn over_time<DB: DrawingBackend>(area: &Area<DB>, p: &PathPlot) -> Plot {
    let (lo, hi) = style::extent(p.values.iter().copied()).unwrap_or((0.0, 1.0));
    let y = style::padded(lo, hi, 0.08);
    let n = p.slot.len();
    let mut c: Chart<DB> = style::chart(
        area,
        &Axes {
            x: 0.0..n.saturating_sub(1) as f64,
            y: y.clone(),
            x_desc: "sample",
            y_desc: "position",
            title: None,
            x_ticks: true,
        },
    )?;
    let skill: Vec<usize> = p.slot.iter().map(|&i| p.sequence[i]).collect();
    style::segment_background(&mut c, &skill, y)?;
    for d in 0..p.dim {
        let series: Vec<(f64, f64)> = (0..n)
            .map(|j| (j as f64, p.values[j * p.dim + d]))
            .collect();
        style::polyline(&mut c, &series, dim_color(d).stroke_width(2))?;
    }
    Ok(())
}
