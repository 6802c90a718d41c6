//! The explorer's diversity reward (paper Eq. 6) and its Euclidean variant
//! (Eq. 9), computed in O(N·d) by sufficient statistics, with the naive
//! pairwise sums kept as test oracles.
//!
//! R_i = Σ_j KL( N(μ_i, σ²_i) ‖ N(μ_j, σ²_j) ), j over a comparison set
//! (the whole buffer by default, docs/algorithm.md). Per dimension, with
//! w_j = 1/σ²_j, B = Σ_j w_j, m = Σ_j w_j μ_j / B (the precision-weighted mean)
//! and D = Σ_j w_j (μ_j − m)²:
//!
//! Σ_j KL_k = ½ [ Σ_j ln σ²_j − M ln σ²_i + σ²_i·B + B (μ_i − m)² + D − M ]
//!
//! because Σ_j w_j (μ_i − μ_j)² = B (μ_i − m)² + D (the cross term vanishes
//! at m). Centring at m instead of expanding μ_i² − 2μ_iμ_j + μ_j² avoids the
//! cancellation of large, nearly equal sums. The comparison set may contain
//! the query itself; its KL to itself is 0.

use crate::gaussian::{GaussianBatch, GaussianError, kl_diag_unchecked};
use num_traits::Float;

/// Per-dimension sufficient statistics of a comparison set for Eq. 6.
#[derive(Debug, Clone)]
pub struct KlStats<T> {
    count: usize,
    /// Σ_j Σ_k ln σ²_jk: only the total over dimensions enters Σ_k.
    sum_log_var: T,
    sum_precision: Vec<T>,
    weighted_mean: Vec<T>,
    centred_spread: Vec<T>,
}

impl<T: Float> KlStats<T> {
    /// Two passes over the comparison set: O(M·d).
    pub fn new(reference: &GaussianBatch<T>) -> Result<Self, GaussianError> {
        if reference.is_empty() {
            return Err(GaussianError::Empty);
        }
        let d = reference.dim();
        let mut sum_log_var = T::zero();
        let mut sum_precision = vec![T::zero(); d];
        let mut sum_weighted = vec![T::zero(); d];
        // 1/σ², kept for the second pass (one division per entry, not two).
        let mut precision = Vec::with_capacity(reference.len() * d);
        for j in 0..reference.len() {
            let (m, v) = (reference.mean(j), reference.var(j));
            sum_log_var = sum_log_var + sum_ln(v);
            for k in 0..d {
                let w = v[k].recip();
                precision.push(w);
                sum_precision[k] = sum_precision[k] + w;
                sum_weighted[k] = sum_weighted[k] + w * m[k];
            }
        }
        let weighted_mean: Vec<T> = sum_weighted
            .iter()
            .zip(&sum_precision)
            .map(|(c, b)| *c / *b)
            .collect();
        let mut centred_spread = vec![T::zero(); d];
        for (j, w) in precision.chunks_exact(d).enumerate() {
            let m = reference.mean(j);
            for k in 0..d {
                let e = m[k] - weighted_mean[k];
                centred_spread[k] = centred_spread[k] + e * e * w[k];
            }
        }
        Ok(Self {
            count: reference.len(),
            sum_log_var,
            sum_precision,
            weighted_mean,
            centred_spread,
        })
    }

    /// Σ_j KL(N(mean, var) ‖ N_j) over the comparison set, in O(d).
    pub fn sum_kl_from(&self, mean: &[T], var: &[T]) -> T {
        let half = T::from(0.5).unwrap_or_else(T::one);
        let m = T::from(self.count).unwrap_or_else(T::zero);
        let d = T::from(mean.len()).unwrap_or_else(T::zero);
        let mut acc = self.sum_log_var - m * sum_ln(var) - m * d;
        for k in 0..mean.len() {
            let e = mean[k] - self.weighted_mean[k];
            acc = acc
                + var[k] * self.sum_precision[k]
                + self.sum_precision[k] * e * e
                + self.centred_spread[k];
        }
        // Each term of the sum is ≥ 0; clamp the rounding error of a
        // query that equals every reference (R = 0 exactly in theory).
        (half * acc).max(T::zero())
    }
}

/// Σ_k ln x_k as the log of running products: one `ln` per ~d entries
/// instead of one per entry (the `ln` calls were most of Eq. 6's cost). The
/// product is taken while it stays within [q⁻¹, q], q = max^¼ of the type,
/// so it never overflows or loses precision to subnormals; a factor outside
/// that range gets its own `ln`. The result differs from the plain sum by a
/// few ulps of the product (relative ~1e-15 in f64).
fn sum_ln<T: Float>(x: &[T]) -> T {
    let q = T::max_value().sqrt().sqrt();
    let lo = q.recip();
    let (mut total, mut product) = (T::zero(), T::one());
    for &v in x {
        if !(v >= lo && v <= q) {
            total = total + v.ln();
            continue;
        }
        product = product * v;
        if !(product >= lo && product <= q) {
            total = total + product.ln();
            product = T::one();
        }
    }
    total + product.ln()
}

fn check_dims<T: Float>(a: &GaussianBatch<T>, b: &GaussianBatch<T>) -> Result<(), GaussianError> {
    if a.dim() != b.dim() {
        return Err(GaussianError::DimensionMismatch {
            expected: b.dim(),
            found: a.dim(),
        });
    }
    Ok(())
}

/// Eq. 6 for every query: R_i = Σ_j KL(N_i ‖ N_j), j over `reference`, in
/// O((N + M)·d).
pub fn kl_diversity<T: Float>(
    queries: &GaussianBatch<T>,
    reference: &GaussianBatch<T>,
) -> Result<Vec<T>, GaussianError> {
    check_dims(queries, reference)?;
    let stats = KlStats::new(reference)?;
    Ok((0..queries.len())
        .map(|i| stats.sum_kl_from(queries.mean(i), queries.var(i)))
        .collect())
}

/// The naive O(N·M·d) pairwise form of [`kl_diversity`]: the test oracle
/// and the benchmark's baseline.
pub fn kl_diversity_pairwise<T: Float>(
    queries: &GaussianBatch<T>,
    reference: &GaussianBatch<T>,
) -> Result<Vec<T>, GaussianError> {
    check_dims(queries, reference)?;
    if reference.is_empty() {
        return Err(GaussianError::Empty);
    }
    Ok((0..queries.len())
        .map(|i| {
            (0..reference.len()).fold(T::zero(), |acc, j| {
                acc + kl_diag_unchecked(
                    queries.mean(i),
                    queries.var(i),
                    reference.mean(j),
                    reference.var(j),
                )
            })
        })
        .collect())
}

/// Points z (N × d, row-major) for the Euclidean variant.
fn rows<T: Float>(flat: &[T], dim: usize) -> Result<usize, GaussianError> {
    if dim == 0 {
        return Err(GaussianError::ZeroDimension);
    }
    if !flat.len().is_multiple_of(dim) {
        return Err(GaussianError::RaggedBuffer {
            len: flat.len(),
            dim,
        });
    }
    if let Some(index) = flat.iter().position(|x| !x.is_finite()) {
        return Err(GaussianError::BadMean {
            index,
            value: flat[index].to_f64().unwrap_or(f64::NAN),
        });
    }
    Ok(flat.len() / dim)
}

/// Eq. 9: R_i = Σ_j ‖z_i − z_j‖² over the reference points, in O((N + M)·d):
/// Σ_j ‖z_i − z_j‖² = M ‖z_i − z̄‖² + Σ_j ‖z_j − z̄‖² (centred at the mean z̄).
pub fn euclidean_diversity<T: Float>(
    queries: &[T],
    reference: &[T],
    dim: usize,
) -> Result<Vec<T>, GaussianError> {
    let n = rows(queries, dim)?;
    let m = rows(reference, dim)?;
    if m == 0 {
        return Err(GaussianError::Empty);
    }
    let mf = T::from(m).unwrap_or_else(T::one);
    let mut centre = vec![T::zero(); dim];
    for z in reference.chunks_exact(dim) {
        for k in 0..dim {
            centre[k] = centre[k] + z[k];
        }
    }
    centre.iter_mut().for_each(|c| *c = *c / mf);
    let spread = reference
        .chunks_exact(dim)
        .fold(T::zero(), |acc, z| acc + sq_dist(z, &centre));
    Ok((0..n)
        .map(|i| mf * sq_dist(&queries[i * dim..(i + 1) * dim], &centre) + spread)
        .collect())
}

/// The naive pairwise form of [`euclidean_diversity`] (test oracle).
pub fn euclidean_diversity_pairwise<T: Float>(
    queries: &[T],
    reference: &[T],
    dim: usize,
) -> Result<Vec<T>, GaussianError> {
    rows(queries, dim)?;
    if rows(reference, dim)? == 0 {
        return Err(GaussianError::Empty);
    }
    Ok(queries
        .chunks_exact(dim)
        .map(|zi| {
            reference
                .chunks_exact(dim)
                .fold(T::zero(), |acc, zj| acc + sq_dist(zi, zj))
        })
        .collect())
}

fn sq_dist<T: Float>(a: &[T], b: &[T]) -> T {
    a.iter()
        .zip(b)
        .fold(T::zero(), |acc, (x, y)| acc + (*x - *y) * (*x - *y))
}

/// How rewards are normalised before the per-environment scale (paper App. B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardNormalisation {
    /// Use R_i as computed.
    #[default]
    None,
    /// R_i / mean_j R_j (dimensionless; the mean is taken over this batch).
    DivideByMean,
    /// (R_i − mean) / std over this batch.
    Standardise,
    /// The rank of R_i in this batch mapped to [0, 1] (ties share their
    /// mean rank): invariant to any monotone change of the reward's scale,
    /// e.g. the ~1/T shrinkage of the posterior variance.
    Rank,
}

impl RewardNormalisation {
    /// The affine map R ↦ a·R + b this mode applies to `rewards`, or `None`
    /// for [`RewardNormalisation::Rank`], which is not affine. Batches too
    /// small or too uniform to normalise (mean or std ≤ 1e-12) are left
    /// unscaled (or centred), never divided by ~0.
    pub fn affine(self, rewards: &[f64]) -> Option<(f64, f64)> {
        let n = rewards.len();
        if n == 0 {
            return Some((1.0, 0.0));
        }
        let mean = rewards.iter().sum::<f64>() / n as f64;
        match self {
            RewardNormalisation::None => Some((1.0, 0.0)),
            RewardNormalisation::DivideByMean if mean.abs() > 1e-12 => Some((1.0 / mean, 0.0)),
            RewardNormalisation::DivideByMean => Some((1.0, 0.0)),
            RewardNormalisation::Standardise => {
                let var = rewards.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n as f64;
                let std = var.sqrt();
                Some(if std > 1e-12 {
                    (1.0 / std, -mean / std)
                } else {
                    (0.0, 0.0)
                })
            }
            RewardNormalisation::Rank => None,
        }
    }
}

/// Ranks of `values` scaled to [0, 1] (0 the smallest, 1 the largest; ties
/// share their mean rank; a single value gets 0.5).
pub fn ranks01(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n == 1 {
        return vec![0.5];
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|a, b| values[*a].total_cmp(&values[*b]));
    let mut out = vec![0.0; n];
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        let mean_rank = (i + j) as f64 / 2.0;
        for &o in &order[i..=j] {
            out[o] = mean_rank / (n - 1) as f64;
        }
        i = j + 1;
    }
    out
}

/// Applies `mode` then multiplies by `scale`, in place.
pub fn normalise_rewards(rewards: &mut [f64], mode: RewardNormalisation, scale: f64) {
    match mode.affine(rewards) {
        Some((a, b)) => rewards.iter_mut().for_each(|r| *r = a * *r + b),
        None => {
            let ranks = ranks01(rewards);
            rewards.copy_from_slice(&ranks);
        }
    }
    rewards.iter_mut().for_each(|r| *r *= scale);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Seeds, standard_normal, uniform};

    fn random_batch(n: usize, d: usize, seed: u64) -> GaussianBatch<f64> {
        let mut rng = Seeds::new(seed).rng("batch");
        let mean = (0..n * d)
            .map(|_| 2.0 * standard_normal(&mut rng))
            .collect();
        // Variances over four orders of magnitude.
        let var = (0..n * d)
            .map(|_| 10f64.powf(uniform(&mut rng, -2.0, 2.0)))
            .collect();
        GaussianBatch::new(d, mean, var).expect("valid batch")
    }

    fn assert_close(fast: &[f64], slow: &[f64], rel: f64) {
        assert_eq!(fast.len(), slow.len());
        for (i, (a, b)) in fast.iter().zip(slow).enumerate() {
            let err = (a - b).abs() / b.abs().max(1e-300);
            assert!(
                err <= rel,
                "entry {i}: fast {a} vs pairwise {b}, rel err {err:e}"
            );
        }
    }

    #[test]
    fn decomposed_kl_matches_pairwise_oracle() {
        for (n, d, seed) in [
            (1, 1, 1),
            (2, 3, 2),
            (10, 16, 3),
            (100, 16, 4),
            (1000, 16, 5),
        ] {
            let b = random_batch(n, d, seed);
            let fast = kl_diversity(&b, &b).expect("fast");
            let slow = kl_diversity_pairwise(&b, &b).expect("slow");
            assert_close(&fast, &slow, 1e-9);
            assert!(fast.iter().all(|r| *r >= 0.0));
        }
    }

    #[test]
    fn decomposed_kl_against_a_separate_reference_set() {
        let q = random_batch(37, 5, 11);
        let r = random_batch(250, 5, 12);
        assert_close(
            &kl_diversity(&q, &r).expect("fast"),
            &kl_diversity_pairwise(&q, &r).expect("slow"),
            1e-9,
        );
    }

    #[test]
    fn sum_ln_matches_the_plain_sum_over_extreme_ranges() {
        let xs: Vec<f64> = vec![
            1e-300, 3.0, 1e290, 0.5, 1e-20, 7e10, 2.0, 1e150, 1e-160, 4.5,
        ];
        let want: f64 = xs.iter().map(|x| x.ln()).sum();
        assert!((super::sum_ln(&xs) - want).abs() < 1e-12 * want.abs().max(1.0));
        let fs: Vec<f32> = vec![1e-30, 3.0, 1e30, 0.5, 1e-20, 7e10, 2.0];
        let want: f32 = fs.iter().map(|x| x.ln()).sum();
        assert!((super::sum_ln(&fs) - want).abs() < 1e-4);
        assert_eq!(super::sum_ln::<f64>(&[]), 0.0);
    }

    #[test]
    fn identical_gaussians_have_zero_diversity() {
        let b = GaussianBatch::new(2, vec![0.5, -1.0, 0.5, -1.0], vec![0.2, 3.0, 0.2, 3.0])
            .expect("valid");
        for r in kl_diversity(&b, &b).expect("fast") {
            assert!(r.abs() < 1e-12, "{r}");
        }
    }

    #[test]
    fn euclidean_matches_pairwise_oracle() {
        let mut rng = Seeds::new(9).rng("z");
        let d = 16;
        let z: Vec<f64> = (0..1000 * d)
            .map(|_| 3.0 * standard_normal(&mut rng))
            .collect();
        assert_close(
            &euclidean_diversity(&z, &z, d).expect("fast"),
            &euclidean_diversity_pairwise(&z, &z, d).expect("slow"),
            1e-9,
        );
    }

    #[test]
    fn mismatched_or_empty_inputs_error() {
        let a = random_batch(3, 2, 1);
        let b = random_batch(3, 4, 1);
        assert!(matches!(
            kl_diversity(&a, &b),
            Err(GaussianError::DimensionMismatch { .. })
        ));
        let empty = GaussianBatch::<f64>::new(2, vec![], vec![]).expect("empty is valid");
        assert_eq!(kl_diversity(&a, &empty), Err(GaussianError::Empty));
        assert!(euclidean_diversity(&[1.0, f64::NAN], &[0.0, 0.0], 2).is_err());
    }

    #[test]
    fn normalisation_modes() {
        let mut r = vec![1.0, 2.0, 3.0];
        normalise_rewards(&mut r, RewardNormalisation::DivideByMean, 2.0);
        assert_eq!(r, vec![1.0, 2.0, 3.0]);
        let mut s = vec![1.0, 2.0, 3.0];
        normalise_rewards(&mut s, RewardNormalisation::Standardise, 1.0);
        assert!((s.iter().sum::<f64>()).abs() < 1e-12);
        let mut z = vec![0.0, 0.0];
        normalise_rewards(&mut z, RewardNormalisation::DivideByMean, 5.0);
        assert_eq!(z, vec![0.0, 0.0]);
    }

    #[test]
    fn rank_normalisation_maps_to_unit_interval_with_shared_ties() {
        let mut r = vec![10.0, -3.0, 10.0, 1e9, 0.5];
        normalise_rewards(&mut r, RewardNormalisation::Rank, 2.0);
        // Sorted: −3 (0), 0.5 (1), 10, 10 (2.5 each), 1e9 (4); / 4, × 2.
        assert_eq!(r, vec![1.25, 0.0, 1.25, 2.0, 0.5]);
        assert_eq!(ranks01(&[7.0]), vec![0.5]);
        assert!(RewardNormalisation::Rank.affine(&r).is_none());
        // Monotone transforms do not change ranks.
        let a = ranks01(&[1.0, 4.0, 2.0]);
        let b = ranks01(&[1.0f64.exp(), 4.0f64.exp(), 2.0f64.exp()]);
        assert_eq!(a, b);
    }
}
