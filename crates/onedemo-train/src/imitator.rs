//! The imitation learner of a run: E and π(s, z) (core's [`Imitator`]), and
//! the no-encoder baseline π(s) trained alongside on exactly the same
//! minibatches (paper Fig. 4), so the two differ only by z.

use burn::prelude::*;
use onedemo_core::algorithm::{ComponentError, Imitator};
use onedemo_core::buffer::{TrajectoryBuffer, TrajectoryId};
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::seed::Rng;
use onedemo_core::trajectory::Trajectory;
use onedemo_nn::encoder::GaussianEncoder;
use onedemo_nn::imitation::{BcLearner, ImitationBatch, ImitationLearner};
use onedemo_nn::imitator::GaussianImitator;

/// E + π(s, z), and π(s) on the same batches.
pub struct RunImitator {
    /// One-Demo's learner.
    pub learner: ImitationLearner<GaussianEncoder>,
    /// The no-encoder baseline.
    pub no_encoder: BcLearner,
    /// The autodiff device both live on.
    pub device: Device,
    /// The no-encoder loss of the last step.
    pub last_no_encoder_loss: f64,
}

impl Imitator for RunImitator {
    fn imitation_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        let t0 = std::time::Instant::now();
        let steps = buffer.sample_steps(ids, rng)?;
        let batch = ImitationBatch::from_buffer(buffer, &steps, 1, None, &self.device)?;
        let t1 = t0.elapsed();
        let loss = self.learner.step(&batch);
        let t2 = t0.elapsed();
        self.last_no_encoder_loss = f64::from(
            self.no_encoder
                .step(batch.obs.clone(), batch.actions.clone()),
        );
        tracing::debug!(batch = ?t1, one_demo = ?(t2 - t1), no_encoder = ?(t0.elapsed() - t2), "imitation step");
        Ok(f64::from(loss))
    }

    fn encode(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<GaussianBatch<f64>, ComponentError> {
        encode_with(&self.learner.encoder, trajectories)
    }
}

/// The posteriors of `trajectories` under `encoder` (evaluated without autodiff).
pub fn encode_with(
    encoder: &GaussianEncoder,
    trajectories: &[&Trajectory],
) -> Result<GaussianBatch<f64>, ComponentError> {
    // GaussianImitator owns the one conversion from tensors to core's batch.
    GaussianImitator::posteriors(&encoder.valid(), trajectories)
}
