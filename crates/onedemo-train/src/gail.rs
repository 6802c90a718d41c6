//! GAIL as the imitation learner (`imitation.learner = "gail"`; paper Fig. 6
//! / Q3, after Ghasemipour et al. 2020, "SMILe"): in place of BC, the
//! context policy π(s, z) is a SAC agent on [s, z] trained by RL on a
//! z-conditioned discriminator's reward, and E learns only through that
//! discriminator.
//!
//! Each outer iteration, after Algorithm 1's exploration and relabelling:
//! 1. **Rollouts.** `rollouts` times: a source trajectory τ of B (uniform),
//!    z = the posterior mean of E(τ) (as at test time), one episode of
//!    π(·|s, z) (SAC's sampled action) in τ's task from a fresh reset. The
//!    pair (τ, rollout) enters a FIFO of the last `replay_rollouts` pairs.
//! 2. **Discriminator and E.** `discriminator_steps` steps, each on
//!    `sources_per_step` pairs of the FIFO: D(s, a, z) with z = E(τ_k)
//!    (sampled as in the BC step) is trained by binary cross-entropy to
//!    call `rows_per_source` (s, a) of τ_k "expert" (1) and as many of the
//!    rollout conditioned on τ_k "policy" (0); the same loss's gradient is
//!    E's only update ([`ImitationLearner::adversarial_step`]). D tells
//!    whether behaviour came from τ or from π imitating τ, so what E must
//!    put in z is what distinguishes τ's behaviour.
//! 3. **Policy.** With D and E fixed, every (s, a) of the FIFO gets the GAIL
//!    reward r = −log(1 − D(s, a, z)) = softplus(logit), z = E's posterior
//!    mean of its source; then `updates_per_step` SAC updates per env step
//!    of this iteration's rollouts, on uniform minibatches of those rows
//!    (off-policy GAIL with rewards from the current D, as in DAC,
//!    Kostrikov et al. 2019).
//!
//! At test time One-Demo's agent is π's deterministic action tanh(μ([s,
//! z_demo])). The rollouts are extra environment interaction beyond the
//! explorer's (GAIL needs them; BC does not): `onedemo train` reports them
//! separately (`gail_env_steps`).

use burn::prelude::*;
use onedemo_core::algorithm::ComponentError;
use onedemo_core::buffer::{TrajectoryBuffer, TransitionBatch};
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::Env;
use onedemo_core::policy::Policy;
use onedemo_core::seed::{Rng, Seeds};
use onedemo_core::trajectory::{Trajectory, TrajectoryParts};
use onedemo_nn::convert::{pad_trajectories, tensor2, values};
use onedemo_nn::gail::{AdversarialBatch, Discriminator, DiscriminatorConfig};
use onedemo_nn::imitation::ImitationLearner;
use onedemo_nn::init::seeded;
use onedemo_nn::trajectory_encoder::TrajectoryEncoder;
use onedemo_sac::{Sac, SacConfig};
use rand::Rng as _;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::Path;

/// Why GAIL's learner could not be restored from a checkpoint.
#[derive(Debug, thiserror::Error)]
pub enum GailError {
    /// Its SAC agent or state file could not be read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The saved rollout pairs are malformed.
    #[error("checkpoint {path}: {what}")]
    Mismatch {
        /// The state file.
        path: String,
        /// What is wrong.
        what: String,
    },
}

/// The GAIL learner's settings (`[gail]`; used with `imitation.learner =
/// "gail"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GailSettings {
    /// Episodes of π(s, z) per outer iteration (default 10: as many as the
    /// explorer collects per iteration at Table 1's settings).
    pub rollouts: usize,
    /// Discriminator (and E) steps per outer iteration (default 50: the BC
    /// step's count, `loop.imitation_steps`' default).
    pub discriminator_steps: usize,
    /// (τ, rollout) pairs per discriminator step.
    pub sources_per_step: usize,
    /// (s, a) rows per pair and side in a discriminator step.
    pub rows_per_source: usize,
    /// SAC updates of π per env step of the iteration's rollouts.
    pub updates_per_step: usize,
    /// Pairs kept (FIFO).
    pub replay_rollouts: usize,
    /// The discriminator's hidden width (2 hidden layers).
    pub hidden: usize,
    /// The discriminator's Adam learning rate.
    pub lr: f64,
}

impl Default for GailSettings {
    fn default() -> Self {
        Self {
            rollouts: 10,
            discriminator_steps: 50,
            sources_per_step: 32,
            rows_per_source: 8,
            updates_per_step: 1,
            replay_rollouts: 200,
            // D's defaults are declared once, in onedemo-nn's config.
            hidden: DiscriminatorConfig::new(1, 1, 0).hidden,
            lr: DiscriminatorConfig::new(1, 1, 0).lr,
        }
    }
}

impl GailSettings {
    /// One-line errors naming the key.
    pub fn validate(&self) -> Result<(), onedemo_sac::InvalidSetting> {
        for (key, v) in [
            ("gail.rollouts", self.rollouts),
            ("gail.discriminator_steps", self.discriminator_steps),
            ("gail.sources_per_step", self.sources_per_step),
            ("gail.rows_per_source", self.rows_per_source),
            ("gail.replay_rollouts", self.replay_rollouts),
            ("gail.hidden", self.hidden),
        ] {
            if v == 0 {
                return Err(format!("{key} must be ≥ 1").into());
            }
            // The networks' widths share SAC's cap; the counts a far larger
            // one (each is a loop count or a buffer of rollouts).
            let max = if key == "gail.hidden" {
                onedemo_sac::config::MAX_WIDTH
            } else {
                1 << 20
            };
            if v > max {
                return Err(format!("{key} = {v} must be at most {max}").into());
            }
        }
        if !(self.lr.is_finite() && self.lr > 0.0) {
            return Err(format!("gail.lr must be a positive number, not {}", self.lr).into());
        }
        Ok(())
    }
}

/// A source trajectory of B and π's rollout conditioned on its encoding.
#[derive(Debug, Clone)]
struct Pair {
    source: Trajectory,
    rollout: Trajectory,
}

/// What one GAIL phase did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GailReport {
    /// Env steps of this phase's rollouts.
    pub env_steps: u64,
    /// Mean discriminator loss over the phase's steps.
    pub discriminator_loss: f64,
    /// Mean GAIL reward over the FIFO's rows.
    pub reward_mean: f64,
}

/// The checkpointed part of a [`GailLearner`] besides its networks.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct GailState {
    rng: Rng,
    env_steps: u64,
    last_loss: f64,
    pairs: Vec<(TrajectoryParts, TrajectoryParts)>,
}

/// π(s, z) as SAC on [s, z], the discriminator, and their data.
pub struct GailLearner {
    /// π: SAC on [s, z].
    pub sac: Sac,
    /// D(s, a, z).
    pub disc: Discriminator,
    settings: GailSettings,
    pairs: VecDeque<Pair>,
    rng: Rng,
    env_steps: u64,
    last_loss: f64,
    obs_dim: usize,
    latent: usize,
}

/// π(·|[s, z]) with z fixed for the episode.
struct Conditioned<'a> {
    sac: &'a mut Sac,
    z: &'a [f32],
    input: Vec<f32>,
}

impl Policy for Conditioned<'_> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.input.clear();
        self.input.extend_from_slice(obs);
        self.input.extend_from_slice(self.z);
        action.copy_from_slice(&self.sac.act(&self.input, false));
    }
}

impl GailLearner {
    /// A fresh learner: SAC on `obs_dim + latent` inputs with `sac`'s
    /// settings, D initialised from `seeds`' `disc-init` stream.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        latent: usize,
        settings: GailSettings,
        sac: SacConfig,
        seeds: &Seeds,
    ) -> Self {
        let device = Device::flex().autodiff();
        let mut disc = DiscriminatorConfig::new(obs_dim, act_dim, latent)
            .with_hidden(settings.hidden)
            .with_lr(settings.lr)
            .init(&device);
        disc.net = seeded(disc.net, &mut seeds.rng("disc-init"));
        Self {
            sac: Sac::new(obs_dim + latent, act_dim, sac, &seeds.child("sac")),
            disc,
            settings,
            pairs: VecDeque::new(),
            rng: seeds.rng("gail"),
            env_steps: 0,
            last_loss: f64::NAN,
            obs_dim,
            latent,
        }
    }

    /// Env steps of every rollout so far.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }

    /// The last phase's mean discriminator loss (NaN before the first).
    pub fn last_loss(&self) -> f64 {
        self.last_loss
    }

    /// One GAIL phase (module doc, steps 1–3) on B's trajectories, with the
    /// run's E in `learner`. B empty: nothing to imitate yet, nothing done.
    pub fn phase(
        &mut self,
        env: &mut dyn Env,
        buffer: &TrajectoryBuffer,
        learner: &mut ImitationLearner<TrajectoryEncoder>,
        reads: onedemo_nn::convert::EncoderReads,
    ) -> Result<GailReport, ComponentError> {
        if buffer.is_empty() {
            return Ok(GailReport {
                env_steps: 0,
                discriminator_loss: f64::NAN,
                reward_mean: f64::NAN,
            });
        }
        let steps = self.collect(env, buffer, learner, reads)?;
        let device = Device::flex().autodiff();
        let mut losses = 0.0;
        for _ in 0..self.settings.discriminator_steps {
            let batch = self.adversarial_batch(reads, &device);
            losses += f64::from(learner.adversarial_step(&mut self.disc, &batch));
        }
        self.last_loss = losses / self.settings.discriminator_steps as f64;
        let reward_mean = self.train_policy(learner, reads, steps)?;
        Ok(GailReport {
            env_steps: steps as u64,
            discriminator_loss: self.last_loss,
            reward_mean,
        })
    }

    /// Step 1: the rollouts; returns their env steps.
    fn collect(
        &mut self,
        env: &mut dyn Env,
        buffer: &TrajectoryBuffer,
        learner: &ImitationLearner<TrajectoryEncoder>,
        reads: onedemo_nn::convert::EncoderReads,
    ) -> Result<usize, ComponentError> {
        let ids = buffer.sample_ids(self.settings.rollouts, &mut self.rng)?;
        let sources: Vec<&Trajectory> = ids
            .iter()
            .map(|id| buffer.get(*id).ok_or("a sampled trajectory left B"))
            .collect::<Result<_, _>>()?;
        let z = values(
            learner
                .encoder
                .valid()
                .encode_trajectories(&sources, reads, &Device::flex())
                .mean,
        );
        let mut steps = 0;
        for (k, source) in sources.iter().enumerate() {
            let zk = &z[k * self.latent..(k + 1) * self.latent];
            if zk.iter().any(|v| !v.is_finite()) {
                return Err("a source trajectory's encoding is not finite".into());
            }
            let seed = self.rng.random::<u64>();
            let mut pi = Conditioned {
                sac: &mut self.sac,
                z: zk,
                input: Vec::with_capacity(self.obs_dim + self.latent),
            };
            let episode = onedemo_core::rollout::rollout(env, &mut pi, seed, Some(source.task()))?;
            steps += episode.trajectory.len();
            self.pairs.push_back(Pair {
                source: (*source).clone(),
                rollout: episode.trajectory,
            });
            while self.pairs.len() > self.settings.replay_rollouts {
                self.pairs.pop_front();
            }
        }
        self.env_steps += steps as u64;
        Ok(steps)
    }

    /// Step 2's minibatch: pairs uniform from the FIFO, rows uniform (with
    /// replacement) within each side.
    fn adversarial_batch(
        &mut self,
        reads: onedemo_nn::convert::EncoderReads,
        device: &Device,
    ) -> AdversarialBatch {
        let (k, m) = (
            self.settings.sources_per_step,
            self.settings.rows_per_source,
        );
        let picks: Vec<usize> = (0..k)
            .map(|_| self.rng.random_range(0..self.pairs.len()))
            .collect();
        let (mut eo, mut ea, mut po, mut pa) = (vec![], vec![], vec![], vec![]);
        for &p in &picks {
            let pair = &self.pairs[p];
            for (t, obs, act) in [
                (&pair.source, &mut eo, &mut ea),
                (&pair.rollout, &mut po, &mut pa),
            ] {
                for _ in 0..m {
                    let s = self.rng.random_range(0..t.len());
                    obs.extend_from_slice(t.obs(s));
                    act.extend_from_slice(t.action(s));
                }
            }
        }
        let sources: Vec<&Trajectory> = picks.iter().map(|p| &self.pairs[*p].source).collect();
        let (od, ad) = (self.obs_dim, self.sac.act_dim());
        AdversarialBatch {
            sources: pad_trajectories(&sources, reads, device),
            expert_obs: tensor2(&eo, k * m, od, device),
            expert_actions: tensor2(&ea, k * m, ad, device),
            policy_obs: tensor2(&po, k * m, od, device),
            policy_actions: tensor2(&pa, k * m, ad, device),
            rows_per_source: m,
        }
    }

    /// Step 3: rewards from the current D and E for every rollout row, then
    /// SAC updates on them; returns the mean reward.
    fn train_policy(
        &mut self,
        learner: &ImitationLearner<TrajectoryEncoder>,
        reads: onedemo_nn::convert::EncoderReads,
        steps: usize,
    ) -> Result<f64, ComponentError> {
        let dev = Device::flex();
        let (od, ad, d) = (self.obs_dim, self.sac.act_dim(), self.latent);
        let sources: Vec<&Trajectory> = self.pairs.iter().map(|p| &p.source).collect();
        let z = values(
            learner
                .encoder
                .valid()
                .encode_trajectories(&sources, reads, &dev)
                .mean,
        );
        // Rows of the FIFO's rollouts: [s, z], a, [s', z], terminal.
        let rows: usize = self.pairs.iter().map(|p| p.rollout.len()).sum();
        let (mut obs, mut next, mut act, mut zs, mut term) = (
            Vec::with_capacity(rows * (od + d)),
            Vec::with_capacity(rows * (od + d)),
            Vec::with_capacity(rows * ad),
            Vec::with_capacity(rows * d),
            Vec::with_capacity(rows),
        );
        let (mut plain_obs, mut plain_act) = (Vec::with_capacity(rows * od), Vec::new());
        for (k, p) in self.pairs.iter().enumerate() {
            let zk = &z[k * d..(k + 1) * d];
            let t = &p.rollout;
            for s in 0..t.len() {
                obs.extend_from_slice(t.obs(s));
                obs.extend_from_slice(zk);
                next.extend_from_slice(t.obs(s + 1));
                next.extend_from_slice(zk);
                act.extend_from_slice(t.action(s));
                zs.extend_from_slice(zk);
                plain_obs.extend_from_slice(t.obs(s));
                term.push(if t.ends_terminally_at(s) { 1.0 } else { 0.0 });
            }
            plain_act.extend_from_slice(t.actions());
        }
        let rewards = self.disc.reward(
            tensor2(&plain_obs, rows, od, &self.disc_device()),
            tensor2(&plain_act, rows, ad, &self.disc_device()),
            tensor2(&zs, rows, d, &self.disc_device()),
        );
        if rewards.iter().any(|r| !r.is_finite()) {
            return Err("the GAIL reward is not finite".into());
        }
        let reward_mean = rewards.iter().map(|r| f64::from(*r)).sum::<f64>() / rows as f64;
        // SAC's schedule with GAIL's own gradient steps per env step.
        let schedule = onedemo_core::schedule::OffPolicySchedule {
            updates_per_step: self.settings.updates_per_step,
            ..self.sac.config().schedule()
        };
        let (rng, sac) = (&mut self.rng, &mut self.sac);
        let updated: Result<usize, std::convert::Infallible> = schedule.train(steps, |batch| {
            let mut b = TransitionBatch {
                obs: Vec::with_capacity(batch * (od + d)),
                actions: Vec::with_capacity(batch * ad),
                rewards: Vec::with_capacity(batch),
                next_obs: Vec::with_capacity(batch * (od + d)),
                terminated: Vec::with_capacity(batch),
            };
            for _ in 0..batch {
                let r = rng.random_range(0..rows);
                b.obs
                    .extend_from_slice(&obs[r * (od + d)..(r + 1) * (od + d)]);
                b.next_obs
                    .extend_from_slice(&next[r * (od + d)..(r + 1) * (od + d)]);
                b.actions.extend_from_slice(&act[r * ad..(r + 1) * ad]);
                b.rewards.push(rewards[r]);
                b.terminated.push(term[r]);
            }
            sac.update(&b);
            Ok(())
        });
        let Ok(_) = updated;
        Ok(reward_mean)
    }

    fn disc_device(&self) -> Device {
        Device::flex().autodiff()
    }

    /// π's deterministic policy tanh(μ([s, z])) for evaluation.
    pub fn actor(&self) -> onedemo_core::mlp_policy::MlpPolicy {
        self.sac
            .export_policy("GAIL context policy π([s, z])".into())
    }

    /// Writes the learner into `dir` (a directory of the run's checkpoint).
    pub fn save(&self, dir: &Path) -> Result<(), CheckpointError> {
        use onedemo_nn::checkpoint::{save_module, save_optimizer};
        std::fs::create_dir_all(dir).map_err(|source| CheckpointError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        self.sac.save(&dir.join("sac"))?;
        save_module(&self.disc.net, &dir.join("disc.bpk"))?;
        save_optimizer(self.disc.optimizer(), &dir.join("disc_optim.bpk"))?;
        onedemo_core::checkpoint::write_json(
            &dir.join("state.json"),
            &GailState {
                rng: self.rng.clone(),
                env_steps: self.env_steps,
                last_loss: self.last_loss,
                pairs: self
                    .pairs
                    .iter()
                    .map(|p| {
                        (
                            p.source.clone().into_parts(),
                            p.rollout.clone().into_parts(),
                        )
                    })
                    .collect(),
            },
        )
    }

    /// Restores a learner written by [`GailLearner::save`] (its settings
    /// from the run's config).
    pub fn load(
        dir: &Path,
        obs_dim: usize,
        act_dim: usize,
        latent: usize,
        settings: GailSettings,
    ) -> Result<Self, GailError> {
        use onedemo_nn::checkpoint::{load_module, load_optimizer};
        let sac = Sac::load(&dir.join("sac"))?;
        let mut learner = Self::new(
            obs_dim,
            act_dim,
            latent,
            settings,
            sac.config().clone(),
            &Seeds::new(0),
        );
        learner.sac = sac;
        learner.disc.net = load_module(learner.disc.net.clone(), &dir.join("disc.bpk"))?;
        let optim = load_optimizer(
            learner.disc.optimizer().clone(),
            &dir.join("disc_optim.bpk"),
        )?;
        learner.disc.set_optimizer(optim);
        let state: GailState = onedemo_core::checkpoint::read_json(&dir.join("state.json"))?;
        let bad = |e: onedemo_core::trajectory::TrajectoryError| GailError::Mismatch {
            path: dir.join("state.json").display().to_string(),
            what: e.to_string(),
        };
        learner.pairs = state
            .pairs
            .into_iter()
            .map(|(s, r)| {
                Ok(Pair {
                    source: Trajectory::new(s).map_err(bad)?,
                    rollout: Trajectory::new(r).map_err(bad)?,
                })
            })
            .collect::<Result<_, GailError>>()?;
        learner.rng = state.rng;
        learner.env_steps = state.env_steps;
        learner.last_loss = state.last_loss;
        Ok(learner)
    }
}
