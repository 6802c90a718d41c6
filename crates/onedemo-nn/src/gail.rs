//! A GAIL discriminator conditioned on z: D(s, a, z) → logit of "expert".

use crate::mlp::{Mlp, MlpConfig};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::activation::softplus;

/// Configuration of a [`Discriminator`].
#[derive(Config, Debug)]
pub struct DiscriminatorConfig {
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// Latent size d (0: unconditioned).
    pub latent: usize,
    /// Hidden width.
    #[config(default = 64)]
    pub hidden: usize,
    /// Adam learning rate.
    #[config(default = 1e-3)]
    pub lr: f64,
}

/// The discriminator network.
#[derive(Module, Debug)]
pub struct DiscriminatorNet {
    net: Mlp,
}

/// The discriminator with its optimizer.
pub struct Discriminator {
    /// The network.
    pub net: DiscriminatorNet,
    optim: ModuleOptimizer,
    lr: f64,
}

impl DiscriminatorConfig {
    /// Builds the discriminator.
    pub fn init(&self, device: &Device) -> Discriminator {
        Discriminator {
            net: DiscriminatorNet {
                net: MlpConfig::new(self.obs_dim + self.act_dim + self.latent, 1)
                    .with_hidden(self.hidden)
                    .with_layers(2)
                    .init(device),
            },
            optim: AdamConfig::new().init(),
            lr: self.lr,
        }
    }
}

impl DiscriminatorNet {
    /// Logits `[n, 1]` for rows [s, a, z].
    pub fn logits(&self, obs: Tensor<2>, actions: Tensor<2>, z: Tensor<2>) -> Tensor<2> {
        self.net.forward(Tensor::cat(vec![obs, actions, z], 1))
    }
}

impl Discriminator {
    /// The GAIL reward −log(1 − D) = softplus(logit) per row.
    pub fn reward(&self, obs: Tensor<2>, actions: Tensor<2>, z: Tensor<2>) -> Vec<f32> {
        crate::convert::values(softplus(self.net.valid().logits(obs, actions, z), 1.0))
    }

    /// Binary cross-entropy, expert rows labelled 1 and policy rows 0:
    /// mean softplus(−D_e) + mean softplus(D_p) (rows are [s, a, z]).
    pub fn loss(&self, expert: [Tensor<2>; 3], policy: [Tensor<2>; 3]) -> Tensor<1> {
        let [se, ae, ze] = expert;
        let [sp, ap, zp] = policy;
        let le = self.net.logits(se, ae, ze);
        let lp = self.net.logits(sp, ap, zp);
        softplus(le.neg(), 1.0).mean() + softplus(lp, 1.0).mean()
    }

    /// One Adam step of the network on its part of `grads` (a backward
    /// through a loss built with [`Discriminator::loss`]; other modules'
    /// gradients stay in `grads`).
    pub fn apply(&mut self, grads: &mut burn::tensor::Gradients) {
        let g = GradientsParams::from_module(grads, &self.net);
        self.net = self.optim.step(self.lr, self.net.clone(), g);
    }

    /// One Adam step of [`Discriminator::loss`]; returns the loss.
    pub fn step(&mut self, expert: [Tensor<2>; 3], policy: [Tensor<2>; 3]) -> f32 {
        let loss = self.loss(expert, policy);
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        self.apply(&mut grads);
        value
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

/// A discriminator minibatch for GAIL as the imitation learner (paper
/// Fig. 6): K source trajectories τ_k of B, and for each `rows_per_source`
/// (s, a) rows of τ_k itself ("expert", label 1) and as many of the context
/// policy's rollout conditioned on z = E(τ_k) ("policy", label 0), in
/// source order.
pub struct AdversarialBatch {
    /// The sources τ_k, padded (E encodes them, with gradient).
    pub sources: crate::convert::PaddedSteps,
    /// `[K · rows_per_source, obs_dim]` from the sources.
    pub expert_obs: Tensor<2>,
    /// Their actions.
    pub expert_actions: Tensor<2>,
    /// `[K · rows_per_source, obs_dim]` from the rollouts.
    pub policy_obs: Tensor<2>,
    /// Their actions.
    pub policy_actions: Tensor<2>,
    /// Rows per source, on each side.
    pub rows_per_source: usize,
}
