//! SAC's networks: the tanh-Gaussian actor, twin Q critics, and log α.

use burn::module::Param;
use burn::prelude::*;
use onedemo_nn::gaussian_head::{SquashedSample, TanhGaussianHead, TanhGaussianHeadConfig};
use onedemo_nn::mlp::{Mlp, MlpConfig};

/// π(a | s): an MLP trunk (`layers` × `hidden`, ReLU) and a tanh-squashed
/// Gaussian head.
#[derive(Module, Debug)]
pub struct Actor {
    trunk: Mlp,
    head: TanhGaussianHead,
}

impl Actor {
    /// Builds the actor; the trunk's last hidden layer feeds the head.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: usize,
        layers: usize,
        device: &Device,
    ) -> Self {
        Self {
            trunk: MlpConfig::new(obs_dim, hidden)
                .with_hidden(hidden)
                .with_layers(layers.saturating_sub(1))
                .init(device),
            head: TanhGaussianHeadConfig::new(hidden, act_dim).init(device),
        }
    }

    fn features(&self, obs: Tensor<2>) -> Tensor<2> {
        burn::tensor::activation::relu(self.trunk.forward(obs))
    }

    /// a = tanh(μ + σ ε) and log π(a | s).
    pub fn sample(&self, obs: Tensor<2>, noise: Tensor<2>) -> SquashedSample {
        self.head.sample_with(self.features(obs), noise)
    }

    /// tanh(μ): the evaluation action.
    pub fn deterministic(&self, obs: Tensor<2>) -> Tensor<2> {
        self.head.deterministic(self.features(obs))
    }

    /// The deterministic policy tanh(μ(s)) as plain numbers (ReLU after every
    /// trunk layer, as [`Actor::features`]), runnable without burn.
    pub fn export(&self, source: String) -> onedemo_core::mlp_policy::MlpPolicy {
        let mut layers = self.trunk.dense_layers();
        layers.push(self.head.mean_layer());
        onedemo_core::mlp_policy::MlpPolicy { source, layers }
    }
}

/// Q1 and Q2 (clipped double-Q, Fujimoto et al. 2018).
#[derive(Module, Debug)]
pub struct TwinCritic {
    q1: Mlp,
    q2: Mlp,
}

impl TwinCritic {
    /// Two independent `layers` × `hidden` critics on [s, a].
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: usize,
        layers: usize,
        device: &Device,
    ) -> Self {
        let q = || {
            MlpConfig::new(obs_dim + act_dim, 1)
                .with_hidden(hidden)
                .with_layers(layers)
                .init(device)
        };
        Self { q1: q(), q2: q() }
    }

    /// (Q1(s, a), Q2(s, a)), each `[batch, 1]`.
    pub fn forward(&self, obs: Tensor<2>, actions: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = Tensor::cat(vec![obs, actions], 1);
        (self.q1.forward(x.clone()), self.q2.forward(x))
    }

    /// min(Q1, Q2), `[batch, 1]`.
    pub fn min_q(&self, obs: Tensor<2>, actions: Tensor<2>) -> Tensor<2> {
        let (a, b) = self.forward(obs, actions);
        a.min_pair(b)
    }
}

/// log α as a trainable parameter (optimising log α, not α, keeps α > 0:
/// Haarnoja et al. 2018b, as Stable-Baselines3 does).
#[derive(Module, Debug)]
pub struct LogAlpha {
    value: Param<Tensor<1>>,
}

impl LogAlpha {
    /// log α = ln(`alpha`).
    pub fn new(alpha: f64, device: &Device) -> Self {
        Self {
            value: Param::from_tensor(Tensor::from_floats([alpha.ln() as f32], device)),
        }
    }

    /// log α, `[1]`.
    pub fn log_alpha(&self) -> Tensor<1> {
        self.value.val()
    }

    /// α as a number (read without autodiff: an `exp` on the tracked
    /// parameter that no backward consumes would be an orphan graph, ADR 0004).
    pub fn alpha(&self) -> f64 {
        f64::from(self.value.val().detach().inner().exp().into_scalar::<f32>())
    }
}
