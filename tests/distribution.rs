//! The distribution check (src/harness/distribution.rs) on the stored seeds:
//! its false-alarm rate on splits of one spec's seeds, and a worked example of
//! it firing on a real difference. Reads results/ only; trains nothing. The
//! numbers printed here are the ones in docs/reproducibility.md
//! (`cargo test --release --test distribution -- --nocapture`).

use std::collections::BTreeMap;
use std::path::Path;

use skid::harness::distribution::{
    check, false_alarms, fires, stored_groups, Metrics, FAMILY_ALPHA, METRICS,
};
use skid::harness::{load_plan, Layout, PlanOptions};

fn groups(spec: &str) -> BTreeMap<String, Vec<Metrics>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let plan = load_plan(
        &root.join(format!("experiments/{spec}.yaml")),
        &PlanOptions::default(),
    )
    .unwrap();
    stored_groups(&plan, &Layout::new(&root.join("results"), None)).unwrap()
}

fn only(spec: &str) -> Vec<Metrics> {
    let g = groups(spec);
    assert_eq!(g.len(), 1, "{spec}: {:?}", g.keys());
    g.into_values().next().unwrap()
}

#[test]
fn the_rule_rarely_fires_on_splits_of_the_stored_seeds() {
    let one_d = only("synthetic-1d");
    assert_eq!(one_d.len(), 10, "results/synthetic-1d holds 10 seeds");
    let fa = false_alarms(&one_d, 5);
    println!(
        "synthetic-1d, 5 vs 5: fired on {} of {} splits ({:.1} %), per metric {:?} of {METRICS:?}",
        fa.fired,
        fa.splits,
        100.0 * fa.rate(),
        fa.per_metric
    );
    assert_eq!(fa.splits, 252, "each of the 126 splits, both ways round");
    assert!(fa.rate() <= FAMILY_ALPHA, "{fa:?}");
    let sweep = groups("s-sweep");
    assert_eq!(sweep.len(), 5, "{:?}", sweep.keys());
    let (mut fired, mut splits) = (0, 0);
    for (point, seeds) in &sweep {
        assert_eq!(seeds.len(), 15, "{point}");
        let fa = false_alarms(seeds, 5);
        println!(
            "s-sweep {point}, 5 fresh vs 10 stored: fired on {} of {} splits ({:.2} %), per metric {:?}",
            fa.fired,
            fa.splits,
            100.0 * fa.rate(),
            fa.per_metric
        );
        assert!(fa.rate() <= FAMILY_ALPHA, "{point}: {fa:?}");
        (fired, splits) = (fired + fa.fired, splits + fa.splits);
    }
    println!(
        "s-sweep, all points: fired on {fired} of {splits} splits ({:.2} %)",
        100.0 * fired as f64 / splits as f64
    );
}

fn show(name: &str, stored: &[Metrics], fresh: &[Metrics]) -> bool {
    let c = check(stored, fresh);
    println!(
        "{name}: {} fresh vs {} stored seeds: {}",
        fresh.len(),
        stored.len(),
        if fires(&c) { "FIRES" } else { "same" }
    );
    for m in &c {
        println!("  {m}");
    }
    fires(&c)
}

/// Worked examples: the conditional prior (experiments/conditioning-prior.yaml,
/// another `model.conditioning`) against the stored 1-D seeds, and S = 8
/// skills against S = 6 of the S-sweep. Both are real differences of config.
#[test]
fn the_rule_fires_on_a_real_difference() {
    let one_d = only("synthetic-1d");
    let prior = only("conditioning-prior");
    let prior_fires = show("conditioning-prior vs synthetic-1d", &one_d, &prior);
    let sweep = groups("s-sweep");
    let (six, eight) = (&sweep["model.skills=6"], &sweep["model.skills=8"]);
    assert!(show("S=8 (seeds 0-4) vs S=6", six, &eight[..5]));
    assert!(show("S=8 (seeds 0-4) vs synthetic-1d", &one_d, &eight[..5]));
    assert!(!show(
        "S-sweep S=6 (seeds 0-4) vs synthetic-1d (the same config)",
        &one_d,
        &six[..5]
    ));
    // Recorded in docs/reproducibility.md: the prior's shift of label accuracy
    // (median 0.9899 vs 0.9894) is too small for 5 against 10 seeds (p 0.21).
    assert!(!prior_fires);
}
