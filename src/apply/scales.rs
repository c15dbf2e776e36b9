//! What a run's training data say about time, in the file's units: how long a
//! demonstration lasts (the streaming window), how long a skill lasts, and how
//! often the recordings were sampled. Generated data sets count in steps.

use super::TrainedRun;
use crate::evaluation::Segmentation;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales {
    /// Median duration of a training demonstration: the default window.
    pub demo: f64,
    /// Median duration of a segment the test model finds on the test set.
    pub skill: f64,
    /// Samples per time unit (1 for generated data sets: one per step).
    pub rate: f64,
    /// The time unit's name, for messages.
    pub unit: &'static str,
}

impl Scales {
    /// The scales of `run`, with `test` its test-set segmentations.
    pub fn of(run: &TrainedRun, test: &[Segmentation]) -> Self {
        let (demo, rate, unit) = match run.training_recordings() {
            Some(recs) => {
                let durations: Vec<f64> = recs
                    .iter()
                    .map(|r| r.times[r.times.len() - 1] - r.times[0])
                    .collect();
                let steps: Vec<f64> = recs
                    .iter()
                    .flat_map(|r| r.times.windows(2).map(|w| w[1] - w[0]))
                    .collect();
                // The cuts' median when the run trained on cuts of its recordings.
                let demo = run.data.demo_duration.unwrap_or_else(|| median(durations));
                (demo, 1.0 / median(steps), "time units of the file")
            }
            None => ((run.steps() - 1) as f64, 1.0, "steps"),
        };
        let fractions: Vec<f64> = test
            .iter()
            .flat_map(|s| s.segments.iter().map(|g| (g.1 - g.0) as f64))
            .collect();
        Self {
            demo,
            skill: median(fractions) * demo,
            rate,
            unit,
        }
    }
}

/// The median of `v` (the mean of the middle two for an even count); NaN if empty.
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(Vec::new()).is_nan());
    }
}
