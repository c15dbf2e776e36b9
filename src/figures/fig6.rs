//! Fig. 6 (`fig:missed_skills`): (a) the maximum log-likelihood over training of
//! the train and test model per data set, median and interquartile range over
//! runs; (b) missed skills at the end of training per data set: box (interquartile
//! range, whiskers, crosses for outliers), density (violin) and mean (black line).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::style::{
    self, font, quantile, size, Area, Axes, BoxStats, Chart, Mark, Plot, TEST, TRAIN,
};
use super::{caption, Figure, FigureError, Render, Row, Sources};

/// The box plot's colour; the mean line is black, as in the paper.
const BOX: RGBColor = RGBColor(90, 90, 90);

/// Fewest runs that get a density: a kernel estimate of one or two values
/// draws a bump that is only the kernel (docs/figures.md, fig6).
const MIN_VIOLIN_RUNS: usize = 3;

/// The per-run numbers of one data set.
struct Stats {
    max_train: Vec<f64>,
    max_test: Vec<f64>,
    missed: Vec<f64>,
}

pub struct Fig6 {
    rows: Vec<Row>,
    stats: Vec<Option<Stats>>,
    missing: Vec<String>,
}

impl Fig6 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let rows = Row::load_all(Figure::Fig6, sources, false)?;
        let mut stats = Vec::new();
        for row in &rows {
            stats.push(match &row.data {
                Some((r, _)) => Some(Stats {
                    max_train: r.per_run_max("train_ll")?,
                    max_test: r.per_run_max("test_ll")?,
                    missed: r
                        .per_run("final.missed_skills")?
                        .into_iter()
                        .filter(|v| v.is_finite())
                        .collect(),
                }),
                None => None,
            });
        }
        let missing = rows
            .iter()
            .filter_map(|r| r.missing_note(sources))
            .collect();
        Ok(Self {
            rows,
            stats,
            missing,
        })
    }
}

/// Category labels under the x axis (x = 0, 1, …); plotters' own ticks would land between them.
fn categories<DB: DrawingBackend>(c: &Chart<DB>, area: &Area<DB>, rows: &[Row], y: f64) -> Plot {
    let base = area.get_base_pixel();
    for (i, row) in rows.iter().enumerate() {
        let (x, py) = c.backend_coord(&(i as f64, y));
        let (x, py) = (x - base.0, py - base.1);
        let mut parts = row.slot.title.splitn(2, " (");
        let (name, note) = (
            parts.next().unwrap_or_default(),
            parts.next().map(|n| format!("({n}")),
        ); // "2-D HRI" / "(stand-in)"
        style::text(
            area,
            name,
            (x, py + 8),
            font(size::TICK),
            (HPos::Center, VPos::Top),
        )?;
        if let Some(n) = note {
            style::text(
                area,
                &n,
                (x, py + 32),
                font(size::TICK - 2.0).color(&style::MUTED),
                (HPos::Center, VPos::Top),
            )?;
        }
    }
    Ok(())
}

/// Median marker with interquartile whiskers at `x`.
fn median_iqr<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    x: f64,
    values: &[f64],
    color: RGBColor,
) -> Plot {
    let mut v: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return Ok(());
    }
    v.sort_by(f64::total_cmp);
    let (q1, q2, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
    let line = color.stroke_width(3);
    c.draw_series(std::iter::once(PathElement::new(
        vec![(x, q1), (x, q3)],
        line,
    )))?;
    for q in [q1, q3] {
        c.draw_series(std::iter::once(PathElement::new(
            vec![(x - 0.06, q), (x + 0.06, q)],
            line,
        )))?;
    }
    c.draw_series(std::iter::once(Circle::new((x, q2), 8, color.filled())))?;
    Ok(())
}

fn not_run<DB: DrawingBackend>(c: &mut Chart<DB>, x: f64, y: f64) -> Plot {
    c.draw_series(std::iter::once(Text::new(
        "not yet run",
        (x, y),
        font(size::TICK)
            .color(&style::MUTED)
            .pos(plotters::style::text_anchor::Pos::new(
                HPos::Center,
                VPos::Center,
            )),
    )))?;
    Ok(())
}

impl Fig6 {
    fn max_ll<DB: DrawingBackend>(&self, area: &Area<DB>) -> Plot {
        let all = self
            .stats
            .iter()
            .flatten()
            .flat_map(|s| s.max_train.iter().chain(&s.max_test))
            .copied();
        let (lo, hi) = style::extent(all).unwrap_or((0.0, 1.0));
        let y = style::padded(lo, hi, 0.1);
        let n = self.rows.len() as f64;
        let (plot, _) = area.split_vertically(area.dim_in_pixel().1 - 60);
        let mut c = style::chart(
            &plot,
            &Axes {
                x: -0.5..n - 0.5,
                y: y.clone(),
                x_desc: "",
                y_desc: "max log-likelihood (nats / trajectory)",
                title: None,
                x_ticks: false,
            },
        )?;
        for (i, s) in self.stats.iter().enumerate() {
            match s {
                Some(s) => {
                    median_iqr(&mut c, i as f64 - 0.14, &s.max_train, TRAIN)?;
                    median_iqr(&mut c, i as f64 + 0.14, &s.max_test, TEST)?;
                }
                None => not_run(&mut c, i as f64, (y.start + y.end) / 2.0)?,
            }
        }
        categories(&c, &area.strip_coord_spec(), &self.rows, y.start)
    }

    fn missed<DB: DrawingBackend>(&self, area: &Area<DB>) -> Plot {
        let top = self
            .stats
            .iter()
            .flatten()
            .flat_map(|s| s.missed.iter())
            .copied()
            .fold(1.0, f64::max);
        let y = -0.6..top + 1.2;
        let n = self.rows.len() as f64;
        let (plot, _) = area.split_vertically(area.dim_in_pixel().1 - 60);
        let mut c = style::chart(
            &plot,
            &Axes {
                x: -0.5..n - 0.5,
                y: y.clone(),
                x_desc: "",
                y_desc: "missed skills",
                title: None,
                x_ticks: false,
            },
        )?;
        for (i, s) in self.stats.iter().enumerate() {
            let x = i as f64;
            match s
                .as_ref()
                .and_then(|s| BoxStats::of(&s.missed).map(|b| (s, b)))
            {
                Some((s, b)) => {
                    if s.missed.len() >= MIN_VIOLIN_RUNS {
                        style::violin(&mut c, x, 0.36, &s.missed, y.clone(), 0.35, TEST)?;
                    }
                    style::box_plot(&mut c, x, 0.12, &b, BOX)?;
                }
                None => not_run(&mut c, x, (y.start + y.end) / 2.0)?,
            }
        }
        categories(&c, &area.strip_coord_spec(), &self.rows, y.start)
    }
}

impl Render for Fig6 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let (h_w, h) = root.dim_in_pixel();
        let (top, rest) = root.split_vertically(56);
        let (body, foot) = rest.split_vertically(h - 56 - style::FOOT);
        let (ta, tb) = top.split_horizontally(h_w / 2);
        style::panel_letter(&ta, "a")?;
        style::legend(
            &ta,
            50,
            &[
                (Mark::Line(TRAIN), "train".into()),
                (Mark::Line(TEST), "test".into()),
                (
                    Mark::Swatch(style::MUTED, 0.0),
                    "● median, bars: interquartile range".into(),
                ),
            ],
        )?;
        style::panel_letter(&tb, "b")?;
        style::legend(
            &tb,
            50,
            &[
                (Mark::Swatch(TEST, 0.25), "density".into()),
                (
                    Mark::Line(BOX),
                    "box: IQR, whiskers 1.5 IQR, × outliers".into(),
                ),
                (Mark::Line(BLACK), "mean".into()),
            ],
        )?;
        let halves = body.split_evenly((1, 2));
        self.max_ll(&halves[0])?;
        self.missed(&halves[1])?;
        style::caption_line(
            &foot,
            &format!(
                "{} · (a) maximum over each run's evaluations · (b) at the last evaluation",
                caption(&self.rows, false)
            ),
        )
    }

    fn missing(&self) -> Vec<String> {
        self.missing.clone()
    }
}
