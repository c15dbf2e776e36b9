//! Per-dimension standardisation over the training set (design note, finding 5).
//! The fitted values are saved with the results, so a trained model can be applied
//! to raw data and its reconstructions mapped back to raw units.

use serde::{Deserialize, Serialize};

use super::{Dataset, Trajectory};

/// Mean and std of every dimension over all steps of all training trajectories.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Standardizer {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

impl Standardizer {
    /// Fits on the training split of `data`.
    pub fn fit(data: &Dataset) -> Self {
        Self::fit_trajectories(&data.train, data.dim)
    }

    /// Fits on `trajs` of `dim` dimensions. Two passes (mean, then squared
    /// deviations) in f64, so millions of f32 values lose no precision.
    /// A dimension with no spread (or no data) gets std 1, so `apply` stays finite.
    pub fn fit_trajectories(trajs: &[Trajectory], dim: usize) -> Self {
        let rows = || trajs.iter().flat_map(|t| t.values.chunks_exact(dim));
        let mut mean = vec![0.0; dim];
        let mut count = 0usize;
        for row in rows() {
            mean.iter_mut().zip(row).for_each(|(m, &v)| *m += v as f64);
            count += 1;
        }
        let n = count.max(1) as f64;
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0; dim];
        for row in rows() {
            for ((s, &v), m) in var.iter_mut().zip(row).zip(&mean) {
                *s += (v as f64 - m).powi(2);
            }
        }
        let std = var
            .iter()
            .map(|s| (s / n).sqrt())
            .map(|s| if s > 0.0 { s } else { 1.0 })
            .collect();
        Self { mean, std }
    }

    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// (x − mean) / std for a trajectory `values[t * dim + d]`.
    pub fn apply(&self, values: &[f32]) -> Vec<f32> {
        self.map(values, |v, m, s| (v - m) / s)
    }

    /// Inverse of [`Standardizer::apply`]: x · std + mean.
    pub fn invert(&self, values: &[f32]) -> Vec<f32> {
        self.map(values, |v, m, s| v * s + m)
    }

    fn map(&self, values: &[f32], f: impl Fn(f64, f64, f64) -> f64) -> Vec<f32> {
        debug_assert_eq!(values.len() % self.dim(), 0);
        let per_dim = self.mean.iter().zip(&self.std).cycle();
        values
            .iter()
            .zip(per_dim)
            .map(|(&v, (&m, &s))| f(v as f64, m, s) as f32)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(values: Vec<f32>) -> Trajectory {
        Trajectory {
            values,
            truth: None,
        }
    }

    #[test]
    fn fitted_values_are_per_dimension_moments() {
        // Two 2-D trajectories of 2 steps: dim 0 takes 1, 3, 5, 7; dim 1 takes 10 four times.
        let trajs = [
            traj(vec![1.0, 10.0, 3.0, 10.0]),
            traj(vec![5.0, 10.0, 7.0, 10.0]),
        ];
        let s = Standardizer::fit_trajectories(&trajs, 2);
        assert_eq!(s.mean, vec![4.0, 10.0]);
        assert_eq!(s.std, vec![5f64.sqrt(), 1.0]); // constant dimension falls back to 1
        let z = s.apply(&trajs[0].values);
        assert!((z[0] + 3.0 / 5f32.sqrt()).abs() < 1e-6 && z[1] == 0.0);
    }

    #[test]
    fn standardizer_round_trips_and_serialises() {
        let trajs = [
            traj(vec![0.3, -2.0, 0.9, 4.0, -1.1, 0.5]),
            traj(vec![2.0, 1.0, -0.7, 3.3, 0.0, 0.1]),
        ];
        let s = Standardizer::fit_trajectories(&trajs, 3);
        for t in &trajs {
            let z = s.apply(&t.values);
            assert_ne!(z, t.values);
            for (a, b) in s.invert(&z).iter().zip(&t.values) {
                assert!((a - b).abs() < 1e-6, "{a} vs {b}");
            }
        }
        let back: Standardizer = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }
}
