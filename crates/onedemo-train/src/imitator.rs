//! The imitation learner of a run: E and π(s, z) (core's [`Imitator`]),
//! with the baselines trained on exactly its minibatches
//! ([`crate::baselines`]: the no-encoder π(s), the hindsight π(s, g)).

use crate::baselines::BaselinesOnB;
use crate::config::{
    ConditioningMode, EncoderKind, ExplorerKind, ImitationEngine, ImitationLearnerKind, TrainConfig,
};
use crate::error::RunError;
use burn::module::Module as _;
use burn::prelude::*;
use onedemo_core::algorithm::{ComponentError, Imitator};
use onedemo_core::buffer::{TrajectoryBuffer, TrajectoryId};
use onedemo_core::checkpoint::{CheckpointError, read_json, write_json};
use onedemo_core::env::EnvSpec;
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::seed::Rng;
use onedemo_core::seed::Seeds;
use onedemo_core::trajectory::Trajectory;
use onedemo_nn::checkpoint::{load_module, load_optimizer, save_module, save_optimizer};
use onedemo_nn::context_policy::{Conditioning, ContextPolicyConfig};
use onedemo_nn::encoder::GaussianEncoderConfig;
use onedemo_nn::gru_encoder::GruEncoderConfig;
use onedemo_nn::imitation::{ImitationBatch, LatentRecovery};
use onedemo_nn::imitation::{ImitationConfig, ImitationLearner};
use onedemo_nn::imitator::GaussianImitator;
use onedemo_nn::init::seeded;
use onedemo_nn::last_obs_encoder::LastObsEncoderConfig;
use onedemo_nn::trajectory_encoder::TrajectoryEncoder;
use onedemo_nn::vae_encoder::VaeEncoderConfig;
use std::path::Path;

/// E + π(s, z), and π(s) on the same batches.
pub struct RunImitator {
    /// One-Demo's learner (and its autodiff device).
    pub main: GaussianImitator,
    /// The baselines trained on the same batches (`crate::baselines`).
    pub baselines: BaselinesOnB,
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
        GaussianImitator::prefix_posteriors(
            &self.main.learner.encoder.valid(),
            trajectories,
            self.main.reads,
        )
    }
}

impl RunImitator {
    /// E, π(s, z), π(s) and π(s, g), initialised from the run's seeds
    /// (stream `imitation-init` for E and π, `no-encoder-init`,
    /// `hindsight-init`), on burn; `z_noise` draws z's reparameterisation.
    pub fn build(config: &TrainConfig, spec: &EnvSpec, seeds: &Seeds, z_noise: Rng) -> Self {
        let device = Device::flex().autodiff();
        let mut init = seeds.rng("imitation-init");
        let e = &config.encoder;
        let encoder = match e.kind {
            EncoderKind::Gaussian => TrajectoryEncoder::Gaussian(seeded(
                GaussianEncoderConfig::new(spec.obs_dim, spec.act_dim)
                    .with_latent(e.latent)
                    .with_hidden(e.hidden)
                    .with_layers(e.layers)
                    .with_prior(e.prior)
                    .init(&device),
                &mut init,
            )),
            EncoderKind::Vae => TrajectoryEncoder::Vae(seeded(
                VaeEncoderConfig::new(spec.obs_dim + spec.act_dim)
                    .with_latent(e.latent)
                    .with_hidden(e.hidden)
                    .with_beta(e.vae_beta)
                    .init(&device),
                &mut init,
            )),
            EncoderKind::Gru => TrajectoryEncoder::Gru(seeded(
                GruEncoderConfig::new(spec.obs_dim + spec.act_dim)
                    .with_latent(e.latent)
                    .with_hidden(e.hidden)
                    .init(&device),
                &mut init,
            )),
            EncoderKind::LastObs => TrajectoryEncoder::LastObs(seeded(
                LastObsEncoderConfig::new(spec.obs_dim)
                    .with_latent(e.latent)
                    .with_hidden(e.hidden)
                    .with_layers(e.layers)
                    .init(&device),
                &mut init,
            )),
        };
        let p = &config.policy;
        let conditioning = match p.conditioning {
            ConditioningMode::Concat => Conditioning::Concat,
            ConditioningMode::Net => Conditioning::Net,
            ConditioningMode::Cbn => Conditioning::Cbn,
        };
        let policy = seeded(
            ContextPolicyConfig::new(spec.obs_dim, e.latent, spec.act_dim)
                .with_hidden(p.hidden)
                .with_layers(p.layers)
                .with_conditioning(conditioning)
                .init(&device),
            &mut init,
        );
        let baselines = BaselinesOnB::build(config, spec, seeds, &device);
        let i = &config.imitation;
        RunImitator {
            main: GaussianImitator {
                learner: ImitationLearner::new(
                    encoder,
                    policy,
                    ImitationConfig::new()
                        .with_lr_policy(i.lr_policy)
                        .with_lr_encoder(i.lr_encoder)
                        .with_sample_z(i.sample_z),
                    z_noise,
                ),
                device,
                reads: e.reads(),
                fused: None,
                shadow: None,
            },
            baselines,
            // The DIAYN term, only for the latent explorer that asks for it.
            recovery: (config.explorer == ExplorerKind::LatentSac
                && config.latent.recovery_weight > 0.0)
                .then_some(LatentRecovery {
                    weight: config.latent.recovery_weight as f32,
                    var_floor: config.latent.var_floor as f32,
                }),
            bc: config.imitation.learner == ImitationLearnerKind::Bc,
        }
    }

    /// [`RunImitator::build`] from the run's seeds (z's noise from stream
    /// `z-noise`), moved to the fused engine when `imitation.engine`
    /// resolves to it.
    pub fn new(config: &TrainConfig, spec: &EnvSpec, seeds: &Seeds) -> Result<Self, RunError> {
        let mut imitator = Self::build(config, spec, seeds, seeds.rng("z-noise"));
        if config.imitation_engine() == ImitationEngine::Fused {
            imitator
                .main
                .enable_fused()
                .map_err(|e| RunError::Imitation(e.to_string()))?;
        }
        Ok(imitator)
    }

    /// Writes the networks, their optimizers and the fused engine's Adam
    /// state into the checkpoint directory `dir`.
    pub fn save(&self, dir: &Path) -> Result<(), CheckpointError> {
        let l = &self.main.learner;
        l.encoder.save(&dir.join("encoder.bpk"))?;
        save_module(&l.policy, &dir.join("policy.bpk"))?;
        let (enc_opt, pol_opt) = l.optimizers();
        save_optimizer(enc_opt, &dir.join("encoder_optim.bpk"))?;
        save_optimizer(pol_opt, &dir.join("policy_optim.bpk"))?;
        if let Some(f) = &self.main.fused {
            write_json(&dir.join("imitation_fused.json"), &f.state())?;
        }
        self.baselines.save(dir)
    }

    /// The imitator [`RunImitator::save`] wrote into `dir`; `z_noise` is the
    /// saved noise stream.
    pub fn load(
        config: &TrainConfig,
        spec: &EnvSpec,
        dir: &Path,
        z_noise: Rng,
    ) -> Result<Self, RunError> {
        let mut imitator = Self::build(config, spec, &Seeds::new(config.seed), z_noise);
        let l = &mut imitator.main.learner;
        l.encoder = l.encoder.clone().load(&dir.join("encoder.bpk"))?;
        l.policy = load_module(l.policy.clone(), &dir.join("policy.bpk"))?;
        let (enc_opt, pol_opt) = l.optimizers();
        let enc_opt = load_optimizer(enc_opt.clone(), &dir.join("encoder_optim.bpk"))?;
        let pol_opt = load_optimizer(pol_opt.clone(), &dir.join("policy_optim.bpk"))?;
        l.set_optimizers(enc_opt, pol_opt);
        if config.imitation_engine() == ImitationEngine::Fused {
            // The loaded networks and noise stream, then the fused Adam state.
            imitator
                .main
                .enable_fused()
                .map_err(|e| RunError::Imitation(e.to_string()))?;
            let saved = read_json(&dir.join("imitation_fused.json"))?;
            if let Some(f) = &mut imitator.main.fused {
                f.restore(saved).map_err(|e| RunError::Mismatch {
                    path: dir.join("imitation_fused.json").display().to_string(),
                    what: e.to_string(),
                })?;
            }
        }
        imitator.baselines = imitator.baselines.load(dir)?;
        Ok(imitator)
    }

    /// One step of both baselines on One-Demo's own batch.
    fn step_baselines(&mut self, batch: ImitationBatch) {
        self.baselines.step(batch);
    }
}

/// The posteriors of `trajectories` under the imitator's encoder (evaluated
/// without autodiff, reading what it reads: its `reads`).
pub fn encode_with(
    imitator: &GaussianImitator,
    trajectories: &[&Trajectory],
) -> Result<GaussianBatch<f64>, ComponentError> {
    // GaussianImitator owns the one conversion from tensors to core's batch.
    GaussianImitator::posteriors(
        &imitator.learner.encoder.valid(),
        trajectories,
        imitator.reads,
    )
}
