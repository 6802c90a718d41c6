//! The Gaussian-factor trajectory encoder (paper Eqs. 3–5).
//!
//! Each step k gives a factor N(μ_k, σ²_k) = f_φ(s_k, a_k); the trajectory's
//! posterior is their precision-weighted product (Eq. 4):
//! 1/σ²_τ = Σ_k m_k/σ²_k,  μ_τ = σ²_τ · Σ_k m_k μ_k/σ²_k, with m_k the step mask,
//! so padding never contributes a factor.

use crate::context::{Context, ContextEncoder};
use crate::convert::PaddedSteps;
use crate::mlp::{Activation, Mlp, MlpConfig};
use burn::prelude::*;

/// Variance bounds after the softplus (docs/algorithm.md: [1e-6, 1e6]).
pub const VAR_MIN: f32 = 1e-6;
/// See [`VAR_MIN`].
pub const VAR_MAX: f32 = 1e6;

/// Configuration of a [`GaussianEncoder`].
#[derive(Config, Debug)]
pub struct GaussianEncoderConfig {
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// Latent size d (the paper: 16).
    #[config(default = 16)]
    pub latent: usize,
    /// Hidden width of f_φ (the paper: 32).
    #[config(default = 32)]
    pub hidden: usize,
    /// Hidden layers of f_φ (the paper: 3).
    #[config(default = 3)]
    pub layers: usize,
    /// Multiply in an N(0, I) prior factor (default off, as in the paper).
    #[config(default = false)]
    pub prior: bool,
    /// Hidden nonlinearity of f_φ (the paper: ReLU).
    #[config(default = "Activation::Relu")]
    pub activation: Activation,
}

/// f_φ and the product of its factors.
#[derive(Module, Debug)]
pub struct GaussianEncoder {
    net: Mlp,
    #[module(skip)]
    latent: usize,
    #[module(skip)]
    prior: bool,
}

/// A batch of posteriors: μ_τ and σ²_τ, each `[batch, d]`.
#[derive(Debug, Clone)]
pub struct Posterior {
    /// μ_τ.
    pub mean: Tensor<2>,
    /// σ²_τ.
    pub var: Tensor<2>,
}

impl GaussianEncoderConfig {
    /// Builds the encoder.
    pub fn init(&self, device: &Device) -> GaussianEncoder {
        GaussianEncoder {
            net: MlpConfig::new(self.obs_dim + self.act_dim, 2 * self.latent)
                .with_hidden(self.hidden)
                .with_layers(self.layers)
                .with_activation(self.activation)
                .init(device),
            latent: self.latent,
            prior: self.prior,
        }
    }
}

impl GaussianEncoder {
    /// Per-step factors: `steps` `[batch, T, obs_dim + act_dim]` →
    /// (μ_k, σ²_k), each `[batch, T, d]`, σ²_k = clamp(softplus(·), 1e-6, 1e6).
    pub fn factors(&self, steps: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
        let [b, t, f] = steps.dims();
        let out = self
            .net
            .forward(steps.reshape([b * t, f]))
            .reshape([b, t, 2 * self.latent]);
        let mean = out.clone().narrow(2, 0, self.latent);
        let raw = out.narrow(2, self.latent, self.latent);
        let var = burn::tensor::activation::softplus(raw, 1.0).clamp(VAR_MIN, VAR_MAX);
        (mean, var)
    }

    /// The posterior of each trajectory. `steps`: `[batch, T, obs_dim + act_dim]`
    /// (the pairs (s_k, a_k)); `mask`: `[batch, T]`, 1 for real steps and 0 for
    /// padding. Every trajectory needs at least one real step (or the prior).
    pub fn encode(&self, steps: Tensor<3>, mask: Tensor<2>) -> Posterior {
        let (mean, var) = self.factors(steps);
        let m = mask.unsqueeze_dim::<3>(2);
        let precision = m.div(var);
        let mut total = precision.clone().sum_dim(1).squeeze_dim::<2>(1);
        let mut weighted = (mean * precision).sum_dim(1).squeeze_dim::<2>(1);
        if self.prior {
            // N(0, I): precision 1, weighted mean 0.
            total = total.add_scalar(1.0);
            weighted = weighted.add_scalar(0.0);
        }
        let var = total.recip();
        Posterior {
            mean: weighted * var.clone(),
            var,
        }
    }

    /// The posterior after each prefix s_0..s_k (for the per-step rewards of
    /// Eqs. 7–8): (μ, σ²), each `[batch, T, d]`; entry k uses steps 0..=k.
    /// Padded steps repeat the last real prefix.
    pub fn prefix_encodings(&self, steps: Tensor<3>, mask: Tensor<2>) -> (Tensor<3>, Tensor<3>) {
        let (mean, var) = self.factors(steps);
        let precision = mask.unsqueeze_dim::<3>(2).div(var);
        let mut total = precision.clone().cumsum(1);
        let weighted = (mean * precision).cumsum(1);
        if self.prior {
            total = total.add_scalar(1.0);
        }
        // Before the first real step of a trajectory without a prior the
        // precision is 0; guard the division (only possible with all-zero masks).
        let var = total.clamp_min(1.0 / VAR_MAX).recip();
        (weighted * var.clone(), var)
    }

    /// Encodes core trajectories directly, reading what `reads` says (all of
    /// each: [`EncoderReads::ALL`](crate::convert::EncoderReads::ALL)).
    pub fn encode_trajectories(
        &self,
        trajectories: &[&onedemo_core::trajectory::Trajectory],
        reads: crate::convert::EncoderReads,
        device: &Device,
    ) -> Posterior {
        let batch = crate::convert::pad_trajectories(trajectories, reads, device);
        self.encode(batch.steps, batch.mask)
    }

    /// The latent size d.
    pub fn latent(&self) -> usize {
        self.latent
    }

    /// Whether an N(0, I) prior factor is multiplied in.
    pub fn prior(&self) -> bool {
        self.prior
    }

    /// f_φ.
    pub fn net(&self) -> &Mlp {
        &self.net
    }
}

impl ContextEncoder for GaussianEncoder {
    /// z = μ_τ at evaluation; z = μ_τ + σ_τ ε (σ = √σ²) when sampling.
    fn context(&self, batch: &PaddedSteps, noise: Option<&mut onedemo_core::seed::Rng>) -> Context {
        let post = self.encode(batch.steps.clone(), batch.mask.clone());
        let z = if let Some(rng) = noise {
            let [n, d] = post.mean.dims();
            post.sample_with(crate::convert::normal_noise(n, d, rng, &post.mean.device()))
        } else {
            post.mean.clone()
        };
        Context { z, aux_loss: None }
    }

    fn latent_dim(&self) -> usize {
        self.latent
    }
}

impl Posterior {
    /// The reparameterised sample z = μ + σ ⊙ ε with σ = sqrt(σ²) (the
    /// authors' code used σ² as σ: docs/reference-code.md 2). `noise` is ε,
    /// `[batch, d]`, standard normal.
    pub fn sample_with(&self, noise: Tensor<2>) -> Tensor<2> {
        self.mean.clone() + self.var.clone().sqrt() * noise
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::{tensor2, tensor3, values};

    fn setup() -> (GaussianEncoder, Device) {
        let device = Device::flex();
        device.seed(3);
        (
            GaussianEncoderConfig::new(3, 2)
                .with_latent(4)
                .init(&device),
            device,
        )
    }

    fn steps(t: usize, device: &Device) -> Tensor<3> {
        let data: Vec<f32> = (0..t * 5)
            .map(|i| ((i * 37 % 11) as f32 - 5.0) / 5.0)
            .collect();
        tensor3(&data, [1, t, 5], device)
    }

    fn close(a: &[f32], b: &[f32], tol: f32) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= tol * y.abs().max(1.0), "{x} vs {y}");
        }
    }

    #[test]
    fn output_shapes() {
        let (enc, device) = setup();
        let data = vec![0.1; 2 * 6 * 5];
        let post = enc.encode(
            tensor3(&data, [2, 6, 5], &device),
            tensor2(&[1.0; 12], 2, 6, &device),
        );
        assert_eq!(post.mean.dims(), [2, 4]);
        assert_eq!(post.var.dims(), [2, 4]);
    }

    #[test]
    fn order_of_steps_does_not_matter() {
        let (enc, device) = setup();
        let s = steps(7, &device);
        let reversed = s.clone().flip([1]);
        let mask = tensor2(&[1.0; 7], 1, 7, &device);
        let a = enc.encode(s, mask.clone());
        let b = enc.encode(reversed, mask);
        close(&values(a.mean), &values(b.mean), 1e-5);
        close(&values(a.var), &values(b.var), 1e-5);
    }

    #[test]
    fn padding_never_changes_the_result() {
        let (enc, device) = setup();
        let s = steps(5, &device);
        let short = enc.encode(s.clone(), tensor2(&[1.0; 5], 1, 5, &device));
        let junk = tensor3(&[9.0; 3 * 5], [1, 3, 5], &device);
        let padded = Tensor::cat(vec![s, junk], 1);
        let mut mask = vec![1.0; 5];
        mask.extend([0.0; 3]);
        let long = enc.encode(padded, tensor2(&mask, 1, 8, &device));
        close(&values(short.mean), &values(long.mean), 1e-6);
        close(&values(short.var), &values(long.var), 1e-6);
    }

    #[test]
    fn one_step_gives_that_steps_factor() {
        let (enc, device) = setup();
        let s = steps(1, &device);
        let (m, v) = enc.factors(s.clone());
        let post = enc.encode(s, tensor2(&[1.0], 1, 1, &device));
        close(&values(post.mean), &values(m), 1e-6);
        close(&values(post.var), &values(v), 1e-6);
    }

    #[test]
    fn product_matches_core_math() {
        // The tensor product agrees with onedemo-core's f64 product of Gaussians.
        let (enc, device) = setup();
        let s = steps(6, &device);
        let (m, v) = enc.factors(s.clone());
        let (m, v) = (values(m), values(v));
        let factors: Vec<_> = (0..6)
            .map(|k| {
                onedemo_core::gaussian::DiagGaussian::new(
                    m[k * 4..(k + 1) * 4]
                        .iter()
                        .map(|x| f64::from(*x))
                        .collect(),
                    v[k * 4..(k + 1) * 4]
                        .iter()
                        .map(|x| f64::from(*x))
                        .collect(),
                )
                .expect("valid factor")
            })
            .collect();
        let want = onedemo_core::gaussian::product_of_gaussians(&factors, None).expect("product");
        let post = enc.encode(s, tensor2(&[1.0; 6], 1, 6, &device));
        let want_mean: Vec<f32> = want.mean().iter().map(|x| *x as f32).collect();
        let want_var: Vec<f32> = want.var().iter().map(|x| *x as f32).collect();
        close(&values(post.mean), &want_mean, 1e-4);
        close(&values(post.var), &want_var, 1e-4);
    }

    #[test]
    fn gradients_through_the_product_match_finite_differences() {
        // L = Σ μ_τ + Σ ln σ²_τ, differentiated with respect to the inputs.
        let device = Device::flex().autodiff();
        // A smooth f_φ (tanh) so central differences are accurate everywhere
        // (the product, softplus and clamp are what is under test), with
        // weights from a fixed stream so the check is the same on every run.
        let enc = crate::init::seeded(
            GaussianEncoderConfig::new(3, 2)
                .with_latent(4)
                .with_activation(Activation::Tanh)
                .init(&device),
            &mut onedemo_core::seed::Seeds::new(7).rng("init"),
        );
        let data: Vec<f32> = (0..4 * 5)
            .map(|i| ((i * 37 % 11) as f32 - 5.0) / 5.0)
            .collect();
        let mask = tensor2(&[1.0; 4], 1, 4, &device);
        let loss = |x: Tensor<3>| {
            let p = enc.encode(x, mask.clone());
            p.mean.sum() + p.var.log().sum()
        };
        let x = tensor3(&data, [1, 4, 5], &device).require_grad();
        let grads = loss(x.clone()).backward();
        let analytic = values(x.grad(&grads).expect("gradient"));
        let h = 5e-3f32;
        for i in 0..data.len() {
            let mut up = data.clone();
            let mut down = data.clone();
            up[i] += h;
            down[i] -= h;
            let f = |d: &[f32]| values(loss(tensor3(d, [1, 4, 5], &device)))[0];
            let (fu, fd) = (f(&up), f(&down));
            let numeric = (fu - fd) / (2.0 * h);
            // f32 rounding of L itself limits the difference quotient.
            let rounding = 8.0 * f32::EPSILON * fu.abs().max(fd.abs()) / (2.0 * h);
            assert!(
                (numeric - analytic[i]).abs() <= 2e-2 * analytic[i].abs() + 1e-3 + rounding,
                "input {i}: analytic {} vs numeric {numeric}",
                analytic[i]
            );
        }
    }

    #[test]
    fn sample_uses_the_standard_deviation() {
        let device = Device::flex();
        let post = Posterior {
            mean: tensor2(&[1.0, -1.0], 1, 2, &device),
            var: tensor2(&[4.0, 0.25], 1, 2, &device),
        };
        let z = values(post.sample_with(tensor2(&[1.0, 1.0], 1, 2, &device)));
        // σ = 2 and 0.5, not σ² = 4 and 0.25.
        close(&z, &[3.0, -0.5], 1e-6);
    }

    #[test]
    fn prior_factor_shrinks_toward_zero() {
        let device = Device::flex();
        let with = GaussianEncoderConfig::new(3, 2)
            .with_latent(4)
            .with_prior(true)
            .init(&device);
        let s = steps(3, &device);
        let post = with.encode(s, tensor2(&[1.0; 3], 1, 3, &device));
        assert!(values(post.var).iter().all(|v| *v < 1.0));
    }
}
