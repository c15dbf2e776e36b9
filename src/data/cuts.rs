//! Random cuts of long recordings (issue 17, item 3): the paper's HRI recipe
//! (Sec. III, 2-D HRI: "1000 random cuts ... each trajectory consists of 2 to 5
//! of those locations") for recordings whose goal locations are unknown, so the
//! cut points are random times rather than goal visits.
//!
//! A cut draws its length uniformly from `length` (in the file's time units or in
//! samples, as `unit` says), then a recording with probability proportional to its
//! length, then a start uniformly among those that fit. The window is resampled to
//! T steps like a whole demonstration, and its ground truth is clipped to the
//! window ([`clip_truth`]). Everything is drawn from the data seed's streams, so
//! the cuts are a pure function of the config and the file.

use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::resample::{resample, step_of, Base, Recording, TimedTruth};
use super::GroundTruth;
use crate::config::ConfigError;

/// `cuts:` of a `kind: csv` source: how many random windows to cut, and how long.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutsConfig {
    /// Training cuts, drawn from the training recordings (the paper: 1,000).
    pub count: usize,
    /// Test cuts, drawn from the test recordings (from the training recordings
    /// when `test_fraction` is 0); absent: the test recordings are used whole.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test_count: Option<usize>,
    /// [lo, hi]: each cut's length is uniform in this range, in `unit`s.
    pub length: [f64; 2],
    /// What `length` counts.
    pub unit: CutUnit,
}

/// The unit of a cut's length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CutUnit {
    /// The units of the file's time column (seconds when `t` is in seconds;
    /// `seconds` is accepted as another name for it).
    #[serde(alias = "seconds")]
    Time,
    /// Samples (rows of the file): lengths are whole numbers >= 2.
    Samples,
}

impl CutUnit {
    fn name(self) -> &'static str {
        match self {
            Self::Time => "time units",
            Self::Samples => "samples",
        }
    }
}

fn bad(field: &str, value: impl std::fmt::Display, fix: &str) -> ConfigError {
    ConfigError {
        field: field.into(),
        value: value.to_string(),
        fix: fix.into(),
    }
}

impl CutsConfig {
    /// Checks the fields alone; [`CutsConfig::check_fits`] checks them against the file.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.count == 0 {
            return Err(bad(
                "data.source.cuts.count",
                0,
                "make at least 1 cut (the paper's HRI set uses 1000)",
            ));
        }
        if self.test_count == Some(0) {
            return Err(bad(
                "data.source.cuts.test_count",
                0,
                "make at least 1 test cut, or leave test_count out to test on whole recordings",
            ));
        }
        let [lo, hi] = self.length;
        let shown = format!("[{lo}, {hi}]");
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(bad(
                "data.source.cuts.length",
                shown,
                "need finite 0 < lo <= hi, e.g. [10, 20] with unit: time",
            ));
        }
        if self.unit == CutUnit::Samples && (lo.fract() != 0.0 || hi.fract() != 0.0 || lo < 2.0) {
            return Err(bad(
                "data.source.cuts.length",
                shown,
                "with unit: samples give whole numbers >= 2 (a cut holds at least 2 samples), e.g. [100, 200]",
            ));
        }
        Ok(())
    }

    /// Why the cuts cannot be taken from `recs`, if they cannot: the longest cut
    /// must fit in the shortest recording (the rule is simple and found before
    /// any work). The error holds the offending recording's index, the problem
    /// and the fix.
    pub fn check_fits(&self, recs: &[&Recording]) -> Result<(), (usize, String, String)> {
        let hi = self.length[1];
        let (i, shortest) = recs
            .iter()
            .map(|r| length_of(r, self.unit))
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("at least one recording");
        if hi > shortest {
            let unit = self.unit.name();
            return Err((
                i,
                format!(
                    "data.source.cuts.length: the longest cut ({hi} {unit}) is longer than demonstration `{}` ({shortest} {unit}), the shortest one cuts are taken from",
                    recs[i].id,
                ),
                format!("lower cuts.length's hi to at most {shortest}, or remove the short demonstration"),
            ));
        }
        Ok(())
    }
}

/// A recording's length in `unit`s: its time span, or its number of samples.
fn length_of(rec: &Recording, unit: CutUnit) -> f64 {
    match unit {
        CutUnit::Time => rec.times[rec.times.len() - 1] - rec.times[0],
        CutUnit::Samples => rec.times.len() as f64,
    }
}

/// A cut resampled to T steps, with its duration in the file's time units.
#[derive(Clone, Debug, PartialEq)]
pub struct Cut {
    pub base: Base,
    pub duration: f64,
    /// The recording it came from (index into the slice given) and its window.
    pub recording: usize,
    pub window: [f64; 2],
}

/// `count` random cuts of `recs` (each fits: [`CutsConfig::check_fits`]), T `steps` each.
pub fn draw_cuts(
    cfg: &CutsConfig,
    recs: &[&Recording],
    count: usize,
    steps: usize,
    rng: &mut Pcg64,
) -> Vec<Cut> {
    let weights: Vec<f64> = recs.iter().map(|r| length_of(r, cfg.unit)).collect();
    let total: f64 = weights.iter().sum();
    let mut values = Vec::new();
    (0..count)
        .map(|_| {
            let [lo, hi] = cfg.length;
            let length = match cfg.unit {
                CutUnit::Time => rng.gen_range(lo..=hi),
                CutUnit::Samples => rng.gen_range(lo as usize..=hi as usize) as f64,
            };
            let recording = pick(&weights, total, rng.gen_range(0.0..total));
            let rec = recs[recording];
            let window = match cfg.unit {
                CutUnit::Time => {
                    let t0 = rec.times[0];
                    let slack = (length_of(rec, CutUnit::Time) - length).max(0.0);
                    let start = t0 + rng.gen_range(0.0..=slack);
                    [start, start + length]
                }
                CutUnit::Samples => {
                    let n = length as usize;
                    let s = rng.gen_range(0..=rec.times.len() - n);
                    [rec.times[s], rec.times[s + n - 1]]
                }
            };
            resample(&rec.times, &rec.values, rec.dim, window, steps, &mut values);
            let truth = rec.truth.as_ref().map(|t| clip_truth(t, window, steps));
            Cut {
                base: Base {
                    values: values.clone(),
                    truth,
                },
                duration: window[1] - window[0],
                recording,
                window,
            }
        })
        .collect()
}

/// The index whose cumulative weight first exceeds `x` (x in [0, total)).
fn pick(weights: &[f64], total: f64, x: f64) -> usize {
    let mut acc = 0.0;
    for (i, w) in weights.iter().enumerate() {
        acc += w;
        if x < acc {
            return i;
        }
    }
    debug_assert!(x < total);
    weights.len() - 1
}

/// `truth` of the window [t0, t1] resampled to T `steps`: the segments that
/// overlap the window, each boundary at its nearest step. A segment left with no
/// step of its own (a sliver at an edge, or one shorter than a step) is dropped,
/// so the boundaries are distinct steps strictly inside (0, T − 1), as a whole
/// demonstration's must be; it never fails, unlike a whole demonstration's.
pub fn clip_truth(truth: &TimedTruth, window: [f64; 2], steps: usize) -> GroundTruth {
    let [t0, t1] = window;
    // Segment k runs from boundary k − 1 to boundary k; the first overlapping one
    // is the one t0 lies in.
    let first = truth.boundaries.iter().filter(|&&b| b <= t0).count();
    let mut skills = vec![truth.skills[first]];
    let mut boundaries: Vec<usize> = Vec::new();
    for (k, &b) in truth.boundaries.iter().enumerate().skip(first) {
        if b >= t1 {
            break;
        }
        let step = step_of(b, window, steps);
        let next = truth.skills[k + 1];
        if step >= steps - 1 {
            // The segment after b has less than half a step in the window.
            break;
        }
        if step == 0 || boundaries.last() == Some(&step) {
            // The segment before b has no step of its own: b's successor replaces it.
            *skills.last_mut().expect("one skill at least") = next;
        } else {
            boundaries.push(step);
            skills.push(next);
        }
    }
    GroundTruth {
        goals: Vec::new(),
        boundaries,
        skills,
        rests: None,
    }
}

/// The median of `xs` (the mean of the two middle values for an even count);
/// `None` when empty.
pub fn median(xs: &[f64]) -> Option<f64> {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::stream_rng;

    /// A 1-D ramp x = t sampled every 0.1 from 0 to `end`, labelled with skill
    /// (k mod 3) for segment k, segments changing every `every` time units.
    fn ramp(id: &str, end: f64, every: f64) -> Recording {
        let n = (end / 0.1).round() as usize + 1;
        let times: Vec<f64> = (0..n).map(|j| j as f64 * 0.1).collect();
        let segments = (end / every).ceil() as usize;
        let boundaries: Vec<f64> = (1..segments).map(|k| k as f64 * every - 0.05).collect();
        Recording {
            id: id.into(),
            dim: 1,
            values: times.clone(),
            truth: Some(TimedTruth {
                goals: Vec::new(),
                skills: (0..segments).map(|k| k % 3).collect(),
                boundaries,
                rests: None,
            }),
            times,
        }
    }

    fn cuts(unit: CutUnit, length: [f64; 2]) -> CutsConfig {
        CutsConfig {
            count: 200,
            test_count: None,
            length,
            unit,
        }
    }

    /// The skill of the original recording at time `t`.
    fn skill_at(truth: &TimedTruth, t: f64) -> usize {
        truth.skills[truth.boundaries.iter().filter(|&&b| b <= t).count()]
    }

    /// The skill of a cut's ground truth at step `s`.
    fn skill_of_step(gt: &GroundTruth, s: usize) -> usize {
        gt.skills[gt.boundaries.iter().filter(|&&b| b <= s).count()]
    }

    #[test]
    fn cut_lengths_stay_within_bounds_in_both_units() {
        let (a, b) = (ramp("a", 30.0, 4.0), ramp("b", 12.0, 3.0));
        let recs = [&a, &b];
        let time = cuts(CutUnit::Time, [5.0, 8.0]);
        let drawn = draw_cuts(&time, &recs, 200, 50, &mut stream_rng(1, 34, 0));
        for c in &drawn {
            assert!((5.0..=8.0).contains(&c.duration), "{}", c.duration);
            let rec = recs[c.recording];
            assert!(c.window[0] >= rec.times[0] && c.window[1] <= *rec.times.last().unwrap());
            // x = t: the resampled cut runs from its window's start to its end.
            assert!((c.base.values[0] - c.window[0]).abs() < 1e-9);
            assert!((c.base.values[49] - c.window[1]).abs() < 1e-9);
        }
        let lengths: Vec<f64> = drawn.iter().map(|c| c.duration).collect();
        assert!(lengths.iter().any(|&l| l < 5.5) && lengths.iter().any(|&l| l > 7.5));
        // Recordings are drawn in proportion to their length (30 vs 12).
        let from_a = drawn.iter().filter(|c| c.recording == 0).count();
        assert!((120..=170).contains(&from_a), "{from_a} of 200 from a");
        let samples = cuts(CutUnit::Samples, [20.0, 40.0]);
        for c in draw_cuts(&samples, &recs, 200, 50, &mut stream_rng(1, 34, 0)) {
            // n samples span (n − 1) · 0.1.
            let n = (c.duration / 0.1).round() as usize + 1;
            assert!((20..=40).contains(&n), "{n} samples");
            assert!((c.window[0] / 0.1 - (c.window[0] / 0.1).round()).abs() < 1e-9);
        }
    }

    #[test]
    fn truth_is_clipped_to_the_window() {
        let rec = ramp("a", 30.0, 4.0);
        let truth = rec.truth.as_ref().unwrap();
        // Window [2.52, 10.52]: segment 0 (ends 3.95), 1 (to 7.95), 2 (to 11.95).
        let gt = clip_truth(truth, [2.52, 10.52], 81);
        assert_eq!(gt.skills, vec![0, 1, 2]);
        // Boundaries 3.95 and 7.95 at steps (t − 2.52) · 10 = 14.3 → 14 and 54.3 → 54.
        assert_eq!(gt.boundaries, vec![14, 54]);
        // Inside one segment: one skill, no boundary.
        let gt = clip_truth(truth, [4.5, 7.5], 31);
        assert_eq!((gt.skills, gt.boundaries), (vec![1], vec![]));
        // A sliver of 0.02 at either edge has no step of its own and is dropped.
        let gt = clip_truth(truth, [3.93, 7.97], 41);
        assert_eq!(
            (gt.skills.clone(), gt.boundaries.clone()),
            (vec![1], vec![])
        );
        // A window that starts on the last segment: the final skill.
        let gt = clip_truth(truth, [28.5, 29.5], 11);
        assert_eq!(gt.skills, vec![skill_at(truth, 29.0)]);
    }

    #[test]
    fn every_step_of_a_cut_carries_the_recordings_label() {
        let (a, b) = (ramp("a", 30.0, 1.3), ramp("b", 20.0, 0.7));
        let recs = [&a, &b];
        let steps = 60;
        for c in draw_cuts(
            &cuts(CutUnit::Time, [2.0, 9.0]),
            &recs,
            300,
            steps,
            &mut stream_rng(7, 34, 0),
        ) {
            let gt = c.base.truth.as_ref().unwrap();
            assert!(gt.boundaries.iter().all(|&s| s > 0 && s < steps - 1));
            assert!(gt.boundaries.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(gt.skills.len(), gt.boundaries.len() + 1);
            let truth = recs[c.recording].truth.as_ref().unwrap();
            let [t0, t1] = c.window;
            let dt = (t1 - t0) / (steps - 1) as f64;
            for s in 0..steps {
                let t = t0 + dt * s as f64;
                let near = truth.boundaries.iter().any(|&b| (b - t).abs() <= dt);
                if !near {
                    assert_eq!(
                        skill_of_step(gt, s),
                        skill_at(truth, t),
                        "step {s} of {c:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn cuts_are_a_pure_function_of_the_seed() {
        let (a, b) = (ramp("a", 30.0, 4.0), ramp("b", 12.0, 3.0));
        let recs = [&a, &b];
        let cfg = cuts(CutUnit::Time, [3.0, 9.0]);
        let draw = |seed| draw_cuts(&cfg, &recs, 50, 40, &mut stream_rng(seed, 34, 0));
        assert_eq!(draw(3), draw(3));
        assert_ne!(draw(3), draw(4));
    }

    #[test]
    fn bad_lengths_and_counts_are_named() {
        let field = |c: CutsConfig| c.validate().err().map(|e| e.field);
        let ok = cuts(CutUnit::Time, [1.0, 2.0]);
        assert_eq!(field(ok.clone()), None);
        for length in [[2.0, 1.0], [0.0, 1.0], [-1.0, 1.0], [1.0, f64::INFINITY]] {
            assert_eq!(
                field(CutsConfig {
                    length,
                    ..ok.clone()
                })
                .as_deref(),
                Some("data.source.cuts.length"),
                "{length:?}"
            );
        }
        let samples = cuts(CutUnit::Samples, [10.5, 20.0]);
        assert_eq!(field(samples).as_deref(), Some("data.source.cuts.length"));
        assert_eq!(field(cuts(CutUnit::Samples, [10.0, 20.0])), None);
        assert_eq!(
            field(CutsConfig {
                count: 0,
                ..ok.clone()
            })
            .as_deref(),
            Some("data.source.cuts.count")
        );
        assert_eq!(
            field(CutsConfig {
                test_count: Some(0),
                ..ok
            })
            .as_deref(),
            Some("data.source.cuts.test_count")
        );
    }

    #[test]
    fn a_cut_longer_than_the_shortest_recording_is_refused() {
        let (a, b) = (ramp("a", 30.0, 4.0), ramp("b", 12.0, 3.0));
        let (i, problem, fix) = cuts(CutUnit::Time, [5.0, 12.5])
            .check_fits(&[&a, &b])
            .unwrap_err();
        assert_eq!(i, 1);
        assert!(
            problem.contains("demonstration `b` (12 time units)"),
            "{problem}"
        );
        assert!(
            fix.contains("lower cuts.length's hi to at most 12"),
            "{fix}"
        );
        assert!(cuts(CutUnit::Time, [5.0, 12.0])
            .check_fits(&[&a, &b])
            .is_ok());
        // b has 121 samples.
        assert!(cuts(CutUnit::Samples, [5.0, 122.0])
            .check_fits(&[&a, &b])
            .is_err());
        assert!(cuts(CutUnit::Samples, [5.0, 121.0])
            .check_fits(&[&a, &b])
            .is_ok());
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }
}
