//! The SAC agent: acting, and one update split into the paper's steps.

use crate::config::{SacConfig, Temperature};
use crate::networks::{Actor, LogAlpha, TwinCritic};
use crate::polyak::polyak_update;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use onedemo_core::buffer::TransitionBatch;
use onedemo_core::seed::{Rng, Seeds, standard_normal};
use onedemo_nn::convert::{tensor2, values};
use onedemo_nn::gaussian_head::SquashedSample;
use onedemo_nn::init::seeded;

/// What one update measured.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct UpdateStats {
    /// ½ (MSE(Q1, y) + MSE(Q2, y)).
    pub critic_loss: f32,
    /// E[α log π(a|s) − min Q(s, a)].
    pub actor_loss: f32,
    /// −E[log α (log π + H̄)] (0 with a fixed α).
    pub alpha_loss: f32,
    /// α after the update.
    pub alpha: f32,
    /// −E[log π(a|s)]: the policy's entropy estimate.
    pub entropy: f32,
    /// E[Q1(s, a)] on the batch.
    pub q_mean: f32,
}

/// The scalar part of a SAC checkpoint.
#[derive(serde::Serialize, serde::Deserialize)]
struct SacState {
    config: SacConfig,
    obs_dim: usize,
    act_dim: usize,
    rng: Rng,
    updates: u64,
}

/// A batch on the device.
struct Batch {
    obs: Tensor<2>,
    actions: Tensor<2>,
}

/// Soft Actor-Critic with twin critics, target critics and automatic
/// temperature (Haarnoja et al. 2018b).
pub struct Sac {
    actor: Actor,
    critic: TwinCritic,
    target: TwinCritic,
    log_alpha: LogAlpha,
    actor_optim: ModuleOptimizer,
    critic_optim: ModuleOptimizer,
    alpha_optim: ModuleOptimizer,
    config: SacConfig,
    target_entropy: f64,
    obs_dim: usize,
    act_dim: usize,
    device: Device,
    /// Exploration and update noise come from this host generator (not burn's
    /// device RNG), so a run's randomness is one checkpointable stream.
    rng: Rng,
    updates: u64,
    /// A non-autodiff copy of the actor for acting, rebuilt after updates.
    /// Forward passes on the autodiff actor without a backward leave graph
    /// nodes that burn's autodiff sweeps on every later backward of any
    /// network, so acting with it made every update slower over time.
    inference_actor: Option<Actor>,
    /// The last update's statistics (not checkpointed: a numerics check).
    last_update: Option<UpdateStats>,
}

impl Sac {
    /// A fresh agent; network initialisation and noise draw from named
    /// streams of `seeds`.
    pub fn new(obs_dim: usize, act_dim: usize, config: SacConfig, seeds: &Seeds) -> Self {
        let device = Device::flex().autodiff();
        // Weights come from the run's own "sac-init" stream, not burn's
        // process-wide generator (see onedemo_nn::init::seeded).
        let mut init = seeds.rng("sac-init");
        let (h, l) = (config.hidden, config.layers);
        let actor = seeded(Actor::new(obs_dim, act_dim, h, l, &device), &mut init);
        let critic = seeded(TwinCritic::new(obs_dim, act_dim, h, l, &device), &mut init);
        let (initial, target_entropy) = match config.temperature {
            Temperature::Auto {
                initial,
                target_entropy,
            } => (initial, target_entropy.unwrap_or(-(act_dim as f64))),
            Temperature::Fixed { alpha } => (alpha, -(act_dim as f64)),
        };
        Self {
            actor,
            // The target critics are never trained: held without autodiff.
            target: critic.valid(),
            critic,
            log_alpha: LogAlpha::new(initial, &device),
            actor_optim: AdamConfig::new().init(),
            critic_optim: AdamConfig::new().init(),
            alpha_optim: AdamConfig::new().init(),
            config,
            target_entropy,
            obs_dim,
            act_dim,
            device,
            rng: seeds.rng("sac-noise"),
            updates: 0,
            inference_actor: None,
            last_update: None,
        }
    }

    /// The settings.
    pub fn config(&self) -> &SacConfig {
        &self.config
    }

    /// Input size of actor and critics.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Number of updates so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// α now.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.alpha()
    }

    fn noise(&mut self, rows: usize, device: &Device) -> Tensor<2> {
        let n: Vec<f32> = (0..rows * self.act_dim)
            .map(|_| standard_normal(&mut self.rng) as f32)
            .collect();
        tensor2(&n, rows, self.act_dim, device)
    }

    /// The action for one observation: a sample of π(·|s) for exploration,
    /// or tanh(μ) for evaluation.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        let device = Device::flex();
        let s = tensor2(obs, 1, self.obs_dim, &device);
        let noise = (!deterministic).then(|| {
            let n: Vec<f32> = (0..self.act_dim)
                .map(|_| standard_normal(&mut self.rng) as f32)
                .collect();
            tensor2(&n, 1, self.act_dim, &device)
        });
        let actor = self
            .inference_actor
            .get_or_insert_with(|| self.actor.valid());
        let a = match noise {
            None => actor.deterministic(s),
            Some(noise) => actor.sample(s, noise).action,
        };
        values(a)
    }

    fn to_device(&self, b: &TransitionBatch) -> Batch {
        let n = b.rewards.len();
        Batch {
            obs: tensor2(&b.obs, n, self.obs_dim, &self.device),
            actions: tensor2(&b.actions, n, self.act_dim, &self.device),
        }
    }

    /// One SAC update on a replay batch, in Stable-Baselines3's order:
    /// temperature, critics, actor, then the Polyak step of the targets.
    pub fn update(&mut self, batch: &TransitionBatch) -> UpdateStats {
        let b = self.to_device(batch);
        let n = batch.rewards.len();
        let device = self.device.clone();
        let eps_pi = self.noise(n, &device);
        // The target y needs no gradient: it is computed on the inner
        // (non-autodiff) backend, so no forward-only graph is left behind
        // (ADR 0004).
        let eps_next = self.noise(n, &Device::flex());
        // One reparameterised sample ã ~ π(·|s) serves the temperature step
        // (detached) and the actor step (with its graph); the actor does not
        // change in between.
        let pi = self.actor.sample(b.obs.clone(), eps_pi);
        let (alpha_loss, entropy) = self.update_temperature(pi.log_prob.clone().detach());
        let (critic_loss, q_mean) = self.update_critics(&b, batch, eps_next);
        let actor_loss = self.update_actor(&b, pi);
        self.target = polyak_update(self.target.clone(), &self.critic.valid(), self.config.tau);
        self.updates += 1;
        let stats = UpdateStats {
            critic_loss,
            actor_loss,
            alpha_loss,
            alpha: self.alpha() as f32,
            entropy,
            q_mean,
        };
        self.last_update = Some(stats);
        stats
    }

    /// The last update's statistics (`None` before the first update or
    /// after a load).
    pub fn last_update(&self) -> Option<UpdateStats> {
        self.last_update
    }

    /// The first of its numbers that is not finite (α, the last update's
    /// losses), as (name, value): a run stops on it before writing anything.
    pub fn non_finite(&self) -> Option<(&'static str, f64)> {
        let mut checks = vec![("SAC α", self.alpha())];
        if let Some(u) = self.last_update {
            checks.extend([
                ("SAC critic loss", f64::from(u.critic_loss)),
                ("SAC actor loss", f64::from(u.actor_loss)),
                ("SAC temperature loss", f64::from(u.alpha_loss)),
            ]);
        }
        checks.into_iter().find(|(_, v)| !v.is_finite())
    }

    /// J(α) = E[−log α · (log π(a|s) + H̄)], H̄ = −dim(A) (Haarnoja et al.
    /// 2018b, Eq. 18). Returns (loss, entropy estimate).
    fn update_temperature(&mut self, log_prob: Tensor<2>) -> (f32, f32) {
        // On the inner backend: an op on a detached autodiff tensor that no
        // backward consumes is an orphan graph (ADR 0004).
        let entropy = -log_prob.clone().inner().mean().into_scalar::<f32>();
        if matches!(self.config.temperature, Temperature::Fixed { .. }) {
            return (0.0, entropy);
        }
        let target = log_prob.add_scalar(self.target_entropy).reshape([-1]);
        let loss = (self.log_alpha.log_alpha() * target).mean().neg();
        let value = loss.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.backward(), &self.log_alpha);
        self.log_alpha = self
            .alpha_optim
            .step(self.config.lr, self.log_alpha.clone(), grads);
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
        let y = Tensor::from_inner(rewards + not_done * soft.mul_scalar(self.config.gamma));
        let (q1, q2) = self.critic.forward(b.obs.clone(), b.actions.clone());
        let q_mean = q1.clone().mean().into_scalar::<f32>();
        let loss = ((q1 - y.clone()).powf_scalar(2.0).mean() + (q2 - y).powf_scalar(2.0).mean())
            .mul_scalar(0.5);
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        let grads = GradientsParams::from_module(&mut grads, &self.critic);
        self.critic = self
            .critic_optim
            .step(self.config.lr, self.critic.clone(), grads);
        (value, q_mean)
    }

    /// J(π) = E[α log π(ã|s) − min_i Q_i(s, ã)], ã = tanh(μ + σ ε) (Eq. 7,
    /// reparameterised). Only the actor's parameters are stepped.
    fn update_actor(&mut self, b: &Batch, sample: SquashedSample) -> f32 {
        let alpha = self.alpha();
        let q = self.critic.min_q(b.obs.clone(), sample.action);
        let loss = (sample.log_prob.mul_scalar(alpha) - q).mean();
        let value = loss.clone().into_scalar::<f32>();
        let mut grads = loss.backward();
        let grads = GradientsParams::from_module(&mut grads, &self.actor);
        self.inference_actor = None;
        self.actor = self
            .actor_optim
            .step(self.config.lr, self.actor.clone(), grads);
        value
    }

    /// Writes every network, target and optimizer (burnpack) and the scalar
    /// The deterministic policy tanh(μ(s)) as plain numbers (see
    /// [`onedemo_core::mlp_policy::MlpPolicy`]); `source` records its origin.
    pub fn export_policy(&self, source: String) -> onedemo_core::mlp_policy::MlpPolicy {
        self.actor.valid().export(source)
    }

    /// state (JSON) into `dir`, each file atomically.
    pub fn save(&self, dir: &std::path::Path) -> Result<(), crate::checkpoint::CheckpointError> {
        use onedemo_nn::checkpoint::{save_module, save_optimizer};
        std::fs::create_dir_all(dir).map_err(|e| crate::checkpoint::io_err(dir, e))?;
        save_module(&self.actor, &dir.join("actor.bpk"))?;
        save_module(&self.critic, &dir.join("critic.bpk"))?;
        save_module(&self.target, &dir.join("target.bpk"))?;
        save_module(&self.log_alpha, &dir.join("log_alpha.bpk"))?;
        save_optimizer(&self.actor_optim, &dir.join("actor_optim.bpk"))?;
        save_optimizer(&self.critic_optim, &dir.join("critic_optim.bpk"))?;
        save_optimizer(&self.alpha_optim, &dir.join("alpha_optim.bpk"))?;
        let state = SacState {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            rng: self.rng.clone(),
            updates: self.updates,
        };
        crate::checkpoint::write_json(&dir.join("sac.json"), &state)
    }

    /// Restores an agent written by [`Sac::save`]; it continues exactly as
    /// the saved one would have.
    pub fn load(dir: &std::path::Path) -> Result<Self, crate::checkpoint::CheckpointError> {
        use onedemo_nn::checkpoint::{load_module, load_optimizer};
        let path = dir.join("sac.json");
        let state: SacState = crate::checkpoint::read_json(&path)?;
        // Sizes from the file are checked before anything is allocated.
        let dims_ok = |d: usize| (1..=crate::config::MAX_WIDTH).contains(&d);
        let invalid = match state.config.validate() {
            Err(what) => Some(what),
            Ok(()) if !(dims_ok(state.obs_dim) && dims_ok(state.act_dim)) => Some(format!(
                "obs_dim {} / act_dim {} out of range",
                state.obs_dim, state.act_dim
            )),
            Ok(()) => None,
        };
        if let Some(what) = invalid {
            return Err(crate::checkpoint::CheckpointError::Json { path, what });
        }
        let mut sac = Sac::new(state.obs_dim, state.act_dim, state.config, &Seeds::new(0));
        sac.actor = load_module(sac.actor, &dir.join("actor.bpk"))?;
        sac.critic = load_module(sac.critic, &dir.join("critic.bpk"))?;
        sac.target = load_module(sac.target, &dir.join("target.bpk"))?;
        sac.log_alpha = load_module(sac.log_alpha, &dir.join("log_alpha.bpk"))?;
        sac.actor_optim = load_optimizer(sac.actor_optim, &dir.join("actor_optim.bpk"))?;
        sac.critic_optim = load_optimizer(sac.critic_optim, &dir.join("critic_optim.bpk"))?;
        sac.alpha_optim = load_optimizer(sac.alpha_optim, &dir.join("alpha_optim.bpk"))?;
        sac.rng = state.rng;
        sac.updates = state.updates;
        Ok(sac)
    }

    /// Q1(s, a) for rows of observations and actions (diagnostics, tests).
    pub fn q_values(&self, obs: &[f32], actions: &[f32]) -> Vec<f32> {
        let n = obs.len() / self.obs_dim;
        let device = Device::flex();
        let (q1, _) = self.critic.valid().forward(
            tensor2(obs, n, self.obs_dim, &device),
            tensor2(actions, n, self.act_dim, &device),
        );
        values(q1)
    }
}
