//! Real recordings from a CSV file in long layout (issue 5, item 3): one row per
//! sample, columns `demonstration id, time (or step), one per dimension`, and the
//! optional ground-truth columns `segment` and `skill`.
//!
//! Every problem is reported with its row (1-based line number; the header is
//! row 1) and column before anything is trained, so a bad file costs seconds,
//! not a run. Loading resamples each demonstration to T steps and, when asked,
//! augments it exactly as the stand-ins are augmented. The format is in
//! `docs/data.md`.

use std::fmt;
use std::path::Path;

use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::augment::Augmenter;
use super::cuts::{draw_cuts, median, CutsConfig};
use super::resample::{augmented, base_of, unaugmented, Base, Recording, TimedTruth};
use super::{stream_rng, DataConfig, Dataset};

/// Where the data come from when they are recorded, and how they are prepared.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvConfig {
    /// The CSV file, relative to the working directory.
    pub path: String,
    /// Fraction of the demonstrations held out as the test set (at least one is).
    #[serde(default = "default_test_fraction")]
    pub test_fraction: f64,
    /// Augmented training trajectories in total (each demonstration used equally
    /// often); absent: the training demonstrations as they are.
    #[serde(default)]
    pub train_trajectories: Option<usize>,
    /// Augmented test trajectories; absent: the test demonstrations as they are.
    #[serde(default)]
    pub test_trajectories: Option<usize>,
    /// Largest marginal std of the augmentation, in the file's units (the goals, and
    /// so d_min, are unknown for recordings).
    #[serde(default)]
    pub augmentation_std: f64,
    /// Random cuts of the recordings (issue 17, item 3; `src/data/cuts.rs`):
    /// training (and, with `test_count`, test) trajectories are windows of the
    /// recordings rather than whole ones. Left out of the serialised config while
    /// absent, so configs without cuts keep their job ids.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cuts: Option<CutsConfig>,
}

fn default_test_fraction() -> f64 {
    0.1
}

impl CsvConfig {
    pub fn new(path: &str) -> Self {
        Self {
            path: path.into(),
            test_fraction: default_test_fraction(),
            train_trajectories: None,
            test_trajectories: None,
            augmentation_std: 0.0,
            cuts: None,
        }
    }
}

/// A malformed CSV file: where, what, and how to fix it.
#[derive(Debug, Error, PartialEq)]
pub struct CsvError {
    pub file: String,
    /// 1-based line number; the header is row 1.
    pub row: Option<usize>,
    /// 1-based column number and the header's name for it.
    pub column: Option<(usize, String)>,
    pub problem: String,
    pub fix: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(r) = self.row {
            write!(f, ": row {r}")?;
        }
        if let Some((c, name)) = &self.column {
            write!(f, ", column {c} (`{name}`)")?;
        }
        write!(f, ": {}; {}", self.problem, self.fix)
    }
}

/// A demonstration read from a file, with the row where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    pub first_row: usize,
    pub recording: Recording,
}

/// Reads and checks the CSV file at `path`.
pub fn load_csv(path: &Path) -> Result<Vec<Loaded>, CsvError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| CsvError {
        file: file.clone(),
        row: None,
        column: None,
        problem: format!("cannot read it: {e}"),
        fix: "check the path (relative to the working directory) and that the file is UTF-8 text"
            .into(),
    })?;
    parse_csv(&text, &file)
}

/// The header's layout: which columns are dimensions and which hold ground truth.
struct Layout {
    names: Vec<String>,
    dims: Vec<usize>,
    segment: Option<usize>,
    skill: Option<usize>,
}

/// One parsed data row.
struct Row {
    line: usize,
    id: String,
    time: f64,
    values: Vec<Option<f64>>,
    segment: Option<usize>,
    skill: Option<usize>,
}

/// Parses CSV `text` (named `file` in errors) into checked demonstrations.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<Loaded>, CsvError> {
    let err = |row: Option<usize>, column: Option<(usize, String)>, problem: String, fix: &str| {
        CsvError {
            file: file.into(),
            row,
            column,
            problem,
            fix: fix.into(),
        }
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((header_row, header)) = lines.next() else {
        return Err(err(
            None,
            None,
            "the file is empty".into(),
            "write a header row such as `demo,t,x,y` and one row per sample",
        ));
    };
    let layout =
        parse_header(header).map_err(|(problem, fix)| err(Some(header_row), None, problem, fix))?;
    let mut rows = Vec::new();
    for (line, text) in lines {
        rows.push(
            parse_row(&layout, line, text).map_err(|(col, problem, fix)| {
                err(
                    Some(line),
                    col.map(|c| (c + 1, layout.names[c].clone())),
                    problem,
                    fix,
                )
            })?,
        );
    }
    if rows.is_empty() {
        return Err(err(
            Some(header_row),
            None,
            "the file has a header but no samples".into(),
            "add one row per sample below the header",
        ));
    }
    group(&layout, rows).map_err(|(row, col, problem, fix)| {
        err(
            Some(row),
            col.map(|c| (c + 1, layout.names[c].clone())),
            problem,
            fix,
        )
    })
}

type HeaderProblem = (String, &'static str);

fn parse_header(header: &str) -> Result<Layout, HeaderProblem> {
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    if names.len() == 1 {
        if let Some(d) = other_delimiter(header) {
            return Err((
                format!(
                    "the header is one column and contains {d}: the file is not comma-separated"
                ),
                "separate the columns with commas (`demo,t,x,y`)",
            ));
        }
    }
    if names.len() < 3 {
        return Err((
            format!("the header has {} column(s)", names.len()),
            "give a demonstration id, a time or step, and one column per dimension (`demo,t,x,y`)",
        ));
    }
    if let Some((i, n)) = names
        .iter()
        .enumerate()
        .find(|(i, n)| n.is_empty() || names[..*i].contains(n))
    {
        return Err((
            format!("column {} is named `{n}`, empty or already used", i + 1),
            "give every column a distinct name",
        ));
    }
    let find = |want: &str| {
        names
            .iter()
            .skip(2)
            .position(|n| n.eq_ignore_ascii_case(want))
            .map(|p| p + 2)
    };
    let (segment, skill) = (find("segment"), find("skill"));
    if segment.is_some() && skill.is_none() {
        return Err((
            "there is a `segment` column but no `skill` column".into(),
            "add a `skill` column (an integer id per segment), or drop `segment`",
        ));
    }
    let dims: Vec<usize> = (2..names.len())
        .filter(|c| Some(*c) != segment && Some(*c) != skill)
        .collect();
    if dims.is_empty() {
        return Err((
            "no dimension columns".into(),
            "add one column per dimension after the id and time columns",
        ));
    }
    Ok(Layout {
        names,
        dims,
        segment,
        skill,
    })
}

/// A delimiter other than a comma that `line` seems to use, quoted for a message.
fn other_delimiter(line: &str) -> Option<&'static str> {
    [(';', "`;`"), ('\t', "tabs"), ('|', "`|`")]
        .into_iter()
        .find(|(c, _)| line.contains(*c))
        .map(|(_, name)| name)
}

type RowProblem = (Option<usize>, String, &'static str);

fn parse_row(layout: &Layout, line: usize, text: &str) -> Result<Row, RowProblem> {
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    if fields.len() != layout.names.len() {
        let hint = other_delimiter(text).map_or(String::new(), |d| {
            format!(" (it contains {d}: a wrong delimiter?)")
        });
        return Err((
            None,
            format!(
                "the row has {} field(s), the header has {}{hint}",
                fields.len(),
                layout.names.len()
            ),
            "give every row one value per header column, separated by commas",
        ));
    }
    if fields[0].is_empty() {
        return Err((
            Some(0),
            "the demonstration id is empty".into(),
            "give every row the id of its demonstration",
        ));
    }
    let time =
        number(fields[1]).map_err(|p| (Some(1), p, "write the time or step as a finite number"))?;
    let mut values = Vec::with_capacity(layout.dims.len());
    for &c in &layout.dims {
        values.push(match fields[c] {
            "" => None,
            s => Some(number(s).map_err(|p| {
                (
                    Some(c),
                    p,
                    "write a finite decimal number, or drop the sample",
                )
            })?),
        });
    }
    let label = |c: Option<usize>| -> Result<Option<usize>, RowProblem> {
        c.map(|c| {
            fields[c].parse::<usize>().map_err(|_| {
                (
                    Some(c),
                    format!("`{}` is not an integer >= 0", fields[c]),
                    "label every row's segment and skill with integer ids >= 0",
                )
            })
        })
        .transpose()
    };
    Ok(Row {
        line,
        id: fields[0].to_string(),
        time,
        values,
        segment: label(layout.segment)?,
        skill: label(layout.skill)?,
    })
}

fn number(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("`{s}` is not a finite number (NaN or infinite)")),
        Err(_) if s.is_empty() => Err("the value is empty".into()),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

type GroupProblem = (usize, Option<usize>, String, &'static str);

/// Rows to demonstrations: contiguous ids, increasing times, complete dimensions,
/// at least two samples each.
fn group(layout: &Layout, rows: Vec<Row>) -> Result<Vec<Loaded>, GroupProblem> {
    let mut out: Vec<Loaded> = Vec::new();
    let mut start = 0;
    for i in 1..=rows.len() {
        if i < rows.len() && rows[i].id == rows[start].id {
            if rows[i].time <= rows[i - 1].time {
                return Err((
                    rows[i].line,
                    Some(1),
                    format!(
                        "time {} does not increase (row {} has {})",
                        rows[i].time,
                        rows[i - 1].line,
                        rows[i - 1].time
                    ),
                    "sort each demonstration's rows by strictly increasing time",
                ));
            }
            continue;
        }
        let demo = &rows[start..i];
        if let Some(prev) = out.iter().find(|l| l.recording.id == demo[0].id) {
            return Err((demo[0].line, Some(0), format!("demonstration `{}` continues here after other demonstrations (it started at row {})", demo[0].id, prev.first_row), "keep each demonstration's rows together"));
        }
        out.push(Loaded {
            first_row: demo[0].line,
            recording: demonstration(layout, demo)?,
        });
        start = i;
    }
    Ok(out)
}

fn demonstration(layout: &Layout, demo: &[Row]) -> Result<Recording, GroupProblem> {
    let first = &demo[0];
    if demo.len() < 2 {
        return Err((
            first.line,
            Some(0),
            format!("demonstration `{}` has only 1 sample", first.id),
            "give every demonstration at least 2 samples (a start and an end), or remove it",
        ));
    }
    check_dimensions(layout, demo)?;
    let dim = layout.dims.len();
    let values = demo
        .iter()
        .flat_map(|r| r.values.iter().map(|v| v.expect("checked complete")))
        .collect();
    let truth = match layout.skill {
        Some(col) => Some(segments(demo, col)?),
        None => None,
    };
    Ok(Recording {
        id: first.id.clone(),
        dim,
        times: demo.iter().map(|r| r.time).collect(),
        values,
        truth,
    })
}

/// A demonstration whose rows all leave the same dimension columns empty was
/// recorded with fewer dimensions; any other empty cell is a missing value.
fn check_dimensions(layout: &Layout, demo: &[Row]) -> Result<(), GroupProblem> {
    let missing = |r: &Row| -> Vec<usize> {
        r.values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_none())
            .map(|(k, _)| k)
            .collect()
    };
    let first = missing(&demo[0]);
    if !first.is_empty() && demo.iter().all(|r| missing(r) == first) {
        let has = layout.dims.len() - first.len();
        let col = layout.dims[first[0]];
        let problem = format!("demonstration `{}` has {has} dimension(s) but the file has {}: column `{}` is empty in all its rows (mixed dimensions)", demo[0].id, layout.dims.len(), layout.names[col]);
        return Err((demo[0].line, Some(col), problem, "record every demonstration with the same dimensions, or put demonstrations of other dimensions in their own file"));
    }
    for r in demo {
        if let Some(&k) = missing(r).first() {
            return Err((
                r.line,
                Some(layout.dims[k]),
                "the value is empty".into(),
                "fill in every dimension of every sample, or drop the sample",
            ));
        }
    }
    Ok(())
}

/// Ground truth from the label columns: a segment ends where the segment id (or,
/// without a segment column, the skill id) changes, half way between the two samples.
fn segments(demo: &[Row], skill_col: usize) -> Result<TimedTruth, GroupProblem> {
    let key = |r: &Row| r.segment.unwrap_or_else(|| r.skill.expect("skill column"));
    let mut truth = TimedTruth {
        goals: Vec::new(),
        boundaries: Vec::new(),
        skills: vec![demo[0].skill.expect("skill column")],
        rests: None,
    };
    for w in demo.windows(2) {
        let skill = w[1].skill.expect("skill column");
        if key(&w[1]) != key(&w[0]) {
            truth.boundaries.push(0.5 * (w[0].time + w[1].time));
            truth.skills.push(skill);
        } else if Some(skill) != w[0].skill {
            return Err((
                w[1].line,
                Some(skill_col),
                format!("skill {skill} changes inside segment {}", key(&w[1])),
                "give all rows of a segment the same skill id",
            ));
        }
    }
    Ok(truth)
}

/// Long-layout CSV of `recs` (columns `demo,t,<dims>`, and `segment,skill` when they
/// have ground truth), values with 6 decimals: the format [`parse_csv`] reads.
pub fn write_csv(recs: &[Recording], dim_names: &[&str]) -> String {
    let truth = recs.iter().all(|r| r.truth.is_some());
    let mut s = format!(
        "demo,t,{}{}\n",
        dim_names.join(","),
        if truth { ",segment,skill" } else { "" }
    );
    for r in recs {
        for (j, &t) in r.times.iter().enumerate() {
            s.push_str(&format!("{},{t:.6}", r.id));
            for x in &r.values[j * r.dim..(j + 1) * r.dim] {
                s.push_str(&format!(",{x:.6}"));
            }
            if let Some(gt) = r.truth.as_ref().filter(|_| truth) {
                let seg = gt.boundaries.iter().filter(|&&b| b <= t).count();
                s.push_str(&format!(",{seg},{}", gt.skills[seg]));
            }
            s.push('\n');
        }
    }
    s
}

const SPLIT: u64 = 31;
const AUGMENT_TRAIN: u64 = 32;
const AUGMENT_TEST: u64 = 33;
const CUT_TRAIN: u64 = 34;
const CUT_TEST: u64 = 35;

/// The data set of a CSV file: demonstrations split by the data seed, cut when the
/// config asks, resampled to T steps and augmented when the config asks.
/// The recordings a run trained on cuts of is scored on whole (issue 18,
/// `crate::apply::whole`): the test recordings, or every recording when
/// `test_fraction` is 0 (the test cuts then come from the training
/// recordings, as the HMM segmentation literature fits and scores the same
/// sequences). None without cuts or without ground truth in every recording.
pub fn whole_recordings(
    cfg: &DataConfig,
    csv: &CsvConfig,
) -> Result<Option<Vec<Recording>>, CsvError> {
    if csv.cuts.is_none() {
        return Ok(None);
    }
    let loaded = load_csv(Path::new(&csv.path))?;
    let (train_idx, test_idx) = split(loaded.len(), csv.test_fraction, cfg.seed);
    let idx = if test_idx.is_empty() {
        train_idx
    } else {
        test_idx
    };
    let recs: Vec<Recording> = idx.iter().map(|&i| loaded[i].recording.clone()).collect();
    Ok(recs.iter().all(|r| r.truth.is_some()).then_some(recs))
}

pub fn generate_csv(cfg: &DataConfig, csv: &CsvConfig) -> Result<Dataset, CsvError> {
    let loaded = load_csv(Path::new(&csv.path))?;
    let needed = if csv.test_fraction > 0.0 { 2 } else { 1 };
    if loaded.len() < needed {
        return Err(fail(
            csv,
            None,
            format!("the file holds {} demonstration(s)", loaded.len()),
            "give at least 2 demonstrations: one to train on and one to test".into(),
        ));
    }
    let (train_idx, test_idx) = split(loaded.len(), csv.test_fraction, cfg.seed);
    let (train, test, durations) = match &csv.cuts {
        None => {
            // Every demonstration is checked, in file order, before the split is used.
            let whole: Vec<Base> = loaded
                .iter()
                .map(|l| whole_base(cfg, csv, l))
                .collect::<Result<_, _>>()?;
            let take =
                |idx: &[usize]| -> Vec<Base> { idx.iter().map(|&i| whole[i].clone()).collect() };
            let durations = train_idx
                .iter()
                .map(|&i| duration(&loaded[i].recording))
                .collect();
            (take(&train_idx), take(&test_idx), durations)
        }
        Some(cuts) => {
            let pick =
                |idx: &[usize]| -> Vec<&Loaded> { idx.iter().map(|&i| &loaded[i]).collect() };
            cut_sets(cfg, csv, cuts, &pick(&train_idx), &pick(&test_idx))?
        }
    };
    let dim = loaded[0].recording.dim;
    let augmenter = Augmenter::with_max_std(cfg.steps, csv.augmentation_std);
    let prepare = |bases: &[Base], count: Option<usize>, domain: u64| match count {
        Some(n) => augmented(
            bases,
            n,
            dim,
            &augmenter,
            &mut stream_rng(cfg.seed, domain, 0),
        ),
        None => unaugmented(bases),
    };
    let skills: Vec<usize> = loaded
        .iter()
        .filter_map(|l| l.recording.truth.as_ref())
        .flat_map(|t| t.skills.iter().copied())
        .collect();
    let mut task_skills = skills.clone();
    task_skills.sort_unstable();
    task_skills.dedup();
    Ok(Dataset {
        name: cfg.name.clone(),
        dim,
        steps: cfg.steps,
        train: prepare(&train, csv.train_trajectories, AUGMENT_TRAIN),
        test: prepare(&test, csv.test_trajectories, AUGMENT_TEST),
        goal_positions: Vec::new(),
        true_skills: skills.iter().max().map_or(0, |m| m + 1),
        task_skills,
        demo_duration: median(&durations),
    })
}

/// An error about `csv`'s file at `row`.
fn fail(csv: &CsvConfig, row: Option<usize>, problem: String, fix: String) -> CsvError {
    CsvError {
        file: csv.path.clone(),
        row,
        column: None,
        problem,
        fix,
    }
}

/// A recording's time span.
fn duration(r: &Recording) -> f64 {
    r.times[r.times.len() - 1] - r.times[0]
}

/// A whole demonstration resampled to T steps, or why its segments do not fit.
fn whole_base(cfg: &DataConfig, csv: &CsvConfig, l: &Loaded) -> Result<Base, CsvError> {
    base_of(&l.recording, cfg.steps).map_err(|p| {
        fail(
            csv,
            Some(l.first_row),
            format!("demonstration `{}`: {p}", l.recording.id),
            format!(
                "merge or drop its shortest segment, or raise data.steps above {}",
                cfg.steps
            ),
        )
    })
}

/// Training bases, test bases, and the training cuts' durations.
type CutSets = (Vec<Base>, Vec<Base>, Vec<f64>);

/// (train, test) bases and the training cuts' durations: training cuts from the
/// training recordings; test cuts from the test recordings (from the training
/// recordings when none is held out), or without `test_count` the test
/// recordings whole.
fn cut_sets(
    cfg: &DataConfig,
    csv: &CsvConfig,
    cuts: &CutsConfig,
    train: &[&Loaded],
    test: &[&Loaded],
) -> Result<CutSets, CsvError> {
    let mut cut_from = train.to_vec();
    if cuts.test_count.is_some() {
        cut_from.extend(test.iter().copied());
    }
    let recs: Vec<&Recording> = cut_from.iter().map(|l| &l.recording).collect();
    cuts.check_fits(&recs)
        .map_err(|(i, problem, fix)| fail(csv, Some(cut_from[i].first_row), problem, fix))?;
    let draw = |from: &[&Loaded], count: usize, domain: u64| {
        let recs: Vec<&Recording> = from.iter().map(|l| &l.recording).collect();
        draw_cuts(
            cuts,
            &recs,
            count,
            cfg.steps,
            &mut stream_rng(cfg.seed, domain, 0),
        )
    };
    let train_cuts = draw(train, cuts.count, CUT_TRAIN);
    let durations = train_cuts.iter().map(|c| c.duration).collect();
    let test = match cuts.test_count {
        Some(n) => {
            let from = if test.is_empty() { train } else { test };
            draw(from, n, CUT_TEST)
                .into_iter()
                .map(|c| c.base)
                .collect()
        }
        None => test
            .iter()
            .map(|l| {
                whole_base(cfg, csv, l).map_err(|mut e| {
                    e.fix.push_str(
                        " (it is a held-out test recording: cuts.test_count cuts it too)",
                    );
                    e
                })
            })
            .collect::<Result<_, _>>()?,
    };
    let train = train_cuts.into_iter().map(|c| c.base).collect();
    Ok((train, test, durations))
}

/// (train, test) indices of n demonstrations: ceil(fraction · n) of them, at
/// least 1 and at most n − 1, drawn by the data seed, are held out; none for a
/// fraction of 0 (test cuts then come from the training recordings).
fn split(n: usize, fraction: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    if fraction == 0.0 {
        return ((0..n).collect(), Vec::new());
    }
    let held = ((fraction * n as f64).ceil() as usize).clamp(1, n - 1);
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut stream_rng(seed, SPLIT, 0));
    let mut test_idx = order[..held].to_vec();
    test_idx.sort_unstable();
    let train_idx = (0..n).filter(|i| !test_idx.contains(i)).collect();
    (train_idx, test_idx)
}
