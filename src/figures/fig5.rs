//! Fig. 5 (`fig:evals`): per data set, the train and test log-likelihood over
//! iterations, median with 50 % and 90 % quantile bands over the runs.

use std::ops::Range;

use plotters::prelude::*;

use super::style::{self, Area, Axes, Band, Chart, DrawError, Mark, Plot, TEST, TRAIN};
use super::{caption, Figure, FigureError, Render, Row, Sources};

pub struct Fig5 {
    rows: Vec<Row>,
    bands: Vec<Option<(Band, Band)>>,
    missing: Vec<String>,
}

impl Fig5 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let rows = Row::load_all(Figure::Fig5, sources, false)?;
        let bands = rows
            .iter()
            .map(|r| {
                r.data
                    .as_ref()
                    .map(|(d, _)| Ok::<_, FigureError>((d.band("train_ll")?, d.band("test_ll")?)))
                    .transpose()
            })
            .collect::<Result<_, _>>()?;
        let missing = rows
            .iter()
            .filter_map(|r| r.missing_note(sources))
            .collect();
        Ok(Self {
            rows,
            bands,
            missing,
        })
    }
}

/// The y range: the bands after the first tenth of training, so the steep start
/// does not flatten the rest (earlier values are drawn clipped at the bottom).
pub fn ll_range(bands: &[&Band]) -> Range<f64> {
    let late = |b: &Band| {
        let (x0, x1) = (
            b.x.first().copied().unwrap_or(0.0),
            b.x.last().copied().unwrap_or(0.0),
        );
        let cut = if b.x.len() >= 5 {
            x0 + 0.1 * (x1 - x0)
        } else {
            f64::NEG_INFINITY
        };
        let keep = |v: &Vec<f64>| {
            b.x.iter()
                .zip(v)
                .filter(|(x, _)| **x >= cut)
                .map(|(_, v)| *v)
                .collect::<Vec<_>>()
        };
        keep(&b.q05).into_iter().chain(keep(&b.q95))
    };
    let (lo, hi) = style::extent(bands.iter().flat_map(|b| late(b))).unwrap_or((0.0, 1.0));
    style::padded(lo, hi, 0.06)
}

/// A band clamped into `y`, since plotters does not clip polygons to the plot.
pub fn clamped(b: &Band, y: &Range<f64>) -> Band {
    let c = |v: &Vec<f64>| v.iter().map(|x| x.clamp(y.start, y.end)).collect();
    Band {
        x: b.x.clone(),
        q05: c(&b.q05),
        q25: c(&b.q25),
        q50: c(&b.q50),
        q75: c(&b.q75),
        q95: c(&b.q95),
    }
}

/// One panel of train and test bands on the y range `y`; returns the chart so
/// callers can mark more (Fig. 7 D's phase changes).
pub fn ll_panel<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    title: Option<&str>,
    (train, test): (&Band, &Band),
    y: Range<f64>,
    y_label: bool,
) -> Result<Chart<'a, DB>, DrawError> {
    let (x0, x1) = style::extent(train.x.iter().chain(&test.x).copied()).unwrap_or((0.0, 1.0));
    let y_desc = if y_label {
        "log-likelihood (nats / trajectory)"
    } else {
        ""
    };
    let axes = Axes {
        x: x0..x1.max(x0 + 1.0),
        y: y.clone(),
        x_desc: "iteration",
        y_desc,
        title,
        x_ticks: true,
    };
    let mut c = style::chart(area, &axes)?;
    style::draw_band(&mut c, &clamped(train, &y), TRAIN)?;
    style::draw_band(&mut c, &clamped(test, &y), TEST)?;
    Ok(c)
}

/// The shared legend of every log-likelihood panel.
pub fn ll_legend<DB: DrawingBackend>(area: &Area<DB>, left: i32) -> Plot {
    style::legend(
        area,
        left,
        &[
            (Mark::Line(TRAIN), "train (continuous z_s)".into()),
            (Mark::Line(TEST), "test (one-hot z_s, held-out set)".into()),
            (Mark::Swatch(style::MUTED, 0.45), "50 % of runs".into()),
            (Mark::Swatch(style::MUTED, 0.2), "90 % of runs".into()),
            (Mark::Line(style::MUTED), "median".into()),
        ],
    )
}

impl Render for Fig5 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let (top, rest) = root.split_vertically(56);
        let (body, foot) = rest.split_vertically(rest.dim_in_pixel().1 - style::FOOT);
        ll_legend(&top, 20)?;
        for (i, (panel, (row, band))) in body
            .split_evenly((2, 2))
            .iter()
            .zip(self.rows.iter().zip(&self.bands))
            .enumerate()
        {
            let letter = ["a", "b", "c", "d"][i];
            let (head, plot) = panel.split_vertically(44);
            style::panel_letter(&head, letter)?;
            match band {
                Some((train, test)) => {
                    let r = row
                        .data
                        .as_ref()
                        .map(|(d, _)| d.profile())
                        .unwrap_or_default();
                    style::heading(&head, row.slot.title, &format!("{} · {r}", row.spec), 44)?;
                    ll_panel(&plot, None, (train, test), ll_range(&[train, test]), true)?;
                }
                None => {
                    style::heading(&head, row.slot.title, "", 44)?;
                    style::not_yet_run(
                        &plot,
                        "not yet run",
                        &format!("skid run experiments/{}.yaml", row.spec),
                    )?;
                }
            }
        }
        style::caption_line(&foot, &caption(&self.rows, false))?;
        Ok(())
    }

    fn missing(&self) -> Vec<String> {
        self.missing.clone()
    }
}
