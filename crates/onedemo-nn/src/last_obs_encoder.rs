//! Baseline encoder "MLP + last observation": z = MLP(s_T).

use crate::context::{Context, ContextEncoder};
use crate::convert::PaddedSteps;
use crate::mlp::{Mlp, MlpConfig};
use burn::prelude::*;

/// Configuration of a [`LastObsEncoder`].
#[derive(Config, Debug)]
pub struct LastObsEncoderConfig {
    /// Observation size.
    pub obs_dim: usize,
    /// Latent size d.
    #[config(default = 16)]
    pub latent: usize,
    /// Hidden width.
    #[config(default = 32)]
    pub hidden: usize,
    /// Hidden layers.
    #[config(default = 3)]
    pub layers: usize,
}

/// z = MLP(last observation).
#[derive(Module, Debug)]
pub struct LastObsEncoder {
    net: Mlp,
    #[module(skip)]
    latent: usize,
}

impl LastObsEncoderConfig {
    /// Builds the encoder.
    pub fn init(&self, device: &Device) -> LastObsEncoder {
        LastObsEncoder {
            net: MlpConfig::new(self.obs_dim, self.latent)
                .with_hidden(self.hidden)
                .with_layers(self.layers)
                .init(device),
            latent: self.latent,
        }
    }
}

impl ContextEncoder for LastObsEncoder {
    fn context(
        &self,
        batch: &PaddedSteps,
        _noise: Option<&mut onedemo_core::seed::Rng>,
    ) -> Context {
        Context {
            z: self.net.forward(batch.last_obs.clone()),
            aux_loss: None,
        }
    }

    fn latent_dim(&self) -> usize {
        self.latent
    }
}
