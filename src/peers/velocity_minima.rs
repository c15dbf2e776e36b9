//! `method: velocity-minima`: boundaries at minima of the smoothed speed, the
//! usual heuristic for goal-directed motion (a reach slows to rest at its goal,
//! e.g. Fod, Matarić and Jenkins 2002), then k-means over the segments
//! resampled to L points for the skill labels, k = S. Parameters and their
//! defaults: docs/peers.md, "Velocity minima".

use super::kmeans::{kmeans, nearest};
use super::{resample_cut, transition_matrix, Cut, CutFn, Fit, Series};
use crate::config::VelocityMinimaConfig;

/// Velocity at every step of a trajectory (T × D values): the central
/// difference, one-sided at both ends (T × D values).
pub fn velocity(x: &[f64], dim: usize) -> Vec<f64> {
    let steps = x.len() / dim;
    let at = |t: usize| &x[t * dim..(t + 1) * dim];
    (0..steps)
        .flat_map(|t| {
            let (a, b) = (t.saturating_sub(1), (t + 1).min(steps - 1));
            let span = (b - a).max(1) as f64;
            at(b).iter().zip(at(a)).map(move |(p, q)| (p - q) / span)
        })
        .collect()
}

/// Smoothed speed: the norm of the velocity after smoothing each dimension
/// with a Gaussian of std `sigma` steps. Smoothing the velocity, not the
/// speed, lets noise cancel instead of adding up in the norm.
pub fn smoothed_speed(x: &[f64], dim: usize, sigma: f64) -> Vec<f64> {
    let v = velocity(x, dim);
    let per_dim: Vec<Vec<f64>> = (0..dim)
        .map(|d| {
            smooth(
                &v.iter().skip(d).step_by(dim).copied().collect::<Vec<_>>(),
                sigma,
            )
        })
        .collect();
    (0..x.len() / dim)
        .map(|t| per_dim.iter().map(|c| c[t] * c[t]).sum::<f64>().sqrt())
        .collect()
}

/// `s` convolved with a Gaussian of std `sigma` steps (cut at 3 sigma, the
/// weights renormalised where the kernel leaves the trajectory); 0 = unchanged.
pub fn smooth(s: &[f64], sigma: f64) -> Vec<f64> {
    if sigma <= 0.0 {
        return s.to_vec();
    }
    let half = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-half..=half)
        .map(|j| (-0.5 * (j as f64 / sigma).powi(2)).exp())
        .collect();
    let n = s.len() as isize;
    (0..n)
        .map(|t| {
            let (mut sum, mut norm) = (0.0, 0.0);
            for (j, wj) in (-half..=half).zip(&w) {
                let u = t + j;
                if (0..n).contains(&u) {
                    sum += wj * s[u as usize];
                    norm += wj;
                }
            }
            sum / norm
        })
        .collect()
}

/// Interior local minima of `s` with their prominence. A flat run of equal
/// values lower than both neighbours is one minimum, at its middle. The
/// prominence of a minimum at value v is min(left, right) − v, where left
/// (right) is the highest value between it and the nearest lower value to the
/// left (right), or the trajectory's end (the peak prominence of −s).
pub fn minima(s: &[f64]) -> Vec<(usize, f64)> {
    let n = s.len();
    let mut out = Vec::new();
    let mut i = 1;
    while i + 1 < n {
        let mut j = i;
        while j + 1 < n && s[j + 1] == s[i] {
            j += 1;
        }
        if j + 1 < n && s[i - 1] > s[i] && s[j + 1] > s[i] {
            let v = s[i];
            let left = s[..i]
                .iter()
                .rev()
                .take_while(|&&u| u >= v)
                .fold(v, |m, &u| m.max(u));
            let right = s[j + 1..]
                .iter()
                .take_while(|&&u| u >= v)
                .fold(v, |m, &u| m.max(u));
            out.push(((i + j) / 2, left.min(right) - v));
        }
        i = j + 1;
    }
    out
}

/// Boundaries (steps) of one trajectory: the minima of its smoothed speed
/// ([`smoothed_speed`]) whose
/// prominence is at least `cfg.prominence` of the smoothed speed's range,
/// taken most prominent first, each at least `cfg.min_segment` steps from
/// both ends and from every boundary already taken. Sorted.
pub fn boundaries(x: &[f64], dim: usize, cfg: &VelocityMinimaConfig) -> Vec<usize> {
    let s = smoothed_speed(x, dim, cfg.smoothing);
    let steps = s.len();
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let floor = cfg.prominence * (hi - lo);
    let mut cands: Vec<(usize, f64)> = minima(&s)
        .into_iter()
        .filter(|m| m.1 > 0.0 && m.1 >= floor)
        .collect();
    cands.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let gap = cfg.min_segment;
    let mut kept: Vec<usize> = Vec::new();
    for (t, _) in cands {
        let clear = t >= gap && t + gap < steps && kept.iter().all(|&k| k.abs_diff(t) >= gap);
        if clear {
            kept.push(t);
        }
    }
    kept.sort_unstable();
    kept
}

/// Segments the fit trajectories at their speed minima and clusters their
/// segments (resampled to `sub_steps` points) into `skills` clusters; the
/// returned `cut` labels the segments of any trajectory with the nearest centroid.
pub fn fit(
    series: &Series,
    skills: usize,
    sub_steps: usize,
    cfg: &VelocityMinimaConfig,
    seed: u64,
) -> Fit {
    let dim = series.dim;
    let cut =
        |x: &Vec<f64>| -> Vec<Cut> { Cut::from_boundaries(&boundaries(x, dim, cfg), series.steps) };
    let train_cuts: Vec<Vec<Cut>> = series.train.iter().map(cut).collect();
    let points: Vec<Vec<f64>> = series
        .train
        .iter()
        .zip(&train_cuts)
        .flat_map(|(x, cuts)| cuts.iter().map(move |c| resample_cut(x, dim, c, sub_steps)))
        .collect();
    let km = kmeans(&points, skills, cfg.restarts, seed, 0);
    let mut labels = km.labels.iter();
    let train_cuts: Vec<Vec<Cut>> = train_cuts
        .into_iter()
        .map(|cuts| {
            cuts.into_iter()
                .map(|c| Cut {
                    label: *labels.next().expect("one label per segment"),
                    ..c
                })
                .collect()
        })
        .collect();
    let (centroids, cfg_owned) = (km.centroids.clone(), cfg.clone());
    let label_cuts: CutFn = Box::new(move |x: &[f64]| {
        let steps = x.len() / dim;
        Cut::from_boundaries(&boundaries(x, dim, &cfg_owned), steps)
            .into_iter()
            .map(|c| Cut {
                label: nearest(&centroids, &resample_cut(x, dim, &c, sub_steps)).0,
                ..c
            })
            .collect()
    });
    let conditioning = transition_matrix(&train_cuts, skills);
    let params = serde_json::json!({
        "method": "velocity-minima",
        "units": "standardised (see params.json standardizer)",
        "centroids": km.centroids,
        "inertia": km.inertia,
        "segments_clustered": points.len(),
    });
    Fit {
        cut: label_cuts,
        train_cuts,
        library: km.centroids,
        conditioning,
        params,
        restart_scores: km.restart_inertia.iter().map(|i| -i).collect(),
        chosen: km.chosen,
        iterations: km.iterations as u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> VelocityMinimaConfig {
        VelocityMinimaConfig::default()
    }

    #[test]
    fn minima_of_a_known_speed_profile_are_found_with_their_prominence() {
        // |sin| with zeros at 50, 100, 150 over 0..=200, plus a dip of depth
        // 0.02 at 75 (on the hump between 50 and 100) and a flat run 118..=122.
        let mut s: Vec<f64> = (0..=200)
            .map(|t| (std::f64::consts::PI * t as f64 / 50.0).sin().abs())
            .collect();
        s[75] -= 0.02;
        let m = minima(&s);
        let at: Vec<usize> = m.iter().map(|p| p.0).collect();
        assert_eq!(at, vec![50, 75, 100, 150]);
        assert!((m[0].1 - 1.0).abs() < 1e-3, "{m:?}");
        // The dip's prominence: up to its higher neighbour 74 (= 76), minus its value.
        assert!((m[1].1 - (s[74] - s[75])).abs() < 1e-12, "{m:?}");
        // A plateau counts once, at its middle.
        let mut flat = vec![3.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 3.0];
        assert_eq!(minima(&flat), vec![(4, 2.0)]);
        flat[0] = 1.0; // a trajectory end is never a minimum
        assert_eq!(minima(&flat[2..]), vec![]);
    }

    #[test]
    fn boundaries_keep_prominent_minima_apart_and_off_the_ends() {
        // Positions whose central-difference speed is the profile averaged
        // symmetrically about each step, so its minima stay at 50, 100, 150.
        let profile = |t: usize| (std::f64::consts::PI * t as f64 / 50.0).sin().abs() + 0.05;
        let mut x = vec![0.0];
        for t in 1..=200 {
            x.push(x[t - 1] + 0.5 * (profile(t) + profile(t - 1)));
        }
        // A shallow wobble at 75 (prominence far below 0.1 of the range) is rejected.
        x[75] -= 0.01;
        let b = boundaries(&x, 1, &cfg());
        assert_eq!(b, vec![50, 100, 150]);
        // With segments of at least 60 steps, 50 and 150 are too near the ends
        // and only 100 is left.
        let tight = VelocityMinimaConfig {
            min_segment: 60,
            ..cfg()
        };
        assert_eq!(boundaries(&x, 1, &tight), vec![100]);
    }

    #[test]
    fn min_jerk_reaches_are_cut_at_their_junctions() {
        // Three reaches 0 -> 1 -> -1 -> 0.5 of 60, 80 and 61 steps: speed is zero
        // exactly at the junctions 60 and 140.
        let reach = |a: f64, b: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let u = i as f64 / n as f64;
                    a + (b - a) * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5))
                })
                .collect()
        };
        let mut x = reach(0.0, 1.0, 60);
        x.extend(reach(1.0, -1.0, 80));
        x.extend(reach(-1.0, 0.5, 60));
        x.push(0.5);
        assert_eq!(x.len(), 201);
        let b = boundaries(&x, 1, &cfg());
        assert_eq!(b.len(), 2, "{b:?}");
        assert!(b[0].abs_diff(60) <= 1 && b[1].abs_diff(140) <= 1, "{b:?}");
    }
}
