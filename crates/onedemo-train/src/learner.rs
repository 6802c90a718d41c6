//! How E and π(s, z) learn from B (`imitation.learner`), as a run's
//! component: the paper's BC step, which runs inside Algorithm 1's
//! imitation (lines 5–10; [`crate::imitator`]), or GAIL (paper Fig. 6 /
//! Q3), a phase of its own after each iteration ([`crate::gail`]). A run
//! holds a `Box<dyn RunLearner>`, built and restored here, and never asks
//! which one it is.

use crate::agents::ContextNet;
use crate::config::{ImitationLearnerKind, TrainConfig};
use crate::error::RunError;
use crate::gail::GailLearner;
use crate::imitator::RunImitator;
use burn::module::Module as _;
use onedemo_core::algorithm::ComponentError;
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::{Env, EnvSpec};
use onedemo_core::seed::Seeds;
use std::path::Path;

/// The imitation learner as a run holds it.
pub trait RunLearner {
    /// After Algorithm 1's iteration, the learner's own phase (GAIL: its
    /// rollouts, discriminator and E steps, π's SAC updates); `Some(loss)`
    /// is the iteration's imitation loss in place of the BC step's. The BC
    /// learner has none: its step ran inside the iteration.
    fn phase(
        &mut self,
        env: &mut dyn Env,
        buffer: &TrajectoryBuffer,
        imitator: &mut RunImitator,
        reads: onedemo_nn::convert::EncoderReads,
    ) -> Result<Option<f64>, ComponentError> {
        let _ = (env, buffer, imitator, reads);
        Ok(None)
    }

    /// One-Demo's context policy π(s, z) on the current networks.
    fn context_net(&self, imitator: &RunImitator) -> ContextNet;

    /// Env steps of its own rollouts, beyond the explorer's.
    fn env_steps(&self) -> u64 {
        0
    }

    /// A quantity of its own that became NaN or infinite, if any.
    fn non_finite(&self) -> Option<(&'static str, f64)> {
        None
    }

    /// Writes its own state into the checkpoint directory `dir` (E and π
    /// are the imitator's).
    fn save(&self, dir: &Path) -> Result<(), CheckpointError> {
        let _ = dir;
        Ok(())
    }
}

/// The paper's learner: π(s, z) and E by the joint BC step of Algorithm 1.
pub struct BcLearner;

impl RunLearner for BcLearner {
    fn context_net(&self, imitator: &RunImitator) -> ContextNet {
        ContextNet::Bc(Box::new(imitator.main.learner.policy.valid()))
    }
}

impl RunLearner for GailLearner {
    fn phase(
        &mut self,
        env: &mut dyn Env,
        buffer: &TrajectoryBuffer,
        imitator: &mut RunImitator,
        reads: onedemo_nn::convert::EncoderReads,
    ) -> Result<Option<f64>, ComponentError> {
        let report = GailLearner::phase(self, env, buffer, &mut imitator.main.learner, reads)?;
        Ok(Some(report.discriminator_loss))
    }

    fn context_net(&self, _: &RunImitator) -> ContextNet {
        ContextNet::Gail(self.actor())
    }

    fn env_steps(&self) -> u64 {
        GailLearner::env_steps(self)
    }

    fn non_finite(&self) -> Option<(&'static str, f64)> {
        self.sac.non_finite()
    }

    fn save(&self, dir: &Path) -> Result<(), CheckpointError> {
        GailLearner::save(self, &dir.join("gail"))
    }
}

/// The configured learner, fresh (GAIL's networks from stream `gail`).
pub fn build(config: &TrainConfig, spec: &EnvSpec, seeds: &Seeds) -> Box<dyn RunLearner> {
    match config.imitation.learner {
        ImitationLearnerKind::Bc => Box::new(BcLearner),
        ImitationLearnerKind::Gail => Box::new(GailLearner::new(
            spec.obs_dim,
            spec.act_dim,
            config.encoder.latent,
            config.gail.clone(),
            config.sac.clone(),
            &seeds.child("gail"),
        )),
    }
}

/// The configured learner, restored from the checkpoint directory `dir`.
pub fn load(
    config: &TrainConfig,
    spec: &EnvSpec,
    dir: &Path,
) -> Result<Box<dyn RunLearner>, RunError> {
    Ok(match config.imitation.learner {
        ImitationLearnerKind::Bc => Box::new(BcLearner),
        ImitationLearnerKind::Gail => Box::new(GailLearner::load(
            &dir.join("gail"),
            spec.obs_dim,
            spec.act_dim,
            config.encoder.latent,
            config.gail.clone(),
        )?),
    })
}
