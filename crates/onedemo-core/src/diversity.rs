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

/// Independent accumulators per sum. The compiler may not reorder
/// floating-point additions, so a sum with one accumulator is a serial chain
/// of dependent adds (~4 cycles each, most of Eq. 6's time at d = 16); four
/// chains run in parallel and map onto one 256-bit vector of f64.
const LANES: usize = 4;

/// Per-dimension sufficient statistics of a comparison set for Eq. 6.
#[derive(Debug, Clone)]
pub struct KlStats<T> {
    count: usize,
    /// Σ_j Σ_k ln σ²_jk: only the total over dimensions enters Σ_k.
    sum_log_var: T,
    /// Σ_k D_k: enters every query's sum unchanged.
    total_spread: T,
    sum_precision: Vec<T>,
    weighted_mean: Vec<T>,
}

impl<T: Float> KlStats<T> {
    /// Two passes over the comparison set: O(M·d).
    pub fn new(reference: &GaussianBatch<T>) -> Result<Self, GaussianError> {
        Self::build(reference, None)
    }

    /// As [`KlStats::new`], with Σ_j Σ_k ln σ²_jk given (when the caller
    /// already has it) or computed (`None`).
    fn build(reference: &GaussianBatch<T>, sum_log_var: Option<T>) -> Result<Self, GaussianError> {
        if reference.is_empty() {
            return Err(GaussianError::Empty);
        }
        let d = reference.dim();
        // Σ ln σ² over the whole set: one product chain, a few `ln` in all.
        let sum_log_var = sum_log_var.unwrap_or_else(|| sum_ln(reference.vars()));
        let mut sum_precision = vec![T::zero(); d];
        let mut sum_weighted = vec![T::zero(); d];
        // Per-dimension accumulators are already d independent chains; zips
        // instead of indices so the loops have no bounds checks and vectorise.
        let rows = || {
            reference
                .means()
                .chunks_exact(d)
                .zip(reference.vars().chunks_exact(d))
        };
        for (m, v) in rows() {
            for ((b, c), (&m, &v)) in sum_precision
                .iter_mut()
                .zip(&mut sum_weighted)
                .zip(m.iter().zip(v))
            {
                let w = v.recip();
                *b = *b + w;
                *c = *c + w * m;
            }
        }
        let weighted_mean: Vec<T> = sum_weighted
            .iter()
            .zip(&sum_precision)
            .map(|(c, b)| *c / *b)
            .collect();
        // Second pass: D_k = Σ_j w_jk (μ_jk − m_k)². Recomputing 1/σ² costs
        // less than storing M·d of them (a vectorised divide against a
        // buffer's allocation, fill and reload).
        let mut centred_spread = vec![T::zero(); d];
        for (m, v) in rows() {
            for (s, ((&m, &v), &c)) in centred_spread
                .iter_mut()
                .zip(m.iter().zip(v).zip(&weighted_mean))
            {
                let e = m - c;
                *s = *s + e * e / v;
            }
        }
        Ok(Self {
            count: reference.len(),
            sum_log_var,
            total_spread: lane_sum(&centred_spread),
            sum_precision,
            weighted_mean,
        })
    }

    /// Σ_j KL(N(mean, var) ‖ N_j) over the comparison set, in O(d).
    pub fn sum_kl_from(&self, mean: &[T], var: &[T]) -> T {
        self.sum_kl_given_log_var(mean, var, sum_ln(var))
    }

    /// [`KlStats::sum_kl_from`] with the query's Σ_k ln σ²_k given.
    fn sum_kl_given_log_var(&self, mean: &[T], var: &[T], log_var: T) -> T {
        let half = T::from(0.5).unwrap_or_else(T::one);
        let m = T::from(self.count).unwrap_or_else(T::zero);
        let d = T::from(mean.len()).unwrap_or_else(T::zero);
        // Σ_k B_k (σ²_ik + (μ_ik − m_k)²), in LANES independent chains.
        let term = |mu: T, v: T, c: T, b: T| {
            let e = mu - c;
            b * (v + e * e)
        };
        let (mu4, mu_tail) = mean.as_chunks::<LANES>();
        let (v4, v_tail) = var.as_chunks::<LANES>();
        let (c4, c_tail) = self.weighted_mean.as_chunks::<LANES>();
        let (b4, b_tail) = self.sum_precision.as_chunks::<LANES>();
        let mut lanes = [T::zero(); LANES];
        for ((mu, v), (c, b)) in mu4.iter().zip(v4).zip(c4.iter().zip(b4)) {
            for l in 0..LANES {
                lanes[l] = lanes[l] + term(mu[l], v[l], c[l], b[l]);
            }
        }
        let mut acc = lane_sum(&lanes);
        for ((&mu, &v), (&c, &b)) in mu_tail.iter().zip(v_tail).zip(c_tail.iter().zip(b_tail)) {
            acc = acc + term(mu, v, c, b);
        }
        acc = acc + self.total_spread + (self.sum_log_var - m * log_var - m * d);
        // Each term of the sum is ≥ 0; clamp the rounding error of a
        // query that equals every reference (R = 0 exactly in theory).
        (half * acc).max(T::zero())
    }
}

/// Σ x in LANES independent chains (pairwise at the end).
fn lane_sum<T: Float>(x: &[T]) -> T {
    let mut lanes = [T::zero(); LANES];
    let mut chunks = x.chunks_exact(LANES);
    for c in &mut chunks {
        for l in 0..LANES {
            lanes[l] = lanes[l] + c[l];
        }
    }
    let tail = chunks.remainder().iter().fold(T::zero(), |a, &v| a + v);
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// Σ_k ln x_k (see [`LnSum`]).
fn sum_ln<T: Float>(x: &[T]) -> T {
    let mut sum = LnSum::new();
    sum.push(x);
    sum.finish()
}

/// Σ ln x over any number of slices as the log of running products: a
/// handful of `ln` calls in all instead of one per entry (the `ln` calls were
/// most of Eq. 6's cost), in LANES independent product chains. A factor
/// within [r⁻¹, r], r = max^(1/16) of the type, joins a lane's product; one
/// outside (or NaN, or ≤ 0) gets its own `ln`, which propagates NaN. Each
/// lane is checked every BLOCK factors and folded into the total by one `ln`
/// once it leaves [q⁻¹, q], q = max^(1/4): it starts a block within [q⁻¹, q]
/// and gains at most r^BLOCK = q in it, so it stays within max^(±1/2) —
/// never an overflow, never a subnormal. The result differs from the plain
/// sum by a few ulps of the products (relative ~1e-15 in f64).
struct LnSum<T> {
    total: T,
    product: [T; LANES],
    chunks: usize,
    /// (q⁻¹, q) and (r⁻¹, r), computed once.
    q: (T, T),
    r: (T, T),
}

impl<T: Float> LnSum<T> {
    const BLOCK: usize = 4;

    fn new() -> Self {
        let q = T::max_value().sqrt().sqrt();
        let r = q.sqrt().sqrt();
        Self {
            total: T::zero(),
            product: [T::one(); LANES],
            chunks: 0,
            q: (q.recip(), q),
            r: (r.recip(), r),
        }
    }

    fn in_range(v: T, (lo, hi): (T, T)) -> bool {
        v >= lo && v <= hi
    }

    #[inline]
    fn push(&mut self, x: &[T]) {
        let (r_lo, r_hi) = self.r;
        let (quads, rest) = x.as_chunks::<LANES>();
        for c in quads {
            // `&` not `&&`: four compares, one branch, and the common case
            // (every factor in range) is four independent multiplies.
            let all_in = c.iter().fold(true, |ok, &v| ok & (v >= r_lo) & (v <= r_hi));
            if all_in {
                for (p, &v) in self.product.iter_mut().zip(c) {
                    *p = *p * v;
                }
            } else {
                for (p, &v) in self.product.iter_mut().zip(c) {
                    if Self::in_range(v, self.r) {
                        *p = *p * v;
                    } else {
                        self.total = self.total + v.ln();
                    }
                }
            }
            self.chunks += 1;
            if self.chunks.is_multiple_of(Self::BLOCK) {
                self.fold_out_of_range();
            }
        }
        // Fewer than LANES left: into lane 0, checked after each factor.
        for &v in rest {
            if Self::in_range(v, self.r) {
                self.product[0] = self.product[0] * v;
                if !Self::in_range(self.product[0], self.q) {
                    self.total = self.total + self.product[0].ln();
                    self.product[0] = T::one();
                }
            } else {
                self.total = self.total + v.ln();
            }
        }
    }

    fn fold_out_of_range(&mut self) {
        for p in &mut self.product {
            if !Self::in_range(*p, self.q) {
                self.total = self.total + p.ln();
                *p = T::one();
            }
        }
    }

    fn finish(mut self) -> T {
        self.fold_out_of_range();
        // Each lane within [q⁻¹, q], so each pair within max^(±1/2).
        let [p0, p1, p2, p3] = self.product;
        let (a, b) = (p0 * p1, p2 * p3);
        if Self::in_range(a, self.q) && Self::in_range(b, self.q) {
            self.total + (a * b).ln()
        } else {
            self.total + a.ln() + b.ln()
        }
    }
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
    let log_var: Vec<T> = (0..queries.len()).map(|i| sum_ln(queries.var(i))).collect();
    // When the comparison set is the query set itself (Alg. 1's default,
    // the whole of B: the caller passes the same batch twice), its Σ ln σ²
    // is the sum of the queries' own: one pass over the set saved.
    let shared = std::ptr::eq(queries, reference).then(|| lane_sum(&log_var));
    let stats = KlStats::build(reference, shared)?;
    Ok((0..queries.len())
        .map(|i| stats.sum_kl_given_log_var(queries.mean(i), queries.var(i), log_var[i]))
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
            // The same set passed twice shares its Σ ln σ²; an equal copy
            // takes the separate pass: the same rewards either way.
            let copy = kl_diversity(&b, &b.clone()).expect("copy");
            assert_close(&fast, &copy, 1e-12);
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

    /// The lanes, blocks and remainder of `LnSum`: every length 0–70, runs
    /// of factors at the edge of the in-lane range (r = 2^64 in f64) that
    /// would overflow a product not folded in time, subnormals, and the
    /// same data pushed in uneven pieces.
    #[test]
    fn ln_sum_lanes_blocks_and_pieces_match_the_plain_sum() {
        let mut rng = Seeds::new(9).rng("ln");
        let kinds = [1.0e19, 1.0e-19, 1.8e19, 5.0e-20, 1e300, 1e-310, 3.0, 0.01];
        for (n, every) in (0..=70).flat_map(|n| [(n, 1), (n, 3)]) {
            for pattern in 0..kinds.len() {
                let xs: Vec<f64> = (0..n)
                    .map(|i| {
                        if i % every == 0 {
                            kinds[pattern]
                        } else {
                            10f64.powf(uniform(&mut rng, -19.0, 19.0))
                        }
                    })
                    .collect();
                let want: f64 = xs.iter().map(|x| x.ln()).sum();
                let tol = 1e-12 * want.abs().max(1.0);
                let got = super::sum_ln(&xs);
                assert!(
                    (got - want).abs() < tol,
                    "n {n} kind {pattern}: {got} vs {want}"
                );
                let mut pieces = LnSum::new();
                let cut = (n / 3, n / 3 + n / 5);
                pieces.push(&xs[..cut.0]);
                pieces.push(&xs[cut.0..cut.1]);
                pieces.push(&xs[cut.1..]);
                let got = pieces.finish();
                assert!((got - want).abs() < tol, "pieces n {n}: {got} vs {want}");
            }
        }
        // NaN and non-positive entries propagate whatever lane they land in.
        for at in 0..9 {
            let mut xs = vec![2.0f64; 9];
            xs[at] = f64::NAN;
            assert!(super::sum_ln(&xs).is_nan());
            xs[at] = 0.0;
            assert_eq!(super::sum_ln(&xs), f64::NEG_INFINITY);
            xs[at] = -1.0;
            assert!(super::sum_ln(&xs).is_nan());
        }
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
