//! k-nearest-neighbour (particle-entropy) diversity, as in APT (Liu & Abbeel
//! 2021, "Behavior From the Void") and URLB's PBE:
//!
//! R_i = log(1 + mean_{j ∈ kNN(i)} D(i, j) / D̄)
//!
//! where kNN(i) are the k trajectories of the comparison set closest to i
//! (i itself excluded), D is a distance between encodings and D̄ is the mean
//! of the kNN means over this relabelling (all of B is relabelled every
//! iteration, so the batch mean plays the role of APT's running mean).
//!
//! Why it is here (docs/algorithm.md): Eq. 6 sums KL over the whole set,
//! which contains B·(μ_i − m)², a squared distance from the centroid, so it
//! is maximised by piling trajectories onto opposite extremes. The kNN form
//! only looks at i's neighbourhood: a trajectory added to an already dense
//! region gains nothing, so the buffer's optimum is even coverage.
//!
//! Exact search, O(N·M·d): at N = M = 1 000 and d = 16 it is a few tens of
//! ms (`cargo bench -p onedemo-core --bench diversity`), below one SAC update
//! per trajectory, so no tree is needed at the buffer sizes of Table 1.

use crate::gaussian::{GaussianBatch, GaussianError, kl_diag_unchecked};

/// The distance D(i, j) between two encodings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KnnDistance {
    /// KL(N_i ‖ N_j): Eq. 6's divergence, neighbourhood only.
    #[default]
    Kl,
    /// ½ [KL(N_i ‖ N_j) + KL(N_j ‖ N_i)].
    SymmetricKl,
    /// ‖μ_i − μ_j‖ (the posterior means only).
    Euclidean,
}

/// Why a kNN reward could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KnnError {
    /// The encodings were invalid or of different sizes.
    #[error(transparent)]
    Gaussian(#[from] GaussianError),
    /// k must be at least 1.
    #[error("k must be at least 1")]
    ZeroK,
    /// A query has fewer than k candidates (the comparison set less itself).
    #[error("k = {k} but query {query} has only {available} other trajectories to compare with")]
    TooFewNeighbours {
        /// k.
        k: usize,
        /// The query's index.
        query: usize,
        /// Its candidates.
        available: usize,
    },
    /// `self_index` must have one entry per query.
    #[error("self_index has {found} entries for {expected} queries")]
    SelfIndexLength {
        /// Queries.
        expected: usize,
        /// Entries.
        found: usize,
    },
}

/// D(i, j) for encodings `i` of `a` and `j` of `b`.
pub fn distance(
    a: &GaussianBatch<f64>,
    i: usize,
    b: &GaussianBatch<f64>,
    j: usize,
    kind: KnnDistance,
) -> f64 {
    let (mi, vi, mj, vj) = (a.mean(i), a.var(i), b.mean(j), b.var(j));
    match kind {
        KnnDistance::Kl => kl_diag_unchecked(mi, vi, mj, vj),
        KnnDistance::SymmetricKl => {
            0.5 * (kl_diag_unchecked(mi, vi, mj, vj) + kl_diag_unchecked(mj, vj, mi, vi))
        }
        KnnDistance::Euclidean => mi
            .iter()
            .zip(mj)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt(),
    }
}

/// The mean distance from each query to its k nearest references, excluding
/// `self_index[i]` (the query's own row in `reference`, if it is there).
pub fn knn_mean_distances(
    queries: &GaussianBatch<f64>,
    reference: &GaussianBatch<f64>,
    self_index: &[Option<usize>],
    k: usize,
    kind: KnnDistance,
) -> Result<Vec<f64>, KnnError> {
    if queries.dim() != reference.dim() {
        return Err(GaussianError::DimensionMismatch {
            expected: reference.dim(),
            found: queries.dim(),
        }
        .into());
    }
    if k == 0 {
        return Err(KnnError::ZeroK);
    }
    if self_index.len() != queries.len() {
        return Err(KnnError::SelfIndexLength {
            expected: queries.len(),
            found: self_index.len(),
        });
    }
    let mut row = Vec::with_capacity(reference.len());
    (0..queries.len())
        .map(|i| {
            row.clear();
            row.extend(
                (0..reference.len())
                    .filter(|j| self_index[i] != Some(*j))
                    .map(|j| distance(queries, i, reference, j, kind)),
            );
            if row.len() < k {
                return Err(KnnError::TooFewNeighbours {
                    k,
                    query: i,
                    available: row.len(),
                });
            }
            // Partial selection: the k smallest in O(M), then their mean.
            row.select_nth_unstable_by(k - 1, f64::total_cmp);
            Ok(row[..k].iter().sum::<f64>() / k as f64)
        })
        .collect()
}

/// R_i = log(1 + d_i / D̄) with d_i the kNN mean distance and D̄ the mean of
/// the d_i (1 when that mean is 0: every encoding identical gives R = 0).
pub fn knn_diversity(
    queries: &GaussianBatch<f64>,
    reference: &GaussianBatch<f64>,
    self_index: &[Option<usize>],
    k: usize,
    kind: KnnDistance,
) -> Result<Vec<f64>, KnnError> {
    let d = knn_mean_distances(queries, reference, self_index, k, kind)?;
    let mean = d.iter().sum::<f64>() / d.len().max(1) as f64;
    let scale = if mean > 1e-12 { mean } else { 1.0 };
    Ok(d.iter().map(|x| (x / scale).ln_1p()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Seeds, standard_normal, uniform};

    fn batch(n: usize, d: usize, seed: u64) -> GaussianBatch<f64> {
        let mut rng = Seeds::new(seed).rng("knn");
        let mean = (0..n * d).map(|_| standard_normal(&mut rng)).collect();
        let var = (0..n * d).map(|_| uniform(&mut rng, 0.05, 2.0)).collect();
        GaussianBatch::new(d, mean, var).expect("batch")
    }

    /// The naive oracle: sort every row fully.
    fn naive(b: &GaussianBatch<f64>, k: usize, kind: KnnDistance) -> Vec<f64> {
        (0..b.len())
            .map(|i| {
                let mut row: Vec<f64> = (0..b.len())
                    .filter(|j| *j != i)
                    .map(|j| distance(b, i, b, j, kind))
                    .collect();
                row.sort_by(f64::total_cmp);
                row[..k].iter().sum::<f64>() / k as f64
            })
            .collect()
    }

    fn own(n: usize) -> Vec<Option<usize>> {
        (0..n).map(Some).collect()
    }

    #[test]
    fn knn_means_match_a_full_sort_for_every_distance() {
        let b = batch(40, 5, 3);
        for kind in [
            KnnDistance::Kl,
            KnnDistance::SymmetricKl,
            KnnDistance::Euclidean,
        ] {
            for k in [1, 4, 12, 39] {
                let fast = knn_mean_distances(&b, &b, &own(40), k, kind).expect("knn");
                let slow = naive(&b, k, kind);
                for (a, s) in fast.iter().zip(&slow) {
                    assert!((a - s).abs() <= 1e-12 * s.abs().max(1.0), "{kind:?} k={k}");
                }
            }
        }
    }

    #[test]
    fn a_trajectory_in_a_dense_cluster_earns_less_than_an_isolated_one() {
        // Ten encodings at 0 (a dense cluster) and one far away.
        let mut mean = vec![0.0; 10];
        mean.push(5.0);
        let mut mean_jittered: Vec<f64> = mean.clone();
        for (i, m) in mean_jittered.iter_mut().enumerate().take(10) {
            *m += 0.01 * i as f64;
        }
        let b = GaussianBatch::new(1, mean_jittered, vec![0.1; 11]).expect("batch");
        let r = knn_diversity(&b, &b, &own(11), 3, KnnDistance::Kl).expect("knn");
        assert!(r[10] > 5.0 * r[0], "{r:?}");
        // Eq. 6 would also reward the outlier, but adding an 11th member to
        // the cluster changes nothing here: kNN is local.
        assert!(r.iter().all(|x| *x >= 0.0 && x.is_finite()));
    }

    #[test]
    fn identical_encodings_give_zero_and_self_is_excluded() {
        let b = GaussianBatch::new(2, vec![1.0; 8], vec![0.5; 8]).expect("batch");
        let r = knn_diversity(&b, &b, &own(4), 2, KnnDistance::SymmetricKl).expect("knn");
        assert!(r.iter().all(|x| *x == 0.0));
        // Without excluding itself, k = 1 finds the query at distance 0.
        let c = batch(5, 2, 1);
        let with_self = knn_mean_distances(&c, &c, &[None; 5], 1, KnnDistance::Kl).expect("knn");
        assert!(with_self.iter().all(|x| *x == 0.0));
        let without = knn_mean_distances(&c, &c, &own(5), 1, KnnDistance::Kl).expect("knn");
        assert!(without.iter().all(|x| *x > 0.0));
    }

    #[test]
    fn bad_settings_are_typed_errors() {
        let b = batch(5, 2, 1);
        assert_eq!(
            knn_diversity(&b, &b, &own(5), 0, KnnDistance::Kl),
            Err(KnnError::ZeroK)
        );
        assert!(matches!(
            knn_diversity(&b, &b, &own(5), 5, KnnDistance::Kl),
            Err(KnnError::TooFewNeighbours {
                k: 5,
                available: 4,
                ..
            })
        ));
        assert!(matches!(
            knn_diversity(&b, &b, &own(3), 2, KnnDistance::Kl),
            Err(KnnError::SelfIndexLength { .. })
        ));
        let other = batch(5, 3, 1);
        assert!(matches!(
            knn_diversity(&b, &other, &own(5), 2, KnnDistance::Kl),
            Err(KnnError::Gaussian(_))
        ));
    }
}
