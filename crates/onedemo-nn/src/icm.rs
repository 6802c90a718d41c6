//! Intrinsic Curiosity Module (Pathak et al. 2017): features φ(s), an
//! inverse model g(φ(s), φ(s')) → â and a forward model f(φ(s), a) → φ̂(s').
//! Every part is a registered module trained by Adam (the authors' ICM had
//! shared, untrained blocks: docs/reference-code.md 9).

use crate::imitation::euclidean_loss;
use crate::mlp::{Mlp, MlpConfig};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

/// Configuration of an [`Icm`].
#[derive(Config, Debug)]
pub struct IcmConfig {
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// Feature size.
    #[config(default = 32)]
    pub features: usize,
    /// Hidden width of the three networks.
    #[config(default = 64)]
    pub hidden: usize,
    /// β: weight of the forward loss against the inverse loss (Pathak: 0.2).
    #[config(default = 0.2)]
    pub forward_weight: f64,
    /// Adam learning rate.
    #[config(default = 1e-3)]
    pub lr: f64,
}

/// The three ICM networks.
#[derive(Module, Debug)]
pub struct IcmNets {
    feature: Mlp,
    inverse: Mlp,
    forward: Mlp,
}

/// ICM with its optimizer.
pub struct Icm {
    /// The networks.
    pub nets: IcmNets,
    optim: ModuleOptimizer,
    config: IcmConfig,
}

/// The two ICM losses of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcmLosses {
    /// ‖g(φ(s), φ(s')) − a‖².
    pub inverse: f32,
    /// ½‖f(φ(s), a) − φ(s')‖².
    pub forward: f32,
}

impl IcmConfig {
    /// Builds the networks and optimizer.
    pub fn init(&self, device: &Device) -> Icm {
        let mlp = |i, o| {
            MlpConfig::new(i, o)
                .with_hidden(self.hidden)
                .with_layers(2)
                .init(device)
        };
        Icm {
            nets: IcmNets {
                feature: mlp(self.obs_dim, self.features),
                inverse: mlp(2 * self.features, self.act_dim),
                forward: mlp(self.features + self.act_dim, self.features),
            },
            optim: AdamConfig::new().init(),
            config: self.clone(),
        }
    }
}

impl IcmNets {
    /// φ(s), `[n, features]`.
    pub fn features(&self, obs: Tensor<2>) -> Tensor<2> {
        self.feature.forward(obs)
    }

    /// (inverse loss, per-row forward error ½‖f(φ(s), a) − φ(s')‖² `[n, 1]`).
    fn losses(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        next_obs: Tensor<2>,
    ) -> (Tensor<1>, Tensor<2>) {
        let f = self.features(obs);
        let f_next = self.features(next_obs);
        let a_hat = self
            .inverse
            .forward(Tensor::cat(vec![f.clone(), f_next.clone()], 1))
            .tanh();
        let inverse = euclidean_loss(a_hat, actions.clone());
        // The forward model predicts the features; it does not move them.
        let pred = self
            .forward
            .forward(Tensor::cat(vec![f.detach(), actions], 1));
        let fwd = (pred - f_next.detach())
            .powf_scalar(2.0)
            .sum_dim(1)
            .mul_scalar(0.5);
        (inverse, fwd)
    }
}

impl Icm {
    /// The curiosity reward η/2 ‖f(φ(s), a) − φ(s')‖² per transition (η = 1), `[n]`.
    pub fn intrinsic_reward(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        next_obs: Tensor<2>,
    ) -> Vec<f32> {
        let (_, fwd) = self.nets.valid().losses(obs, actions, next_obs);
        crate::convert::values(fwd)
    }

    /// One Adam step on (1 − β)·L_inverse + β·L_forward.
    pub fn step(&mut self, obs: Tensor<2>, actions: Tensor<2>, next_obs: Tensor<2>) -> IcmLosses {
        let (inverse, fwd) = self.nets.losses(obs, actions, next_obs);
        let fwd = fwd.mean();
        let b = self.config.forward_weight;
        let total = inverse.clone().mul_scalar(1.0 - b) + fwd.clone().mul_scalar(b);
        let losses = IcmLosses {
            inverse: inverse.into_scalar::<f32>(),
            forward: fwd.into_scalar::<f32>(),
        };
        let grads = GradientsParams::from_grads(total.backward(), &self.nets);
        self.nets = self.optim.step(self.config.lr, self.nets.clone(), grads);
        losses
    }

    /// The optimizer's state (for checkpoints).
    pub fn optimizer(&self) -> &ModuleOptimizer {
        &self.optim
    }

    /// Replaces the optimizer's state (checkpoint restore).
    pub fn set_optimizer(&mut self, optim: ModuleOptimizer) {
        self.optim = optim;
    }
}
