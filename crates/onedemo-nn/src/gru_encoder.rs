//! Baseline encoder of One-Shot Imitation (Duan et al. 2017, the paper's
//! "One Shot Imitation + ICM"): a GRU over the (s, a) sequence; z is a
//! linear map of the hidden state after the last real step.

use crate::context::{Context, ContextEncoder};
use crate::convert::PaddedSteps;
use burn::nn::{Gru, GruConfig, Linear, LinearConfig};
use burn::prelude::*;

/// Configuration of a [`GruEncoder`].
#[derive(Config, Debug)]
pub struct GruEncoderConfig {
    /// obs_dim + act_dim.
    pub input: usize,
    /// Latent size d.
    #[config(default = 16)]
    pub latent: usize,
    /// GRU hidden size.
    #[config(default = 32)]
    pub hidden: usize,
}

/// GRU → last real hidden state → Linear → z.
#[derive(Module, Debug)]
pub struct GruEncoder {
    gru: Gru,
    out: Linear,
    #[module(skip)]
    latent: usize,
}

impl GruEncoderConfig {
    /// Builds the encoder.
    pub fn init(&self, device: &Device) -> GruEncoder {
        crate::init::materialized(GruEncoder {
            gru: GruConfig::new(self.input, self.hidden, true).init(device),
            out: LinearConfig::new(self.hidden, self.latent).init(device),
            latent: self.latent,
        })
    }
}

/// One-hot `[batch, T]` of each row's last real step, from a prefix mask.
pub(crate) fn last_step_selector(mask: Tensor<2>) -> Tensor<2> {
    let [b, t] = mask.dims();
    let shifted = Tensor::cat(
        vec![
            mask.clone().narrow(1, 1, t - 1),
            Tensor::zeros([b, 1], &mask.device()),
        ],
        1,
    );
    mask - shifted
}

impl ContextEncoder for GruEncoder {
    fn context(
        &self,
        batch: &PaddedSteps,
        _noise: Option<&mut onedemo_core::seed::Rng>,
    ) -> Context {
        let h = self.gru.forward(batch.steps.clone(), None); // [b, T, hidden]
        let select = last_step_selector(batch.mask.clone()).unsqueeze_dim::<3>(2);
        let last = (h * select).sum_dim(1).squeeze_dim::<2>(1);
        Context {
            z: self.out.forward(last),
            aux_loss: None,
        }
    }

    fn latent_dim(&self) -> usize {
        self.latent
    }
}
