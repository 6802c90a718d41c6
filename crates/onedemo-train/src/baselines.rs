//! The baselines trained on B beside One-Demo, on exactly its minibatches:
//! the no-encoder π(s) (paper Fig. 4), so the two differ only by z, and the
//! goal-conditioned hindsight π(s, g) (`onedemo_nn::hindsight`, g = the
//! trajectory's final observation), so all three differ only in what they
//! condition on. Their sizes are π's (`[policy]`), their rate π's
//! (`imitation.lr_policy`); they are built, stepped and checkpointed here.

use crate::config::TrainConfig;
use burn::prelude::*;
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::EnvSpec;
use onedemo_core::seed::Seeds;
use onedemo_nn::checkpoint::{load_module, load_optimizer, save_module, save_optimizer};
use onedemo_nn::context_policy::{BcPolicyConfig, ContextPolicyConfig};
use onedemo_nn::hindsight::HindsightLearner;
use onedemo_nn::imitation::{BcLearner, ImitationBatch};
use onedemo_nn::init::seeded;
use std::path::Path;

/// π(s) and π(s, g), trained on One-Demo's batches.
pub struct BaselinesOnB {
    /// The no-encoder baseline π(s).
    pub no_encoder: BcLearner,
    /// Its loss at the last step.
    pub last_no_encoder_loss: f64,
    /// The hindsight baseline π(s, g); `None` in a run resumed from a
    /// checkpoint written before it existed (its scores are then NaN, not
    /// those of a policy trained on part of the run).
    pub hindsight: Option<HindsightLearner>,
    /// Its loss at the last step.
    pub last_hindsight_loss: f64,
}

impl BaselinesOnB {
    /// Both, initialised from the run's seeds (streams `no-encoder-init` and
    /// `hindsight-init`) on `device`.
    pub fn build(config: &TrainConfig, spec: &EnvSpec, seeds: &Seeds, device: &Device) -> Self {
        let p = &config.policy;
        let no_encoder = seeded(
            BcPolicyConfig::new(spec.obs_dim, spec.act_dim)
                .with_hidden(p.hidden)
                .with_layers(p.layers)
                .init(device),
            &mut seeds.rng("no-encoder-init"),
        );
        // π(s, g): the policy's network, g (an observation) in place of z.
        let hindsight = seeded(
            ContextPolicyConfig::new(spec.obs_dim, spec.obs_dim, spec.act_dim)
                .with_hidden(p.hidden)
                .with_layers(p.layers)
                .init(device),
            &mut seeds.rng("hindsight-init"),
        );
        let lr = config.imitation.lr_policy;
        Self {
            no_encoder: BcLearner::new(no_encoder, lr),
            last_no_encoder_loss: f64::NAN,
            hindsight: Some(HindsightLearner::new(hindsight, lr)),
            last_hindsight_loss: f64::NAN,
        }
    }

    /// One step of each on One-Demo's own batch.
    pub fn step(&mut self, batch: ImitationBatch) {
        if let Some(h) = &mut self.hindsight {
            self.last_hindsight_loss = f64::from(h.step(&batch));
        }
        self.last_no_encoder_loss = f64::from(self.no_encoder.step(batch.obs, batch.actions));
    }

    /// Writes both networks and optimizers into the checkpoint directory.
    pub fn save(&self, dir: &Path) -> Result<(), CheckpointError> {
        save_module(&self.no_encoder.policy, &dir.join("no_encoder.bpk"))?;
        save_optimizer(
            self.no_encoder.optimizer(),
            &dir.join("no_encoder_optim.bpk"),
        )?;
        if let Some(h) = &self.hindsight {
            save_module(&h.policy, &dir.join("hindsight.bpk"))?;
            save_optimizer(h.optimizer(), &dir.join("hindsight_optim.bpk"))?;
        }
        Ok(())
    }

    /// These networks with the state [`BaselinesOnB::save`] wrote into `dir`.
    pub fn load(mut self, dir: &Path) -> Result<Self, CheckpointError> {
        let ne = &mut self.no_encoder;
        ne.policy = load_module(ne.policy.clone(), &dir.join("no_encoder.bpk"))?;
        let ne_opt = load_optimizer(ne.optimizer().clone(), &dir.join("no_encoder_optim.bpk"))?;
        ne.set_optimizer(ne_opt);
        // A checkpoint from before the hindsight baseline has none: it stays
        // absent (NaN scores) rather than starting half-way through the run.
        if dir.join("hindsight.bpk").exists() {
            if let Some(h) = &mut self.hindsight {
                h.policy = load_module(h.policy.clone(), &dir.join("hindsight.bpk"))?;
                let h_opt =
                    load_optimizer(h.optimizer().clone(), &dir.join("hindsight_optim.bpk"))?;
                h.set_optimizer(h_opt);
            }
        } else {
            self.hindsight = None;
        }
        Ok(self)
    }
}
