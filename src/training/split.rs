//! `train.revive_split` (issue 19, teaching; docs/model.md, "Directed
//! splits"). Not in the paper.
//!
//! A revived slot starts as an exact copy of its source, and the encoder then
//! gives both the same logit for every window: only the Gumbel noise sends a
//! segment to one or the other, so the two part slowly, and on teaching a
//! check 1,000 iterations later finds the copy redundant and frees it again.
//! The split of LBG vector quantisation and of bisecting k-means parts them
//! at once: the source's segment windows are split in two (2-means in the
//! window space, started from the source's decoded skill and the window it
//! fits worst), and the copy's logit is tilted toward the far cluster, the
//! one the source's skill does not draw. With `h` the encoder's last hidden
//! layer and `u` the difference of the two clusters' mean `h`, the copy gains
//! `beta u · (h − mid)`: +gap at the far cluster's mean, −gap at the near one's.

/// Lloyd iterations of the 2-means (the clusters settle in a few).
const ROUNDS: usize = 10;

/// Per window: whether it belongs to the cluster far from `skill` (2-means
/// over squared distance, centres started at `skill` and at the window
/// farthest from it; ties go to the near cluster). Deterministic.
pub fn far_cluster(windows: &[Vec<f32>], skill: &[f32]) -> Vec<bool> {
    let d = |w: &[f32], c: &[f64]| -> f64 {
        w.iter().zip(c).map(|(x, y)| (*x as f64 - y).powi(2)).sum()
    };
    let mut near: Vec<f64> = skill.iter().map(|&v| v as f64).collect();
    let Some(worst) = (0..windows.len()).max_by(|&i, &j| {
        d(&windows[i], &near)
            .total_cmp(&d(&windows[j], &near))
            .then(j.cmp(&i))
    }) else {
        return Vec::new();
    };
    let mut far: Vec<f64> = windows[worst].iter().map(|&v| v as f64).collect();
    let mut member = vec![false; windows.len()];
    for _ in 0..ROUNDS {
        member = windows.iter().map(|w| d(w, &far) < d(w, &near)).collect();
        let mean = |pick: bool| mean_of(windows, &member, pick);
        match (mean(false), mean(true)) {
            (Some(n), Some(f)) => (near, far) = (n, f),
            _ => break,
        }
    }
    member
}

/// Mean of the `rows` whose `member` is `pick`, none if there are none.
fn mean_of(rows: &[Vec<f32>], member: &[bool], pick: bool) -> Option<Vec<f64>> {
    let picked: Vec<&Vec<f32>> = rows
        .iter()
        .zip(member)
        .filter(|(_, &m)| m == pick)
        .map(|(r, _)| r)
        .collect();
    let first = picked.first()?;
    let mut sum = vec![0.0; first.len()];
    for r in &picked {
        sum.iter_mut()
            .zip(r.iter())
            .for_each(|(s, &v)| *s += v as f64);
    }
    Some(sum.into_iter().map(|s| s / picked.len() as f64).collect())
}

/// The tilt of the copy's logit, (per hidden unit, bias): `beta u` and
/// `−beta u · mid` with `beta = 2 gap / |u|²`, so the copy's logit exceeds
/// the source's by `gap` at the far cluster's mean hidden layer and falls
/// short by `gap` at the near one's. None if either cluster is empty or
/// their means coincide.
pub fn tilt(hidden: &[Vec<f32>], far: &[bool], gap: f64) -> Option<(Vec<f32>, f32)> {
    let (near, far) = (mean_of(hidden, far, false)?, mean_of(hidden, far, true)?);
    let u: Vec<f64> = far.iter().zip(&near).map(|(f, n)| f - n).collect();
    let norm2: f64 = u.iter().map(|v| v * v).sum();
    if norm2 == 0.0 {
        return None;
    }
    let beta = 2.0 * gap / norm2;
    let mid_dot: f64 = u
        .iter()
        .zip(far.iter().zip(&near))
        .map(|(u, (f, n))| u * (f + n) / 2.0)
        .sum();
    let dw = u.iter().map(|v| (beta * v) as f32).collect();
    Some((dw, (-beta * mid_dot) as f32))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two clusters along the first coordinate; the skill sits on the near one.
    fn windows() -> Vec<Vec<f32>> {
        let mut w: Vec<Vec<f32>> = (0..6).map(|i| vec![0.1 * i as f32, 0.0]).collect();
        w.extend((0..3).map(|i| vec![5.0 + 0.1 * i as f32, 1.0]));
        w
    }

    #[test]
    fn the_far_cluster_is_the_one_the_skill_does_not_draw() {
        let member = far_cluster(&windows(), &[0.2, 0.0]);
        assert_eq!(member, [vec![false; 6], vec![true; 3]].concat());
        // A skill between them still splits the two groups (started from the worst window).
        let member = far_cluster(&windows(), &[2.4, 0.5]);
        assert_eq!(member, [vec![false; 6], vec![true; 3]].concat());
        assert!(far_cluster(&[], &[0.0, 0.0]).is_empty());
    }

    #[test]
    fn the_tilt_is_plus_and_minus_the_gap_at_the_cluster_means() {
        let hidden = windows();
        let far = far_cluster(&hidden, &[0.2, 0.0]);
        let (dw, db) = tilt(&hidden, &far, 2.0).unwrap();
        let logit =
            |h: &[f64]| h.iter().zip(&dw).map(|(h, w)| h * *w as f64).sum::<f64>() + db as f64;
        let (near, far_mean) = (
            mean_of(&hidden, &far, false).unwrap(),
            mean_of(&hidden, &far, true).unwrap(),
        );
        assert!(
            (logit(&far_mean) - 2.0).abs() < 1e-5,
            "{}",
            logit(&far_mean)
        );
        assert!((logit(&near) + 2.0).abs() < 1e-5, "{}", logit(&near));
        // One cluster only, or both at one point: no direction to tilt along.
        assert_eq!(tilt(&hidden, &[false; 9], 2.0), None);
        let same = vec![vec![1.0, 1.0]; 4];
        assert_eq!(tilt(&same, &[false, true, false, true], 2.0), None);
    }
}
