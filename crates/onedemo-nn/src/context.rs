//! What every trajectory encoder provides to the context policy: z, and
//! optionally an auxiliary loss (the VAE's KL term).

use crate::convert::PaddedSteps;
use burn::module::Module;
use burn::prelude::*;
use onedemo_core::seed::Rng;

/// A batch of contexts.
#[derive(Debug, Clone)]
pub struct Context {
    /// z, `[batch, d]`.
    pub z: Tensor<2>,
    /// An extra term the imitation loss adds (e.g. β·KL(q ‖ N(0, I))), `[1]`.
    pub aux_loss: Option<Tensor<1>>,
}

/// A trajectory encoder E: trajectories → z (paper Eq. 3 and its baselines).
pub trait ContextEncoder: Module + Clone + std::fmt::Debug {
    /// Encodes each trajectory of the batch. With `noise`, z is drawn
    /// stochastically from that stream (training); without, z is the
    /// deterministic summary (evaluation).
    fn context(&self, batch: &PaddedSteps, noise: Option<&mut Rng>) -> Context;

    /// The size d of z.
    fn latent_dim(&self) -> usize;
}
