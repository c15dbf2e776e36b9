//! Maximum-weight assignment (Kuhn–Munkres, the "Hungarian" method) for matching
//! learned skills to true skills before scoring them (design note, "What a run
//! reports": skill-label accuracy after Hungarian matching).
//!
//! Definition. Given an r × c weight matrix `w` (rows = learned skills, columns =
//! true skills), an *assignment* pairs rows with columns one-to-one and has exactly
//! min(r, c) pairs; its weight is the sum of `w[i][j]` over its pairs.
//! [`hungarian_max`] returns an assignment of maximum weight. With non-negative
//! weights (confusion counts) this is also a maximum-weight matching of any size,
//! since adding a pair never lowers the total.
//!
//! Method: the shortest-augmenting-path form with row and column potentials
//! (Kuhn 1955, Munkres 1957; as in Jonker & Volgenant 1987), O(r² c) for r ≤ c.
//! A matrix with more rows than columns is solved transposed, so no padding is
//! needed and dummy entries cannot leak into the result.

/// Maximum-weight assignment of rows to columns: entry i of the result is the column
/// assigned to row i, or `None` when the row is left out (only when rows outnumber
/// columns). Exactly min(rows, columns) rows get a column, no column twice.
///
/// Ties between assignments of equal weight are broken arbitrarily but deterministically.
///
/// # Panics
/// If rows differ in length or a weight is not finite.
pub fn hungarian_max(weights: &[Vec<f64>]) -> Vec<Option<usize>> {
    let rows = weights.len();
    let cols = weights.first().map_or(0, Vec::len);
    for (i, row) in weights.iter().enumerate() {
        assert_eq!(
            row.len(),
            cols,
            "hungarian_max: row {i} has {} entries, row 0 has {cols}; pass a rectangular matrix",
            row.len()
        );
        assert!(
            row.iter().all(|w| w.is_finite()),
            "hungarian_max: row {i} has a non-finite weight; weights must be finite"
        );
    }
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    if rows <= cols {
        // Maximising w is minimising −w.
        let cost: Vec<Vec<f64>> = weights
            .iter()
            .map(|r| r.iter().map(|w| -w).collect())
            .collect();
        min_cost_rows_to_cols(&cost).into_iter().map(Some).collect()
    } else {
        let cost: Vec<Vec<f64>> = (0..cols)
            .map(|j| (0..rows).map(|i| -weights[i][j]).collect())
            .collect();
        let mut result = vec![None; rows];
        for (j, i) in min_cost_rows_to_cols(&cost).into_iter().enumerate() {
            result[i] = Some(j);
        }
        result
    }
}

/// Minimum-cost assignment for n ≤ m: for each of the n rows, its column.
///
/// Rows are added one at a time; each addition runs a Dijkstra-like search for the
/// cheapest augmenting path in reduced costs `cost[i][j] − u[i] − v[j]` (which the
/// potentials keep non-negative), then flips the path. Indices are 1-based inside,
/// with column 0 a virtual start for the row being added.
fn min_cost_rows_to_cols(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    let m = cost[0].len();
    debug_assert!(n <= m);
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut row_of_col = vec![0usize; m + 1]; // 0 = column free
    let mut way = vec![0usize; m + 1]; // previous column on the augmenting path
    for i in 1..=n {
        row_of_col[0] = i;
        let mut j0 = 0;
        let mut min_reduced = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        // Grow the alternating tree until it reaches a free column.
        loop {
            used[j0] = true;
            let i0 = row_of_col[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let reduced = cost[i0 - 1][j - 1] - u[i0] - v[j];
                if reduced < min_reduced[j] {
                    min_reduced[j] = reduced;
                    way[j] = j0;
                }
                if min_reduced[j] < delta {
                    delta = min_reduced[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[row_of_col[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_reduced[j] -= delta;
                }
            }
            j0 = j1;
            if row_of_col[j0] == 0 {
                break;
            }
        }
        // Flip the path back to the virtual column 0.
        while j0 != 0 {
            let j1 = way[j0];
            row_of_col[j0] = row_of_col[j1];
            j0 = j1;
        }
    }
    let mut col_of_row = vec![0usize; n];
    for j in 1..=m {
        if row_of_col[j] != 0 {
            col_of_row[row_of_col[j] - 1] = j - 1;
        }
    }
    col_of_row
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    /// Weight of an assignment, checking that it is one (injective, min(r, c) pairs).
    fn assignment_weight(weights: &[Vec<f64>], assignment: &[Option<usize>]) -> f64 {
        let cols = weights.first().map_or(0, Vec::len);
        assert_eq!(assignment.len(), weights.len());
        let pairs: Vec<(usize, usize)> = assignment
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.map(|j| (i, j)))
            .collect();
        assert_eq!(
            pairs.len(),
            weights.len().min(cols),
            "not a full assignment: {assignment:?}"
        );
        let mut seen = vec![false; cols];
        for &(_, j) in &pairs {
            assert!(!seen[j], "column {j} assigned twice: {assignment:?}");
            seen[j] = true;
        }
        pairs.iter().map(|&(i, j)| weights[i][j]).sum()
    }

    /// Best weight over all assignments by exhaustive search.
    fn brute_force_best(weights: &[Vec<f64>]) -> f64 {
        fn search(w: &[Vec<f64>], row: usize, used: &mut [bool], left_out: usize) -> f64 {
            if row == w.len() {
                return 0.0;
            }
            let mut best = f64::NEG_INFINITY;
            if left_out > 0 {
                best = search(w, row + 1, used, left_out - 1);
            }
            for j in 0..used.len() {
                if !used[j] {
                    used[j] = true;
                    best = best.max(w[row][j] + search(w, row + 1, used, left_out));
                    used[j] = false;
                }
            }
            best
        }
        let cols = weights[0].len();
        let left_out = weights.len().saturating_sub(cols);
        search(weights, 0, &mut vec![false; cols], left_out)
    }

    fn random_matrix(rng: &mut Pcg64, rows: usize, cols: usize, integer: bool) -> Vec<Vec<f64>> {
        (0..rows)
            .map(|_| {
                (0..cols)
                    .map(|_| {
                        if integer {
                            rng.gen_range(0..4) as f64
                        } else {
                            rng.gen_range(-10.0..10.0)
                        }
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn assignment_matches_brute_force_on_random_matrices_of_all_small_shapes() {
        let mut rng = Pcg64::seed_from_u64(7);
        for rows in 1..=6 {
            for cols in 1..=6 {
                for trial in 0..8 {
                    // Small integers make many ties; reals make a unique optimum likely.
                    let w = random_matrix(&mut rng, rows, cols, trial % 2 == 0);
                    let got = assignment_weight(&w, &hungarian_max(&w));
                    let best = brute_force_best(&w);
                    assert!(
                        (got - best).abs() < 1e-9,
                        "{rows}x{cols}: got {got}, best {best}, w = {w:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn permutation_matrix_is_recovered() {
        let perm = [2, 0, 3, 1];
        let w: Vec<Vec<f64>> = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| if perm[i] == j { 5.0 } else { 1.0 })
                    .collect()
            })
            .collect();
        assert_eq!(
            hungarian_max(&w),
            perm.iter().map(|&j| Some(j)).collect::<Vec<_>>()
        );
    }

    #[test]
    fn greedy_choice_is_not_taken_when_it_loses_overall() {
        // Greedy takes (0,0)=10 and then (1,1)=1: 11. Optimal is 9 + 8 = 17.
        let w = vec![vec![10.0, 9.0], vec![8.0, 1.0]];
        assert_eq!(hungarian_max(&w), vec![Some(1), Some(0)]);
    }

    #[test]
    fn extra_rows_are_left_out_and_extra_columns_ignored() {
        let tall = vec![vec![1.0, 0.0], vec![0.0, 1.0], vec![3.0, 0.0]];
        assert_eq!(hungarian_max(&tall), vec![None, Some(1), Some(0)]);
        let wide = vec![vec![0.0, 1.0, 4.0], vec![0.0, 2.0, 5.0]];
        let got = hungarian_max(&wide);
        assert_eq!(assignment_weight(&wide, &got), 6.0);
    }

    #[test]
    fn empty_matrices_give_no_pairs() {
        assert!(hungarian_max(&[]).is_empty());
        assert_eq!(hungarian_max(&[vec![], vec![]]), vec![None, None]);
    }

    #[test]
    #[should_panic(expected = "rectangular")]
    fn ragged_matrix_is_rejected() {
        hungarian_max(&[vec![1.0, 2.0], vec![1.0]]);
    }
}
