//! The tanh-squashed diagonal Gaussian head (SAC's actor; Haarnoja et al.
//! 2018, App. C), with a numerically stable log-probability.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

/// log σ is clamped to this range (the common SAC choice) so σ never
/// vanishes or explodes.
pub const LOG_STD_MIN: f32 = -20.0;
/// See [`LOG_STD_MIN`].
pub const LOG_STD_MAX: f32 = 2.0;

/// Configuration of a [`TanhGaussianHead`].
#[derive(Config, Debug)]
pub struct TanhGaussianHeadConfig {
    /// Input (feature) size.
    pub input: usize,
    /// Action size.
    pub act_dim: usize,
}

/// Features → (μ, log σ) of a Gaussian over pre-squash actions u; a = tanh(u).
#[derive(Module, Debug)]
pub struct TanhGaussianHead {
    mean: Linear,
    log_std: Linear,
}

/// A squashed sample: the action in (-1, 1) and its log-density.
#[derive(Debug, Clone)]
pub struct SquashedSample {
    /// a = tanh(μ + σ ε), `[batch, act_dim]`.
    pub action: Tensor<2>,
    /// log π(a | s), `[batch, 1]`.
    pub log_prob: Tensor<2>,
}

impl TanhGaussianHeadConfig {
    /// Builds the head.
    pub fn init(&self, device: &Device) -> TanhGaussianHead {
        crate::init::materialized(TanhGaussianHead {
            mean: LinearConfig::new(self.input, self.act_dim).init(device),
            log_std: LinearConfig::new(self.input, self.act_dim).init(device),
        })
    }
}

impl TanhGaussianHead {
    /// The mean layer μ as plain numbers (the deterministic action is tanh(μ)).
    pub fn mean_layer(&self) -> onedemo_core::mlp_policy::DenseLayer {
        crate::mlp::dense_layer(&self.mean)
    }

    /// (μ, log σ), each `[batch, act_dim]`, log σ clamped.
    pub fn forward(&self, features: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let mean = self.mean.forward(features.clone());
        let log_std = self
            .log_std
            .forward(features)
            .clamp(LOG_STD_MIN, LOG_STD_MAX);
        (mean, log_std)
    }

    /// The deterministic (evaluation) action tanh(μ).
    pub fn deterministic(&self, features: Tensor<2>) -> Tensor<2> {
        self.forward(features).0.tanh()
    }

    /// The reparameterised sample with standard-normal `noise` ε.
    pub fn sample_with(&self, features: Tensor<2>, noise: Tensor<2>) -> SquashedSample {
        let (mean, log_std) = self.forward(features);
        squash(mean, log_std, noise)
    }
}

/// a = tanh(u), u = μ + σ ε, and
/// log π(a) = Σ [log N(u; μ, σ) − log(1 − tanh²u)], with the stable form
/// log(1 − tanh²u) = 2 (log 2 − u − softplus(−2u)) (no log of ~0 near |a| = 1).
pub fn squash(mean: Tensor<2>, log_std: Tensor<2>, noise: Tensor<2>) -> SquashedSample {
    let u = mean + log_std.clone().exp() * noise.clone();
    let half_log_2pi = 0.5 * (2.0 * std::f32::consts::PI).ln();
    let log_normal = noise.powf_scalar(2.0).mul_scalar(-0.5) - log_std - half_log_2pi;
    let log_det = (u.clone().neg().add_scalar(std::f32::consts::LN_2)
        - burn::tensor::activation::softplus(u.clone().mul_scalar(-2.0), 1.0))
    .mul_scalar(2.0);
    let log_prob = (log_normal - log_det).sum_dim(1);
    SquashedSample {
        action: u.tanh(),
        log_prob,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::{tensor2, values};

    #[test]
    fn log_prob_matches_the_change_of_variables_formula() {
        let device = Device::flex();
        let mean = [0.3f32, -1.2];
        let log_std = [-0.5f32, 0.4];
        let eps = [0.7f32, -1.1];
        let s = squash(
            tensor2(&mean, 1, 2, &device),
            tensor2(&log_std, 1, 2, &device),
            tensor2(&eps, 1, 2, &device),
        );
        let mut want = 0.0f64;
        for k in 0..2 {
            let sd = f64::from(log_std[k]).exp();
            let u = f64::from(mean[k]) + sd * f64::from(eps[k]);
            let logn = -0.5 * f64::from(eps[k]).powi(2)
                - sd.ln()
                - 0.5 * (2.0 * std::f64::consts::PI).ln();
            want += logn - (1.0 - u.tanh().powi(2)).ln();
        }
        let got = f64::from(values(s.log_prob)[0]);
        assert!((got - want).abs() < 1e-4, "{got} vs {want}");
        assert!(values(s.action).iter().all(|a| a.abs() < 1.0));
    }

    #[test]
    fn log_prob_stays_finite_when_saturated() {
        let device = Device::flex();
        let s = squash(
            tensor2(&[30.0, -30.0], 1, 2, &device),
            tensor2(&[LOG_STD_MIN, LOG_STD_MIN], 1, 2, &device),
            tensor2(&[0.0, 0.0], 1, 2, &device),
        );
        assert!(values(s.log_prob)[0].is_finite());
    }
}
