//! From timed recordings to the model's input: a time window resampled to T steps
//! ("Trajectories are normalized to 200 steps", paper Sec. III-A), the ground-truth
//! boundary times turned into steps, and augmented copies (Eq. augmentation).
//!
//! The stand-ins and the CSV loader share this path, so a recording read from a file
//! is prepared exactly as a simulated one.

use rand_pcg::Pcg64;

use super::augment::Augmenter;
use super::{GroundTruth, Trajectory};

/// A demonstration as a tracker records it: samples at increasing times.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The demonstration id (the CSV's first column).
    pub id: String,
    pub dim: usize,
    /// Sample times, strictly increasing.
    pub times: Vec<f64>,
    /// `values[j * dim + d]`, raw units.
    pub values: Vec<f64>,
    pub truth: Option<TimedTruth>,
}

/// Ground truth in time rather than steps.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedTruth {
    /// Goal index sequence (n + 1 entries), or empty when the goals are unknown.
    pub goals: Vec<usize>,
    /// Times of the n − 1 internal boundaries, increasing.
    pub boundaries: Vec<f64>,
    /// Skill id of each of the n segments.
    pub skills: Vec<usize>,
    /// Per internal boundary, the rest around it `[start, end]` in time, where
    /// known (see [`GroundTruth::rests`]).
    pub rests: Option<Vec<[f64; 2]>>,
}

/// A recording resampled to T steps: the base that augmented copies disturb.
#[derive(Clone, Debug, PartialEq)]
pub struct Base {
    pub values: Vec<f64>,
    pub truth: Option<GroundTruth>,
}

/// The step (0 ..= T − 1) nearest time `t` of the window [t0, t1].
pub fn step_of(t: f64, [t0, t1]: [f64; 2], steps: usize) -> usize {
    let f = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    (f * (steps - 1) as f64).round() as usize
}

/// Samples the piecewise-linear recording (`times`, `values`) at T evenly spaced
/// times from t0 to t1 (inside the recorded span) into `out` (T · dim values).
pub fn resample(
    times: &[f64],
    values: &[f64],
    dim: usize,
    [t0, t1]: [f64; 2],
    steps: usize,
    out: &mut Vec<f64>,
) {
    out.clear();
    let mut j = 0;
    for s in 0..steps {
        let t = t0 + (t1 - t0) * s as f64 / (steps - 1) as f64;
        while j + 2 < times.len() && times[j + 1] <= t {
            j += 1;
        }
        let w = ((t - times[j]) / (times[j + 1] - times[j])).clamp(0.0, 1.0);
        let (a, b) = (
            &values[j * dim..(j + 1) * dim],
            &values[(j + 1) * dim..(j + 2) * dim],
        );
        out.extend(a.iter().zip(b).map(|(x, y)| x + (y - x) * w));
    }
}

/// `truth` of the window [t0, t1] in steps, or why it cannot be: the internal
/// boundaries must be distinct steps strictly inside (0, T − 1).
pub fn truth_in_steps(
    truth: &TimedTruth,
    window: [f64; 2],
    steps: usize,
) -> Result<GroundTruth, String> {
    let boundaries: Vec<usize> = truth
        .boundaries
        .iter()
        .map(|&t| step_of(t, window, steps))
        .collect();
    let inside = boundaries.iter().all(|&b| b > 0 && b < steps - 1);
    if !inside || boundaries.windows(2).any(|w| w[0] >= w[1]) {
        return Err(format!(
            "its segments fall on steps {boundaries:?} of {steps}: a segment shorter than one step after resampling"
        ));
    }
    // A rest is stretched to the steps nearest its ends; clamped so that it
    // holds its boundary whatever the rounding.
    let rests = truth.rests.as_ref().map(|rs| {
        rs.iter()
            .zip(&boundaries)
            .map(|(&[s, e], &b)| {
                [
                    step_of(s, window, steps).min(b),
                    step_of(e, window, steps).max(b),
                ]
            })
            .collect()
    });
    Ok(GroundTruth {
        goals: truth.goals.clone(),
        boundaries,
        skills: truth.skills.clone(),
        rests,
    })
}

/// A whole recording resampled to T steps, with its ground truth in steps.
pub fn base_of(rec: &Recording, steps: usize) -> Result<Base, String> {
    let window = [
        rec.times[0],
        *rec.times.last().expect("two samples at least"),
    ];
    let mut values = Vec::with_capacity(steps * rec.dim);
    resample(&rec.times, &rec.values, rec.dim, window, steps, &mut values);
    let truth = rec
        .truth
        .as_ref()
        .map(|t| truth_in_steps(t, window, steps))
        .transpose()?;
    Ok(Base { values, truth })
}

/// `count` trajectories, trajectory i being base i mod (number of bases) plus its own
/// draw of eps; every base is used equally often (± 1).
pub fn augmented(
    bases: &[Base],
    count: usize,
    dim: usize,
    augmenter: &Augmenter,
    rng: &mut Pcg64,
) -> Vec<Trajectory> {
    let mut buf = Vec::new();
    (0..count)
        .map(|i| {
            let base = &bases[i % bases.len()];
            buf.clear();
            buf.extend_from_slice(&base.values);
            augmenter.add_noise(rng, dim, &mut buf);
            Trajectory {
                values: buf.iter().map(|&v| v as f32).collect(),
                truth: base.truth.clone(),
            }
        })
        .collect()
}

/// The bases themselves as trajectories (no augmentation).
pub fn unaugmented(bases: &[Base]) -> Vec<Trajectory> {
    bases
        .iter()
        .map(|b| Trajectory {
            values: b.values.iter().map(|&v| v as f32).collect(),
            truth: b.truth.clone(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_interpolates_linearly_and_hits_both_ends() {
        let times = [0.0, 1.0, 3.0];
        let values = [0.0, 10.0, 2.0, 20.0, 6.0, 40.0];
        let mut out = Vec::new();
        resample(&times, &values, 2, [0.0, 3.0], 7, &mut out);
        // Steps at t = 0, 0.5, ..., 3.
        assert_eq!(out.len(), 14);
        assert_eq!(&out[..2], &[0.0, 10.0]);
        assert_eq!(&out[2..4], &[1.0, 15.0]);
        assert_eq!(&out[4..6], &[2.0, 20.0]);
        assert_eq!(&out[12..], &[6.0, 40.0]);
        resample(&times, &values, 2, [0.5, 2.0], 2, &mut out);
        assert_eq!(out, vec![1.0, 15.0, 4.0, 30.0]);
    }

    #[test]
    fn boundaries_become_steps_or_an_explanation() {
        let truth = TimedTruth {
            goals: vec![],
            boundaries: vec![1.0, 2.0],
            skills: vec![0, 1, 2],
            rests: Some(vec![[0.9, 1.2], [1.95, 2.0]]),
        };
        let gt = truth_in_steps(&truth, [0.0, 3.0], 301).unwrap();
        assert_eq!(gt.boundaries, vec![100, 200]);
        assert_eq!(gt.rests, Some(vec![[90, 120], [195, 200]]));
        let squeezed = TimedTruth {
            boundaries: vec![1.0, 1.001],
            ..truth
        };
        assert!(truth_in_steps(&squeezed, [0.0, 3.0], 301)
            .unwrap_err()
            .contains("shorter than one step"));
    }
}
