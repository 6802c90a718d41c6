//! The per-step diversity reward of the paper's Eqs. 7–8: at step j,
//!
//! R_{i,j} = Σ_k KL( N(μ_{i,j}, σ²_{i,j}) ‖ N(μ_{k,j}, σ²_{k,j}) ),
//!
//! where N(μ_{i,j}, σ²_{i,j}) is the posterior of the first j steps of
//! trajectory i. A prefix posterior is a product of the first j factors, so
//! all prefixes of a trajectory are cumulative sums of precisions and
//! precision-weighted means: O(T·d) per trajectory (the encoder's
//! `prefix_encodings`). Each step j is then Eq. 6 over the comparison set's
//! j-prefixes, O((N + M)·d) by [`crate::diversity::KlStats`], so the whole
//! relabelling is O(N·T·d).
//!
//! A comparison trajectory shorter than j (an env that terminates) enters
//! step j with its full posterior: it is what that trajectory became.

use crate::diversity::KlStats;
use crate::gaussian::{GaussianBatch, GaussianError};

/// The j-prefix posterior of each of `rows` (the last one when shorter).
fn prefixes_at(
    prefixes: &[GaussianBatch<f64>],
    rows: &[usize],
    j: usize,
) -> Result<GaussianBatch<f64>, GaussianError> {
    let d = prefixes.first().ok_or(GaussianError::Empty)?.dim();
    let mut mean = Vec::with_capacity(rows.len() * d);
    let mut var = Vec::with_capacity(rows.len() * d);
    for &r in rows {
        let p = &prefixes[r];
        let k = j.min(p.len() - 1);
        mean.extend_from_slice(p.mean(k));
        var.extend_from_slice(p.var(k));
    }
    GaussianBatch::new(d, mean, var)
}

/// Eq. 8 for every trajectory and step: `prefixes[i]` holds trajectory i's
/// prefix posteriors (row j = steps 0..=j); `comparison` indexes the
/// trajectories summed over. Returns R_{i,j} for j = 0..T_i.
pub fn prefix_kl_diversity(
    prefixes: &[GaussianBatch<f64>],
    comparison: &[usize],
) -> Result<Vec<Vec<f64>>, GaussianError> {
    let Some(first) = prefixes.first() else {
        return Ok(vec![]);
    };
    if comparison.is_empty() || prefixes.iter().any(GaussianBatch::is_empty) {
        return Err(GaussianError::Empty);
    }
    if let Some(p) = prefixes.iter().find(|p| p.dim() != first.dim()) {
        return Err(GaussianError::DimensionMismatch {
            expected: first.dim(),
            found: p.dim(),
        });
    }
    let horizon = prefixes.iter().map(GaussianBatch::len).max().unwrap_or(0);
    let mut out: Vec<Vec<f64>> = prefixes
        .iter()
        .map(|p| Vec::with_capacity(p.len()))
        .collect();
    for j in 0..horizon {
        let stats = KlStats::new(&prefixes_at(prefixes, comparison, j)?)?;
        for (i, p) in prefixes.iter().enumerate() {
            if j < p.len() {
                out[i].push(stats.sum_kl_from(p.mean(j), p.var(j)));
            }
        }
    }
    Ok(out)
}

/// Prefix posteriors from per-step factors (row k = factor of step k):
/// cumulative sums of precisions and precision-weighted means, O(T·d).
pub fn prefix_products(factors: &GaussianBatch<f64>) -> Result<GaussianBatch<f64>, GaussianError> {
    let d = factors.dim();
    let (mut precision, mut weighted) = (vec![0.0; d], vec![0.0; d]);
    let mut mean = Vec::with_capacity(factors.len() * d);
    let mut var = Vec::with_capacity(factors.len() * d);
    for k in 0..factors.len() {
        for c in 0..d {
            let w = 1.0 / factors.var(k)[c];
            precision[c] += w;
            weighted[c] += w * factors.mean(k)[c];
            var.push(1.0 / precision[c]);
            mean.push(weighted[c] / precision[c]);
        }
    }
    GaussianBatch::new(d, mean, var)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaussian::{DiagGaussian, kl_diag, product_of_gaussians};
    use crate::seed::{Seeds, standard_normal, uniform};

    fn factors(t: usize, d: usize, seed: u64) -> GaussianBatch<f64> {
        let mut rng = Seeds::new(seed).rng("factors");
        let mean = (0..t * d).map(|_| standard_normal(&mut rng)).collect();
        let var = (0..t * d).map(|_| uniform(&mut rng, 0.1, 3.0)).collect();
        GaussianBatch::new(d, mean, var).expect("factors")
    }

    #[test]
    fn cumulative_prefixes_equal_a_product_per_prefix() {
        let f = factors(9, 3, 1);
        let p = prefix_products(&f).expect("prefixes");
        for j in 0..9 {
            let items: Vec<DiagGaussian<f64>> = (0..=j).map(|k| f.get(k)).collect();
            let naive = product_of_gaussians(&items, None).expect("product");
            for c in 0..3 {
                assert!((p.mean(j)[c] - naive.mean()[c]).abs() < 1e-12);
                assert!((p.var(j)[c] - naive.var()[c]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn prefix_rewards_match_a_naive_recomputation_per_prefix() {
        // Trajectories of different lengths (a terminating env).
        let lens = [6, 4, 6, 1, 5];
        let prefixes: Vec<_> = lens
            .iter()
            .enumerate()
            .map(|(i, t)| prefix_products(&factors(*t, 2, 10 + i as u64)).expect("p"))
            .collect();
        let comparison = [0, 2, 3, 4];
        let fast = prefix_kl_diversity(&prefixes, &comparison).expect("rewards");
        for (i, p) in prefixes.iter().enumerate() {
            assert_eq!(fast[i].len(), p.len());
            for j in 0..p.len() {
                let naive: f64 = comparison
                    .iter()
                    .map(|&k| {
                        let q = &prefixes[k];
                        let jj = j.min(q.len() - 1);
                        kl_diag(p.mean(j), p.var(j), q.mean(jj), q.var(jj)).expect("kl")
                    })
                    .sum();
                let err = (fast[i][j] - naive).abs() / naive.abs().max(1e-9);
                assert!(err < 1e-9, "i={i} j={j}: {} vs {naive}", fast[i][j]);
            }
        }
    }

    #[test]
    fn empty_or_mismatched_inputs_are_errors() {
        let a = prefix_products(&factors(3, 2, 1)).expect("p");
        let b = prefix_products(&factors(3, 3, 2)).expect("p");
        assert!(prefix_kl_diversity(&[], &[]).expect("empty").is_empty());
        assert_eq!(
            prefix_kl_diversity(std::slice::from_ref(&a), &[]),
            Err(GaussianError::Empty)
        );
        assert!(matches!(
            prefix_kl_diversity(&[a, b], &[0, 1]),
            Err(GaussianError::DimensionMismatch { .. })
        ));
    }
}
