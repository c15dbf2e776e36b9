//! `skid verify --distribution`: the fair check across numeric platforms.
//!
//! Training is chaotic: on another numeric platform (docs/reproducibility.md)
//! one run's bits, and after thousands of iterations its metrics, differ from
//! the stored run of the same seed without anything being wrong. What must
//! hold is the distribution over seeds. For each metric of [`METRICS`] (the
//! final boundary F1, label accuracy, missed skills and test LL of Sec. IV)
//! the check reports the stored and the fresh seeds' quartiles and a
//! permutation p-value of the Mann–Whitney rank statistic: how often a random
//! split of the pooled seeds into groups of the two sizes separates them at
//! least as well. Ranks, not values: one chaotic seed (a run that collapsed,
//! F1 0.74 among 0.93s) weighs no more than any other.
//!
//! The rule: a metric differs when its p-value is at most
//! [`FAMILY_ALPHA`] / 4 (Bonferroni over the four metrics), and the check
//! fires when any metric differs. The p-value is exact (every split of the
//! pooled seeds into groups of the two sizes) up to [`EXACT_SPLITS`] splits,
//! else estimated from [`SAMPLED_SPLITS`] random splits with a fixed seed.
//! If the seeds of both sides come from one distribution, the rule fires in
//! at most 5 % of comparisons; [`false_alarms`] measures it on stored seeds.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use thiserror::Error;

use super::plan::Plan;
use super::run::Layout;

/// The metrics compared, as dotted keys of `summary.json`.
pub const METRICS: [&str; 4] = [
    "final.boundary_f1",
    "final.label_accuracy",
    "final.missed_skills",
    "final.test_ll",
];
/// Chance that the check fires on two samples of one distribution, at most.
pub const FAMILY_ALPHA: f64 = 0.05;
/// Fewest seeds per side: with 3 per side no split is rare enough to fire.
pub const MIN_SEEDS: usize = 4;
/// Up to this many splits the p-value is exact.
pub const EXACT_SPLITS: u64 = 200_000;
/// Random splits for a larger pool.
pub const SAMPLED_SPLITS: usize = 20_000;

/// One seed's values of [`METRICS`].
pub type Metrics = [f64; METRICS.len()];

#[derive(Debug, Error)]
pub enum DistributionError {
    #[error("reading {path}: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}: `{metric}` is missing or not a number; rerun the job so that its summary.json is complete")]
    Missing { path: PathBuf, metric: String },
    #[error("{what}: {n} seeds stored; the distribution check needs at least {MIN_SEEDS} on each side (run more seeds, e.g. `--seeds 0..5`)")]
    TooFew { what: String, n: usize },
}

/// First quartile, median and third quartile (linear interpolation between order statistics).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quartiles {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
}

impl Quartiles {
    pub fn of(values: &[f64]) -> Self {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Self {
            q1: quantile(&v, 0.25),
            median: quantile(&v, 0.5),
            q3: quantile(&v, 0.75),
        }
    }
}

/// The `p` quantile of sorted, non-empty `v`.
fn quantile(v: &[f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + frac * (v[hi] - v[lo])
}

/// One metric's comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricCheck {
    pub metric: &'static str,
    pub stored: Quartiles,
    pub fresh: Quartiles,
    /// Share of the pooled seeds' splits that differ at least as much (rank statistic).
    pub p: f64,
    pub differs: bool,
}

/// `final.test_ll  stored median -5.0735 [Q1 -23.0485, Q3 9.9315]  fresh … p 0.2308`.
impl std::fmt::Display for MetricCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (s, n) = (&self.stored, &self.fresh);
        write!(
            f,
            "{:<22} stored median {:>10.4} [Q1 {:.4}, Q3 {:.4}]  fresh {:>10.4} [{:.4}, {:.4}]  p {:.4}{}",
            self.metric,
            s.median,
            s.q1,
            s.q3,
            n.median,
            n.q1,
            n.q3,
            self.p,
            if self.differs { "  DIFFERS" } else { "" }
        )
    }
}

/// The Mann–Whitney statistic of a split of `pool` into the group `inside`
/// (A) and the rest (B): |Σ over pairs (a, b) of sign(a − b)|, i.e. twice the
/// distance of U from its centre. Ties count 0; it uses ranks only, so one
/// outlying seed moves it no more than any other seed.
fn statistic(pool: &[f64], inside: &[bool]) -> f64 {
    let pick = |want: bool| {
        pool.iter()
            .zip(inside)
            .filter(move |(_, &i)| i == want)
            .map(|(x, _)| *x)
    };
    let s: i64 = pick(true)
        .map(|a| {
            pick(false)
                .map(|b| (a > b) as i64 - (a < b) as i64)
                .sum::<i64>()
        })
        .sum();
    s.abs() as f64
}

/// The null distribution of [`statistic`] over the splits of a pool into a
/// group of `k` and the rest, sorted: exact or sampled.
struct Null(Vec<f64>);

impl Null {
    fn new(pool: &[f64], k: usize) -> Self {
        let stat = |inside: &[bool]| statistic(pool, inside);
        let mut t = Vec::new();
        if binomial(pool.len(), k) <= EXACT_SPLITS {
            let mut inside = vec![false; pool.len()];
            for_each_subset(pool.len(), k, &mut |idx| {
                inside.fill(false);
                idx.iter().for_each(|&i| inside[i] = true);
                t.push(stat(&inside));
            });
        } else {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5EED);
            let mut inside = vec![false; pool.len()];
            for _ in 0..SAMPLED_SPLITS {
                inside.fill(false);
                for i in rand::seq::index::sample(&mut rng, pool.len(), k) {
                    inside[i] = true;
                }
                t.push(stat(&inside));
            }
        }
        t.sort_by(f64::total_cmp);
        Self(t)
    }

    /// Share of splits with a statistic ≥ `observed` (an integer).
    fn p(&self, observed: f64) -> f64 {
        let at_least = self.0.len() - self.0.partition_point(|&t| t < observed - 0.5);
        at_least as f64 / self.0.len() as f64
    }
}

fn binomial(n: usize, k: usize) -> u64 {
    (0..k.min(n - k)).fold(1u64, |acc, i| {
        acc.saturating_mul((n - i) as u64) / (i as u64 + 1)
    })
}

/// Calls `f` with every `k`-subset of `0..n` (indices ascending).
fn for_each_subset(n: usize, k: usize, f: &mut dyn FnMut(&[usize])) {
    fn go(start: usize, n: usize, k: usize, cur: &mut Vec<usize>, f: &mut dyn FnMut(&[usize])) {
        if cur.len() == k {
            return f(cur);
        }
        for i in start..=n - (k - cur.len()) {
            cur.push(i);
            go(i + 1, n, k, cur, f);
            cur.pop();
        }
    }
    go(0, n, k, &mut Vec::with_capacity(k), f);
}

fn column(rows: &[Metrics], m: usize) -> Vec<f64> {
    rows.iter().map(|r| r[m]).collect()
}

/// Compares fresh seeds with stored ones, metric by metric, by the rule of this module.
pub fn check(stored: &[Metrics], fresh: &[Metrics]) -> Vec<MetricCheck> {
    let threshold = FAMILY_ALPHA / METRICS.len() as f64;
    METRICS
        .iter()
        .enumerate()
        .map(|(m, &metric)| {
            let (s, f) = (column(stored, m), column(fresh, m));
            let pool: Vec<f64> = f.iter().chain(&s).copied().collect();
            let inside: Vec<bool> = (0..pool.len()).map(|i| i < f.len()).collect();
            let p = Null::new(&pool, f.len()).p(statistic(&pool, &inside));
            MetricCheck {
                metric,
                stored: Quartiles::of(&s),
                fresh: Quartiles::of(&f),
                p,
                differs: p <= threshold,
            }
        })
        .collect()
}

/// Whether the check fires: some metric differs.
pub fn fires(checks: &[MetricCheck]) -> bool {
    checks.iter().any(|c| c.differs)
}

/// How often the rule fires when both sides come from the same seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct FalseAlarms {
    /// Splits of the seeds into `fresh` and the rest that were tried (all of them).
    pub splits: usize,
    /// Splits on which the check fired.
    pub fired: usize,
    /// Per metric of [`METRICS`], splits on which it differed.
    pub per_metric: [usize; METRICS.len()],
}

impl FalseAlarms {
    pub fn rate(&self) -> f64 {
        self.fired as f64 / self.splits as f64
    }
}

/// Splits `seeds` into `fresh` and the rest in every way and counts how often
/// [`check`] fires: its false-alarm rate on these seeds. (The pool of every
/// split is the same, so the null distribution is computed once per metric.)
pub fn false_alarms(seeds: &[Metrics], fresh: usize) -> FalseAlarms {
    let threshold = FAMILY_ALPHA / METRICS.len() as f64;
    let nulls: Vec<(Vec<f64>, Null)> = (0..METRICS.len())
        .map(|m| {
            let pool = column(seeds, m);
            let null = Null::new(&pool, fresh);
            (pool, null)
        })
        .collect();
    let mut out = FalseAlarms {
        splits: 0,
        fired: 0,
        per_metric: [0; METRICS.len()],
    };
    let mut inside = vec![false; seeds.len()];
    for_each_subset(seeds.len(), fresh, &mut |idx| {
        inside.fill(false);
        idx.iter().for_each(|&i| inside[i] = true);
        let mut any = false;
        for (m, (pool, null)) in nulls.iter().enumerate() {
            if null.p(statistic(pool, &inside)) <= threshold {
                out.per_metric[m] += 1;
                any = true;
            }
        }
        out.splits += 1;
        out.fired += usize::from(any);
    });
    out
}

/// The [`METRICS`] of one `summary.json`.
pub fn read_metrics(path: &Path) -> Result<Metrics, DistributionError> {
    let read = |reason: String| DistributionError::Read {
        path: path.to_path_buf(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|e| read(e.to_string()))?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| read(e.to_string()))?;
    let mut out = [0.0; METRICS.len()];
    for (slot, metric) in out.iter_mut().zip(METRICS) {
        let leaf = metric.split('.').try_fold(&v, |node, key| node.get(key));
        *slot =
            leaf.and_then(serde_json::Value::as_f64)
                .ok_or_else(|| DistributionError::Missing {
                    path: path.to_path_buf(),
                    metric: metric.to_string(),
                })?;
    }
    Ok(out)
}

/// The stored seeds of each sweep point of `plan` in `layout`, keyed by the
/// point (`model.skills=8`, or the spec's name without a sweep); points with
/// no stored job are left out.
pub fn stored_groups(
    plan: &Plan,
    layout: &Layout,
) -> Result<BTreeMap<String, Vec<Metrics>>, DistributionError> {
    let mut groups: BTreeMap<String, Vec<Metrics>> = BTreeMap::new();
    for job in &plan.jobs {
        let summary = layout.job_dir(job).join("summary.json");
        if !summary.exists() {
            continue;
        }
        let key = if job.point.is_empty() {
            plan.spec.clone()
        } else {
            let parts: Vec<String> = job.point.iter().map(|(k, v)| format!("{k}={v}")).collect();
            parts.join(",")
        };
        groups.entry(key).or_default().push(read_metrics(&summary)?);
    }
    Ok(groups)
}

/// One sweep point's comparison of stored and fresh seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupCheck {
    pub group: String,
    pub n_stored: usize,
    pub n_fresh: usize,
    pub metrics: Vec<MetricCheck>,
}

/// Compares every sweep point of `plan` that `fresh` holds with the same point in `stored`.
pub fn compare(
    plan: &Plan,
    stored: &Layout,
    fresh: &Layout,
) -> Result<Vec<GroupCheck>, DistributionError> {
    let stored_g = stored_groups(plan, stored)?;
    let fresh_g = stored_groups(plan, fresh)?;
    if fresh_g.is_empty() {
        return Err(DistributionError::TooFew {
            what: format!("{} in {}", plan.spec, fresh.results.display()),
            n: 0,
        });
    }
    let mut out = Vec::new();
    for (group, f) in fresh_g {
        let s = stored_g.get(&group).map_or(&[][..], Vec::as_slice);
        for (side, rows, dir) in [("stored", s, stored), ("fresh", &f[..], fresh)] {
            if rows.len() < MIN_SEEDS {
                return Err(DistributionError::TooFew {
                    what: format!("{group} ({side}, {})", dir.results.display()),
                    n: rows.len(),
                });
            }
        }
        out.push(GroupCheck {
            n_stored: s.len(),
            n_fresh: f.len(),
            metrics: check(s, &f),
            group,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(v: &[f64]) -> Vec<Metrics> {
        v.iter().map(|&x| [x, x / 10.0, 0.0, -x]).collect()
    }

    #[test]
    fn quartiles_interpolate_between_order_statistics() {
        let q = Quartiles::of(&[4.0, 1.0, 3.0, 2.0, 5.0]);
        assert_eq!((q.q1, q.median, q.q3), (2.0, 3.0, 4.0));
        let q = Quartiles::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!((q.q1, q.median, q.q3), (1.75, 2.5, 3.25));
    }

    #[test]
    fn every_subset_is_visited_once() {
        let mut seen = Vec::new();
        for_each_subset(5, 2, &mut |s| seen.push(s.to_vec()));
        assert_eq!(seen.len(), 10);
        assert_eq!(seen[0], vec![0, 1]);
        assert_eq!(seen[9], vec![3, 4]);
        assert_eq!(binomial(10, 5), 252);
        assert_eq!(binomial(15, 5), 3003);
    }

    /// Known answer: 5 fresh seeds all above 5 stored ones (statistic 25). Of
    /// the 252 splits of the pool, only this one and its mirror reach it:
    /// p = 2/252 ≈ 0.0079 ≤ 0.0125, so the metrics differ (missed skills, all
    /// zero on both sides, has statistic 0 and p = 1).
    #[test]
    fn separated_samples_fire_with_the_exact_p_value() {
        let stored = rows(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        let fresh = rows(&[11.0, 12.0, 13.0, 14.0, 15.0]);
        let c = check(&stored, &fresh);
        assert!((c[0].p - 2.0 / 252.0).abs() < 1e-12, "{c:?}");
        assert!(c[0].differs && c[1].differs && c[3].differs);
        assert_eq!((c[2].p, c[2].differs), (1.0, false));
        assert!(fires(&c));
        assert_eq!(c[0].fresh.median, 13.0);
    }

    #[test]
    fn interleaved_samples_do_not_fire() {
        let stored = rows(&[1.0, 3.0, 5.0, 7.0, 9.0]);
        let fresh = rows(&[2.0, 4.0, 6.0, 8.0, 10.0]);
        let c = check(&stored, &fresh);
        assert!(!fires(&c), "{c:?}");
        assert!(c[0].p > 0.5);
    }

    #[test]
    fn a_large_pool_samples_its_splits_and_still_fires_on_a_shift() {
        let stored: Vec<f64> = (0..30).map(f64::from).collect();
        let fresh: Vec<f64> = (100..130).map(f64::from).collect();
        assert!(binomial(60, 30) > EXACT_SPLITS);
        let c = check(&rows(&stored), &rows(&fresh));
        assert!(c[0].differs && c[0].p < 1e-3, "{:?}", c[0]);
    }

    /// On ten distinct values split 5/5, p ≤ 0.0125 only for complete
    /// separation (2 of 252 splits); with one metric varying, the false-alarm
    /// rate is 2/252. Statistic 23 (one pair swapped) has p = 4/252 = 0.016.
    #[test]
    fn the_false_alarm_count_of_a_known_pool() {
        let seeds: Vec<Metrics> = (0..10).map(|i| [f64::from(i), 0.0, 0.0, 0.0]).collect();
        let fa = false_alarms(&seeds, 5);
        assert_eq!((fa.splits, fa.fired), (252, 2));
        assert_eq!(fa.per_metric, [2, 0, 0, 0]);
        let pool: Vec<f64> = (0..10).map(f64::from).collect();
        let mut inside = vec![false; 10];
        [0, 1, 2, 3, 5].iter().for_each(|&i| inside[i] = true);
        assert_eq!(statistic(&pool, &inside), 23.0);
        assert!((Null::new(&pool, 5).p(23.0) - 4.0 / 252.0).abs() < 1e-12);
    }
}
