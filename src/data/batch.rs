//! Seeded mini-batches of item indices, reshuffled every epoch, resumable from a
//! checkpoint.
//!
//! The shuffle of epoch e uses its own Pcg64 derived from (seed, e), so the RNG
//! state is implied by the epoch: a checkpoint stores (epoch, position) and a
//! restored batcher continues with exactly the batches the original would have made.

use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::stream_rng;

/// Stream domain of the shuffles, distinct from the data generator's.
const BATCH_STREAM: u64 = 3;

#[derive(Debug, Error, PartialEq)]
pub enum BatchError {
    #[error("cannot batch an empty training set: check the data config and any skill filter")]
    NoItems,
    #[error("batch size is 0: set train.batch >= 1")]
    ZeroBatch,
    #[error("batcher state has position {position} beyond its {n_items} items: the checkpoint does not belong to this data set")]
    BadPosition { position: usize, n_items: usize },
}

/// Everything needed to resume a [`Batcher`]; saved in checkpoints.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatcherState {
    pub n_items: usize,
    pub batch: usize,
    pub seed: u64,
    /// Epoch whose permutation is being consumed.
    pub epoch: u64,
    /// Items of that permutation already handed out.
    pub position: usize,
}

/// Yields batches of `batch` indices into `0 .. n_items`; every index exactly once per
/// epoch, the last batch of an epoch holding the remainder (possibly fewer than `batch`).
#[derive(Clone, Debug)]
pub struct Batcher {
    state: BatcherState,
    order: Vec<usize>,
}

impl Batcher {
    pub fn new(n_items: usize, batch: usize, seed: u64) -> Result<Self, BatchError> {
        Self::restore(BatcherState {
            n_items,
            batch,
            seed,
            epoch: 0,
            position: 0,
        })
    }

    /// Continues from a state saved by [`Batcher::state`].
    pub fn restore(state: BatcherState) -> Result<Self, BatchError> {
        if state.n_items == 0 {
            return Err(BatchError::NoItems);
        }
        if state.batch == 0 {
            return Err(BatchError::ZeroBatch);
        }
        if state.position > state.n_items {
            return Err(BatchError::BadPosition {
                position: state.position,
                n_items: state.n_items,
            });
        }
        let order = permutation(state.n_items, state.seed, state.epoch);
        Ok(Self { state, order })
    }

    pub fn state(&self) -> BatcherState {
        self.state.clone()
    }

    pub fn epoch(&self) -> u64 {
        self.state.epoch
    }

    /// Batches per epoch, counting a final partial batch.
    pub fn batches_per_epoch(&self) -> usize {
        self.state.n_items.div_ceil(self.state.batch)
    }

    /// The next batch of indices; starts the next epoch when the current one is used up.
    pub fn next_batch(&mut self) -> &[usize] {
        let s = &mut self.state;
        if s.position == s.n_items {
            s.epoch += 1;
            s.position = 0;
            self.order = permutation(s.n_items, s.seed, s.epoch);
        }
        let start = s.position;
        s.position = (start + s.batch).min(s.n_items);
        &self.order[start..s.position]
    }
}

/// The shuffled order of epoch `epoch`, from its own RNG stream.
fn permutation(n: usize, seed: u64, epoch: u64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut stream_rng(seed, BATCH_STREAM, epoch));
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_index_once_per_epoch_in_a_new_order() {
        let mut b = Batcher::new(10, 4, 5).unwrap();
        assert_eq!(b.batches_per_epoch(), 3);
        let mut epochs = Vec::new();
        for _ in 0..3 {
            let mut seen = Vec::new();
            for len in [4, 4, 2] {
                let batch = b.next_batch();
                assert_eq!(batch.len(), len);
                seen.extend_from_slice(batch);
            }
            let mut sorted = seen.clone();
            sorted.sort();
            assert_eq!(sorted, (0..10).collect::<Vec<_>>());
            epochs.push(seen);
        }
        assert_eq!(b.epoch(), 2);
        assert_ne!(epochs[0], epochs[1]);
        assert_ne!(
            epochs[0],
            (0..10).collect::<Vec<_>>(),
            "epoch 0 was not shuffled"
        );
    }

    #[test]
    fn restored_state_continues_identically() {
        let mut a = Batcher::new(23, 5, 9).unwrap();
        for _ in 0..7 {
            a.next_batch(); // into epoch 1, mid-epoch
        }
        let json = serde_json::to_string(&a.state()).unwrap();
        let mut b = Batcher::restore(serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(b.state(), a.state());
        for _ in 0..20 {
            assert_eq!(a.next_batch().to_vec(), b.next_batch().to_vec());
        }
        let mut other_seed = Batcher::new(23, 5, 10).unwrap();
        assert_ne!(
            Batcher::new(23, 5, 9).unwrap().next_batch().to_vec(),
            other_seed.next_batch().to_vec()
        );
    }

    #[test]
    fn impossible_batchers_are_refused() {
        assert_eq!(Batcher::new(0, 4, 0).unwrap_err(), BatchError::NoItems);
        assert_eq!(Batcher::new(4, 0, 0).unwrap_err(), BatchError::ZeroBatch);
        let bad = BatcherState {
            n_items: 4,
            batch: 2,
            seed: 0,
            epoch: 0,
            position: 5,
        };
        assert!(matches!(
            Batcher::restore(bad),
            Err(BatchError::BadPosition { .. })
        ));
    }
}
