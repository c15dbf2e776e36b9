//! The mocap6 figure (issue 18; docs/mocap6.md): the 6 CMU exercise sequences
//! as coloured label bars, as the BP-AR-HMM papers draw them (Fox et al.,
//! AOAS 2014, Fig. 5): the true exercises above SKID's and each peer's labels,
//! each learned label coloured as the exercise it is matched to (one Hungarian
//! matching over all 6 sequences, `whole/metrics.json`), unmatched labels
//! grey; beside them SKID's library, each skill a heat map of its 12 channels
//! over its sub-trajectory. The runs drawn are each method's representative:
//! the highest `best.test_ll` (chosen without labels, as in Figs. 3 and 4).
//! The footer gives every method's whole-sequence scores over its seeds and
//! the published numbers (docs/mocap6.md, "Results").

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::data::{f64s, job_yaml, strings, JobFiles, SpecResults};
use super::style::{self, font, size, skill_color, text, Area, Plot, MUTED};
use super::{Figure, FigureError, Render, Slot, Sources};
use crate::data::recordings::load_csv;
use crate::data::resample::Recording;
use crate::tables;

/// SKID's runs and the peers' runs on mocap6.
pub const SLOTS: [Slot; 2] = [
    Slot {
        spec: "mocap6",
        title: "SKID",
        stand_in: false,
    },
    Slot {
        spec: "peers-mocap6",
        title: "peers",
        stand_in: false,
    },
];

/// The peers, in the order drawn.
const PEERS: [&str; 2] = ["velocity-minima", "ar-hmm"];

/// The exercises of `experiments/data/mocap6/SOURCE.md`, by their id.
pub const EXERCISES: [&str; 12] = [
    "ArmCircle",
    "Box",
    "Jog",
    "JumpJack",
    "KneeRaise",
    "SideBend",
    "SideReach",
    "Squat",
    "ToeTouchOneHand",
    "ToeTouchTwoHands",
    "Twist",
    "UpDown",
];

/// Per-frame accuracy of the published methods on the same 6 sequences
/// (1 − normalised Hamming distance after one-to-one matching).
pub const PUBLISHED: [(&str, &str); 2] = [
    ("BP-AR-HMM, Fox et al. 2014", "≈ 0.80 (best runs)"),
    (
        "sticky HDP-AR-HMM, Hughes et al. 2015",
        "0.70 / 0.66 / 0.51 (merge, birth+merge, Gibbs)",
    ),
];

/// Unmatched learned labels.
const UNMATCHED: RGBColor = RGBColor(190, 190, 190);

/// One method's labelling of the sequences and its scores over seeds.
struct Method {
    job: String,
    /// Learned label (from 0) → the exercise it is matched to.
    mapping: Vec<Option<usize>>,
    /// Per sequence (file order), the true exercise each frame's label is matched to.
    frames: BTreeMap<String, Vec<Option<usize>>>,
    /// (label accuracy, boundary F1, segments found) of every seed.
    seeds: Vec<(f64, f64, f64)>,
}

pub struct Mocap6 {
    recordings: Vec<Recording>,
    /// SKID first, then the peers; None where not yet run.
    methods: Vec<(String, Option<Method>)>,
    library: Option<JobFiles>,
    /// Per channel (mean, std) of the recordings, to colour the library.
    channels: Vec<(f64, f64)>,
    profiles: Vec<String>,
}

impl Mocap6 {
    pub fn load(sources: &Sources) -> Result<Self, FigureError> {
        let skid = sources.load(&SLOTS[0])?;
        let peers = sources.load(&SLOTS[1])?;
        if skid.is_none() && peers.is_none() {
            return Err(FigureError::NoResults {
                figure: Figure::Mocap6,
                spec: "mocap6`, `peers-mocap6".into(),
                results: sources.results.clone(),
                command: sources.make_command("mocap6"),
            });
        }
        let csv = Path::new("experiments/data/mocap6/mocap6.csv");
        let recordings: Vec<Recording> = load_csv(csv)
            .map_err(|e| FigureError::Read {
                path: csv.to_path_buf(),
                reason: e.to_string(),
                fix: "run from the repository's top folder".into(),
            })?
            .into_iter()
            .map(|l| l.recording)
            .collect();
        let mut methods = vec![(
            "SKID".to_string(),
            skid.as_ref()
                .map(|r| method(r, None, "SKID"))
                .transpose()?
                .flatten(),
        )];
        for p in PEERS {
            let m = peers
                .as_ref()
                .map(|r| method(r, Some(p), p))
                .transpose()?
                .flatten();
            methods.push((p.to_string(), m));
        }
        let library = match (&skid, &methods[0].1) {
            (Some(r), Some(m)) => Some(r.job(&m.job)?),
            _ => None,
        };
        // A peer fits to convergence: its "iterations" are EM or Lloyd steps,
        // not a training profile, so its runs are counted instead.
        let profiles = vec![
            match &skid {
                Some(r) => format!("{}: {}", sources.spec(&SLOTS[0]), r.profile()),
                None => format!("{}: not yet run", sources.spec(&SLOTS[0])),
            },
            match &peers {
                Some(r) => format!("{}: {} peer runs", sources.spec(&SLOTS[1]), r.n_runs()),
                None => format!("{}: not yet run", sources.spec(&SLOTS[1])),
            },
        ];
        Ok(Self {
            channels: channel_stats(&recordings),
            recordings,
            methods,
            library,
            profiles,
        })
    }
}

/// The representative run of `method` (all runs when None) and its scores.
/// None if the spec has no run of that method.
fn method(r: &SpecResults, only: Option<&str>, name: &str) -> Result<Option<Method>, FigureError> {
    let err = |reason: String| FigureError::NotDrawable {
        figure: Figure::Mocap6,
        reason,
    };
    let ids = r.job_ids()?;
    let keep: Vec<bool> = match only {
        Some(m) => methods(r, &ids)?.iter().map(|v| v == m).collect(),
        None => vec![true; ids.len()],
    };
    let col = |c: &str| f64s(&r.runs, c).map_err(|e| err(format!("runs.csv: `{c}`: {e}")));
    let (acc, f1, found, ll) = (
        col("whole.label_accuracy")?,
        col("whole.boundary_f1")?,
        col("whole.segments_found")?,
        col("best.test_ll")?,
    );
    let rows: Vec<usize> = (0..ids.len()).filter(|&i| keep[i]).collect();
    if rows.is_empty() {
        return Ok(None);
    }
    let best = rows
        .iter()
        .copied()
        .filter(|&i| ll[i].is_finite())
        .fold(None, |b: Option<usize>, i| match b {
            Some(j) if ll[j] >= ll[i] => Some(j),
            _ => Some(i),
        })
        .ok_or_else(|| err(format!("no {name} run has a finite best.test_ll")))?;
    let dir = r.dir.join(&ids[best]);
    let mapping = mapping(&dir)?;
    Ok(Some(Method {
        job: ids[best].clone(),
        frames: matched_frames(&dir, &mapping)?,
        mapping,
        seeds: rows.iter().map(|&i| (acc[i], f1[i], found[i])).collect(),
    }))
}

/// Each job's method: the sweep's `method` column, or (a spec of one method)
/// `config.method` of its `job.yaml`.
fn methods(r: &SpecResults, ids: &[String]) -> Result<Vec<String>, FigureError> {
    if let Ok(m) = strings(&r.runs, "method") {
        return Ok(m);
    }
    ids.iter()
        .map(|id| {
            job_yaml(&r.dir.join(id))
                .and_then(|v| v.pointer("/config/method")?.as_str().map(str::to_string))
                .ok_or_else(|| FigureError::NotDrawable {
                    figure: Figure::Mocap6,
                    reason: format!("job {id}: no `config.method` in its job.yaml"),
                })
        })
        .collect()
}

fn read_err(path: &Path, reason: String) -> FigureError {
    FigureError::Read {
        path: path.to_path_buf(),
        reason,
        fix: "the job has no whole-sequence outputs: rerun it with `skid run` (jobs from before issue 18 lack them)".into(),
    }
}

/// The matching of a job's learned labels (from 0) to exercises, `whole/metrics.json`.
fn mapping(dir: &Path) -> Result<Vec<Option<usize>>, FigureError> {
    let mpath = dir.join("whole/metrics.json");
    let text = std::fs::read_to_string(&mpath).map_err(|e| read_err(&mpath, e.to_string()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| read_err(&mpath, e.to_string()))?;
    let mapping: Vec<Option<usize>> = v["mapping"]
        .as_array()
        .ok_or_else(|| read_err(&mpath, "no `mapping`".into()))?
        .iter()
        .map(|m| m.as_u64().map(|m| m as usize))
        .collect();
    Ok(mapping)
}

/// `whole/labels.csv` of a job, each label replaced by the exercise `mapping` gives it.
fn matched_frames(
    dir: &Path,
    mapping: &[Option<usize>],
) -> Result<BTreeMap<String, Vec<Option<usize>>>, FigureError> {
    let lpath = dir.join("whole/labels.csv");
    let df = tables::read_csv(&lpath).map_err(|e| read_err(&lpath, format!("{e:#}")))?;
    let demos = strings(&df, "demo").map_err(|e| read_err(&lpath, e.to_string()))?;
    let skills = f64s(&df, "skill").map_err(|e| read_err(&lpath, e.to_string()))?;
    let mut out: BTreeMap<String, Vec<Option<usize>>> = BTreeMap::new();
    for (d, k) in demos.into_iter().zip(skills) {
        // labels.csv numbers skills from 1; the mapping from 0.
        let learned = k as usize - 1;
        out.entry(d)
            .or_default()
            .push(mapping.get(learned).copied().flatten());
    }
    Ok(out)
}

fn channel_stats(recs: &[Recording]) -> Vec<(f64, f64)> {
    let dim = recs.first().map_or(0, |r| r.dim);
    (0..dim)
        .map(|d| {
            let v: Vec<f64> = recs
                .iter()
                .flat_map(|r| r.values.iter().skip(d).step_by(dim).copied())
                .collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
            (mean, var.sqrt().max(1e-9))
        })
        .collect()
}

/// Median and interquartile range, as "0.52 [0.49, 0.55]".
fn median_iqr(mut v: Vec<f64>, digits: usize) -> String {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return "–".into();
    }
    v.sort_by(f64::total_cmp);
    let q = |p| style::quantile(&v, p);
    format!(
        "{:.digits$} [{:.digits$}, {:.digits$}]",
        q(0.5),
        q(0.25),
        q(0.75)
    )
}

impl Mocap6 {
    fn true_frames(&self, rec: &Recording) -> Vec<Option<usize>> {
        let truth = rec.truth.as_ref().expect("mocap6 has ground truth");
        rec.times
            .iter()
            .map(|&t| Some(truth.skills[truth.boundaries.iter().filter(|&&b| b <= t).count()]))
            .collect()
    }

    fn key<DB: DrawingBackend>(&self, area: &Area<DB>) -> Plot {
        let mut x = 16;
        let y = 22;
        for (k, name) in EXERCISES.iter().enumerate() {
            area.draw(&Rectangle::new(
                [(x, y - 9), (x + 22, y + 9)],
                skill_color(k).filled(),
            ))?;
            text(
                area,
                name,
                (x + 28, y),
                font(size::CAPTION),
                (HPos::Left, VPos::Center),
            )?;
            x += 34 + area.estimate_text_size(name, &font(size::CAPTION))?.0 as i32;
            if x > 1650 {
                x = 16;
            }
        }
        area.draw(&Rectangle::new(
            [(x, y - 9), (x + 22, y + 9)],
            UNMATCHED.filled(),
        ))?;
        text(
            area,
            "unmatched label",
            (x + 28, y),
            font(size::CAPTION),
            (HPos::Left, VPos::Center),
        )
    }

    /// Panel A: per sequence, the bars of the truth and of every method.
    fn bars<DB: DrawingBackend>(&self, area: &Area<DB>) -> Plot {
        style::panel_letter(area, "A")?;
        let (w, h) = area.dim_in_pixel();
        let label_w = 190i32;
        let longest = self
            .recordings
            .iter()
            .map(|r| r.times.len())
            .max()
            .unwrap_or(1);
        let px = (w as f64 - label_w as f64 - 20.0) / longest as f64;
        let rows = 1 + self.methods.len();
        let block = (h as i32 - 50) / self.recordings.len().max(1) as i32;
        let bar = ((block - 30) / rows as i32).min(24);
        for (i, rec) in self.recordings.iter().enumerate() {
            let top = 50 + i as i32 * block;
            text(
                area,
                &format!("sequence {} ({} frames)", rec.id, rec.times.len()),
                (label_w, top + 10),
                font(size::CAPTION).color(&MUTED),
                (HPos::Left, VPos::Center),
            )?;
            let mut lines: Vec<(String, Option<Vec<Option<usize>>>)> =
                vec![("true".into(), Some(self.true_frames(rec)))];
            for (name, m) in &self.methods {
                lines.push((
                    name.clone(),
                    m.as_ref().and_then(|m| m.frames.get(&rec.id).cloned()),
                ));
            }
            for (r, (name, frames)) in lines.iter().enumerate() {
                let y0 = top + 22 + r as i32 * bar;
                text(
                    area,
                    name,
                    (label_w - 10, y0 + bar / 2),
                    font(size::CAPTION),
                    (HPos::Right, VPos::Center),
                )?;
                let Some(frames) = frames else {
                    text(
                        area,
                        "not yet run",
                        (label_w + 6, y0 + bar / 2),
                        font(size::CAPTION).color(&MUTED),
                        (HPos::Left, VPos::Center),
                    )?;
                    continue;
                };
                for (j, f) in frames.iter().enumerate() {
                    let x0 = label_w + (j as f64 * px) as i32;
                    let x1 = label_w + ((j + 1) as f64 * px).ceil() as i32;
                    let c = f.map_or(UNMATCHED, skill_color);
                    area.draw(&Rectangle::new([(x0, y0), (x1, y0 + bar - 3)], c.filled()))?;
                }
            }
        }
        text(
            area,
            "Exercise labels per frame (10 frames/s): truth, then each method's matched labels",
            (40, 18),
            font(size::ROW),
            (HPos::Left, VPos::Center),
        )
    }

    /// Panel B: SKID's library, a heat map per skill (channels × sub-steps,
    /// each channel in standard deviations of the recordings).
    fn library<DB: DrawingBackend>(&self, area: &Area<DB>) -> Plot {
        style::panel_letter(area, "B")?;
        text(
            area,
            "SKID's library (representative run)",
            (40, 18),
            font(size::ROW),
            (HPos::Left, VPos::Center),
        )?;
        let Some(job) = &self.library else {
            return style::not_yet_run(
                &area.margin(60, 0, 0, 0),
                "SKID on mocap6",
                "skid run experiments/mocap6.yaml",
            );
        };
        let mapping = self.methods[0].1.as_ref().map(|m| &m.mapping);
        let lib = &job.library;
        let body = area.margin(50, 0, 0, 0);
        let cells = body.split_evenly((4, 3));
        for (k, cell) in cells.iter().enumerate().take(lib.skills()) {
            let name = match mapping {
                Some(map) => map
                    .get(k)
                    .copied()
                    .flatten()
                    .map_or("unmatched", |e| EXERCISES[e]),
                None => "",
            };
            let (cw, ch) = cell.dim_in_pixel();
            text(
                cell,
                &format!("skill {} → {name}", k + 1),
                (cw as i32 / 2, 12),
                font(size::CAPTION),
                (HPos::Center, VPos::Center),
            )?;
            let (x0, y0, x1, y1) = (8i32, 26i32, cw as i32 - 8, ch as i32 - 8);
            let (steps, dim) = (lib.steps, lib.dim);
            let (cx, cy) = (
                (x1 - x0) as f64 / steps as f64,
                (y1 - y0) as f64 / dim as f64,
            );
            for d in 0..dim {
                let (mean, std) = self.channels.get(d).copied().unwrap_or((0.0, 1.0));
                for j in 0..steps {
                    let z = (lib.point(k, j)[d] - mean) / std;
                    let c = style::colormap((z + 2.5) / 5.0);
                    let (a, b) = (
                        (x0 + (j as f64 * cx) as i32, y0 + (d as f64 * cy) as i32),
                        (
                            x0 + ((j + 1) as f64 * cx).ceil() as i32,
                            y0 + ((d + 1) as f64 * cy).ceil() as i32,
                        ),
                    );
                    cell.draw(&Rectangle::new([a, b], c.filled()))?;
                }
            }
        }
        Ok(())
    }

    fn footer<DB: DrawingBackend>(&self, area: &Area<DB>) -> Plot {
        let mut y = 16;
        let line = |s: &str, y: i32, muted: bool| {
            let f = font(size::CAPTION);
            text(
                area,
                s,
                (16, y),
                if muted { f.color(&MUTED) } else { f },
                (HPos::Left, VPos::Center),
            )
        };
        line(
            "Whole sequences, all 6 together: per-frame accuracy after one-to-one matching (1 − normalised Hamming distance), boundary F1 within ±5 frames, segments found (truth: 38); median [IQR] over seeds",
            y,
            false,
        )?;
        for (name, m) in &self.methods {
            y += 26;
            let s = match m {
                Some(m) => format!(
                    "{name} ({} seeds; drawn: {}): accuracy {} · F1 {} · segments {}",
                    m.seeds.len(),
                    &m.job[..8],
                    median_iqr(m.seeds.iter().map(|s| s.0).collect(), 2),
                    median_iqr(m.seeds.iter().map(|s| s.1).collect(), 2),
                    median_iqr(m.seeds.iter().map(|s| s.2).collect(), 0),
                ),
                None => format!("{name}: not yet run"),
            };
            line(&s, y, false)?;
        }
        for (who, acc) in PUBLISHED {
            y += 26;
            line(&format!("published: {who}: accuracy {acc}"), y, true)?;
        }
        let (_, h) = area.dim_in_pixel();
        let (_, bottom) = area.split_vertically(h - style::FOOT);
        style::caption_line(
            &bottom,
            &format!(
                "Drawn from {} · B: each channel's value in std of the recordings, −2.5 (dark) to 2.5 (yellow), rows = the 12 channels of mocap6.csv in file order",
                self.profiles.join(" · ")
            ),
        )
    }
}

impl Render for Mocap6 {
    fn render<DB: DrawingBackend>(&self, root: &Area<DB>) -> Plot {
        let (w, h) = root.dim_in_pixel();
        let (top, rest) = root.split_vertically(48);
        self.key(&top)?;
        let (body, foot) = rest.split_vertically(h - 48 - 230);
        let (a, b) = body.split_horizontally(w * 64 / 100);
        self.bars(&a)?;
        self.library(&b)?;
        self.footer(&foot)
    }

    fn missing(&self) -> Vec<String> {
        self.methods
            .iter()
            .filter(|(_, m)| m.is_none())
            .map(|(name, _)| format!("{name} on mocap6 not yet run"))
            .collect()
    }
}
