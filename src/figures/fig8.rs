//! Fig. 8 (`fig:robot_seq`): a sequence of learned 2-D teaching skills composed
//! into one planar path between the stacking places. The paper executed it on a
//! KUKA arm; here (A) draws each skill of the sequence from the library as an
//! arrow coloured by skill, over the demonstration it was segmented from, and (B)
//! shows that demonstration's segmentation over time. The sequence is the one the
//! model inferred for the test demonstration with the most segments, in the run
//! with the highest best test LL.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{JobFiles, Trajectory};
use super::fig3::{short, trajectory_panel, Labels};
use super::style::{self, font, size, skill_color, Area, Axes, Chart, Mark, Plot};
use super::{Figure, FigureError, Render, Row, Sources};

pub struct Fig8 {
    row: Row,
}

impl Fig8 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let mut rows = Row::load_all(Figure::Fig8, sources, true)?;
        let row = rows.remove(0);
        // The library and the shown trajectories must both be planar.
        let planar = |j: &JobFiles| {
            if j.trajectories.iter().all(|t| t.dim == j.dim()) {
                j.dim()
            } else {
                0
            }
        };
        let dim = row
            .data
            .as_ref()
            .and_then(|d| d.1.as_ref())
            .map_or(0, planar);
        if dim != 2 {
            return Err(FigureError::NotDrawable { figure: Figure::Fig8, reason: format!("needs planar (2-D) trajectories, but the runs of spec `{}` have {dim} dimension(s); draw it from the 2-D teaching data (experiments/teaching-2d-standin.yaml)", row.spec) });
        }
        Ok(Self { row })
    }

    fn job(&self) -> &JobFiles {
        self.row
            .data
            .as_ref()
            .and_then(|d| d.1.as_ref())
            .expect("checked in load")
    }
}

/// The shown test demonstration with the most segments (the first of equals).
fn longest(job: &JobFiles) -> &Trajectory {
    job.trajectories
        .iter()
        .fold(&job.trajectories[0], |best, t| {
            if t.segments() > best.segments() {
                t
            } else {
                best
            }
        })
}

/// x and y ranges with equal units per pixel on a plot of `px` pixels.
pub(super) fn equal_aspect(
    points: impl IntoIterator<Item = (f64, f64)>,
    px: (f64, f64),
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let pts: Vec<(f64, f64)> = points
        .into_iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let (x0, x1) = style::extent(pts.iter().map(|p| p.0)).unwrap_or((-1.0, 1.0));
    let (y0, y1) = style::extent(pts.iter().map(|p| p.1)).unwrap_or((-1.0, 1.0));
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let per_px = ((x1 - x0) / px.0).max((y1 - y0) / px.1).max(1e-9) * 1.12;
    let (hx, hy) = (per_px * px.0 / 2.0, per_px * px.1 / 2.0);
    (cx - hx..cx + hx, cy - hy..cy + hy)
}

/// A filled arrowhead at the end of `path`, pointing along its last steps.
pub(super) fn arrowhead(path: &[(f64, f64)], len: f64) -> Option<Vec<(f64, f64)>> {
    let tip = *path.last()?;
    let from = path[path.len().saturating_sub(6)];
    let (dx, dy) = (tip.0 - from.0, tip.1 - from.1);
    let n = (dx * dx + dy * dy).sqrt();
    if n < 1e-12 {
        return None;
    }
    let (ux, uy) = (dx / n, dy / n);
    let base = (tip.0 - ux * len, tip.1 - uy * len);
    Some(vec![
        tip,
        (base.0 - uy * len * 0.5, base.1 + ux * len * 0.5),
        (base.0 + uy * len * 0.5, base.1 - ux * len * 0.5),
    ])
}

fn path_panel<DB: DrawingBackend>(area: &Area<DB>, job: &JobFiles, demo: &Trajectory) -> Plot {
    let lib = &job.library;
    let seq = demo.skill_sequence();
    let path = |k: usize| {
        (0..lib.steps)
            .map(|j| (lib.point(k, j)[0], lib.point(k, j)[1]))
            .collect::<Vec<_>>()
    };
    let demo_pts: Vec<(f64, f64)> = (0..demo.steps)
        .map(|t| (demo.values[2 * t], demo.values[2 * t + 1]))
        .collect();
    let goals = job
        .goals()
        .unwrap_or_default()
        .into_iter()
        .filter(|g| g.len() == 2)
        .map(|g| (g[0], g[1]))
        .collect::<Vec<_>>();
    let (w, h) = area.dim_in_pixel();
    let all = seq
        .iter()
        .flat_map(|&k| path(k))
        .chain(demo_pts.iter().copied())
        .chain(goals.iter().copied());
    let (x, y) = equal_aspect(all, (w as f64 - 110.0, h as f64 - 110.0));
    let len = 0.035 * (x.end - x.start);
    let centre = ((x.start + x.end) / 2.0, (y.start + y.end) / 2.0);
    let mut c: Chart<DB> = style::chart(
        area,
        &Axes {
            x,
            y,
            x_desc: "x position",
            y_desc: "y position",
            title: None,
            x_ticks: true,
        },
    )?;
    style::polyline(&mut c, &demo_pts, style::MUTED.mix(0.5).stroke_width(2))?;
    for (i, g) in goals.iter().enumerate() {
        c.draw_series(std::iter::once(Rectangle::new(
            [
                (g.0 - len * 0.6, g.1 - len * 0.6),
                (g.0 + len * 0.6, g.1 + len * 0.6),
            ],
            style::MUTED.mix(0.35).filled(),
        )))?;
        // Label on the outer side of the place, away from the paths between places.
        let (dy, v) = if g.1 >= centre.1 {
            (len, VPos::Bottom)
        } else {
            (-len, VPos::Top)
        };
        c.draw_series(std::iter::once(Text::new(
            format!("place {}", i + 1),
            (g.0, g.1 + dy),
            font(size::TICK)
                .color(&style::MUTED)
                .pos(Pos::new(HPos::Center, v)),
        )))?;
    }
    for (i, &k) in seq.iter().enumerate() {
        let p = path(k);
        style::polyline(&mut c, &p, skill_color(k).stroke_width(4))?;
        if let Some(head) = arrowhead(&p, len) {
            c.draw_series(std::iter::once(Polygon::new(head, skill_color(k).filled())))?;
        }
        let mid = p[p.len() / 2];
        c.draw_series(std::iter::once(Circle::new(mid, 14, WHITE.filled())))?;
        c.draw_series(std::iter::once(Circle::new(
            mid,
            14,
            skill_color(k).stroke_width(2),
        )))?;
        c.draw_series(std::iter::once(Text::new(
            format!("{}", i + 1),
            mid,
            font(size::TICK).pos(Pos::new(HPos::Center, VPos::Center)),
        )))?;
    }
    Ok(())
}

impl Render for Fig8 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let job = self.job();
        let demo = longest(job);
        let (w, h) = root.dim_in_pixel();
        let (top, rest) = root.split_vertically(52);
        let (body, foot) = rest.split_vertically(h - 52 - style::FOOT);
        style::skill_key(&top, 16, job.library.skills())?;
        let legend = [
            (Mark::Line(style::MUTED), "demonstration".to_string()),
            (
                Mark::Swatch(style::MUTED, 0.35),
                "stacking place".to_string(),
            ),
        ];
        style::legend(&top, w as i32 - 520, &legend)?;
        let (left, right) = body.split_horizontally((w as f64 * 0.62) as u32);
        let (ha, pa) = left.split_vertically(56);
        style::panel_letter(&ha, "A")?;
        let seq: Vec<String> = demo
            .skill_sequence()
            .iter()
            .map(|k| format!("{}", k + 1))
            .collect();
        style::text(
            &ha,
            &format!("skills {} composed into one path", seq.join(" → ")),
            (52, 28),
            font(size::ROW),
            (HPos::Left, VPos::Center),
        )?;
        path_panel(&pa, job, demo)?;
        let (hb, pb) = right.split_vertically(56);
        style::panel_letter(&hb, "B")?;
        style::text(
            &hb,
            "the demonstration's segmentation",
            (52, 28),
            font(size::ROW),
            (HPos::Left, VPos::Center),
        )?;
        let (pb, _) = pb.split_vertically(pb.dim_in_pixel().1 * 3 / 5);
        trajectory_panel(
            &pb,
            demo,
            &format!("test #{} · x (black), y (blue)", demo.test_index),
            Labels { x: true, y: true },
        )?;
        let line = format!("Drawn from {} · run {} (highest best test LL) · test demonstration with the most segments", self.row.profile(), short(&job.id));
        style::caption_line(&foot, &line)
    }

    fn missing(&self) -> Vec<String> {
        Vec::new()
    }
}
