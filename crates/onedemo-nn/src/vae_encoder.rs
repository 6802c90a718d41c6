//! The VAE-style trajectory encoder of the paper's Fig. 7: a masked mean of
//! per-step features → q(z | τ) = N(μ, σ²), trained with the BC loss plus
//! β · KL(q ‖ N(0, I)).

use crate::context::{Context, ContextEncoder};
use crate::convert::PaddedSteps;
use crate::mlp::{Mlp, MlpConfig};
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

/// Configuration of a [`VaeEncoder`].
#[derive(Config, Debug)]
pub struct VaeEncoderConfig {
    /// obs_dim + act_dim.
    pub input: usize,
    /// Latent size d.
    #[config(default = 16)]
    pub latent: usize,
    /// Hidden width of the per-step network.
    #[config(default = 32)]
    pub hidden: usize,
    /// Weight β of the KL term.
    #[config(default = 0.01)]
    pub beta: f64,
}

/// Per-step MLP → masked mean → (μ, log σ²).
#[derive(Module, Debug)]
pub struct VaeEncoder {
    step_net: Mlp,
    mean: Linear,
    log_var: Linear,
    #[module(skip)]
    latent: usize,
    #[module(skip)]
    beta: f64,
}

impl VaeEncoderConfig {
    /// Builds the encoder.
    pub fn init(&self, device: &Device) -> VaeEncoder {
        crate::init::materialized(VaeEncoder {
            step_net: MlpConfig::new(self.input, self.hidden)
                .with_hidden(self.hidden)
                .with_layers(2)
                .init(device),
            mean: LinearConfig::new(self.hidden, self.latent).init(device),
            log_var: LinearConfig::new(self.hidden, self.latent).init(device),
            latent: self.latent,
            beta: self.beta,
        })
    }
}

impl VaeEncoder {
    /// (μ, log σ²) of q(z | τ), each `[batch, d]`.
    pub fn posterior(&self, batch: &PaddedSteps) -> (Tensor<2>, Tensor<2>) {
        let [b, t, f] = batch.steps.dims();
        let h = self
            .step_net
            .forward(batch.steps.clone().reshape([b * t, f]));
        let hidden = h.dims()[1];
        let h = burn::tensor::activation::relu(h).reshape([b, t, hidden]);
        let m = batch.mask.clone().unsqueeze_dim::<3>(2);
        let count = m.clone().sum_dim(1).clamp_min(1.0);
        let pooled = ((h * m).sum_dim(1) / count).squeeze_dim::<2>(1);
        (
            self.mean.forward(pooled.clone()),
            self.log_var.forward(pooled).clamp(-10.0, 10.0),
        )
    }
}

impl ContextEncoder for VaeEncoder {
    fn context(&self, batch: &PaddedSteps, noise: Option<&mut onedemo_core::seed::Rng>) -> Context {
        let (mu, log_var) = self.posterior(batch);
        // KL(N(μ, σ²) ‖ N(0, I)) = ½ Σ (σ² + μ² − 1 − log σ²), batch mean.
        let kl = (log_var.clone().exp() + mu.clone().powf_scalar(2.0) - log_var.clone())
            .add_scalar(-1.0)
            .sum_dim(1)
            .mean()
            .mul_scalar(0.5 * self.beta);
        let z = if let Some(rng) = noise {
            let [n, d] = mu.dims();
            let eps = crate::convert::normal_noise(n, d, rng, &mu.device());
            mu + log_var.mul_scalar(0.5).exp() * eps
        } else {
            mu
        };
        Context {
            z,
            aux_loss: Some(kl),
        }
    }

    fn latent_dim(&self) -> usize {
        self.latent
    }
}
