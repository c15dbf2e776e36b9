//! Ground-truth metrics of a trained model on data whose generator kept the truth
//! (design note, "What a run reports"): missed skills (paper Fig. missed_skills (b),
//! Sec. III-B), and, beyond the paper, boundary F1, segment-count accuracy, skill-label
//! accuracy after Hungarian matching, and the error of the learned skill conditioning
//! (paper Sec. II-A, Fig. results_condition) against the true transition frequencies.
//!
//! Every function is pure, on plain slices; each definition is written out in its doc
//! comment so that result tables can cite it. Inputs that break a function's contract
//! (lengths that disagree, labels out of range) are bugs of the caller and panic
//! with a message naming the argument.

use serde::{Deserialize, Serialize};

use super::hungarian::hungarian_max;
use crate::data::skill_id;

/// Micro-averaged boundary detection score, see [`boundary_f1`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoundaryScore {
    /// tp / n_pred (1 when n_pred = 0: no predicted boundary is wrong).
    pub precision: f64,
    /// tp / n_true (1 when n_true = 0: no true boundary is missed).
    pub recall: f64,
    /// 2 P R / (P + R), 0 when P + R = 0.
    pub f1: f64,
    /// Predicted boundaries matched one-to-one to a true boundary within the tolerance.
    pub tp: usize,
    /// Predicted internal boundaries, over all trajectories.
    pub n_pred: usize,
    /// True internal boundaries, over all trajectories.
    pub n_true: usize,
}

/// Boundary F1 (design note: "boundary F1 within ±5 steps", default `tol` = 5 steps).
///
/// Definition. `pred[k]` and `truth[k]` are the *internal* segment boundaries of
/// trajectory k, in steps (predicted ones may be fractional; order does not matter).
/// Per trajectory, a maximum one-to-one matching pairs predicted boundaries p with
/// true boundaries t such that |p − t| ≤ tol; tp is its size, summed over
/// trajectories. Micro-averaged over the data set: precision = tp / n_pred,
/// recall = tp / n_true, F1 = 2 P R / (P + R). An empty denominator makes its ratio 1
/// (vacuously nothing wrong / nothing missed), so no boundaries anywhere gives
/// P = R = F1 = 1, and boundaries on one side only give F1 = 0.
///
/// # Panics
/// If `pred` and `truth` differ in length or a predicted boundary is not finite.
pub fn boundary_f1(pred: &[Vec<f64>], truth: &[Vec<usize>], tol: f64) -> BoundaryScore {
    assert_eq!(
        pred.len(),
        truth.len(),
        "boundary_f1: pred has {} trajectories, truth {}; pass one entry per trajectory in both",
        pred.len(),
        truth.len()
    );
    let (mut tp, mut n_pred, mut n_true) = (0, 0, 0);
    for (p, t) in pred.iter().zip(truth) {
        assert!(
            p.iter().all(|b| b.is_finite()),
            "boundary_f1: non-finite predicted boundary {p:?}"
        );
        tp += matched_boundaries(p, t, tol);
        n_pred += p.len();
        n_true += t.len();
    }
    score(tp, n_pred, n_true)
}

fn ratio_or_one(num: usize, den: usize) -> f64 {
    if den == 0 {
        1.0
    } else {
        num as f64 / den as f64
    }
}

/// Size of a maximum one-to-one matching of `pred` to `truth` with |p − t| ≤ tol.
///
/// Greedy two-pointer on the sorted lists; it is optimal. Let p and t be the smallest
/// boundaries left. (a) If p < t − tol, p is too far from t and from every later true
/// boundary (all ≥ t), so dropping p loses nothing; (b) symmetrically if t < p − tol.
/// (c) Otherwise |p − t| ≤ tol and some maximum matching contains (p, t): take any
/// maximum matching M. If p and t are both free in M, add the pair. If only one is
/// matched, re-point that pair to the other. If M has (p, t') and (p', t), then
/// p' ≥ p and t' ≥ t give p' − t' ≤ p' − t ≤ tol and t' − p' ≤ t' − p ≤ tol, so
/// swapping to (p, t), (p', t') keeps M valid and as large. Induction on what is left.
/// ([`matched_in_spans`] generalises it to rests; this one is kept as it was, so
/// stored scores are recomputed bit for bit.)
fn matched_boundaries(pred: &[f64], truth: &[usize], tol: f64) -> usize {
    let mut p = pred.to_vec();
    p.sort_by(f64::total_cmp);
    let mut t: Vec<f64> = truth.iter().map(|&b| b as f64).collect();
    t.sort_by(f64::total_cmp);
    let (mut i, mut j, mut hits) = (0, 0, 0);
    while i < p.len() && j < t.len() {
        if (p[i] - t[j]).abs() <= tol {
            hits += 1;
            i += 1;
            j += 1;
        } else if p[i] < t[j] {
            i += 1;
        } else {
            j += 1;
        }
    }
    hits
}

/// Size of a maximum one-to-one matching of `pred` to the true `spans` where p
/// matches span [lo, hi] if lo − tol ≤ p ≤ hi + tol. The spans must be ordered
/// with both ends non-decreasing (true of points and of disjoint rests).
///
/// Greedy two-pointer on the sorted lists; it is optimal. Let p be the smallest
/// prediction and s = [lo, hi] the first span left. (a) If p < lo − tol, p is
/// below every later span too (their lo are ≥ lo), so dropping p loses nothing;
/// (b) if p > hi + tol, every later prediction is above s too, so dropping s loses
/// nothing. (c) Otherwise p matches s and some maximum matching contains (p, s):
/// take any maximum matching M. If p and s are both free in M, add the pair. If
/// only one is matched, re-point that pair to the other. If M has (p, s') and
/// (p', s), then p' ≥ p ≥ lo − tol and p' ≤ hi + tol ≤ hi' + tol give (p', s'),
/// and p ≤ p' ≤ hi + tol with p ≥ lo − tol gives (p, s), so swapping keeps M valid
/// and as large. Induction on what is left.
fn matched_in_spans(pred: &[f64], spans: &[[f64; 2]], tol: f64) -> usize {
    assert!(
        spans
            .windows(2)
            .all(|w| w[0][0] <= w[1][0] && w[0][1] <= w[1][1])
            && spans.iter().all(|s| s[0] <= s[1]),
        "matched_in_spans: spans {spans:?} are not ordered"
    );
    let mut p = pred.to_vec();
    p.sort_by(f64::total_cmp);
    let (mut i, mut j, mut hits) = (0, 0, 0);
    while i < p.len() && j < spans.len() {
        let [lo, hi] = spans[j];
        if p[i] < lo - tol {
            i += 1;
        } else if p[i] > hi + tol {
            j += 1;
        } else {
            hits += 1;
            i += 1;
            j += 1;
        }
    }
    hits
}

/// Rest-aware boundary F1 (issue 19, "the metric"): as [`boundary_f1`], but a
/// predicted boundary matches a true one if it lies inside the rest around it,
/// widened by `tol` on both sides. On the human-motion stand-ins the true
/// boundary is the middle of a rest of 10-40 steps, where any cut is as right as
/// another; `rests[k]` holds, per internal boundary of trajectory k, the first
/// and last step of its rest. Where a rest is a single step (no rest) the score
/// is [`boundary_f1`]'s.
///
/// # Panics
/// If the lengths disagree (trajectories, or rests and boundaries of one
/// trajectory, as `truth[k]` gives them), a rest does not hold its boundary, or
/// a predicted boundary is not finite.
pub fn rest_boundary_f1(
    pred: &[Vec<f64>],
    truth: &[Vec<usize>],
    rests: &[Vec<[usize; 2]>],
    tol: f64,
) -> BoundaryScore {
    assert_eq!(pred.len(), truth.len(), "rest_boundary_f1: pred has {} trajectories, truth {}; pass one entry per trajectory in both", pred.len(), truth.len());
    assert_eq!(
        rests.len(),
        truth.len(),
        "rest_boundary_f1: rests has {} trajectories, truth {}",
        rests.len(),
        truth.len()
    );
    let (mut tp, mut n_pred, mut n_true) = (0, 0, 0);
    for ((p, t), r) in pred.iter().zip(truth).zip(rests) {
        assert_eq!(
            r.len(),
            t.len(),
            "rest_boundary_f1: {} rests for {} boundaries",
            r.len(),
            t.len()
        );
        assert!(
            r.iter().zip(t).all(|(&[lo, hi], &b)| lo <= b && b <= hi),
            "rest_boundary_f1: rests {r:?} do not hold the boundaries {t:?}"
        );
        assert!(
            p.iter().all(|b| b.is_finite()),
            "rest_boundary_f1: non-finite predicted boundary {p:?}"
        );
        let spans: Vec<[f64; 2]> = r.iter().map(|&[lo, hi]| [lo as f64, hi as f64]).collect();
        tp += matched_in_spans(p, &spans, tol);
        n_pred += p.len();
        n_true += t.len();
    }
    score(tp, n_pred, n_true)
}

/// Precision, recall and F1 of `tp` hits among `n_pred` predicted and `n_true`
/// true boundaries (see [`boundary_f1`] for the empty cases).
fn score(tp: usize, n_pred: usize, n_true: usize) -> BoundaryScore {
    let precision = ratio_or_one(tp, n_pred);
    let recall = ratio_or_one(tp, n_true);
    let f1 = if precision + recall > 0.0 {
        2.0 * precision * recall / (precision + recall)
    } else {
        0.0
    };
    BoundaryScore {
        precision,
        recall,
        f1,
        tp,
        n_pred,
        n_true,
    }
}

/// Accuracy of the number of segments (design note, "What a run reports").
///
/// Definition: the fraction of trajectories k with `pred[k] == truth[k]`, where each
/// entry is a trajectory's number of segments (skills used). NaN for no trajectories.
///
/// # Panics
/// If `pred` and `truth` differ in length.
pub fn segment_count_accuracy(pred: &[usize], truth: &[usize]) -> f64 {
    assert_eq!(pred.len(), truth.len(), "segment_count_accuracy: pred has {} trajectories, truth {}; pass one count per trajectory in both", pred.len(), truth.len());
    let hits = pred.iter().zip(truth).filter(|(p, t)| p == t).count();
    hits as f64 / pred.len() as f64
}

/// Skill-label accuracy after matching learned to true skills, see [`label_accuracy`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabelScore {
    /// Steps whose learned label maps to their true label, over all steps.
    pub accuracy: f64,
    /// For each learned skill, the true skill it is matched to, if any.
    pub mapping: Vec<Option<usize>>,
    /// `confusion[i][j]`: steps with learned label i and true label j (n_pred × n_true).
    pub confusion: Vec<Vec<u64>>,
}

/// Skill-label accuracy after Hungarian matching (design note, "What a run reports").
///
/// Definition. `pred[k][t]` ∈ 0..n_pred and `truth[k][t]` ∈ 0..n_true are the learned
/// and true skill labels of step t of trajectory k. The confusion matrix C counts
/// steps per (learned, true) pair over all steps of all trajectories. The mapping is a
/// one-to-one assignment of learned to true skills maximising the matched steps
/// Σ C[i][m(i)] ([`hungarian_max`] on C), with pairs of zero overlap (C[i][m(i)] = 0)
/// removed, so that a learned skill that never co-occurs with a true skill stays
/// unmapped instead of taking an arbitrary leftover. accuracy = Σ C[i][m(i)] / all
/// steps; NaN when there are no steps.
///
/// # Panics
/// If the trajectory counts or the lengths of a trajectory differ, or a label is out
/// of range.
pub fn label_accuracy(
    pred: &[Vec<usize>],
    truth: &[Vec<usize>],
    n_pred: usize,
    n_true: usize,
) -> LabelScore {
    let confusion = confusion_matrix(pred, truth, n_pred, n_true);
    let weights: Vec<Vec<f64>> = confusion
        .iter()
        .map(|r| r.iter().map(|&c| c as f64).collect())
        .collect();
    let mapping: Vec<Option<usize>> = hungarian_max(&weights)
        .into_iter()
        .enumerate()
        .map(|(i, m)| m.filter(|&j| confusion[i][j] > 0))
        .collect();
    let matched: u64 = mapping
        .iter()
        .enumerate()
        .filter_map(|(i, m)| m.map(|j| confusion[i][j]))
        .sum();
    let steps: u64 = confusion.iter().flatten().sum();
    LabelScore {
        accuracy: matched as f64 / steps as f64,
        mapping,
        confusion,
    }
}

fn confusion_matrix(
    pred: &[Vec<usize>],
    truth: &[Vec<usize>],
    n_pred: usize,
    n_true: usize,
) -> Vec<Vec<u64>> {
    assert_eq!(pred.len(), truth.len(), "label_accuracy: pred has {} trajectories, truth {}; pass one label sequence per trajectory in both", pred.len(), truth.len());
    let mut confusion = vec![vec![0u64; n_true]; n_pred];
    for (k, (p, t)) in pred.iter().zip(truth).enumerate() {
        assert_eq!(p.len(), t.len(), "label_accuracy: trajectory {k} has {} predicted labels and {} true ones; pass one label per step in both", p.len(), t.len());
        for (&i, &j) in p.iter().zip(t) {
            assert!(i < n_pred, "label_accuracy: learned label {i} in trajectory {k} is not below n_pred = {n_pred}");
            assert!(
                j < n_true,
                "label_accuracy: true label {j} in trajectory {k} is not below n_true = {n_true}"
            );
            confusion[i][j] += 1;
        }
    }
    confusion
}

/// Missed skills of a learned library, see [`missed_skills`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissedSkills {
    /// True skills that no learned skill matches.
    pub missed: usize,
    /// True skills, G (G − 1).
    pub total: usize,
    /// For each true skill (by [`skill_id`]), the learned skill that matches it best.
    pub matched_by: Vec<Option<usize>>,
}

/// Missed skills (paper Fig. missed_skills (b): "skills that were not recognized and
/// learned"; design note, "What a run reports").
///
/// Definition. `library[s]` is learned skill s decoded with a one-hot z_s: its
/// (start point, end point) in raw data units. `goals` are the G goal positions. The
/// true skills are the pairs goal a → goal b, a ≠ b, numbered by [`skill_id`]
/// (a (G − 1) + b − [b > a]). True skill a → b is *found* by learned skill s when
/// ‖start_s − goal_a‖ ≤ tol and ‖end_s − goal_b‖ ≤ tol (Euclidean); `matched_by`
/// names the finding skill with the smallest sum of the two distances (lowest index on
/// ties). missed = true skills found by no learned skill. The matching is not
/// one-to-one, and only endpoints count: a composite learned skill a → b → c matches
/// the true a → c if there is one, and a → b → a matches nothing.
/// Default tol: [`default_skill_tolerance`].
///
/// # Panics
/// If a point's dimension differs from the goals'.
pub fn missed_skills(
    library: &[(Vec<f64>, Vec<f64>)],
    goals: &[Vec<f64>],
    tol: f64,
) -> MissedSkills {
    let g = goals.len();
    let mut matched_by = vec![None; g * g.saturating_sub(1)];
    for (a, goal_a) in goals.iter().enumerate() {
        for (b, goal_b) in goals.iter().enumerate().filter(|&(b, _)| b != a) {
            matched_by[skill_id(a, b, g)] = best_match(library, goal_a, goal_b, tol);
        }
    }
    let missed = matched_by.iter().filter(|m| m.is_none()).count();
    MissedSkills {
        missed,
        total: matched_by.len(),
        matched_by,
    }
}

/// Learned skill starting within `tol` of `from` and ending within `tol` of `to` with
/// the smallest summed distance, if any.
fn best_match(
    library: &[(Vec<f64>, Vec<f64>)],
    from: &[f64],
    to: &[f64],
    tol: f64,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (s, (start, end)) in library.iter().enumerate() {
        let (d_start, d_end) = (distance(start, from), distance(end, to));
        if d_start <= tol && d_end <= tol && best.is_none_or(|(_, d)| d_start + d_end < d) {
            best = Some((s, d_start + d_end));
        }
    }
    best.map(|(s, _)| s)
}

fn distance(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len(), "missed_skills: a point has {} dimensions and a goal {}; decode the library in the goals' raw units", x.len(), y.len());
    x.iter()
        .zip(y)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt()
}

/// Default tolerance of [`missed_skills`]: half the smallest Euclidean distance between
/// two goals (design note, "What a run reports"), so that a point is within tolerance
/// of at most one goal (of two only when exactly at their midpoint).
///
/// # Panics
/// If there are fewer than two goals.
pub fn default_skill_tolerance(goals: &[Vec<f64>]) -> f64 {
    assert!(
        goals.len() >= 2,
        "default_skill_tolerance: {} goal(s) given; skills need at least two goals",
        goals.len()
    );
    let mut d_min = f64::INFINITY;
    for (a, x) in goals.iter().enumerate() {
        for y in &goals[a + 1..] {
            d_min = d_min.min(distance(x, y));
        }
    }
    0.5 * d_min
}

/// Counts of skill transitions i → j (design note: "the empirical skill-transition
/// frequencies of the test segmentations", beside the learned conditioning of Fig.
/// results_condition).
///
/// Definition: `counts[i][j]` = number of consecutive pairs (seq[k], seq[k + 1]) =
/// (i, j) over all sequences. A sequence is the per-segment skill order of one
/// trajectory (not per-step labels, which would be almost all self-transitions).
///
/// # Panics
/// If a label is not below `n`.
pub fn transition_counts(seqs: &[Vec<usize>], n: usize) -> Vec<Vec<f64>> {
    let mut counts = vec![vec![0.0; n]; n];
    for seq in seqs {
        for pair in seq.windows(2) {
            assert!(
                pair[0] < n && pair[1] < n,
                "transition_counts: label in {pair:?} is not below n = {n}"
            );
            counts[pair[0]][pair[1]] += 1.0;
        }
    }
    counts
}

/// Each row divided by its sum, so non-empty rows sum to 1; all-zero rows stay 0.
pub fn row_normalize(m: &[Vec<f64>]) -> Vec<Vec<f64>> {
    m.iter().map(|row| normalized(row)).collect()
}

fn normalized(row: &[f64]) -> Vec<f64> {
    let sum: f64 = row.iter().sum();
    if sum == 0.0 {
        row.to_vec()
    } else {
        row.iter().map(|x| x / sum).collect()
    }
}

/// Error of the learned skill conditioning against the true transition structure
/// (design note, "What a run reports"; the conditioning is the layer of paper Sec.
/// II-A that adds to the logits of z^n given z^{n−1}).
///
/// Definition. `learned` is the model's S × S row-stochastic conditioning matrix:
/// row i = previous learned skill, column j = next learned skill. `mapping[i]` is the
/// true skill of learned skill i (from [`label_accuracy`]). `true_transitions` is
/// the n_true × n_true true transition-frequency matrix (rows are renormalised here, so
/// raw counts also do). For each learned row i with mapping[i] = a whose true row a has
/// any transitions:
/// 1. project into true-skill space: P[b] = Σ_{j : mapping[j] = b} learned[i][j],
///    dropping the mass of unmapped columns;
/// 2. renormalise P to sum 1 (if all of row i's mass was on unmapped columns, the row
///    counts as distance 1, the maximum);
/// 3. distance_i = ½ Σ_b |P[b] − Q_a[b]|, the total-variation distance to the true
///    row Q_a, in [0, 1].
///
/// The result is the mean of distance_i over those rows; None if no row qualifies.
///
/// # Panics
/// If `learned` is not S × S with S = `mapping.len()`, `true_transitions` is not
/// square, or a mapping points outside it.
pub fn conditioning_error(
    learned: &[Vec<f64>],
    mapping: &[Option<usize>],
    true_transitions: &[Vec<f64>],
) -> Option<f64> {
    check_conditioning_shapes(learned, mapping, true_transitions);
    let truth = row_normalize(true_transitions);
    let n_true = truth.len();
    let distances: Vec<f64> = learned
        .iter()
        .zip(mapping)
        .filter_map(|(row, m)| m.map(|a| (row, &truth[a])))
        .filter(|(_, q)| q.iter().any(|&x| x > 0.0))
        .map(|(row, q)| {
            let mut p = vec![0.0; n_true];
            for (&mass, m) in row.iter().zip(mapping) {
                if let Some(b) = m {
                    p[*b] += mass;
                }
            }
            if p.iter().sum::<f64>() > 0.0 {
                0.5 * normalized(&p)
                    .iter()
                    .zip(q)
                    .map(|(x, y)| (x - y).abs())
                    .sum::<f64>()
            } else {
                1.0
            }
        })
        .collect();
    if distances.is_empty() {
        None
    } else {
        Some(distances.iter().sum::<f64>() / distances.len() as f64)
    }
}

fn check_conditioning_shapes(
    learned: &[Vec<f64>],
    mapping: &[Option<usize>],
    true_transitions: &[Vec<f64>],
) {
    let s = mapping.len();
    assert_eq!(learned.len(), s, "conditioning_error: learned has {} rows but mapping has {s} entries; pass the S x S conditioning matrix and one mapping entry per learned skill", learned.len());
    for (i, row) in learned.iter().enumerate() {
        assert_eq!(
            row.len(),
            s,
            "conditioning_error: learned row {i} has {} entries, expected S = {s}",
            row.len()
        );
    }
    let n = true_transitions.len();
    for (a, row) in true_transitions.iter().enumerate() {
        assert_eq!(
            row.len(),
            n,
            "conditioning_error: true_transitions row {a} has {} entries, expected n_true = {n}",
            row.len()
        );
    }
    for (i, m) in mapping.iter().enumerate() {
        assert!(
            m.is_none_or(|a| a < n),
            "conditioning_error: mapping[{i}] = {m:?} is not below n_true = {n}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    // --- boundary F1 ---

    #[test]
    fn one_hit_among_two_predicted_and_three_true_gives_f1_of_0_4() {
        let s = boundary_f1(&[vec![52.0, 140.0]], &[vec![50, 100, 150]], 5.0);
        assert_eq!((s.tp, s.n_pred, s.n_true), (1, 2, 3));
        assert!(
            close(s.precision, 0.5) && close(s.recall, 1.0 / 3.0) && close(s.f1, 0.4),
            "{s:?}"
        );
    }

    #[test]
    fn boundary_at_exactly_the_tolerance_counts_and_just_beyond_does_not() {
        assert_eq!(boundary_f1(&[vec![55.0]], &[vec![50]], 5.0).tp, 1);
        assert_eq!(boundary_f1(&[vec![44.99]], &[vec![50]], 5.0).tp, 0);
        assert_eq!(boundary_f1(&[vec![55.01]], &[vec![50]], 5.0).tp, 0);
    }

    #[test]
    fn one_predicted_boundary_near_two_true_ones_counts_once() {
        let s = boundary_f1(&[vec![50.0]], &[vec![48, 52]], 5.0);
        assert_eq!(s.tp, 1);
        assert!(close(s.precision, 1.0) && close(s.recall, 0.5));
    }

    #[test]
    fn matching_is_optimal_where_nearest_first_would_lose_a_hit() {
        // Nearest-first pairs 54 with 55 and leaves 50 and 59 unmatched (9 apart).
        // Optimal: 50-54 and 55-59 (both 4 apart).
        assert_eq!(boundary_f1(&[vec![55.0, 50.0]], &[vec![59, 54]], 5.0).tp, 2);
    }

    #[test]
    fn hits_are_counted_per_trajectory_and_micro_averaged() {
        // Trajectory 0: 1 hit of 1. Trajectory 1: its 10.0 would hit trajectory 0's truth if pooled.
        let s = boundary_f1(&[vec![10.0], vec![10.0, 90.0]], &[vec![10], vec![100]], 5.0);
        assert_eq!((s.tp, s.n_pred, s.n_true), (1, 3, 2));
        assert!(close(s.precision, 1.0 / 3.0) && close(s.recall, 0.5));
    }

    #[test]
    fn no_boundaries_anywhere_is_perfect_and_boundaries_on_one_side_only_score_zero() {
        let none = boundary_f1(&[vec![], vec![]], &[vec![], vec![]], 5.0);
        assert_eq!((none.precision, none.recall, none.f1), (1.0, 1.0, 1.0));
        let only_true = boundary_f1(&[vec![]], &[vec![50]], 5.0);
        assert_eq!((only_true.recall, only_true.f1), (0.0, 0.0));
        let only_pred = boundary_f1(&[vec![50.0]], &[vec![]], 5.0);
        assert_eq!((only_pred.precision, only_pred.f1), (0.0, 0.0));
    }

    // --- rest-aware boundaries ---

    #[test]
    fn a_cut_anywhere_in_the_rest_or_within_the_tolerance_of_it_counts() {
        let truth = [vec![50, 120]];
        let rests = [vec![[40, 60], [110, 130]]];
        let hit = |p: f64| rest_boundary_f1(&[vec![p]], &truth, &rests, 5.0).tp;
        assert_eq!([hit(35.0), hit(41.0), hit(60.0), hit(65.0)], [1, 1, 1, 1]);
        assert_eq!([hit(34.9), hit(65.1), hit(90.0)], [0, 0, 0]);
        // Today's ±5 F1 counts only 45..=55 for the first boundary.
        assert_eq!(boundary_f1(&[vec![41.0]], &truth, 5.0).tp, 0);
    }

    #[test]
    fn two_cuts_in_one_rest_count_once_and_the_matching_is_optimal() {
        let s = rest_boundary_f1(&[vec![42.0, 58.0]], &[vec![50]], &[vec![[40, 60]]], 5.0);
        assert_eq!((s.tp, s.n_pred, s.n_true), (1, 2, 1));
        // 62 fits both widened rests [35, 65] and [60, 85]; 58 only the first.
        // Pairing 62 with the first would lose a hit.
        let s = rest_boundary_f1(
            &[vec![62.0, 58.0]],
            &[vec![50, 75]],
            &[vec![[40, 60], [65, 80]]],
            5.0,
        );
        assert_eq!(s.tp, 2);
    }

    #[test]
    fn rests_of_one_step_give_the_plus_minus_tolerance_score() {
        let mut rng = rand_pcg::Pcg64::new(7, 11);
        use rand::Rng;
        for _ in 0..200 {
            let n = rng.gen_range(0..5);
            let mut t: Vec<usize> = (0..n).map(|_| rng.gen_range(1..199)).collect();
            t.sort_unstable();
            t.dedup();
            let p: Vec<f64> = (0..rng.gen_range(0..6))
                .map(|_| rng.gen_range(0.0..199.0))
                .collect();
            let points: Vec<[usize; 2]> = t.iter().map(|&b| [b, b]).collect();
            let a = boundary_f1(std::slice::from_ref(&p), std::slice::from_ref(&t), 5.0);
            let b = rest_boundary_f1(&[p], &[t], &[points], 5.0);
            assert_eq!(a, b);
        }
    }

    // --- segment counts ---

    #[test]
    fn segment_count_accuracy_is_the_fraction_of_equal_counts() {
        assert!(close(
            segment_count_accuracy(&[1, 2, 3, 3], &[1, 2, 2, 3]),
            0.75
        ));
        assert!(segment_count_accuracy(&[], &[]).is_nan());
    }

    // --- label accuracy ---

    #[test]
    fn permuted_labels_have_accuracy_one() {
        let truth = vec![vec![0, 0, 1, 1, 2], vec![2, 2, 0]];
        let pred: Vec<Vec<usize>> = truth
            .iter()
            .map(|s| s.iter().map(|&j| [2, 0, 1][j]).collect())
            .collect();
        let s = label_accuracy(&pred, &truth, 3, 3);
        assert_eq!(s.accuracy, 1.0);
        assert_eq!(s.mapping, vec![Some(1), Some(2), Some(0)]);
    }

    #[test]
    fn label_accuracy_counts_matched_steps_over_all_steps() {
        // Learned 0 covers true 0 (3 steps) and one step of true 1; learned 1 covers true 1.
        let s = label_accuracy(&[vec![0, 0, 0, 0, 1, 1]], &[vec![0, 0, 0, 1, 1, 1]], 2, 2);
        assert_eq!(s.confusion, vec![vec![3, 1], vec![0, 2]]);
        assert!(close(s.accuracy, 5.0 / 6.0));
    }

    #[test]
    fn a_learned_skill_split_in_two_is_matched_to_one_true_skill_only() {
        // Learned 0 and 1 both label true 0; only the larger part counts.
        let s = label_accuracy(&[vec![0, 0, 0, 1, 2, 2]], &[vec![0, 0, 0, 0, 1, 1]], 3, 2);
        assert_eq!(s.mapping, vec![Some(0), None, Some(1)]);
        assert!(close(s.accuracy, 5.0 / 6.0));
    }

    #[test]
    fn unused_learned_skills_stay_unmapped() {
        let s = label_accuracy(&[vec![0, 0, 1]], &[vec![0, 0, 1]], 4, 3);
        assert_eq!(s.mapping, vec![Some(0), Some(1), None, None]);
        assert_eq!(s.accuracy, 1.0);
    }

    #[test]
    #[should_panic(expected = "n_pred")]
    fn label_accuracy_rejects_a_label_out_of_range() {
        label_accuracy(&[vec![3]], &[vec![0]], 3, 1);
    }

    // --- missed skills ---

    fn p(x: f64) -> Vec<f64> {
        vec![x]
    }

    #[test]
    fn default_tolerance_is_half_the_smallest_goal_distance() {
        assert!(close(
            default_skill_tolerance(&[p(-1.0), p(0.0), p(1.0)]),
            0.5
        ));
        let square = [
            vec![1.0, 1.0],
            vec![-1.0, 1.0],
            vec![-1.0, -1.0],
            vec![1.0, -1.0],
        ];
        assert!(close(default_skill_tolerance(&square), 1.0));
    }

    #[test]
    fn a_full_library_misses_nothing_and_is_indexed_by_skill_id() {
        let goals = [p(-1.0), p(0.0), p(1.0)];
        let mut library = Vec::new();
        for a in 0..3 {
            for b in (0..3).filter(|&b| b != a) {
                library.push((p(goals[a][0] + 0.1), p(goals[b][0] - 0.1)));
            }
        }
        library.reverse(); // learned order is arbitrary
        let m = missed_skills(&library, &goals, 0.5);
        assert_eq!((m.missed, m.total), (0, 6));
        assert_eq!(m.matched_by, (0..6).rev().map(Some).collect::<Vec<_>>());
    }

    #[test]
    fn a_composite_learned_skill_matches_neither_of_its_parts() {
        // Goals -1, 0, 1. The library has 0 -> 1 -> 0 (start and end at goal 1) in place
        // of 0 -> 1 and 1 -> 0; the other four skills are learned.
        let goals = [p(-1.0), p(0.0), p(1.0)];
        let library = vec![
            (p(-1.0), p(0.0)),
            (p(-1.0), p(1.0)),
            (p(0.0), p(0.02)),
            (p(1.0), p(-1.0)),
            (p(1.0), p(0.0)),
        ];
        let m = missed_skills(&library, &goals, default_skill_tolerance(&goals));
        assert_eq!((m.missed, m.total), (2, 6));
        assert_eq!(m.matched_by[skill_id(1, 0, 3)], None);
        assert_eq!(m.matched_by[skill_id(1, 2, 3)], None);
        assert_eq!(m.matched_by[skill_id(0, 2, 3)], Some(1));
    }

    #[test]
    fn endpoints_beyond_the_tolerance_do_not_match_and_the_closest_skill_is_named() {
        let goals = [p(0.0), p(1.0)];
        let library = vec![(p(0.2), p(1.0)), (p(0.0), p(1.05)), (p(0.0), p(1.6))];
        let m = missed_skills(&library, &goals, 0.5);
        assert_eq!(m.matched_by, vec![Some(1), None]);
        assert_eq!(m.missed, 1);
    }

    // --- transitions and conditioning ---

    #[test]
    fn transitions_are_counted_within_sequences_only() {
        let c = transition_counts(&[vec![0, 1, 2], vec![2, 0], vec![1]], 3);
        assert_eq!(
            c,
            vec![
                vec![0.0, 1.0, 0.0],
                vec![0.0, 0.0, 1.0],
                vec![1.0, 0.0, 0.0]
            ]
        );
    }

    #[test]
    fn row_normalize_leaves_empty_rows_at_zero() {
        let m = row_normalize(&[vec![1.0, 3.0], vec![0.0, 0.0]]);
        assert_eq!(m, vec![vec![0.25, 0.75], vec![0.0, 0.0]]);
    }

    fn truth_3() -> Vec<Vec<f64>> {
        vec![
            vec![0.0, 0.5, 0.5],
            vec![1.0, 0.0, 0.0],
            vec![0.2, 0.8, 0.0],
        ]
    }

    #[test]
    fn conditioning_equal_to_the_truth_has_error_zero() {
        let identity = [Some(0), Some(1), Some(2)];
        assert!(close(
            conditioning_error(&truth_3(), &identity, &truth_3()).unwrap(),
            0.0
        ));
    }

    #[test]
    fn permuted_conditioning_has_error_zero_under_its_mapping() {
        // Learned skill i is true skill perm[i].
        let perm = [2, 0, 1];
        let t = truth_3();
        let learned: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| t[perm[i]][perm[j]]).collect())
            .collect();
        let mapping: Vec<Option<usize>> = perm.iter().map(|&a| Some(a)).collect();
        assert!(close(
            conditioning_error(&learned, &mapping, &t).unwrap(),
            0.0
        ));
    }

    #[test]
    fn conditioning_with_disjoint_support_has_error_one() {
        let learned = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let truth = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        assert!(close(
            conditioning_error(&learned, &[Some(0), Some(1)], &truth).unwrap(),
            1.0
        ));
    }

    #[test]
    fn unmapped_columns_are_dropped_and_the_row_renormalised() {
        // Learned skill 2 is unmapped: row 0 keeps (0.3, 0.3) -> (0.5, 0.5) vs truth (0, 1).
        // Row 1 has all its mass on the unmapped column: distance 1. Row 2 is unmapped.
        let learned = vec![
            vec![0.3, 0.3, 0.4],
            vec![0.0, 0.0, 1.0],
            vec![0.5, 0.5, 0.0],
        ];
        let truth = vec![vec![0.0, 2.0], vec![1.0, 0.0]]; // raw counts are renormalised
        let e = conditioning_error(&learned, &[Some(0), Some(1), None], &truth).unwrap();
        assert!(close(e, (0.5 + 1.0) / 2.0), "{e}");
    }

    #[test]
    fn rows_without_true_transitions_are_skipped_and_none_if_no_row_is_left() {
        let learned = vec![vec![0.5, 0.5], vec![0.5, 0.5]];
        let truth = vec![vec![0.0, 1.0], vec![0.0, 0.0]];
        assert!(close(
            conditioning_error(&learned, &[Some(0), Some(1)], &truth).unwrap(),
            0.5
        ));
        assert_eq!(conditioning_error(&learned, &[None, Some(1)], &truth), None);
    }
}
