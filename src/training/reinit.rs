//! `train.reinit_inference` (issue 19; not in the paper): at one iteration the
//! inference network, the RNN of Fig. 2a and its output layers (`rnn.*`,
//! `out.*`), is drawn afresh from its own seed stream with the initialisation
//! of [`Skid::new`], while the skill library (`enc.*`, `dec.*`) and the
//! conditioning (`cond.w`) keep their values. Adam's first moments of the
//! redrawn parameters are zeroed (their direction belongs to the old values);
//! the second moments are kept, so the first steps have the size of the
//! gradients' scale rather than the large steps of zeroed moments. The averaged
//! test model takes the new values too. docs/model.md, "Re-initialising the
//! inference network".

use rand::SeedableRng;
use rand_pcg::Pcg64;

use super::{derive_seed, Setup, State};
use crate::model::Skid;

/// The seed stream of the redrawn values (apart from the init, batching,
/// noise, phase and restart streams).
const STREAM: u64 = 8192;

/// Whether a parameter belongs to the inference network.
pub fn is_inference(name: &str) -> bool {
    name.starts_with("rnn.") || name.starts_with("out.")
}

/// Redraws the inference network's parameters in `state`; returns their names.
pub fn reinit_inference(setup: &Setup, state: &mut State) -> Vec<String> {
    let mut rng = Pcg64::seed_from_u64(derive_seed(setup.cfg.train.seed, STREAM));
    let fresh = Skid::new(&setup.cfg.model, setup.data.steps, setup.data.dim, &mut rng);
    let mut names = Vec::new();
    for (i, p) in fresh.store.params.iter().enumerate() {
        if !is_inference(&p.name) {
            continue;
        }
        assert_eq!(state.params.params[i].name, p.name, "parameter order");
        state.params.params[i].data.clone_from(&p.data);
        state.optimiser.m[i].fill(0.0);
        if let Some(avg) = &mut state.ema {
            avg.params[i].data.clone_from(&p.data);
        }
        names.push(p.name.clone());
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tiny synthetic-1d setup.
    fn tiny() -> (Setup, State) {
        Setup::new(&crate::training::tiny_config()).unwrap()
    }

    /// The inference network is exactly the RNN and its output layers: every
    /// parameter of the model is one of those or of the library and conditioning.
    #[test]
    fn the_inference_network_is_the_rnn_and_its_output_layers() {
        let (setup, _) = tiny();
        let names: Vec<&str> = setup
            .model
            .store
            .params
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        let inference: Vec<&str> = names.iter().copied().filter(|n| is_inference(n)).collect();
        assert_eq!(
            inference,
            [
                "rnn.w_x", "rnn.b", "rnn.w_h", "rnn.w_zd", "rnn.w_c", "out.w1", "out.b1", "out.w2",
                "out.b2"
            ]
        );
        for n in names.iter().filter(|n| !is_inference(n)) {
            assert!(
                n.starts_with("enc.") || n.starts_with("dec.") || *n == "cond.w",
                "{n}"
            );
        }
    }

    /// Redrawn: the inference parameters (new values, also in the test model),
    /// their first moments zeroed; kept: the library, the conditioning, every
    /// second moment. The same seed redraws the same values.
    #[test]
    fn reinit_redraws_the_inference_network_and_keeps_the_library() {
        let (setup, mut state) = tiny();
        // The average starts at the first update; one as after a first step.
        state.ema = Some(state.params.clone());
        for (m, v) in state.optimiser.m.iter_mut().zip(&mut state.optimiser.v) {
            m.fill(0.5);
            v.fill(0.25);
        }
        let before = state.clone();
        let names = reinit_inference(&setup, &mut state);
        assert_eq!(names.len(), 9);
        let avg = state
            .ema
            .as_ref()
            .expect("ema 0.998 averages the test model");
        for (i, p) in state.params.params.iter().enumerate() {
            let old = &before.params.params[i].data;
            assert_eq!(state.optimiser.v[i], before.optimiser.v[i], "{}", p.name);
            if is_inference(&p.name) {
                assert_ne!(&p.data, old, "{} redrawn", p.name);
                assert_eq!(avg.params[i].data, p.data, "{} in the test model", p.name);
                assert!(state.optimiser.m[i].iter().all(|&m| m == 0.0), "{}", p.name);
            } else {
                assert_eq!(&p.data, old, "{} kept", p.name);
                assert_eq!(
                    avg.params[i].data,
                    before.ema.as_ref().unwrap().params[i].data
                );
                assert_eq!(state.optimiser.m[i], before.optimiser.m[i], "{}", p.name);
            }
        }
        let mut again = before.clone();
        reinit_inference(&setup, &mut again);
        assert_eq!(again.params.params, state.params.params);
    }
}
