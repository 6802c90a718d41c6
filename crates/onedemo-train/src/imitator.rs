//! The imitation learner of a run: E and π(s, z) (core's [`Imitator`]), and
//! the no-encoder baseline π(s) trained alongside on exactly the same
//! minibatches (paper Fig. 4), so the two differ only by z — and, on the
//! same minibatches again, the goal-conditioned hindsight baseline π(s, g)
//! (`onedemo_nn::hindsight`), so all three differ only in what they condition on.

use burn::module::Module as _;
use onedemo_core::algorithm::{ComponentError, Imitator};
use onedemo_core::buffer::{TrajectoryBuffer, TrajectoryId};
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::seed::Rng;
use onedemo_core::trajectory::Trajectory;
use onedemo_nn::hindsight::HindsightLearner;
use onedemo_nn::imitation::{BcLearner, ImitationBatch, LatentRecovery};
use onedemo_nn::imitator::GaussianImitator;

/// E + π(s, z), and π(s) on the same batches.
pub struct RunImitator {
    /// One-Demo's learner (and its autodiff device).
    pub main: GaussianImitator,
    /// The no-encoder baseline.
    pub no_encoder: BcLearner,
    /// The no-encoder loss of the last step.
    pub last_no_encoder_loss: f64,
    /// The hindsight baseline π(s, g); `None` in a run resumed from a
    /// checkpoint written before it existed (its scores are then NaN, not
    /// those of a policy trained on part of the run).
    pub hindsight: Option<HindsightLearner>,
    /// Its loss at the last step.
    pub last_hindsight_loss: f64,
    /// The latent explorer's DIAYN term (`latent.recovery_weight > 0`).
    pub recovery: Option<LatentRecovery>,
    /// Whether E and π(s, z) learn by the BC step; `false` under GAIL
    /// (`crate::gail`), where the step still samples its batch for the
    /// baselines but leaves E and π alone and reports a loss of 0.
    pub bc: bool,
}

impl Imitator for RunImitator {
    fn imitation_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        if !self.bc {
            let batch = self.main.sample(buffer, ids, rng)?;
            self.step_baselines(batch);
            return Ok(0.0);
        }
        let (loss, batch) = self.main.step_on_sample(buffer, ids, rng)?;
        self.step_baselines(batch);
        Ok(loss)
    }

    fn imitation_step_with_latents(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        targets: &[Vec<f32>],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        let recovery = self
            .recovery
            .ok_or("latents given, but latent.recovery_weight is 0")?;
        let (loss, batch) = self
            .main
            .step_on_sample_with_recovery(buffer, ids, targets, recovery, rng)?;
        self.step_baselines(batch);
        Ok(loss)
    }

    fn encode(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<GaussianBatch<f64>, ComponentError> {
        encode_with(&self.main, trajectories)
    }

    fn encode_prefixes(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<Vec<GaussianBatch<f64>>, ComponentError> {
        GaussianImitator::prefix_posteriors(&self.main.learner.encoder.valid(), trajectories)
    }
}

impl RunImitator {
    /// One step of both baselines on One-Demo's own batch.
    fn step_baselines(&mut self, batch: ImitationBatch) {
        if let Some(h) = &mut self.hindsight {
            self.last_hindsight_loss = f64::from(h.step(&batch));
        }
        self.last_no_encoder_loss = f64::from(self.no_encoder.step(batch.obs, batch.actions));
    }
}

/// The posteriors of `trajectories` under the imitator's encoder (evaluated
/// without autodiff, on its `last_k` steps).
pub fn encode_with(
    imitator: &GaussianImitator,
    trajectories: &[&Trajectory],
) -> Result<GaussianBatch<f64>, ComponentError> {
    // GaussianImitator owns the one conversion from tensors to core's batch.
    GaussianImitator::posteriors(
        &imitator.learner.encoder.valid(),
        trajectories,
        imitator.last_k,
    )
}
