//! Named parameters with run-time shapes, the AdamW optimiser, and the
//! safetensors file they are saved in.
//!
//! dfdx 0.13 fixes `nn::Linear` sizes at compile time and keeps `Adam`'s
//! moments private, so a checkpoint could not hold them. Parameters live here
//! as plain vectors; each training step wraps them in dynamically shaped dfdx
//! tensors, and [`AdamW`] applies the same update rule as dfdx's `Adam` with
//! `WeightDecay::Decoupled` (Loshchilov & Hutter 2019), with state we can save.

use rand::Rng;

use super::fastmath::avx2;
use serde::{Deserialize, Serialize};

/// One parameter matrix (biases are `1 × n`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub rows: usize,
    pub cols: usize,
    #[serde(with = "bits")]
    pub data: Vec<f32>,
}

/// All parameters of a model, in a fixed order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ParamStore {
    pub params: Vec<Param>,
}

impl ParamStore {
    /// Adds a parameter drawn from U(−bound, bound) and returns its index.
    pub fn add(
        &mut self,
        name: &str,
        rows: usize,
        cols: usize,
        bound: f32,
        rng: &mut impl Rng,
    ) -> usize {
        let data = (0..rows * cols)
            .map(|_| rng.gen_range(-bound..=bound))
            .collect();
        self.params.push(Param {
            name: name.into(),
            rows,
            cols,
            data,
        });
        self.params.len() - 1
    }

    pub fn len(&self) -> usize {
        self.params.len()
    }

    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    pub fn count(&self) -> usize {
        self.params.iter().map(|p| p.data.len()).sum()
    }

    /// Polyak averaging: moves every value toward `current`,
    /// `self = decay · self + (1 − decay) · current`.
    pub fn average_toward(&mut self, current: &ParamStore, decay: f32) {
        for (avg, cur) in self.params.iter_mut().zip(&current.params) {
            avx2(|| {
                for (a, &c) in avg.data.iter_mut().zip(&cur.data) {
                    *a = decay * *a + (1.0 - decay) * c;
                }
            });
        }
    }

    /// Global L2 norm of a gradient set laid out like this store.
    pub fn global_norm(grads: &[Vec<f32>]) -> f64 {
        grads
            .iter()
            .flatten()
            .map(|&g| (g as f64) * (g as f64))
            .sum::<f64>()
            .sqrt()
    }

    /// The safetensors encoding: u64 header length, JSON header, little-endian f32 data.
    pub fn to_safetensors(&self) -> Vec<u8> {
        let mut header = serde_json::Map::new();
        let mut offset = 0usize;
        for p in &self.params {
            let end = offset + 4 * p.data.len();
            header.insert(
                p.name.clone(),
                serde_json::json!({"dtype": "F32", "shape": [p.rows, p.cols], "data_offsets": [offset, end]}),
            );
            offset = end;
        }
        let mut head = serde_json::to_vec(&header).expect("header serialises");
        while !head.len().is_multiple_of(8) {
            head.push(b' ');
        }
        let mut out = (head.len() as u64).to_le_bytes().to_vec();
        out.extend_from_slice(&head);
        for p in &self.params {
            out.extend(p.data.iter().flat_map(|v| v.to_le_bytes()));
        }
        out
    }

    /// Reads back [`Self::to_safetensors`] output into a store with the same names.
    pub fn load_safetensors(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        use anyhow::Context;
        let n = u64::from_le_bytes(bytes.get(..8).context("file too short")?.try_into()?) as usize;
        let header: serde_json::Value =
            serde_json::from_slice(bytes.get(8..8 + n).context("truncated header")?)?;
        let body = &bytes[8 + n..];
        for p in &mut self.params {
            let entry = header
                .get(&p.name)
                .with_context(|| format!("parameter `{}` missing", p.name))?;
            let off: Vec<usize> = serde_json::from_value(entry["data_offsets"].clone())?;
            let raw = body.get(off[0]..off[1]).context("truncated data")?;
            anyhow::ensure!(
                raw.len() == 4 * p.data.len(),
                "parameter `{}` has the wrong size",
                p.name
            );
            for (v, c) in p.data.iter_mut().zip(raw.chunks_exact(4)) {
                *v = f32::from_le_bytes(c.try_into().unwrap());
            }
        }
        Ok(())
    }
}

/// AdamW: Adam with decoupled weight decay, `p ← p − lr (m̂ / (√v̂ + eps) + lambda p)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamW {
    pub lr: f64,
    pub weight_decay: f64,
    pub betas: (f64, f64),
    pub eps: f64,
    pub step: u64,
    #[serde(with = "bits::nested")]
    pub m: Vec<Vec<f32>>,
    #[serde(with = "bits::nested")]
    pub v: Vec<Vec<f32>>,
}

/// f32 vectors stored as their bit patterns, so a checkpoint restores every bit.
mod bits {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
        v.iter()
            .map(|x| x.to_bits())
            .collect::<Vec<u32>>()
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
        Ok(Vec::<u32>::deserialize(d)?
            .into_iter()
            .map(f32::from_bits)
            .collect())
    }

    pub mod nested {
        use super::*;

        pub fn serialize<S: Serializer>(v: &[Vec<f32>], s: S) -> Result<S::Ok, S::Error> {
            v.iter()
                .map(|r| r.iter().map(|x| x.to_bits()).collect())
                .collect::<Vec<Vec<u32>>>()
                .serialize(s)
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f32>>, D::Error> {
            let raw = Vec::<Vec<u32>>::deserialize(d)?;
            Ok(raw
                .into_iter()
                .map(|r| r.into_iter().map(f32::from_bits).collect())
                .collect())
        }
    }
}

impl AdamW {
    pub fn new(store: &ParamStore, lr: f64, weight_decay: f64) -> Self {
        let zeros: Vec<Vec<f32>> = store
            .params
            .iter()
            .map(|p| vec![0.0; p.data.len()])
            .collect();
        Self {
            lr,
            weight_decay,
            betas: (0.9, 0.999),
            eps: 1e-8,
            step: 0,
            m: zeros.clone(),
            v: zeros,
        }
    }

    /// One update of every parameter; `grads[i]` belongs to `store.params[i]`.
    pub fn update(&mut self, store: &mut ParamStore, grads: &[Vec<f32>]) {
        self.step += 1;
        let (b1, b2) = self.betas;
        let c1 = 1.0 - b1.powi(self.step as i32);
        let c2 = 1.0 - b2.powi(self.step as i32);
        let (lr, wd, eps) = (self.lr as f32, self.weight_decay as f32, self.eps as f32);
        let (b1, b2, c1, c2) = (b1 as f32, b2 as f32, c1 as f32, c2 as f32);
        for (i, p) in store.params.iter_mut().enumerate() {
            let (m, v, g) = (&mut self.m[i], &mut self.v[i], &grads[i]);
            assert!(m.len() == p.data.len() && v.len() == p.data.len() && g.len() == p.data.len());
            // Element-wise, so AVX2 gives the baseline build's bits (fastmath::avx2).
            avx2(|| {
                for (((p, m), v), &g) in
                    p.data.iter_mut().zip(m.iter_mut()).zip(v.iter_mut()).zip(g)
                {
                    *m = b1 * *m + (1.0 - b1) * g;
                    *v = b2 * *v + (1.0 - b2) * g * g;
                    let m_hat = *m / c1;
                    let v_hat = *v / c2;
                    *p -= lr * (m_hat / (v_hat.sqrt() + eps) + wd * *p);
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn averaging_moves_each_value_by_one_minus_decay() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(0);
        let mut avg = ParamStore::default();
        avg.add("w", 1, 2, 1.0, &mut rng);
        avg.params[0].data = vec![1.0, -2.0];
        let mut cur = avg.clone();
        cur.params[0].data = vec![3.0, 2.0];
        avg.average_toward(&cur, 0.75);
        assert_eq!(avg.params[0].data, vec![1.5, -1.0]);
    }

    #[test]
    fn safetensors_round_trip_preserves_every_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(0);
        let mut a = ParamStore::default();
        a.add("w", 3, 5, 1.0, &mut rng);
        a.add("b", 1, 5, 1.0, &mut rng);
        let bytes = a.to_safetensors();
        let mut b = a.clone();
        b.params
            .iter_mut()
            .for_each(|p| p.data.iter_mut().for_each(|v| *v = 0.0));
        b.load_safetensors(&bytes).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn adamw_first_step_moves_each_weight_by_lr() {
        // With bias correction the first Adam step is lr * sign(g) (plus decay).
        let mut s = ParamStore::default();
        s.params.push(Param {
            name: "w".into(),
            rows: 1,
            cols: 2,
            data: vec![1.0, -1.0],
        });
        let mut opt = AdamW::new(&s, 0.1, 0.0);
        opt.update(&mut s, &[vec![3.0, -0.01]]);
        assert!((s.params[0].data[0] - 0.9).abs() < 1e-5);
        assert!((s.params[0].data[1] + 0.9).abs() < 1e-4);
    }

    #[test]
    fn adamw_decay_is_decoupled_from_the_gradient() {
        let mut s = ParamStore::default();
        s.params.push(Param {
            name: "w".into(),
            rows: 1,
            cols: 1,
            data: vec![2.0],
        });
        let mut opt = AdamW::new(&s, 0.1, 0.5);
        opt.update(&mut s, &[vec![0.0]]);
        assert!((s.params[0].data[0] - (2.0 - 0.1 * 0.5 * 2.0)).abs() < 1e-6);
    }
}
