//! Model inputs: standardised trajectories and the RNN's preprocessing p(tau).
//!
//! Sec. II-A: "p outputting the mean velocity of tau over all dimensions for
//! each timestep ... performed slightly better and was used in all
//! evaluations". We take the mean absolute velocity (finite difference, step 0
//! copies step 1), standardised with one scalar mean and std over the training
//! set (design note, item 5). The paper's other option, the identity
//! (`model.preprocess: identity`), gives the RNN the standardised trajectory.

use serde::{Deserialize, Serialize};

use crate::config::Preprocess;
use crate::data::{Standardizer, Trajectory};

/// Trajectories ready for the model: `x` (N × T·D) standardised per dimension,
/// `p` (N × P) the preprocessed RNN input, P = [`Preprocess::width`].
#[derive(Clone, Debug)]
pub struct Inputs {
    pub n: usize,
    pub steps: usize,
    pub dim: usize,
    pub x: Vec<f32>,
    pub p: Vec<f32>,
    /// P: values of p(tau) per trajectory.
    pub p_width: usize,
}

/// Scalar standardisation of p(tau), fitted on the training set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VelocityScale {
    pub mean: f64,
    pub std: f64,
}

/// Mean over dimensions of |tau_t − tau_{t−1}|, for one T × D trajectory.
pub fn mean_abs_velocity(x: &[f32], steps: usize, dim: usize) -> Vec<f32> {
    let mut v = vec![0f32; steps];
    for t in 1..steps {
        let s: f32 = (0..dim)
            .map(|d| (x[t * dim + d] - x[(t - 1) * dim + d]).abs())
            .sum();
        v[t] = s / dim as f32;
    }
    if steps > 1 {
        v[0] = v[1];
    }
    v
}

impl VelocityScale {
    pub fn fit(inputs_x: &[f32], n: usize, steps: usize, dim: usize) -> Self {
        let (mut s, mut s2) = (0f64, 0f64);
        for i in 0..n {
            for v in mean_abs_velocity(
                &inputs_x[i * steps * dim..(i + 1) * steps * dim],
                steps,
                dim,
            ) {
                s += v as f64;
                s2 += (v as f64) * (v as f64);
            }
        }
        let count = (n * steps).max(1) as f64;
        let mean = s / count;
        let std = (s2 / count - mean * mean).max(0.0).sqrt().max(1e-8);
        Self { mean, std }
    }
}

impl Inputs {
    /// Standardises `trajs` and computes p(tau) with the given scales (the
    /// velocity scale is fitted, and returned, whichever `preprocess` is).
    pub fn new(
        trajs: &[Trajectory],
        steps: usize,
        dim: usize,
        stdz: &Standardizer,
        vel: Option<VelocityScale>,
        preprocess: Preprocess,
    ) -> (Self, VelocityScale) {
        let mut x = Vec::with_capacity(trajs.len() * steps * dim);
        for t in trajs {
            x.extend(stdz.apply(&t.values));
        }
        let n = trajs.len();
        let vel = vel.unwrap_or_else(|| VelocityScale::fit(&x, n, steps, dim));
        let p = match preprocess {
            Preprocess::MeanVelocity => {
                let mut p = Vec::with_capacity(n * steps);
                for i in 0..n {
                    let row = &x[i * steps * dim..(i + 1) * steps * dim];
                    let v = mean_abs_velocity(row, steps, dim);
                    p.extend(v.iter().map(|&v| ((v as f64 - vel.mean) / vel.std) as f32));
                }
                p
            }
            Preprocess::Identity => x.clone(),
        };
        (
            Self {
                n,
                steps,
                dim,
                x,
                p,
                p_width: preprocess.width(steps, dim),
            },
            vel,
        )
    }

    /// `n` rows spread evenly over the set (all of them if there are fewer), as
    /// their own set: data sets are stored grouped by skill count, so a prefix
    /// would see one count only.
    pub fn spread(&self, n: usize) -> Inputs {
        self.rows(&self.spread_rows(n))
    }

    pub fn spread_rows(&self, n: usize) -> Vec<usize> {
        let n = n.min(self.n);
        (0..n).map(|i| i * self.n / n.max(1)).collect()
    }

    /// The rows `idx`, in that order.
    fn rows(&self, idx: &[usize]) -> Inputs {
        let (x, p) = self.gather(idx);
        Inputs {
            n: idx.len(),
            steps: self.steps,
            dim: self.dim,
            x,
            p,
            p_width: self.p_width,
        }
    }

    /// The [`Inputs::spread`] of `n` rows taken out: (the other rows in order, those).
    pub fn hold_out(&self, n: usize) -> (Inputs, Inputs) {
        let held = self.spread_rows(n);
        let mut is_held = vec![false; self.n];
        held.iter().for_each(|&i| is_held[i] = true);
        let rest: Vec<usize> = (0..self.n).filter(|&i| !is_held[i]).collect();
        (self.rows(&rest), self.rows(&held))
    }

    /// The rows `idx`, as (x, p) slices copied into contiguous buffers.
    pub fn gather(&self, idx: &[usize]) -> (Vec<f32>, Vec<f32>) {
        let (rx, rp) = (self.steps * self.dim, self.p_width);
        let mut x = Vec::with_capacity(idx.len() * rx);
        let mut p = Vec::with_capacity(idx.len() * rp);
        for &i in idx {
            x.extend_from_slice(&self.x[i * rx..(i + 1) * rx]);
            p.extend_from_slice(&self.p[i * rp..(i + 1) * rp]);
        }
        (x, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_of_a_ramp_is_constant() {
        let x: Vec<f32> = (0..10).flat_map(|t| [t as f32, -2.0 * t as f32]).collect();
        let v = mean_abs_velocity(&x, 10, 2);
        assert!(v.iter().all(|&s| (s - 1.5).abs() < 1e-6), "{v:?}");
    }

    /// The identity gives the RNN the standardised trajectory, T·D values a row.
    #[test]
    fn identity_preprocessing_passes_the_standardised_trajectory() {
        let trajs: Vec<Trajectory> = (0..3)
            .map(|i| Trajectory {
                values: (0..10)
                    .flat_map(|t| [t as f32 * (i + 1) as f32, (t * t) as f32])
                    .collect(),
                truth: None,
            })
            .collect();
        let stdz = Standardizer::fit_trajectories(&trajs, 2);
        let (mv, vel) = Inputs::new(&trajs, 10, 2, &stdz, None, Preprocess::MeanVelocity);
        let (id, vel_id) = Inputs::new(&trajs, 10, 2, &stdz, None, Preprocess::Identity);
        assert_eq!((mv.p_width, mv.p.len()), (10, 30));
        assert_eq!((id.p_width, id.p.len()), (20, 60));
        assert_eq!(id.p, id.x);
        assert_eq!(vel, vel_id);
        assert_eq!(mv.x, id.x);
        let (_, p) = id.gather(&[2, 0]);
        assert_eq!(&p[..20], &id.x[40..60]);
        assert_eq!(&p[20..], &id.x[..20]);
    }
}
