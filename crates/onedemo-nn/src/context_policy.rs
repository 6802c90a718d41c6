//! The context policy π(s, z) (paper Eq. 2) with the three conditionings of
//! App. Q7, and the context-free BC policy π(s) of the baselines.

use crate::mlp::{Mlp, MlpConfig};
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

/// How z enters the policy (paper App. Q7).
#[derive(Config, Debug, Copy, PartialEq, Eq)]
pub enum Conditioning {
    /// One MLP on [s, z] (the default).
    Concat,
    /// Separate one-layer embeddings of s and z, concatenated, then an MLP.
    Net,
    /// Conditional batch norm / FiLM: each hidden layer h ↦ relu((1 + γ(z)) ⊙ W h + β(z)).
    Cbn,
}

/// Configuration of a [`ContextPolicy`].
#[derive(Config, Debug)]
pub struct ContextPolicyConfig {
    /// Observation size.
    pub obs_dim: usize,
    /// Latent size d.
    pub latent: usize,
    /// Action size.
    pub act_dim: usize,
    /// Hidden width (the paper: 32).
    #[config(default = 32)]
    pub hidden: usize,
    /// Hidden layers (the paper: 3).
    #[config(default = 3)]
    pub layers: usize,
    /// How z is used.
    #[config(default = "Conditioning::Concat")]
    pub conditioning: Conditioning,
}

/// π(s, z) → a ∈ (-1, 1)^act_dim, deterministic. The output passes through
/// tanh, so actions are always in the normalised range the envs expect.
#[derive(Module, Debug)]
pub struct ContextPolicy {
    /// `Concat`: the MLP on [s, z]; `Net`: the MLP after the embeddings.
    trunk: Option<Mlp>,
    /// `Net`: s and z embeddings.
    embed_s: Option<Linear>,
    embed_z: Option<Linear>,
    /// `Cbn`: hidden layers and their FiLM generators, then the output layer.
    film_layers: Vec<Linear>,
    film_gamma: Vec<Linear>,
    film_beta: Vec<Linear>,
    film_out: Option<Linear>,
    #[module(skip)]
    conditioning: Conditioning,
}

impl ContextPolicyConfig {
    /// Builds the policy.
    pub fn init(&self, device: &Device) -> ContextPolicy {
        let (h, l) = (self.hidden, self.layers.max(1));
        let mut p = ContextPolicy {
            trunk: None,
            embed_s: None,
            embed_z: None,
            film_layers: vec![],
            film_gamma: vec![],
            film_beta: vec![],
            film_out: None,
            conditioning: self.conditioning,
        };
        match self.conditioning {
            Conditioning::Concat => {
                p.trunk = Some(
                    MlpConfig::new(self.obs_dim + self.latent, self.act_dim)
                        .with_hidden(h)
                        .with_layers(l)
                        .init(device),
                );
            }
            Conditioning::Net => {
                p.embed_s = Some(LinearConfig::new(self.obs_dim, h).init(device));
                p.embed_z = Some(LinearConfig::new(self.latent, h).init(device));
                p.trunk = Some(
                    MlpConfig::new(2 * h, self.act_dim)
                        .with_hidden(h)
                        .with_layers(l - 1)
                        .init(device),
                );
            }
            Conditioning::Cbn => {
                let mut width = self.obs_dim;
                for _ in 0..l {
                    p.film_layers.push(LinearConfig::new(width, h).init(device));
                    p.film_gamma
                        .push(LinearConfig::new(self.latent, h).init(device));
                    p.film_beta
                        .push(LinearConfig::new(self.latent, h).init(device));
                    width = h;
                }
                p.film_out = Some(LinearConfig::new(h, self.act_dim).init(device));
            }
        }
        crate::init::materialized(p)
    }
}

impl ContextPolicy {
    /// How z enters the policy.
    pub fn conditioning(&self) -> Conditioning {
        self.conditioning
    }

    /// `obs` `[batch, obs_dim]`, `z` `[batch, d]` → actions `[batch, act_dim]`.
    pub fn forward(&self, obs: Tensor<2>, z: Tensor<2>) -> Tensor<2> {
        use burn::tensor::activation::relu;
        let out = match self.conditioning {
            Conditioning::Concat => self
                .trunk
                .as_ref()
                .map(|m| m.forward(Tensor::cat(vec![obs, z], 1))),
            Conditioning::Net => match (&self.embed_s, &self.embed_z, &self.trunk) {
                (Some(es), Some(ez), Some(t)) => {
                    let h = Tensor::cat(vec![relu(es.forward(obs)), relu(ez.forward(z))], 1);
                    Some(t.forward(h))
                }
                _ => None,
            },
            Conditioning::Cbn => {
                let mut h = obs;
                for ((w, g), b) in self
                    .film_layers
                    .iter()
                    .zip(&self.film_gamma)
                    .zip(&self.film_beta)
                {
                    let gamma = g.forward(z.clone()).add_scalar(1.0);
                    h = relu(w.forward(h) * gamma + b.forward(z.clone()));
                }
                self.film_out.as_ref().map(|o| o.forward(h))
            }
        };
        // `init` builds exactly the parts its conditioning needs.
        out.expect("context policy built for its conditioning")
            .tanh()
    }
}

/// Configuration of a [`BcPolicy`].
#[derive(Config, Debug)]
pub struct BcPolicyConfig {
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// Hidden width (same as π: 32).
    #[config(default = 32)]
    pub hidden: usize,
    /// Hidden layers (same as π: 3).
    #[config(default = 3)]
    pub layers: usize,
}

/// The context-free policy π(s) of the BC (1 demo) and no-encoder baselines.
#[derive(Module, Debug)]
pub struct BcPolicy {
    net: Mlp,
}

impl BcPolicyConfig {
    /// Builds the policy.
    pub fn init(&self, device: &Device) -> BcPolicy {
        BcPolicy {
            net: MlpConfig::new(self.obs_dim, self.act_dim)
                .with_hidden(self.hidden)
                .with_layers(self.layers)
                .init(device),
        }
    }
}

impl BcPolicy {
    /// `[batch, obs_dim]` → `[batch, act_dim]` in (-1, 1).
    pub fn forward(&self, obs: Tensor<2>) -> Tensor<2> {
        self.net.forward(obs).tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_conditioning_maps_to_bounded_actions() {
        let device = Device::flex();
        for c in [Conditioning::Concat, Conditioning::Net, Conditioning::Cbn] {
            let p = ContextPolicyConfig::new(5, 4, 2)
                .with_conditioning(c)
                .init(&device);
            let a = p.forward(
                Tensor::ones([3, 5], &device).mul_scalar(10.0),
                Tensor::ones([3, 4], &device),
            );
            assert_eq!(a.dims(), [3, 2]);
            assert!(crate::convert::values(a).iter().all(|x| x.abs() <= 1.0));
        }
    }
}
