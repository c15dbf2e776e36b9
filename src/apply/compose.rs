//! Learned skills chained into one path (Sec. III-D, "Robot Skill Execution",
//! Fig. 8): each named skill is decoded from its one-hot (the skill library of
//! Sec. II-A), resampled to `rate × seconds_per_skill` samples, and placed after
//! the one before. Skills are goal-directed and so have absolute positions: a
//! skill starts where it was learned to, and the jump from one skill's end to
//! the next one's start is reported, with the probability the conditioning
//! layer gives that successor.

use serde::Serialize;

use crate::data::resample::resample;

/// What to compose and how to sample it.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Library indices (0-based), in order.
    pub skills: Vec<usize>,
    /// Samples per time unit.
    pub rate: f64,
    /// Duration of each skill, time units.
    pub per_skill: f64,
    /// Where the path starts: the whole path is shifted by the same offset.
    pub start: Option<Vec<f64>>,
}

/// The gap between two consecutive skills of a path.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Jump {
    /// Position in the sequence of the skill before the jump (0-based).
    pub slot: usize,
    pub from: usize,
    pub to: usize,
    /// Euclidean distance from the end of `from` to the start of `to`, data units.
    pub distance: f64,
    /// p(to | from) of the conditioning layer.
    pub probability: f64,
    /// Below 1 / S: the layer finds this successor less likely than a uniform guess.
    pub unlikely: bool,
}

/// A composed path.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub dim: usize,
    pub times: Vec<f64>,
    /// `values[j * dim + d]`, data units.
    pub values: Vec<f64>,
    /// Which skill of the sequence each sample belongs to (0-based position).
    pub slot: Vec<usize>,
    pub jumps: Vec<Jump>,
}

/// Composes `plan` from `library` (each skill L × `dim`, data units) with the
/// conditioning layer `conditioning` (row = previous skill).
pub fn compose(library: &[Vec<f32>], dim: usize, conditioning: &[Vec<f64>], plan: &Plan) -> Path {
    let n = ((plan.rate * plan.per_skill).round() as usize).max(2);
    let mut path = Path {
        dim,
        times: Vec::with_capacity(n * plan.skills.len()),
        values: Vec::with_capacity(n * plan.skills.len() * dim),
        slot: Vec::with_capacity(n * plan.skills.len()),
        jumps: Vec::new(),
    };
    let offset = plan.start.as_ref().map(|s| {
        let first = &library[plan.skills[0]][..dim];
        s.iter()
            .zip(first)
            .map(|(a, &b)| a - b as f64)
            .collect::<Vec<f64>>()
    });
    let mut buf = Vec::new();
    for (i, &k) in plan.skills.iter().enumerate() {
        let skill: Vec<f64> = library[k].iter().map(|&v| v as f64).collect();
        let points = skill.len() / dim;
        let along: Vec<f64> = (0..points).map(|j| j as f64).collect();
        resample(&along, &skill, dim, [0.0, (points - 1) as f64], n, &mut buf);
        if let Some(off) = &offset {
            buf.chunks_mut(dim)
                .for_each(|p| p.iter_mut().zip(off).for_each(|(v, o)| *v += o));
        }
        if i > 0 {
            let end = &path.values[path.values.len() - dim..];
            let prev = plan.skills[i - 1];
            let probability = conditioning[prev][k];
            path.jumps.push(Jump {
                slot: i - 1,
                from: prev,
                to: k,
                distance: distance(end, &buf[..dim]),
                probability,
                unlikely: probability < 1.0 / conditioning.len() as f64,
            });
        }
        for j in 0..n {
            path.times
                .push(i as f64 * plan.per_skill + j as f64 * plan.per_skill / n as f64);
            path.slot.push(i);
        }
        path.values.extend_from_slice(&buf);
    }
    path
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 1-D skills: 0 → 1 and 1 → 3 (linear, 3 points each).
    fn library() -> Vec<Vec<f32>> {
        vec![vec![0.0, 0.5, 1.0], vec![1.0, 2.0, 3.0]]
    }

    #[test]
    fn skills_are_sampled_end_to_end_at_the_rate_and_jumps_are_measured() {
        let cond = vec![vec![0.1, 0.9], vec![0.8, 0.2]];
        let plan = Plan {
            skills: vec![0, 1, 0],
            rate: 5.0,
            per_skill: 1.0,
            start: None,
        };
        let p = compose(&library(), 1, &cond, &plan);
        assert_eq!(p.values.len(), 15);
        assert_eq!(p.values[..5], [0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(p.values[5..10], [1.0, 1.5, 2.0, 2.5, 3.0]);
        // Uniform sampling across skills: 1 / rate apart everywhere.
        assert!(p
            .times
            .windows(2)
            .all(|w| (w[1] - w[0] - 0.2).abs() < 1e-12));
        assert_eq!(p.jumps.len(), 2);
        assert_eq!((p.jumps[0].distance, p.jumps[0].unlikely), (0.0, false));
        assert_eq!((p.jumps[1].distance, p.jumps[1].probability), (3.0, 0.8));
        let unlikely = compose(&library(), 1, &[vec![0.9, 0.1], vec![0.5, 0.5]], &plan);
        assert!(unlikely.jumps[0].unlikely);
    }

    #[test]
    fn a_start_point_shifts_the_whole_path() {
        let cond = vec![vec![0.5, 0.5]; 2];
        let plan = Plan {
            skills: vec![0, 1],
            rate: 3.0,
            per_skill: 1.0,
            start: Some(vec![10.0]),
        };
        let p = compose(&library(), 1, &cond, &plan);
        assert_eq!(p.values, vec![10.0, 10.5, 11.0, 11.0, 12.0, 13.0]);
        assert_eq!(p.jumps[0].distance, 0.0);
    }
}
