//! Metrics of a segmentation of recordings with ground truth, in the file's
//! samples (docs/apply.md, "Metrics"): boundary F1 within a tolerance in samples,
//! per-sample label accuracy after a one-to-one Hungarian matching of learned to
//! true skills over all recordings together (= 1 − the normalised Hamming
//! distance of the HMM segmentation literature), and segment-count accuracy.
//! The definitions are those of `evaluation::metrics`, applied to samples.

use serde::{Deserialize, Serialize};

use super::segment::Segmented;
use crate::data::resample::{Recording, TimedTruth};
use crate::evaluation::metrics;

/// `metrics.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    pub demonstrations: usize,
    pub samples: usize,
    pub tolerance_samples: f64,
    pub boundary_f1: f64,
    pub boundary_precision: f64,
    pub boundary_recall: f64,
    /// Per-sample accuracy after matching; 1 − normalised Hamming distance.
    pub label_accuracy: f64,
    pub normalized_hamming_distance: f64,
    /// Fraction of demonstrations segmented into exactly their true number of segments.
    pub segment_count_accuracy: f64,
    pub segments_found: usize,
    pub segments_true: usize,
    /// For each learned skill, the true skill it is matched to (None: unmatched).
    pub mapping: Vec<Option<usize>>,
}

/// Scores `segmented` against the truth of `recs` (None if any recording has none).
pub fn score(
    recs: &[Recording],
    segmented: &[Segmented],
    skills: usize,
    tolerance: f64,
) -> Option<Scores> {
    let truths: Vec<&TimedTruth> = recs
        .iter()
        .map(|r| r.truth.as_ref())
        .collect::<Option<_>>()?;
    let pred_b: Vec<Vec<f64>> = recs
        .iter()
        .zip(segmented)
        .map(|(r, s)| {
            let n = s.segments.len();
            s.segments[..n - 1]
                .iter()
                .map(|g| sample_position(&r.times, g.end))
                .collect()
        })
        .collect();
    let true_b: Vec<Vec<usize>> = recs
        .iter()
        .zip(&truths)
        .map(|(r, t)| {
            t.boundaries
                .iter()
                .map(|&b| first_sample_after(&r.times, b))
                .collect()
        })
        .collect();
    let b = metrics::boundary_f1(&pred_b, &true_b, tolerance);
    let pred_l: Vec<Vec<usize>> = segmented.iter().map(Segmented::labels).collect();
    let true_l: Vec<Vec<usize>> = recs
        .iter()
        .zip(&truths)
        .map(|(r, t)| true_labels(&r.times, t))
        .collect();
    let n_true = true_l.iter().flatten().max().map_or(1, |m| m + 1);
    let labels = metrics::label_accuracy(&pred_l, &true_l, skills, n_true);
    let pred_n: Vec<usize> = segmented.iter().map(|s| s.segments.len()).collect();
    let true_n: Vec<usize> = truths.iter().map(|t| t.skills.len()).collect();
    Some(Scores {
        demonstrations: recs.len(),
        samples: pred_l.iter().map(Vec::len).sum(),
        tolerance_samples: tolerance,
        boundary_f1: b.f1,
        boundary_precision: b.precision,
        boundary_recall: b.recall,
        label_accuracy: labels.accuracy,
        normalized_hamming_distance: 1.0 - labels.accuracy,
        segment_count_accuracy: metrics::segment_count_accuracy(&pred_n, &true_n),
        segments_found: pred_n.iter().sum(),
        segments_true: true_n.iter().sum(),
        mapping: labels.mapping,
    })
}

/// The fractional sample index of time `t` (linear between samples).
pub fn sample_position(times: &[f64], t: f64) -> f64 {
    let j = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
    let (a, b) = (times[j - 1], times[j]);
    (j - 1) as f64 + ((t - a) / (b - a)).clamp(0.0, 1.0)
}

/// The index of the first sample at or after time `t`: where a true segment
/// whose boundary lies half way between two samples starts.
fn first_sample_after(times: &[f64], t: f64) -> usize {
    times.partition_point(|&x| x < t)
}

/// The true skill of every sample.
fn true_labels(times: &[f64], truth: &TimedTruth) -> Vec<usize> {
    times
        .iter()
        .map(|&t| truth.skills[truth.boundaries.iter().filter(|&&b| b <= t).count()])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_positions_interpolate_between_sample_times() {
        let times = [0.0, 0.1, 0.2, 0.3];
        assert!((sample_position(&times, 0.15) - 1.5).abs() < 1e-12);
        assert_eq!(sample_position(&times, 0.0), 0.0);
        assert!((sample_position(&times, 0.3) - 3.0).abs() < 1e-12);
        assert_eq!(first_sample_after(&times, 0.15), 2);
    }
}
