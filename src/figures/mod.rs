//! The paper's Figs. 3–8 drawn from stored results: `skid figure figN` writes
//! `figures/figN.png` and `figures/figN.svg`. One module per figure reads the
//! collected tables of its specs ([`data::SpecResults`]) and, for example panels,
//! the per-run files of one representative job per data set: the run with the
//! highest `best.test_ll`. [`style`] holds the shared look. `docs/figures.md`
//! maps every figure to its specs and describes each panel.
//!
//! A figure whose specs have no collected results is not drawn: [`draw`] returns
//! [`FigureError::NoResults`] naming the spec and the `skid run` command that makes
//! them. A figure with some data sets missing is drawn, with those rows marked
//! "not yet run".

pub mod apply;
pub mod data;
mod fig3;
mod fig4;
mod fig5;
mod fig6;
mod fig7;
mod fig8;
pub mod mocap6;
pub mod style;

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use plotters::prelude::*;

use crate::harness::atomic::write_atomic;
use data::{JobFiles, SpecResults};
use style::{Area, DrawError, Plot};

/// A figure of the paper, by its number in the source.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Figure {
    /// Segmentations and skill libraries (`fig:results_overview`).
    Fig3,
    /// Skill conditioning (`fig:results_condition`).
    Fig4,
    /// Train and test log-likelihood bands (`fig:evals`).
    Fig5,
    /// Maximum log-likelihood and missed skills (`fig:missed_skills`).
    Fig6,
    /// S-sweep and continuous learning on 1-D (`fig:additional_evals`).
    Fig7,
    /// A learned 2-D teaching skill sequence (`fig:robot_seq`).
    Fig8,
    /// Not in the paper: the CMU mocap6 benchmark (issue 18, docs/mocap6.md).
    Mocap6,
}

impl Figure {
    pub const ALL: [Figure; 7] = [
        Figure::Fig3,
        Figure::Fig4,
        Figure::Fig5,
        Figure::Fig6,
        Figure::Fig7,
        Figure::Fig8,
        Figure::Mocap6,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Figure::Fig3 => "fig3",
            Figure::Fig4 => "fig4",
            Figure::Fig5 => "fig5",
            Figure::Fig6 => "fig6",
            Figure::Fig7 => "fig7",
            Figure::Fig8 => "fig8",
            Figure::Mocap6 => "mocap6",
        }
    }

    /// The pixel size of the PNG (and SVG); fixed, whatever rows have data.
    pub fn size(self) -> (u32, u32) {
        match self {
            Figure::Fig3 => (1800, 1360),
            Figure::Fig4 => (1800, 1640),
            Figure::Fig5 => (1500, 1120),
            Figure::Fig6 => (1500, 640),
            Figure::Fig7 => (1800, 1400),
            Figure::Fig8 => (1300, 1000),
            Figure::Mocap6 => (1800, 1500),
        }
    }

    /// The slots (data sets or studies) the figure draws, see [`Slot`].
    pub fn slots(self) -> &'static [Slot] {
        match self {
            Figure::Fig3 | Figure::Fig4 | Figure::Fig5 | Figure::Fig6 => &DATA_SETS,
            Figure::Fig7 => &STUDIES,
            Figure::Fig8 => std::slice::from_ref(&DATA_SETS[3]),
            Figure::Mocap6 => &mocap6::SLOTS,
        }
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Figure {
    type Err = FigureError;
    fn from_str(s: &str) -> Result<Self, FigureError> {
        Figure::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| FigureError::Unknown(s.to_string()))
    }
}

/// What a figure row or column draws, and the spec whose results it reads by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    /// The default spec (`experiments/<spec>.yaml`, `results/<spec>/`).
    pub spec: &'static str,
    pub title: &'static str,
    /// A simulated stand-in for a recorded data set (the recordings are not public).
    pub stand_in: bool,
}

/// The paper's four data sets (Sec. III), in its order.
pub const DATA_SETS: [Slot; 4] = [
    Slot {
        spec: "synthetic-1d",
        title: "1-D synthetic",
        stand_in: false,
    },
    Slot {
        spec: "synthetic-3d",
        title: "3-D synthetic",
        stand_in: false,
    },
    Slot {
        spec: "hri-2d-standin",
        title: "2-D HRI (stand-in)",
        stand_in: true,
    },
    Slot {
        spec: "teaching-2d-standin",
        title: "2-D teaching (stand-in)",
        stand_in: true,
    },
];

/// Fig. 7's two 1-D studies: the library size S, and continuous learning.
pub const STUDIES: [Slot; 2] = [
    Slot {
        spec: "s-sweep",
        title: "library size S",
        stand_in: false,
    },
    Slot {
        spec: "continuous",
        title: "continuous learning",
        stand_in: false,
    },
];

/// Where the results are, and which spec fills each slot (default: the slot's own).
#[derive(Clone, Debug)]
pub struct Sources {
    pub results: PathBuf,
    /// Slot spec → spec to read instead, e.g. `synthetic-1d` → `smoke`.
    pub overrides: BTreeMap<String, String>,
}

impl Sources {
    pub fn new(results: &Path) -> Self {
        Self {
            results: results.to_path_buf(),
            overrides: BTreeMap::new(),
        }
    }

    /// The spec read for `slot`.
    pub fn spec(&self, slot: &Slot) -> String {
        self.overrides
            .get(slot.spec)
            .cloned()
            .unwrap_or_else(|| slot.spec.to_string())
    }

    /// The commands that make the results of `spec`.
    pub fn make_command(&self, spec: &str) -> String {
        let at = if self.results == Path::new("results") {
            String::new()
        } else {
            format!(" --results {}", self.results.display())
        };
        format!("`skid run experiments/{spec}.yaml{at}` then `skid collect experiments/{spec}.yaml{at}`")
    }

    /// The collected tables of a slot's spec, if they exist.
    pub fn load(&self, slot: &Slot) -> Result<Option<SpecResults>, FigureError> {
        SpecResults::load(&self.results, &self.spec(slot))
    }
}

#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("unknown figure `{0}`: use one of fig3, fig4, fig5, fig6, fig7, fig8, mocap6 or all")]
    Unknown(String),
    #[error("{figure}: no collected results in {} for `{spec}`; make them with {command}", results.display())]
    NoResults {
        figure: Figure,
        spec: String,
        results: PathBuf,
        command: String,
    },
    #[error("{figure}: {reason}")]
    NotDrawable { figure: Figure, reason: String },
    #[error("reading {}: {reason}; {fix}", path.display())]
    Read {
        path: PathBuf,
        reason: String,
        fix: String,
    },
    #[error("{figure}: drawing failed: {source}")]
    Draw { figure: Figure, source: DrawError },
    #[error("writing {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl FigureError {
    /// True if the figure was left out for missing or unsuitable data, not a failure.
    pub fn is_skip(&self) -> bool {
        matches!(
            self,
            FigureError::NoResults { .. } | FigureError::NotDrawable { .. }
        )
    }
}

/// A drawn figure: its files and what it could not show yet.
#[derive(Clone, Debug)]
pub struct Drawn {
    pub figure: Figure,
    pub png: PathBuf,
    pub svg: PathBuf,
    /// Rows or panels drawn as "not yet run", with the command that fills them.
    pub missing: Vec<String>,
}

/// A figure ready to render on any plotters backend.
trait Render {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot;
    /// Rows or panels without data, with the command that makes it.
    fn missing(&self) -> Vec<String>;
}

/// Draws `figure` from `sources` into `out/<figN>.png` and `.svg`.
pub fn draw(figure: Figure, sources: &Sources, out: &Path) -> Result<Drawn, FigureError> {
    style::init_font();
    match figure {
        Figure::Fig3 => emit(figure, &fig3::Fig3::load(sources)?, out),
        Figure::Fig4 => emit(figure, &fig4::Fig4::load(sources)?, out),
        Figure::Fig5 => emit(figure, &fig5::Fig5::load(sources)?, out),
        Figure::Fig6 => emit(figure, &fig6::Fig6::load(sources)?, out),
        Figure::Fig7 => emit(figure, &fig7::Fig7::load(sources)?, out),
        Figure::Fig8 => emit(figure, &fig8::Fig8::load(sources)?, out),
        Figure::Mocap6 => emit(figure, &mocap6::Mocap6::load(sources)?, out),
    }
}

/// Renders to an RGB buffer (PNG) and to SVG text, then writes both atomically.
fn emit(figure: Figure, fig: &impl Render, out: &Path) -> Result<Drawn, FigureError> {
    let (w, h) = figure.size();
    let draw_err = |source: DrawError| FigureError::Draw { figure, source };
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        render_on(fig, &root).map_err(draw_err)?;
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        render_on(fig, &root).map_err(draw_err)?;
    }
    let png_path = out.join(format!("{figure}.png"));
    let svg_path = out.join(format!("{figure}.svg"));
    let write = |path: &Path, bytes: &[u8]| {
        write_atomic(path, bytes).map_err(|source| FigureError::Write {
            path: path.to_path_buf(),
            source,
        })
    };
    std::fs::create_dir_all(out).map_err(|source| FigureError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    write(
        &png_path,
        &encode_png(&rgb, w, h).map_err(|e| FigureError::Write {
            path: png_path.clone(),
            source: std::io::Error::other(e),
        })?,
    )?;
    write(&svg_path, svg.as_bytes())?;
    Ok(Drawn {
        figure,
        png: png_path,
        svg: svg_path,
        missing: fig.missing(),
    })
}

fn render_on<DB: DrawingBackend>(fig: &impl Render, root: &Area<DB>) -> Plot {
    root.fill(&WHITE)?;
    fig.render(root)?;
    root.present()?;
    Ok(())
}

/// 8-bit RGB PNG; deterministic bytes for the same pixels.
pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // Flat colours and antialiased text compress well; this halves the file.
        enc.set_compression(png::Compression::Best);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(bytes)
}

/// One data set of a per-data-set figure: its tables and its representative job,
/// or None if it has not been run.
pub(crate) struct Row {
    pub slot: Slot,
    pub spec: String,
    pub data: Option<(SpecResults, Option<JobFiles>)>,
}

impl Row {
    /// Loads every slot of `figure`; `with_job` also reads the representative job.
    /// Fails with [`FigureError::NoResults`] if no slot has results.
    fn load_all(
        figure: Figure,
        sources: &Sources,
        with_job: bool,
    ) -> Result<Vec<Row>, FigureError> {
        let mut rows = Vec::new();
        for slot in figure.slots() {
            let data = match sources.load(slot)? {
                Some(r) => {
                    let job = if with_job {
                        Some(r.job(&r.best_job()?)?)
                    } else {
                        None
                    };
                    Some((r, job))
                }
                None => None,
            };
            rows.push(Row {
                slot: *slot,
                spec: sources.spec(slot),
                data,
            });
        }
        if rows.iter().all(|r| r.data.is_none()) {
            let spec = rows.first().map_or_else(String::new, |r| r.spec.clone());
            return Err(FigureError::NoResults {
                figure,
                command: sources.make_command(&spec),
                spec: rows
                    .iter()
                    .map(|r| r.spec.as_str())
                    .collect::<Vec<_>>()
                    .join("`, `"),
                results: sources.results.clone(),
            });
        }
        Ok(rows)
    }

    /// "synthetic-1d: quick profile: 3 seeds × 200 iterations" or "… not yet run". The data set
    /// is named when it is not the spec's name, and stand-in data are labelled.
    pub(crate) fn profile(&self) -> String {
        let Some((r, _)) = &self.data else {
            return format!("{}: not yet run", self.spec);
        };
        let data = r.data_name();
        let stand_in = data
            .as_deref()
            .map_or(self.slot.stand_in, |d| d.contains("standin"));
        let shown = match &data {
            Some(d) if *d != self.spec => format!("{} ({d} data)", self.spec),
            _ => self.spec.clone(),
        };
        format!(
            "{shown}: {}{}",
            r.profile(),
            if stand_in { ", stand-in data" } else { "" }
        )
    }

    fn missing_note(&self, sources: &Sources) -> Option<String> {
        self.data.is_none().then(|| {
            format!(
                "{} not yet run: make it with {}",
                self.slot.title,
                sources.make_command(&self.spec)
            )
        })
    }
}

/// The caption line of a per-data-set figure: each row's profile, and where the
/// example panels come from.
fn caption(rows: &[Row], examples: bool) -> String {
    let profiles: Vec<String> = rows.iter().map(Row::profile).collect();
    let tail = if examples {
        " · examples: the run with the highest best test LL of each data set"
    } else {
        ""
    };
    format!("Drawn from {}{tail}", profiles.join(" · "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_parse_by_name_and_unknown_names_list_the_choices() {
        assert_eq!("fig4".parse::<Figure>().unwrap(), Figure::Fig4);
        assert!(Figure::ALL
            .iter()
            .all(|f| f.name().parse::<Figure>().unwrap() == *f));
        let e = "fig9".parse::<Figure>().unwrap_err().to_string();
        assert!(
            e.contains("fig9") && e.contains("fig3") && e.contains("all"),
            "{e}"
        );
    }

    #[test]
    fn a_figure_without_results_is_skipped_with_the_command_that_makes_them() {
        let tmp = tempfile::tempdir().unwrap();
        let mut sources = Sources::new(&tmp.path().join("results"));
        sources
            .overrides
            .insert("synthetic-1d".into(), "smoke".into());
        for figure in Figure::ALL {
            let e = draw(figure, &sources, &tmp.path().join("figures")).unwrap_err();
            assert!(e.is_skip(), "{figure}: {e}");
            let msg = e.to_string();
            assert!(
                msg.contains("skid run experiments/") && msg.contains("skid collect experiments/"),
                "{msg}"
            );
        }
        assert!(
            !tmp.path().join("figures").exists(),
            "nothing is written for a skipped figure"
        );
        let e = draw(Figure::Fig5, &sources, tmp.path())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`smoke`"),
            "an override names the spec it reads: {e}"
        );
    }
}
