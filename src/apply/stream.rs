//! Streaming over a recording longer than one demonstration (docs/apply.md,
//! "Long recordings"): segment a window of the recording, keep every segment but
//! the last (which may run past the window), start the next window at the last
//! kept boundary, and so on to the end, where the last window keeps all.
//!
//! A window ends at the slowest sample within a quarter window of its nominal
//! end: the model was trained on demonstrations that end at rest, and a window
//! cut mid-motion makes it explain a partial skill, which moves its other
//! boundaries too (docs/apply.md measures the difference).

/// A window of a recording, in its time units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    pub t0: f64,
    pub t1: f64,
    /// The window reaches the end of the recording: all its segments are kept.
    pub last: bool,
}

/// The next window from `t0` of a recording ending at `end`, `length` long,
/// ending at the slowest of the samples (`times`, `speed`) within a quarter
/// window of `t0 + length`. A remainder shorter than half a window is folded
/// into this one, so no window is stretched from a sliver (a window is
/// resampled to T steps whatever its length).
pub fn next_window(t0: f64, end: f64, length: f64, times: &[f64], speed: &[f64]) -> Window {
    if end - t0 <= 1.5 * length {
        return Window {
            t0,
            t1: end,
            last: true,
        };
    }
    let (lo, hi) = (t0 + 0.75 * length, t0 + 1.25 * length);
    let slowest = (0..times.len())
        .filter(|&j| times[j] >= lo && times[j] <= hi)
        .min_by(|&a, &b| speed[a].total_cmp(&speed[b]));
    Window {
        t0,
        t1: slowest.map_or(t0 + length, |j| times[j]),
        last: false,
    }
}

/// Speed of every sample (mean over dimensions of |Δx| / std, centred
/// differences), smoothed over `width` samples: where a window may end.
pub fn speed_profile(values: &[f64], dim: usize, std: &[f64], width: usize) -> Vec<f64> {
    let n = values.len() / dim;
    let raw: Vec<f64> = (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
            let span = (b - a).max(1) as f64;
            (0..dim)
                .map(|d| (values[b * dim + d] - values[a * dim + d]).abs() / std[d])
                .sum::<f64>()
                / (dim as f64 * span)
        })
        .collect();
    let h = width / 2;
    (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(h), (j + h + 1).min(n));
            raw[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Which segments of a window's segmentation stay (a count) and where the next
/// window starts. `ends` are the segments' end times, increasing. With a single
/// segment in a window that is not the last, that segment is kept (a skill longer
/// than the window is cut at the window's end, a failure mode docs/apply.md names).
pub fn keep(ends: &[f64], w: &Window) -> (usize, Option<f64>) {
    if w.last {
        return (ends.len(), None);
    }
    match ends.len() {
        0 => (0, Some(w.t1)),
        1 => (1, Some(ends[0].max(w.t0 + 0.5 * (w.t1 - w.t0)))),
        n => (n - 1, Some(ends[n - 2])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples at t = 0, 1, …, 100 with a constant speed but for a rest at `rest`.
    fn profile(rest: usize) -> (Vec<f64>, Vec<f64>) {
        let times: Vec<f64> = (0..=100).map(f64::from).collect();
        let speed = (0..=100)
            .map(|j| if j == rest { 0.1 } else { 1.0 })
            .collect();
        (times, speed)
    }

    fn window(t0: f64, end: f64, length: f64) -> Window {
        let (times, speed) = profile(1000);
        next_window(t0, end, length, &times, &speed)
    }

    #[test]
    fn a_short_remainder_joins_the_window_before_it() {
        assert_eq!(
            window(0.0, 14.0, 10.0),
            Window {
                t0: 0.0,
                t1: 14.0,
                last: true
            }
        );
        let w = window(0.0, 16.0, 10.0);
        assert_eq!(
            (w.t1, w.last),
            (8.0, false),
            "equal speeds: the first of the range"
        );
    }

    #[test]
    fn a_window_ends_at_the_slowest_sample_near_its_nominal_end() {
        let (times, speed) = profile(22);
        assert_eq!(next_window(0.0, 100.0, 20.0, &times, &speed).t1, 22.0);
        // A rest farther than a quarter window away is not taken.
        let (times, speed) = profile(30);
        assert_eq!(next_window(0.0, 100.0, 20.0, &times, &speed).t1, 15.0);
    }

    #[test]
    fn the_speed_profile_is_the_smoothed_mean_absolute_velocity_in_std_units() {
        let values = [0.0, 0.0, 2.0, 10.0, 4.0, 20.0, 6.0, 30.0];
        let v = speed_profile(&values, 2, &[2.0, 10.0], 1);
        assert_eq!(v, vec![1.0, 1.0, 1.0, 1.0]);
        // Raw speeds 0, 1.5, 1.5, 0, then a 3-sample moving average.
        let s = speed_profile(&[0.0, 0.0, 3.0, 3.0], 1, &[1.0], 3);
        assert_eq!(s, vec![0.75, 1.0, 1.0, 0.75]);
    }

    #[test]
    fn all_but_the_last_segment_stay_and_the_next_window_starts_at_the_last_kept_end() {
        let w = window(0.0, 100.0, 10.0);
        assert_eq!(keep(&[3.0, 6.0, 9.5], &w), (2, Some(6.0)));
        let last = window(95.0, 100.0, 10.0);
        assert_eq!(keep(&[97.0, 100.0], &last), (2, None));
    }

    #[test]
    fn a_window_of_one_segment_still_advances() {
        let w = window(0.0, 100.0, 10.0);
        assert_eq!(w.t1, 8.0);
        assert_eq!(keep(&[7.0], &w), (1, Some(7.0)));
        // A segment ending early cannot stall the stream: at least half a window.
        assert_eq!(keep(&[1.0], &w), (1, Some(4.0)));
        assert_eq!(keep(&[], &w), (0, Some(8.0)));
    }
}
