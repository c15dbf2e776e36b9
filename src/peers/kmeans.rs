//! k-means with k-means++ initialisation (Arthur and Vassilvitskii 2007),
//! several seeded restarts, the lowest inertia kept. Shared by both peers:
//! `velocity_minima` clusters resampled segments, `ar_hmm` seeds EM with it.

use rand::Rng;
use rand_pcg::Pcg64;

/// A clustering of points of `dim` values each.
#[derive(Clone, Debug, PartialEq)]
pub struct KMeans {
    /// k centroids of `dim` values.
    pub centroids: Vec<Vec<f64>>,
    /// Cluster of each point.
    pub labels: Vec<usize>,
    /// Sum of squared distances of the points to their centroids.
    pub inertia: f64,
    /// Inertia of each restart, and the one kept.
    pub restart_inertia: Vec<f64>,
    pub chosen: usize,
    /// Lloyd iterations of the kept restart.
    pub iterations: usize,
}

/// Most Lloyd iterations of one restart; it stops earlier once no label changes.
const MAX_ITERATIONS: usize = 300;

/// Clusters `points` into `k` clusters; restart r draws from PCG stream
/// `stream + r` of `seed`, so a result is a pure function of the arguments.
///
/// # Panics
/// If there are no points, k = 0 or `restarts` = 0.
pub fn kmeans(points: &[Vec<f64>], k: usize, restarts: usize, seed: u64, stream: u64) -> KMeans {
    assert!(
        !points.is_empty() && k > 0 && restarts > 0,
        "kmeans: {} points, k = {k}, {restarts} restarts; need points, k >= 1 and restarts >= 1",
        points.len()
    );
    let mut best: Option<KMeans> = None;
    let mut inertias = Vec::with_capacity(restarts);
    for r in 0..restarts {
        let mut rng = Pcg64::new(u128::from(seed), u128::from(stream + r as u64));
        let init = plus_plus(points, k, &mut rng);
        let run = lloyd(points, init);
        inertias.push(run.inertia);
        if best.as_ref().is_none_or(|b| run.inertia < b.inertia) {
            best = Some(KMeans { chosen: r, ..run });
        }
    }
    let mut best = best.expect("at least one restart");
    best.restart_inertia = inertias;
    best
}

/// The nearest centroid of `p` and its squared distance (the first on a tie).
pub fn nearest(centroids: &[Vec<f64>], p: &[f64]) -> (usize, f64) {
    centroids
        .iter()
        .map(|c| sq_dist(c, p))
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |b, (i, d)| if d < b.1 { (i, d) } else { b },
        )
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// k-means++: the first centroid uniformly, each next one with probability
/// proportional to the squared distance to the nearest chosen centroid.
fn plus_plus(points: &[Vec<f64>], k: usize, rng: &mut Pcg64) -> Vec<Vec<f64>> {
    let mut centroids = vec![points[rng.gen_range(0..points.len())].clone()];
    let mut d2: Vec<f64> = points.iter().map(|p| sq_dist(p, &centroids[0])).collect();
    while centroids.len() < k {
        let total: f64 = d2.iter().sum();
        let pick = if total > 0.0 {
            let mut u = rng.gen::<f64>() * total;
            d2.iter()
                .position(|&d| {
                    u -= d;
                    u < 0.0
                })
                .unwrap_or(points.len() - 1)
        } else {
            // Fewer distinct points than clusters: any point will do.
            rng.gen_range(0..points.len())
        };
        let c = points[pick].clone();
        for (d, p) in d2.iter_mut().zip(points) {
            *d = d.min(sq_dist(p, &c));
        }
        centroids.push(c);
    }
    centroids
}

/// Lloyd's iterations from `centroids` until no label changes; an emptied
/// cluster keeps its centroid.
fn lloyd(points: &[Vec<f64>], mut centroids: Vec<Vec<f64>>) -> KMeans {
    let dim = points[0].len();
    let mut labels = vec![usize::MAX; points.len()];
    let mut iterations = 0;
    loop {
        let mut changed = false;
        for (l, p) in labels.iter_mut().zip(points) {
            let (c, _) = nearest(&centroids, p);
            changed |= *l != c;
            *l = c;
        }
        iterations += 1;
        if !changed || iterations >= MAX_ITERATIONS {
            break;
        }
        let mut sums = vec![vec![0.0; dim]; centroids.len()];
        let mut counts = vec![0usize; centroids.len()];
        for (&l, p) in labels.iter().zip(points) {
            counts[l] += 1;
            sums[l].iter_mut().zip(p).for_each(|(s, v)| *s += v);
        }
        for ((c, s), &n) in centroids.iter_mut().zip(sums).zip(&counts) {
            if n > 0 {
                *c = s.into_iter().map(|v| v / n as f64).collect();
            }
        }
    }
    let inertia = labels
        .iter()
        .zip(points)
        .map(|(&l, p)| sq_dist(&centroids[l], p))
        .sum();
    KMeans {
        centroids,
        labels,
        inertia,
        restart_inertia: Vec::new(),
        chosen: 0,
        iterations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn separated_clusters_are_recovered_exactly() {
        // Three blobs of std 0.1 around centres 10 apart in 2-D: every restart
        // that seeds one centroid per blob ends with the true partition.
        let centres = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let mut rng = Pcg64::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.1).unwrap();
        let mut points = Vec::new();
        let mut truth = Vec::new();
        for i in 0..90 {
            let c = centres[i % 3];
            points.push(vec![
                c[0] + noise.sample(&mut rng),
                c[1] + noise.sample(&mut rng),
            ]);
            truth.push(i % 3);
        }
        let km = kmeans(&points, 3, 5, 7, 0);
        // Same partition up to a permutation of the cluster ids.
        for i in 0..points.len() {
            for j in 0..points.len() {
                assert_eq!(truth[i] == truth[j], km.labels[i] == km.labels[j]);
            }
        }
        for c in &km.centroids {
            let near = centres
                .iter()
                .map(|t| sq_dist(c, t).sqrt())
                .fold(f64::INFINITY, f64::min);
            assert!(near < 0.05, "centroid {c:?} is {near} from its centre");
        }
        assert!(km.inertia < 90.0 * 2.0 * 0.01 * 1.5, "{}", km.inertia);
        assert_eq!(km.restart_inertia.len(), 5);
        assert_eq!(km.inertia, km.restart_inertia[km.chosen]);
    }

    #[test]
    fn the_same_seed_gives_the_same_clustering_and_another_may_not() {
        let points: Vec<Vec<f64>> = (0..50).map(|i| vec![(i * 37 % 50) as f64]).collect();
        assert_eq!(kmeans(&points, 4, 3, 1, 0), kmeans(&points, 4, 3, 1, 0));
    }

    #[test]
    fn more_clusters_than_distinct_points_still_label_every_point() {
        let points = vec![vec![1.0], vec![1.0], vec![2.0]];
        let km = kmeans(&points, 3, 2, 0, 0);
        assert_eq!(km.inertia, 0.0);
        assert_ne!(km.labels[0], km.labels[2]);
    }
}
