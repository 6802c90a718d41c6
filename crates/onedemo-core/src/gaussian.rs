//! Diagonal-Gaussian math: the product of Gaussian factors (paper Eq. 4) and
//! the KL divergence between diagonal Gaussians.
//!
//! Generic over `f32`/`f64`: the encoder produces `f32`, the tests check the
//! algebra in `f64` against closed forms.

use num_traits::Float;

/// Why a set of Gaussian parameters was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaussianError {
    /// Two inputs that must have the same dimension do not.
    #[error("dimension mismatch: expected {expected}, found {found}")]
    DimensionMismatch {
        /// The dimension that was required.
        expected: usize,
        /// The dimension that was given.
        found: usize,
    },
    /// A flat buffer's length is not a multiple of the dimension.
    #[error("buffer of length {len} is not a whole number of rows of dimension {dim}")]
    RaggedBuffer {
        /// The buffer's length.
        len: usize,
        /// The row dimension.
        dim: usize,
    },
    /// A variance is zero, negative or not finite.
    #[error("variance at index {index} is {value}; variances must be finite and > 0")]
    BadVariance {
        /// Flat index of the offending entry.
        index: usize,
        /// Its value (as f64).
        value: f64,
    },
    /// A mean is not finite.
    #[error("mean at index {index} is {value}; means must be finite")]
    BadMean {
        /// Flat index of the offending entry.
        index: usize,
        /// Its value (as f64).
        value: f64,
    },
    /// A product or a statistic over zero elements was requested.
    #[error("empty input: at least one Gaussian is required")]
    Empty,
    /// The dimension is zero.
    #[error("dimension must be at least 1")]
    ZeroDimension,
}

/// A diagonal Gaussian N(μ, diag(σ²)).
#[derive(Debug, Clone, PartialEq)]
pub struct DiagGaussian<T> {
    mean: Vec<T>,
    var: Vec<T>,
}

impl<T: Float> DiagGaussian<T> {
    /// Builds a Gaussian, checking sizes, finiteness and positive variances.
    pub fn new(mean: Vec<T>, var: Vec<T>) -> Result<Self, GaussianError> {
        if mean.is_empty() {
            return Err(GaussianError::ZeroDimension);
        }
        if mean.len() != var.len() {
            return Err(GaussianError::DimensionMismatch {
                expected: mean.len(),
                found: var.len(),
            });
        }
        validate(&mean, &var)?;
        Ok(Self { mean, var })
    }

    /// The standard normal N(0, I) in `dim` dimensions (the optional prior factor).
    pub fn standard(dim: usize) -> Self {
        Self {
            mean: vec![T::zero(); dim],
            var: vec![T::one(); dim],
        }
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// μ.
    pub fn mean(&self) -> &[T] {
        &self.mean
    }

    /// σ² (per dimension).
    pub fn var(&self) -> &[T] {
        &self.var
    }

    /// σ = sqrt(σ²): the standard deviation used by the reparameterised
    /// sample z = μ + σ ⊙ ε. (The authors' code used σ² here, a bug:
    /// docs/reference-code.md item 2.)
    pub fn std(&self) -> Vec<T> {
        self.var.iter().map(|v| v.sqrt()).collect()
    }

    /// KL(self ‖ other), summed over dimensions.
    pub fn kl(&self, other: &Self) -> Result<T, GaussianError> {
        kl_diag(&self.mean, &self.var, &other.mean, &other.var)
    }
}

fn validate<T: Float>(mean: &[T], var: &[T]) -> Result<(), GaussianError> {
    for (index, &m) in mean.iter().enumerate() {
        if !m.is_finite() {
            return Err(GaussianError::BadMean {
                index,
                value: m.to_f64().unwrap_or(f64::NAN),
            });
        }
    }
    for (index, &v) in var.iter().enumerate() {
        if !(v.is_finite() && v > T::zero()) {
            return Err(GaussianError::BadVariance {
                index,
                value: v.to_f64().unwrap_or(f64::NAN),
            });
        }
    }
    Ok(())
}

/// KL( N(μ_p, σ²_p) ‖ N(μ_q, σ²_q) ) for diagonal Gaussians, summed over
/// dimensions. Per dimension (docs/algorithm.md; the paper's printed form has the
/// log ratio inverted):
///
/// ½ · [ log(σ²_q / σ²_p) + (σ²_p + (μ_p − μ_q)²) / σ²_q − 1 ]
pub fn kl_diag<T: Float>(
    mean_p: &[T],
    var_p: &[T],
    mean_q: &[T],
    var_q: &[T],
) -> Result<T, GaussianError> {
    let d = mean_p.len();
    for len in [var_p.len(), mean_q.len(), var_q.len()] {
        if len != d {
            return Err(GaussianError::DimensionMismatch {
                expected: d,
                found: len,
            });
        }
    }
    validate(mean_p, var_p)?;
    validate(mean_q, var_q)?;
    Ok(kl_diag_unchecked(mean_p, var_p, mean_q, var_q))
}

/// [`kl_diag`] without validation, for inner loops whose inputs were checked.
pub(crate) fn kl_diag_unchecked<T: Float>(mp: &[T], vp: &[T], mq: &[T], vq: &[T]) -> T {
    let half = T::from(0.5).unwrap_or_else(T::one);
    let mut acc = T::zero();
    for k in 0..mp.len() {
        let diff = mp[k] - mq[k];
        acc = acc + (vq[k] / vp[k]).ln() + (vp[k] + diff * diff) / vq[k] - T::one();
    }
    half * acc
}

/// The precision-weighted product of Gaussian factors (paper Eq. 4,
/// Bromiley 2003), per dimension:
///
/// 1/σ²_τ = Σ_k 1/σ²_k,   μ_τ = σ²_τ · Σ_k μ_k / σ²_k
///
/// Computed from sums of precisions, never from products of densities, so it
/// is stable for long trajectories. `prior`, when given, is one more factor
/// (the optional N(0, I) of docs/algorithm.md).
pub fn product_of_gaussians<T: Float>(
    factors: &[DiagGaussian<T>],
    prior: Option<&DiagGaussian<T>>,
) -> Result<DiagGaussian<T>, GaussianError> {
    let first = factors.first().or(prior).ok_or(GaussianError::Empty)?;
    let d = first.dim();
    let mut precision = vec![T::zero(); d];
    let mut weighted = vec![T::zero(); d];
    for f in factors.iter().chain(prior) {
        if f.dim() != d {
            return Err(GaussianError::DimensionMismatch {
                expected: d,
                found: f.dim(),
            });
        }
        for k in 0..d {
            let p = f.var[k].recip();
            precision[k] = precision[k] + p;
            weighted[k] = weighted[k] + f.mean[k] * p;
        }
    }
    let var: Vec<T> = precision.iter().map(|p| p.recip()).collect();
    let mean: Vec<T> = weighted.iter().zip(&var).map(|(w, v)| *w * *v).collect();
    DiagGaussian::new(mean, var)
}

/// N diagonal Gaussians of one dimension d, stored row-major (N × d).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianBatch<T> {
    dim: usize,
    mean: Vec<T>,
    var: Vec<T>,
}

impl<T: Float> GaussianBatch<T> {
    /// Builds a batch from flat row-major buffers, validating every entry.
    pub fn new(dim: usize, mean: Vec<T>, var: Vec<T>) -> Result<Self, GaussianError> {
        if dim == 0 {
            return Err(GaussianError::ZeroDimension);
        }
        if !mean.len().is_multiple_of(dim) {
            return Err(GaussianError::RaggedBuffer {
                len: mean.len(),
                dim,
            });
        }
        if var.len() != mean.len() {
            return Err(GaussianError::DimensionMismatch {
                expected: mean.len(),
                found: var.len(),
            });
        }
        validate(&mean, &var)?;
        Ok(Self { dim, mean, var })
    }

    /// Collects single Gaussians into a batch.
    pub fn from_gaussians(items: &[DiagGaussian<T>]) -> Result<Self, GaussianError> {
        let dim = items.first().ok_or(GaussianError::Empty)?.dim();
        let mut mean = Vec::with_capacity(items.len() * dim);
        let mut var = Vec::with_capacity(items.len() * dim);
        for g in items {
            if g.dim() != dim {
                return Err(GaussianError::DimensionMismatch {
                    expected: dim,
                    found: g.dim(),
                });
            }
            mean.extend_from_slice(&g.mean);
            var.extend_from_slice(&g.var);
        }
        Ok(Self { dim, mean, var })
    }

    /// Number of Gaussians N.
    pub fn len(&self) -> usize {
        self.mean.len() / self.dim
    }

    /// True when N = 0.
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// μ of Gaussian i.
    pub fn mean(&self, i: usize) -> &[T] {
        &self.mean[i * self.dim..(i + 1) * self.dim]
    }

    /// σ² of Gaussian i.
    pub fn var(&self, i: usize) -> &[T] {
        &self.var[i * self.dim..(i + 1) * self.dim]
    }

    /// Every μ, row-major (N × d).
    pub fn means(&self) -> &[T] {
        &self.mean
    }

    /// Every σ², row-major (N × d).
    pub fn vars(&self) -> &[T] {
        &self.var
    }

    /// Gaussian i as an owned value.
    pub fn get(&self, i: usize) -> DiagGaussian<T> {
        DiagGaussian {
            mean: self.mean(i).to_vec(),
            var: self.var(i).to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(mean: &[f64], var: &[f64]) -> DiagGaussian<f64> {
        DiagGaussian::new(mean.to_vec(), var.to_vec()).expect("valid")
    }

    #[test]
    fn kl_of_identical_is_zero_and_closed_form_matches() {
        let p = g(&[0.3, -1.0], &[0.5, 2.0]);
        assert_eq!(p.kl(&p).expect("kl"), 0.0);
        // 1-D closed form: KL(N(0,1) ‖ N(1,2)) = ½(ln 2 + (1 + 1)/2 − 1) = ½ ln 2.
        let a = g(&[0.0], &[1.0]);
        let b = g(&[1.0], &[2.0]);
        let kl = a.kl(&b).expect("kl");
        assert!((kl - 0.5 * 2f64.ln()).abs() < 1e-15);
        // The inverted log ratio printed in the paper would give ½(−ln 2) here.
        assert!(kl > 0.0);
    }

    #[test]
    fn product_of_two_unit_gaussians_halves_variance() {
        let a = g(&[1.0], &[1.0]);
        let b = g(&[3.0], &[1.0]);
        let p = product_of_gaussians(&[a, b], None).expect("product");
        assert!((p.mean()[0] - 2.0).abs() < 1e-15);
        assert!((p.var()[0] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn product_with_prior_adds_a_unit_factor() {
        let a = g(&[2.0], &[1.0]);
        let prior = DiagGaussian::standard(1);
        let p = product_of_gaussians(&[a], Some(&prior)).expect("product");
        assert!((p.mean()[0] - 1.0).abs() < 1e-15);
        assert!((p.var()[0] - 0.5).abs() < 1e-15);
    }

    fn random_gaussian(rng: &mut crate::seed::Rng, d: usize) -> DiagGaussian<f64> {
        use crate::seed::{standard_normal, uniform};
        let mean = (0..d).map(|_| 3.0 * standard_normal(rng)).collect();
        let var = (0..d)
            .map(|_| 10f64.powf(uniform(rng, -3.0, 3.0)))
            .collect();
        DiagGaussian::new(mean, var).expect("valid")
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn kl_is_nonnegative_and_zero_only_on_itself_for_random_inputs() {
        let mut rng = crate::seed::Seeds::new(2).rng("kl");
        for _ in 0..2000 {
            let p = random_gaussian(&mut rng, 16);
            let q = random_gaussian(&mut rng, 16);
            assert!(p.kl(&q).expect("kl") > 0.0);
            assert_eq!(p.kl(&p).expect("kl"), 0.0);
        }
    }

    #[test]
    fn kl_matches_numerical_integration_in_one_dimension() {
        // KL(p‖q) = ∫ p(x) ln(p(x)/q(x)) dx by composite Simpson over μ_p ± 14σ_p:
        // an oracle independent of the closed form.
        let mut rng = crate::seed::Seeds::new(4).rng("kl1d");
        for _ in 0..20 {
            let p = random_gaussian(&mut rng, 1);
            let q = random_gaussian(&mut rng, 1);
            let (mp, vp, mq, vq) = (p.mean()[0], p.var()[0], q.mean()[0], q.var()[0]);
            let logpdf = |x: f64, m: f64, v: f64| {
                -0.5 * ((x - m).powi(2) / v + v.ln() + (2.0 * std::f64::consts::PI).ln())
            };
            let f = |x: f64| {
                let lp = logpdf(x, mp, vp);
                lp.exp() * (lp - logpdf(x, mq, vq))
            };
            let (a, b, n) = (mp - 14.0 * vp.sqrt(), mp + 14.0 * vp.sqrt(), 200_000);
            let h = (b - a) / n as f64;
            let mut acc = f(a) + f(b);
            for i in 1..n {
                acc += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            let numeric = acc * h / 3.0;
            let closed = p.kl(&q).expect("kl");
            assert!(
                rel(closed, numeric) < 1e-7,
                "closed {closed} vs numeric {numeric}"
            );
        }
    }

    #[test]
    fn product_equals_pairwise_two_factor_formula_for_random_inputs() {
        // Oracle: fold the two-factor form μ = (μ₁σ₂² + μ₂σ₁²)/(σ₁² + σ₂²),
        // σ² = σ₁²σ₂²/(σ₁² + σ₂²) over the factors, one at a time.
        let mut rng = crate::seed::Seeds::new(3).rng("product");
        for n in [1usize, 2, 5, 50, 200] {
            let factors: Vec<_> = (0..n).map(|_| random_gaussian(&mut rng, 16)).collect();
            let prod = product_of_gaussians(&factors, None).expect("product");
            let mut acc = factors[0].clone();
            for f in &factors[1..] {
                for k in 0..16 {
                    let (m1, v1, m2, v2) = (acc.mean[k], acc.var[k], f.mean[k], f.var[k]);
                    acc.mean[k] = (m1 * v2 + m2 * v1) / (v1 + v2);
                    acc.var[k] = v1 * v2 / (v1 + v2);
                }
            }
            for k in 0..16 {
                assert!(
                    rel(prod.mean()[k], acc.mean[k]) < 1e-9
                        || (prod.mean()[k] - acc.mean[k]).abs() < 1e-12
                );
                assert!(rel(prod.var()[k], acc.var[k]) < 1e-9);
            }
        }
    }

    #[test]
    fn std_is_the_square_root_of_the_variance() {
        let p = g(&[0.0, 0.0], &[4.0, 0.25]);
        assert_eq!(p.std(), vec![2.0, 0.5]);
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert_eq!(
            DiagGaussian::new(vec![0.0], vec![0.0]),
            Err(GaussianError::BadVariance {
                index: 0,
                value: 0.0
            })
        );
        assert!(matches!(
            DiagGaussian::new(vec![f64::NAN], vec![1.0]),
            Err(GaussianError::BadMean { index: 0, .. })
        ));
        assert!(matches!(
            kl_diag(&[0.0, 1.0], &[1.0, 1.0], &[0.0], &[1.0]),
            Err(GaussianError::DimensionMismatch { .. })
        ));
        assert_eq!(
            product_of_gaussians::<f64>(&[], None),
            Err(GaussianError::Empty)
        );
        assert!(matches!(
            GaussianBatch::new(3, vec![0.0; 4], vec![1.0; 4]),
            Err(GaussianError::RaggedBuffer { len: 4, dim: 3 })
        ));
    }
}
