//! Numerical guards: a run whose loss terms, gradient norm or test
//! log-likelihood stop being finite stops with [`NonFinite`], naming the term;
//! the harness adds the job id and the loop the iteration. The guards only
//! read values the step computes anyway, so the numerics never change.
//!
//! Test-only hook: `SKID_TEST_INJECT_NAN_AT=<iteration>[:<term>]` (read once)
//! makes the guard see NaN for `term` (`rec`, `kl_d`, `kl_s`, `loss`, `grad`,
//! `test_ll`; default `rec`) at that 1-based iteration, so the failure path
//! can be tested end to end on the real binary. It replaces only the value the
//! guard reads, never a value training uses (docs/reliability.md).

use std::sync::OnceLock;

/// The environment variable of the test-only NaN hook.
pub const INJECT_ENV: &str = "SKID_TEST_INJECT_NAN_AT";

/// A term of the objective, or its gradient, that stopped being finite.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("the {} became {value}; {}", .term.label(), .term.fix())]
pub struct NonFinite {
    pub term: Term,
    pub value: f64,
}

/// The values the guards watch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    Reconstruction,
    KlD,
    KlS,
    Loss,
    GradientNorm,
    TestLl,
}

impl Term {
    /// The names the test hook accepts.
    const KEYS: [(&'static str, Term); 6] = [
        ("rec", Term::Reconstruction),
        ("kl_d", Term::KlD),
        ("kl_s", Term::KlS),
        ("loss", Term::Loss),
        ("grad", Term::GradientNorm),
        ("test_ll", Term::TestLl),
    ];

    fn label(self) -> &'static str {
        match self {
            Term::Reconstruction => "reconstruction (IWAE) term",
            Term::KlD => "KL_d term",
            Term::KlS => "KL_s term",
            Term::Loss => "total loss (with the anchor term)",
            Term::GradientNorm => "gradient norm",
            Term::TestLl => "test log-likelihood",
        }
    }

    fn fix(self) -> &'static str {
        match self {
            Term::GradientNorm => "lower train.lr or enable train.grad_clip",
            _ => "lower train.lr or check the data for NaN/inf",
        }
    }
}

/// Fails if `value` of `term` at the 1-based `iteration` is not finite.
pub fn check(term: Term, value: f64, iteration: u64) -> Result<(), NonFinite> {
    let value = if injected() == Some((iteration, term)) {
        f64::NAN
    } else {
        value
    };
    if value.is_finite() {
        Ok(())
    } else {
        Err(NonFinite { term, value })
    }
}

/// The test hook's (iteration, term), parsed once; a malformed value is a panic
/// so that a test never passes by accident.
fn injected() -> Option<(u64, Term)> {
    static HOOK: OnceLock<Option<(u64, Term)>> = OnceLock::new();
    *HOOK.get_or_init(|| std::env::var(INJECT_ENV).ok().map(|v| parse_hook(&v)))
}

fn parse_hook(v: &str) -> (u64, Term) {
    let (it, key) = v.split_once(':').unwrap_or((v, "rec"));
    let it = it
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("{INJECT_ENV}={v}: expected <iteration>[:<term>]"));
    let term = Term::KEYS
        .iter()
        .find(|(k, _)| *k == key.trim())
        .map(|(_, t)| *t)
        .unwrap_or_else(|| panic!("{INJECT_ENV}={v}: unknown term `{key}`"));
    (it, term)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_non_finite_values_fail_and_the_message_names_the_term() {
        assert!(check(Term::KlD, -3.5, 1).is_ok());
        let e = check(Term::KlD, f64::NAN, 1).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the KL_d term became NaN; lower train.lr or check the data for NaN/inf"
        );
        let e = check(Term::GradientNorm, f64::INFINITY, 1).unwrap_err();
        assert!(e.to_string().starts_with("the gradient norm became inf"));
    }

    #[test]
    fn the_hook_names_an_iteration_and_a_term() {
        assert_eq!(parse_hook("120"), (120, Term::Reconstruction));
        assert_eq!(parse_hook("7:grad"), (7, Term::GradientNorm));
        assert!(std::panic::catch_unwind(|| parse_hook("7:bogus")).is_err());
    }
}
