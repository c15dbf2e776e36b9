//! Long recordings with ground truth made of a data set's trajectories, to check
//! streaming against the same trajectories segmented one by one
//! (docs/apply.md, "Streaming check"). A trajectory becomes samples at
//! t = 0, 1, …: its T steps as they are, or resampled to a fixed number of
//! samples per skill, as a person performing skills at one pace would record
//! them (a trajectory of T steps holds 1 to 3 skills, so its pace varies
//! threefold). A chain joins trajectories whose first goal is the previous
//! one's last, so the motion continues (up to the goals' noise).

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::data::resample::{resample, Recording, TimedTruth};
use crate::data::Trajectory;

/// One recording per trajectory, samples at t = 0, 1, …: its steps, or
/// `per_skill` samples per skill.
pub fn as_recordings(trajs: &[Trajectory], dim: usize, per_skill: Option<usize>) -> Vec<Recording> {
    trajs
        .iter()
        .enumerate()
        .map(|(i, t)| recording(&format!("traj{i}"), &[t], dim, per_skill))
        .collect()
}

/// A trajectory's values and its boundaries in samples: as it is, or resampled
/// to `per_skill` samples per skill.
fn paced(t: &Trajectory, dim: usize, per_skill: Option<usize>) -> (Vec<f64>, Vec<f64>) {
    let steps = t.values.len() / dim;
    let values: Vec<f64> = t.values.iter().map(|&v| v as f64).collect();
    let bounds: Vec<f64> = t.truth.as_ref().map_or(Vec::new(), |g| {
        g.boundaries.iter().map(|&b| b as f64).collect()
    });
    let Some(m) = per_skill else {
        return (values, bounds);
    };
    let skills = t.truth.as_ref().map_or(1, |g| g.skills.len());
    let n = m * skills;
    let along: Vec<f64> = (0..steps).map(|s| s as f64).collect();
    let mut out = Vec::new();
    resample(&along, &values, dim, [0.0, (steps - 1) as f64], n, &mut out);
    let scale = (n - 1) as f64 / (steps - 1) as f64;
    (out, bounds.iter().map(|b| (b * scale).round()).collect())
}

/// The trajectories `parts` one after another as one recording.
fn recording(id: &str, parts: &[&Trajectory], dim: usize, per_skill: Option<usize>) -> Recording {
    let mut rec = Recording {
        id: id.into(),
        dim,
        times: Vec::new(),
        values: Vec::new(),
        truth: parts.iter().all(|p| p.truth.is_some()).then(|| TimedTruth {
            goals: Vec::new(),
            boundaries: Vec::new(),
            skills: Vec::new(),
            rests: None,
        }),
    };
    for p in parts {
        let offset = rec.times.len() as f64;
        let (values, bounds) = paced(p, dim, per_skill);
        if let (Some(truth), Some(gt)) = (rec.truth.as_mut(), p.truth.as_ref()) {
            if offset > 0.0 {
                truth.boundaries.push(offset - 0.5);
            }
            // A boundary at sample b: the new segment starts there.
            truth
                .boundaries
                .extend(bounds.iter().map(|&b| offset + b - 0.5));
            truth.skills.extend_from_slice(&gt.skills);
        }
        rec.times
            .extend((0..values.len() / dim).map(|s| offset + s as f64));
        rec.values.extend(values);
    }
    rec
}

/// `count` recordings of `skills.0 ..= skills.1` skills each (drawn per
/// recording), chained from `trajs` (which need ground truth with goals), paced
/// as [`as_recordings`]. Each trajectory is used once at most; a chain ends
/// early if no unused trajectory starts where it stopped.
pub fn chains(
    trajs: &[Trajectory],
    dim: usize,
    count: usize,
    skills: (usize, usize),
    per_skill: Option<usize>,
    seed: u64,
) -> Vec<Recording> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut used = vec![false; trajs.len()];
    let goals = |i: usize| &trajs[i].truth.as_ref().expect("ground truth").goals;
    let mut out = Vec::new();
    for c in 0..count {
        let want = rng.gen_range(skills.0..=skills.1);
        let Some(mut cur) = pick(&used, &mut rng, |_| true) else {
            break;
        };
        let mut parts = Vec::new();
        let mut n = 0;
        loop {
            used[cur] = true;
            parts.push(&trajs[cur]);
            n += goals(cur).len() - 1;
            let end = *goals(cur).last().expect("goals");
            let next = pick(&used, &mut rng, |j| goals(j)[0] == end);
            match next {
                Some(j) if n + goals(j).len() - 1 <= skills.1 && n < want => cur = j,
                _ => break,
            }
        }
        out.push(recording(&format!("chain{c}"), &parts, dim, per_skill));
    }
    out
}

/// A random unused index that satisfies `ok`.
fn pick(used: &[bool], rng: &mut Pcg64, ok: impl Fn(usize) -> bool) -> Option<usize> {
    let free: Vec<usize> = (0..used.len()).filter(|&j| !used[j] && ok(j)).collect();
    (!free.is_empty()).then(|| free[rng.gen_range(0..free.len())])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::GroundTruth;

    fn traj(goals: Vec<usize>, boundaries: Vec<usize>, skills: Vec<usize>) -> Trajectory {
        Trajectory {
            values: vec![0.0; 10],
            truth: Some(GroundTruth {
                goals,
                boundaries,
                skills,
                rests: None,
            }),
        }
    }

    #[test]
    fn chains_continue_at_the_last_goal_and_carry_the_truth_in_time() {
        let trajs = vec![
            traj(vec![0, 1, 2], vec![4], vec![0, 3]),
            traj(vec![2, 0], vec![], vec![4]),
            traj(vec![1, 0], vec![], vec![2]),
        ];
        for seed in 0..8 {
            let recs = chains(&trajs, 1, 3, (3, 3), None, seed);
            let mut total = 0;
            for r in &recs {
                let truth = r.truth.as_ref().unwrap();
                assert!(r.times.iter().enumerate().all(|(i, &t)| t == i as f64));
                assert_eq!(truth.skills.len(), truth.boundaries.len() + 1);
                if r.times.len() == 20 {
                    assert!(
                        truth.boundaries.contains(&9.5),
                        "the junction is a boundary"
                    );
                }
                total += truth.skills.len();
            }
            assert_eq!(total, 4, "every trajectory is used once");
            let joined = recs
                .iter()
                .find(|r| r.times.len() == 20)
                .expect("a chain of two");
            let skills = &joined.truth.as_ref().unwrap().skills;
            // Only 0 → 1 → 2 → 0 and 1 → 0 → 1 → 2 continue at their goals.
            assert!(
                skills == &[0, 3, 4] || skills == &[2, 0, 3] || skills == &[4, 0, 3],
                "{skills:?}"
            );
        }
        assert_eq!(as_recordings(&trajs, 1, None).len(), 3);
        // At 4 samples per skill, the first trajectory's boundary at step 4 of 10
        // lands on sample round(4 · 7 / 9) = 3 of 8.
        let paced = as_recordings(&trajs, 1, Some(4));
        assert_eq!(paced[0].times.len(), 8);
        assert_eq!(paced[0].truth.as_ref().unwrap().boundaries, vec![2.5]);
    }
}
