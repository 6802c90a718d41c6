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

    /// One Adam step of binary cross-entropy, expert rows labelled 1 and
    /// policy rows 0: softplus(−D_e) + softplus(D_p). Returns the loss.
    pub fn step(&mut self, expert: [Tensor<2>; 3], policy: [Tensor<2>; 3]) -> f32 {
        let [se, ae, ze] = expert;
        let [sp, ap, zp] = policy;
        let le = self.net.logits(se, ae, ze);
        let lp = self.net.logits(sp, ap, zp);
        let loss = softplus(le.neg(), 1.0).mean() + softplus(lp, 1.0).mean();
        let value = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &self.net);
        self.net = self.optim.step(self.lr, self.net.clone(), grads);
        value
    }
}
