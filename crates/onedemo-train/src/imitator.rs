//! The imitation learner of a run: E and π(s, z) (core's [`Imitator`]),
//! with the baselines trained on exactly its minibatches
//! ([`crate::baselines`]: the no-encoder π(s), the hindsight π(s, g)) —
//! on B's own actions at those rows when the explorer labels B for E and π
//! (`goal.labels`; [`Imitator::labelled_imitation_step`]).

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
        self.step_on(buffer, None, ids, rng)
    }

    fn labelled_imitation_step(
        &mut self,
        labelled: &TrajectoryBuffer,
        taken: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        self.step_on(labelled, Some(taken), ids, rng)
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

    /// One step on the rows `ids`: E and π(s, z) on `buffer`'s, the baselines
    /// on the same rows of `taken` (B as collected, when the explorer
    /// labelled `buffer` for E and π) or else of `buffer`. Under GAIL
    /// (`bc` false) only the baselines step, and the loss is 0.
    fn step_on(
        &mut self,
        buffer: &TrajectoryBuffer,
        taken: Option<&TrajectoryBuffer>,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        if !self.bc {
            let batch = self.main.sample(taken.unwrap_or(buffer), ids, rng)?;
            self.step_baselines(batch);
            return Ok(0.0);
        }
        // The baselines' rows are the main step's, drawn again from a copy of
        // the stream as it was: `sample_steps` reads only the trajectories'
        // lengths, which the labels keep, so the copy picks the same
        // (trajectory, step) rows, here with the actions B took.
        let again = taken.map(|t| (t, rng.clone()));
        let (loss, batch) = self.main.step_on_sample(buffer, ids, rng)?;
        let batch = match again {
            Some((taken, mut again)) => self.main.sample(taken, ids, &mut again)?,
            None => batch,
        };
        self.step_baselines(batch);
        Ok(loss)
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

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::task::Task;
    use onedemo_core::trajectory::TrajectoryParts;
    use rand::SeedableRng as _;

    fn spec() -> EnvSpec {
        onedemo_envs::make("point-multi-goal", None)
            .unwrap()
            .spec()
            .clone()
    }

    /// `n` trajectories of 6 steps of the spec's sizes, actions from `action`
    /// (trajectory, step, entry); the same states whatever the actions.
    fn buffer(n: usize, action: impl Fn(usize, usize, usize) -> f32) -> TrajectoryBuffer {
        let (od, ad) = (spec().obs_dim, spec().act_dim);
        let mut b = TrajectoryBuffer::new(100);
        for i in 0..n {
            let t = 6;
            let observations = (0..=t)
                .flat_map(|k| (0..od).map(move |j| (i * 7 + k * 3 + j) as f32 * 0.01))
                .collect();
            let actions = (0..t)
                .flat_map(|k| (0..ad).map(move |j| (k, j)))
                .map(|(k, j)| action(i, k, j))
                .collect();
            b.push(
                Trajectory::new(TrajectoryParts {
                    obs_dim: od,
                    act_dim: ad,
                    observations,
                    actions,
                    rewards: vec![0.0; t],
                    terminated: false,
                    truncated: true,
                    task: Task::default(),
                })
                .unwrap(),
            )
            .unwrap();
        }
        b
    }

    fn imitator() -> RunImitator {
        RunImitator::new(&TrainConfig::default(), &spec(), &Seeds::new(7)).unwrap()
    }

    /// Three steps; (One-Demo's losses, the baselines' last losses).
    fn steps(
        step: impl Fn(&mut RunImitator, &[TrajectoryId], &mut Rng) -> f64,
        ids: &[TrajectoryId],
    ) -> (Vec<f64>, [f64; 2]) {
        let mut imitator = imitator();
        let mut rng = Rng::seed_from_u64(3);
        let losses = (0..3).map(|_| step(&mut imitator, ids, &mut rng)).collect();
        let b = &imitator.baselines;
        (losses, [b.last_no_encoder_loss, b.last_hindsight_loss])
    }

    #[test]
    fn under_labels_e_and_pi_learn_the_labels_and_the_baselines_the_taken_actions() {
        let taken = buffer(8, |i, k, j| ((i + k + j) % 3) as f32 * 0.5 - 0.5);
        let mut labelled = taken.clone();
        let ids: Vec<TrajectoryId> = taken.iter().map(|(id, _)| id).collect();
        for (id, t) in taken.iter() {
            labelled
                .set_actions(id, vec![0.7; t.actions().len()])
                .unwrap();
        }
        let both = steps(
            |m, ids, rng| {
                m.labelled_imitation_step(&labelled, &taken, ids, rng)
                    .unwrap()
            },
            &ids,
        );
        let on_labels = steps(
            |m, ids, rng| m.imitation_step(&labelled, ids, rng).unwrap(),
            &ids,
        );
        let on_taken = steps(
            |m, ids, rng| m.imitation_step(&taken, ids, rng).unwrap(),
            &ids,
        );
        // One-Demo's steps are those on the labels, bit for bit…
        assert_eq!(both.0, on_labels.0);
        assert_ne!(both.0, on_taken.0);
        // …and the baselines', those on the actions B took, at the same rows.
        assert_eq!(both.1, on_taken.1);
        assert_ne!(both.1, on_labels.1);
    }
}
