//! The imitation learner: one joint step of encoder E and context policy π
//! on a minibatch from B (Alg. 1 lines 5–10), and the context-free BC
//! learner of the baselines.

use crate::context::ContextEncoder;
use crate::context_policy::{BcPolicy, ContextPolicy};
use crate::convert::{EncoderReads, PaddedSteps, pad_trajectories, tensor2};
use crate::encoder::Posterior;
use crate::trajectory_encoder::TrajectoryEncoder;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use onedemo_core::buffer::{StepBatch, TrajectoryBuffer};
use onedemo_core::seed::Rng;

/// Learning rates (docs/algorithm.md: 1e-3 both, the authors' code; Table 1 gives none).
#[derive(Config, Debug)]
pub struct ImitationConfig {
    /// α, the policy's Adam learning rate.
    #[config(default = 1e-3)]
    pub lr_policy: f64,
    /// β, the encoder's Adam learning rate.
    #[config(default = 1e-3)]
    pub lr_encoder: f64,
    /// Sample z from the posterior while training (true), or use its mean.
    #[config(default = true)]
    pub sample_z: bool,
}

/// A minibatch: trajectories, and `rows_per_trajectory` (s, a) pairs from
/// each, in trajectory order.
#[derive(Debug, Clone)]
pub struct ImitationBatch {
    /// The trajectories τ_i, padded.
    pub trajectories: PaddedSteps,
    /// `[n · rows_per_trajectory, obs_dim]`.
    pub obs: Tensor<2>,
    /// `[n · rows_per_trajectory, act_dim]`, the trajectories' own actions.
    pub actions: Tensor<2>,
    /// Pairs per trajectory (docs/algorithm.md default: 1).
    pub rows_per_trajectory: usize,
}

/// Errors building a batch from the buffer.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// An id in the step batch is not in the buffer.
    #[error(transparent)]
    Buffer(#[from] onedemo_core::buffer::BufferError),
    /// Rows are not grouped by trajectory, `rows_per_trajectory` at a time.
    #[error("step batch rows are not {per} consecutive rows per trajectory")]
    Layout {
        /// The expected grouping.
        per: usize,
    },
    /// Nothing to train on.
    #[error("empty batch")]
    Empty,
}

impl ImitationBatch {
    /// Builds a batch from the buffer and a [`StepBatch`] whose rows come in
    /// groups of `rows_per_trajectory` from the same trajectory (what
    /// `TrajectoryBuffer::sample_steps` returns for ids repeated that often).
    pub fn from_buffer(
        buffer: &TrajectoryBuffer,
        steps: &StepBatch,
        rows_per_trajectory: usize,
        reads: EncoderReads,
        device: &Device,
    ) -> Result<Self, BatchError> {
        let (trajs, per) = batch_trajectories(buffer, steps, rows_per_trajectory)?;
        let rows = steps.trajectory.len();
        let (od, ad) = (trajs[0].obs_dim(), trajs[0].act_dim());
        Ok(Self {
            trajectories: pad_trajectories(&trajs, reads, device),
            obs: tensor2(&steps.obs, rows, od, device),
            actions: tensor2(&steps.actions, rows, ad, device),
            rows_per_trajectory: per,
        })
    }
}

/// The trajectories of a [`StepBatch`] whose rows come in groups of
/// `rows_per_trajectory` (at least 1) from one trajectory, one per group,
/// and that group size.
pub fn batch_trajectories<'b>(
    buffer: &'b TrajectoryBuffer,
    steps: &StepBatch,
    rows_per_trajectory: usize,
) -> Result<(Vec<&'b onedemo_core::trajectory::Trajectory>, usize), BatchError> {
    let per = rows_per_trajectory.max(1);
    if steps.trajectory.is_empty() {
        return Err(BatchError::Empty);
    }
    if !steps.trajectory.len().is_multiple_of(per)
        || steps
            .trajectory
            .chunks(per)
            .any(|c| c.iter().any(|id| *id != c[0]))
    {
        return Err(BatchError::Layout { per });
    }
    let trajs = steps
        .trajectory
        .chunks(per)
        .map(|c| {
            buffer
                .get(c[0])
                .ok_or(onedemo_core::buffer::BufferError::UnknownId(c[0]))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((trajs, per))
}

/// Σ_dims (â − a)², averaged over the rows (docs/algorithm.md).
pub fn euclidean_loss(pred: Tensor<2>, target: Tensor<2>) -> Tensor<1> {
    (pred - target).powf_scalar(2.0).sum_dim(1).mean()
}

/// The latent explorer's DIAYN-faithful term (`latent.recovery_weight`,
/// docs/algorithm.md § latent_sac): E also learns to recover the latent c
/// the explorer pursued from the trajectory it produced — DIAYN's
/// discriminator loss with E as the discriminator, its likelihood the one the
/// explorer is rewarded by (σ²_min the same `latent.var_floor`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatentRecovery {
    /// λ.
    pub weight: f32,
    /// σ²_min.
    pub var_floor: f32,
}

impl LatentRecovery {
    /// λ · mean_i (1/d) Σ_k ½[(c_ik − μ_ik)²/(σ²_ik + σ²_min) + ln(σ²_ik + σ²_min)]
    /// (−log N(c; μ, σ² + σ²_min) per dimension, without ½ ln 2π), with
    /// `targets` c `[n, d]`.
    pub fn loss(&self, posterior: &Posterior, targets: Tensor<2>) -> Tensor<1> {
        let [_, d] = posterior.mean.dims();
        let s = posterior.var.clone() + self.var_floor;
        let nll = ((targets - posterior.mean.clone()).powf_scalar(2.0) / s.clone() + s.log())
            .sum_dim(1)
            .mean();
        nll * (0.5 * self.weight / d.max(1) as f32)
    }
}

/// E and π trained jointly by the Euclidean BC loss, each with its own Adam.
pub struct ImitationLearner<E: ContextEncoder> {
    /// The trajectory encoder.
    pub encoder: E,
    /// π(s, z).
    pub policy: ContextPolicy,
    encoder_optim: ModuleOptimizer,
    policy_optim: ModuleOptimizer,
    config: ImitationConfig,
    /// The stream z's reparameterisation noise comes from.
    rng: Rng,
}

impl<E: ContextEncoder> ImitationLearner<E> {
    /// Wraps freshly initialised networks (on an autodiff device); z's
    /// noise is drawn from `rng`.
    pub fn new(encoder: E, policy: ContextPolicy, config: ImitationConfig, rng: Rng) -> Self {
        Self {
            encoder,
            policy,
            encoder_optim: AdamConfig::new().init(),
            policy_optim: AdamConfig::new().init(),
            config,
            rng,
        }
    }

    /// The noise stream's state (for checkpoints).
    pub fn rng(&self) -> &Rng {
        &self.rng
    }

    /// Replaces the noise stream (an engine that drew from a copy hands it back).
    pub fn set_rng(&mut self, rng: Rng) {
        self.rng = rng;
    }

    /// The learning rates and z's sampling.
    pub fn config(&self) -> &ImitationConfig {
        &self.config
    }

    /// The loss on a batch without updating the networks (it advances the
    /// noise stream when z is sampled).
    pub fn loss(&mut self, batch: &ImitationBatch) -> Tensor<1> {
        let noise = self.config.sample_z.then_some(&mut self.rng);
        let ctx = self.encoder.context(&batch.trajectories, noise);
        let z = per_row(ctx.z, batch.rows_per_trajectory);
        let pred = self.policy.forward(batch.obs.clone(), z);
        let loss = euclidean_loss(pred, batch.actions.clone());
        match ctx.aux_loss {
            Some(aux) => loss + aux,
            None => loss,
        }
    }

    /// One gradient step of both networks; returns the loss before the step.
    pub fn step(&mut self, batch: &ImitationBatch) -> f32 {
        let loss = self.loss(batch);
        self.descend(loss)
    }

    /// Backward through `loss` and one Adam step of each network.
    fn descend(&mut self, loss: Tensor<1>) -> f32 {
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        let g_policy = GradientsParams::from_module(&mut grads, &self.policy);
        let g_encoder = GradientsParams::from_module(&mut grads, &self.encoder);
        self.policy = self
            .policy_optim
            .step(self.config.lr_policy, self.policy.clone(), g_policy);
        self.encoder =
            self.encoder_optim
                .step(self.config.lr_encoder, self.encoder.clone(), g_encoder);
        value
    }

    /// The optimizers' states (for checkpoints): (encoder, policy).
    pub fn optimizers(&self) -> (&ModuleOptimizer, &ModuleOptimizer) {
        (&self.encoder_optim, &self.policy_optim)
    }

    /// Replaces the optimizers' states (checkpoint restore).
    pub fn set_optimizers(&mut self, encoder: ModuleOptimizer, policy: ModuleOptimizer) {
        self.encoder_optim = encoder;
        self.policy_optim = policy;
    }
}

impl ImitationLearner<TrajectoryEncoder> {
    /// [`ImitationLearner::step`] on the BC loss plus `recovery` with the
    /// latents c the batch's trajectories were collected with (`targets`,
    /// `[n, d]`, one row per trajectory of the batch); returns the total.
    pub fn step_with_recovery(
        &mut self,
        batch: &ImitationBatch,
        targets: Tensor<2>,
        recovery: LatentRecovery,
    ) -> f32 {
        let posterior = self.encoder.posterior(&batch.trajectories);
        let loss = self.loss(batch) + recovery.loss(&posterior, targets);
        self.descend(loss)
    }
}

impl<E: ContextEncoder> ImitationLearner<E> {
    /// GAIL in place of BC (paper Fig. 6 / Q3, after Ghasemipour et al.
    /// 2020): one step of the z-conditioned discriminator `disc` on `batch`
    /// with z = E(τ_k) (sampled as in the BC step), and of E through the
    /// discriminator's loss only — E's sole training signal under GAIL.
    /// π(s, z) is not touched (GAIL's policy is trained by RL on D's
    /// reward). Returns the loss before the step.
    pub fn adversarial_step(
        &mut self,
        disc: &mut crate::gail::Discriminator,
        batch: &crate::gail::AdversarialBatch,
    ) -> f32 {
        let noise = self.config.sample_z.then_some(&mut self.rng);
        let ctx = self.encoder.context(&batch.sources, noise);
        let z = per_row(ctx.z, batch.rows_per_source);
        let mut loss = disc.loss(
            [
                batch.expert_obs.clone(),
                batch.expert_actions.clone(),
                z.clone(),
            ],
            [batch.policy_obs.clone(), batch.policy_actions.clone(), z],
        );
        if let Some(aux) = ctx.aux_loss {
            loss = loss + aux;
        }
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        let g_encoder = GradientsParams::from_module(&mut grads, &self.encoder);
        disc.apply(&mut grads);
        self.encoder =
            self.encoder_optim
                .step(self.config.lr_encoder, self.encoder.clone(), g_encoder);
        value
    }
}

/// One row of z per (s, a) row: `[n, d]` → `[n · rows, d]`, row r belonging
/// to trajectory r / rows.
fn per_row(z: Tensor<2>, rows: usize) -> Tensor<2> {
    let [n, d] = z.dims();
    z.unsqueeze_dim::<3>(1)
        .repeat_dim(1, rows)
        .reshape([n * rows, d])
}

/// A policy network learning by supervised regression with its own Adam:
/// the context-free π(s) of the BC (1 demo) and no-encoder baselines
/// ([`BcLearner`]) and the hindsight baseline's π(s, g)
/// (`crate::hindsight::HindsightLearner`).
pub struct SupervisedLearner<M> {
    /// The network.
    pub policy: M,
    optim: ModuleOptimizer,
    lr: f64,
}

/// Supervised learning of the context-free π(s): the BC (1 demo) baseline
/// (trained on one demo) and the no-encoder baseline (trained on B).
pub type BcLearner = SupervisedLearner<BcPolicy>;

impl<M: burn::module::Module> SupervisedLearner<M> {
    /// Wraps a freshly initialised network with Adam at `lr`.
    pub fn new(policy: M, lr: f64) -> Self {
        Self {
            policy,
            optim: AdamConfig::new().init(),
            lr,
        }
    }

    /// Backward through `loss` (computed from `self.policy`) and one Adam
    /// step; returns the loss before the step.
    pub fn descend(&mut self, loss: Tensor<1>) -> f32 {
        let value = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &self.policy);
        self.policy = self.optim.step(self.lr, self.policy.clone(), grads);
        value
    }

    /// The optimizer's state (for checkpoints).
    pub fn optimizer(&self) -> &ModuleOptimizer {
        &self.optim
    }

    /// Replaces the optimizer's state (checkpoint restore).
    pub fn set_optimizer(&mut self, optim: ModuleOptimizer) {
        self.optim = optim;
    }
}

impl BcLearner {
    /// One step on rows (`obs` `[n, obs_dim]`, `actions` `[n, act_dim]`);
    /// returns the loss before the step.
    pub fn step(&mut self, obs: Tensor<2>, actions: Tensor<2>) -> f32 {
        let loss = euclidean_loss(self.policy.forward(obs), actions);
        self.descend(loss)
    }
}
