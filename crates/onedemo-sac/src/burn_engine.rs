//! SAC's update on burn (`sac.engine = "burn"`, the reference engine):
//! networks as burn modules, gradients by burn's autodiff, burn's Adam.

use crate::config::{SacConfig, Temperature};
use crate::fused::FusedSac;
use crate::networks::{Actor, LogAlpha, TwinCritic};
use crate::polyak::polyak_update;
use crate::stats::{SacParameters, UpdateStats};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use onedemo_core::buffer::TransitionBatch;
use onedemo_nn::convert::{parameters, tensor2, values, with_parameters};
use onedemo_nn::gaussian_head::SquashedSample;
use onedemo_nn::init::seeded;
use onedemo_nn::layout::LayoutError;

/// A batch on the device.
struct Batch {
    obs: Tensor<2>,
    actions: Tensor<2>,
}

/// The burn engine's networks and optimizers.
#[derive(Clone)]
pub(crate) struct BurnSac {
    pub(crate) actor: Actor,
    pub(crate) critic: TwinCritic,
    pub(crate) target: TwinCritic,
    pub(crate) log_alpha: LogAlpha,
    pub(crate) actor_optim: ModuleOptimizer,
    pub(crate) critic_optim: ModuleOptimizer,
    pub(crate) alpha_optim: ModuleOptimizer,
    obs_dim: usize,
    act_dim: usize,
    device: Device,
    /// A non-autodiff copy of the actor for acting, rebuilt after updates.
    /// Forward passes on the autodiff actor without a backward leave graph
    /// nodes that burn's autodiff sweeps on every later backward of any
    /// network, so acting with it made every update slower over time.
    inference_actor: Option<Actor>,
}

fn vals(p: Vec<(Vec<usize>, Vec<f32>)>) -> Vec<Vec<f32>> {
    p.into_iter().map(|(_, v)| v).collect()
}

impl BurnSac {
    /// Fresh networks: weights from `init` (the run's "sac-init" stream, not
    /// burn's process-wide generator; see onedemo_nn::init::seeded), log α =
    /// ln(`alpha`).
    pub(crate) fn new(
        obs_dim: usize,
        act_dim: usize,
        config: &SacConfig,
        alpha: f64,
        init: &mut onedemo_core::seed::Rng,
    ) -> Self {
        let device = Device::flex().autodiff();
        let (h, l) = (config.hidden, config.layers);
        let actor = seeded(Actor::new(obs_dim, act_dim, h, l, &device), init);
        let critic = seeded(TwinCritic::new(obs_dim, act_dim, h, l, &device), init);
        Self {
            actor,
            // The target critics are never trained: held without autodiff.
            target: critic.valid(),
            critic,
            log_alpha: LogAlpha::new(alpha, &device),
            actor_optim: AdamConfig::new().init(),
            critic_optim: AdamConfig::new().init(),
            alpha_optim: AdamConfig::new().init(),
            obs_dim,
            act_dim,
            device,
            inference_actor: None,
        }
    }

    pub(crate) fn alpha(&self) -> f64 {
        self.log_alpha.alpha()
    }

    /// A sample of π(·|s) with `noise`, or tanh(μ) without.
    pub(crate) fn act(&mut self, obs: &[f32], noise: Option<&[f32]>) -> Vec<f32> {
        let device = Device::flex();
        let s = tensor2(obs, 1, self.obs_dim, &device);
        let actor = self
            .inference_actor
            .get_or_insert_with(|| self.actor.valid());
        let a = match noise {
            None => actor.deterministic(s),
            Some(n) => actor.sample(s, tensor2(n, 1, self.act_dim, &device)).action,
        };
        values(a)
    }

    /// One update: temperature, critics, actor, Polyak step
    /// (Stable-Baselines3's order).
    pub(crate) fn update(
        &mut self,
        batch: &TransitionBatch,
        eps_pi: &[f32],
        eps_next: &[f32],
        config: &SacConfig,
        target_entropy: f64,
    ) -> UpdateStats {
        let n = batch.rewards.len();
        let b = Batch {
            obs: tensor2(&batch.obs, n, self.obs_dim, &self.device),
            actions: tensor2(&batch.actions, n, self.act_dim, &self.device),
        };
        let eps_pi = tensor2(eps_pi, n, self.act_dim, &self.device);
        // The target y needs no gradient: it is computed on the inner
        // (non-autodiff) backend, so no forward-only graph is left behind
        // (ADR 0004).
        let eps_next = tensor2(eps_next, n, self.act_dim, &Device::flex());
        // One reparameterised sample ã ~ π(·|s) serves the temperature step
        // (detached) and the actor step (with its graph); the actor does not
        // change in between.
        let pi = self.actor.sample(b.obs.clone(), eps_pi);
        let (alpha_loss, entropy) =
            self.update_temperature(pi.log_prob.clone().detach(), config, target_entropy);
        let (critic_loss, q_mean) = self.update_critics(&b, batch, eps_next, config);
        let actor_loss = self.update_actor(&b, pi, config);
        self.target = polyak_update(self.target.clone(), &self.critic.valid(), config.tau);
        UpdateStats {
            critic_loss,
            actor_loss,
            alpha_loss,
            alpha: self.alpha() as f32,
            entropy,
            q_mean,
        }
    }

    /// J(α) = E[−log α · (log π(a|s) + H̄)], H̄ = −dim(A) (Haarnoja et al.
    /// 2018b, Eq. 18). Returns (loss, entropy estimate).
    fn update_temperature(
        &mut self,
        log_prob: Tensor<2>,
        config: &SacConfig,
        target_entropy: f64,
    ) -> (f32, f32) {
        // On the inner backend: an op on a detached autodiff tensor that no
        // backward consumes is an orphan graph (ADR 0004).
        let entropy = -log_prob.clone().inner().mean().into_scalar::<f32>();
        if matches!(config.temperature, Temperature::Fixed { .. }) {
            return (0.0, entropy);
        }
        let target = log_prob.add_scalar(target_entropy).reshape([-1]);
        let loss = (self.log_alpha.log_alpha() * target).mean().neg();
        let value = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &self.log_alpha);
        self.log_alpha = self
            .alpha_optim
            .step(config.lr, self.log_alpha.clone(), grads);
        (value, entropy)
    }

    /// J(Q) = ½ Σ_i E[(Q_i(s, a) − y)²], y = r + γ (1 − terminated)
    /// (min_i Q'_i(s', a') − α log π(a'|s')), a' ~ π(·|s') (Eq. 5). Only
    /// `terminated` stops bootstrapping; truncated transitions bootstrap.
    fn update_critics(
        &mut self,
        b: &Batch,
        host: &TransitionBatch,
        noise: Tensor<2>,
        config: &SacConfig,
    ) -> (f32, f32) {
        let alpha = self.alpha();
        let inner = Device::flex();
        let n = host.rewards.len();
        let next_obs = tensor2(&host.next_obs, n, self.obs_dim, &inner);
        let rewards = tensor2(&host.rewards, n, 1, &inner);
        let not_done: Vec<f32> = host.terminated.iter().map(|d| 1.0 - d).collect();
        let not_done = tensor2(&not_done, n, 1, &inner);
        let next = self.actor.valid().sample(next_obs.clone(), noise);
        let q_next = self.target.min_q(next_obs, next.action);
        let soft = q_next - next.log_prob.mul_scalar(alpha);
        let y = Tensor::from_inner(rewards + not_done * soft.mul_scalar(config.gamma));
        let (q1, q2) = self.critic.forward(b.obs.clone(), b.actions.clone());
        let q_mean = q1.clone().mean().into_scalar::<f32>();
        let loss = ((q1 - y.clone()).powf_scalar(2.0).mean() + (q2 - y).powf_scalar(2.0).mean())
            .mul_scalar(0.5);
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        let grads = GradientsParams::from_module(&mut grads, &self.critic);
        self.critic = self
            .critic_optim
            .step(config.lr, self.critic.clone(), grads);
        (value, q_mean)
    }

    /// J(π) = E[α log π(ã|s) − min_i Q_i(s, ã)], ã = tanh(μ + σ ε) (Eq. 7,
    /// reparameterised). Only the actor's parameters are stepped.
    fn update_actor(&mut self, b: &Batch, sample: SquashedSample, config: &SacConfig) -> f32 {
        let alpha = self.alpha();
        let q = self.critic.min_q(b.obs.clone(), sample.action);
        let loss = (sample.log_prob.mul_scalar(alpha) - q).mean();
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        let grads = GradientsParams::from_module(&mut grads, &self.actor);
        self.inference_actor = None;
        self.actor = self.actor_optim.step(config.lr, self.actor.clone(), grads);
        value
    }

    /// The deterministic policy tanh(μ(s)) as plain numbers.
    pub(crate) fn export_policy(&self, source: String) -> onedemo_core::mlp_policy::MlpPolicy {
        self.actor.valid().export(source)
    }

    /// Q1(s, a) for rows of observations and actions.
    pub(crate) fn q_values(&self, obs: &[f32], actions: &[f32]) -> Vec<f32> {
        let n = obs.len() / self.obs_dim;
        let device = Device::flex();
        let (q1, _) = self.critic.valid().forward(
            tensor2(obs, n, self.obs_dim, &device),
            tensor2(actions, n, self.act_dim, &device),
        );
        values(q1)
    }

    /// Every network's parameters in burn's order.
    pub(crate) fn parameters(&self) -> SacParameters {
        SacParameters {
            actor: vals(parameters(&self.actor)),
            critic: vals(parameters(&self.critic)),
            target: vals(parameters(&self.target)),
            log_alpha: self.alpha().ln() as f32,
        }
    }

    /// The same networks on the fused engine (Adam moments start at zero:
    /// burn's optimizer state is not readable from outside burn).
    pub(crate) fn to_fused(&self) -> Result<FusedSac, LayoutError> {
        use crate::fused::{actor::Actor as FusedActor, stack::Stack};
        let critic = parameters(&self.critic);
        let target = parameters(&self.target);
        let half = critic.len() / 2;
        let twin = |p: &[(Vec<usize>, Vec<f32>)]| -> Result<[Stack; 2], LayoutError> {
            Ok([
                Stack::from_parameters(&p[..half], false)?,
                Stack::from_parameters(&p[half..], false)?,
            ])
        };
        let log_alpha = values(self.log_alpha.log_alpha().detach())
            .first()
            .copied()
            .ok_or(LayoutError::Structure("log α has no value"))?;
        Ok(FusedSac::new(
            FusedActor::from_parameters(&parameters(&self.actor))?,
            twin(&critic)?,
            twin(&target)?,
            log_alpha,
        ))
    }

    /// These networks with the fused engine's parameters (the optimizers
    /// are left as they are).
    pub(crate) fn with_networks_of(mut self, fused: &FusedSac) -> Result<Self, LayoutError> {
        let twin = |t: &[crate::fused::stack::Stack; 2]| {
            let mut v = t[0].parameter_values();
            v.extend(t[1].parameter_values());
            v
        };
        self.actor = with_parameters(self.actor, &fused.actor.parameter_values())?;
        self.critic = with_parameters(self.critic, &twin(&fused.critics))?;
        self.target = with_parameters(self.target, &twin(&fused.targets))?;
        self.log_alpha = with_parameters(self.log_alpha, &[vec![fused.log_alpha]])?;
        self.inference_actor = None;
        Ok(self)
    }
}
