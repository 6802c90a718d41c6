//! SAC on an env's true reward: the paper's RL baseline, and how experts
//! without a script (Hopper) are trained.
//!
//! Collection and training alternate per episode: an episode of T steps is
//! collected (uniform random actions for the first `random_steps` env
//! steps), pushed into the replay buffer, then `T × updates_per_step`
//! updates are made — one gradient step per environment step (Table 1),
//! scheduled at episode ends so the buffer holds whole trajectories whose
//! rewards can be relabelled (docs/algorithm.md).

use crate::checkpoint::{CheckpointError, read_json, write_dir_atomically, write_json};
use crate::sac::Sac;
use crate::stats::UpdateStats;
use onedemo_core::buffer::{BufferError, TrajectoryBuffer};
use onedemo_core::env::Env;
use onedemo_core::policy::{Policy, RandomPolicy};
use onedemo_core::rollout::{RolloutError, rollout};
use onedemo_core::schedule::warmup_rollout;
use onedemo_core::seed::{Rng, Seeds};
use onedemo_core::task::Task;

/// Errors of a training run.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The env rejected a reset or an action.
    #[error(transparent)]
    Rollout(#[from] RolloutError),
    /// The replay buffer rejected a trajectory.
    #[error(transparent)]
    Buffer(#[from] BufferError),
}

/// SAC as a [`Policy`]: stochastic or deterministic.
pub struct SacPolicy<'a> {
    /// The agent.
    pub sac: &'a mut Sac,
    /// Use tanh(μ) (evaluation) instead of sampling.
    pub deterministic: bool,
}

impl Policy for SacPolicy<'_> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        action.copy_from_slice(&self.sac.act(obs, self.deterministic));
    }
}

/// Progress after an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeReport {
    /// Environment steps so far.
    pub env_steps: usize,
    /// Episodes so far.
    pub episodes: usize,
    /// The episode's return under the true reward.
    pub episode_return: f64,
    /// The last update's statistics (None before learning starts).
    pub last_update: Option<UpdateStats>,
}

/// The RL loop on one env.
pub struct RlTrainer {
    /// The agent.
    pub sac: Sac,
    buffer: TrajectoryBuffer,
    random: RandomPolicy,
    batch_rng: Rng,
    seeds: Seeds,
    env_steps: usize,
    episodes: usize,
    task: Option<Task>,
}

/// The trainer's scalar state in a checkpoint.
#[derive(serde::Serialize, serde::Deserialize)]
struct TrainerState {
    random_rng: Rng,
    batch_rng: Rng,
    seeds: Seeds,
    env_steps: usize,
    episodes: usize,
    task: Option<Task>,
}

impl RlTrainer {
    /// A trainer for `env` with `sac`'s config; all randomness from `seeds`.
    pub fn new(sac: Sac, seeds: Seeds) -> Self {
        let capacity = sac.config().buffer_capacity;
        Self {
            sac,
            buffer: TrajectoryBuffer::new(capacity),
            random: RandomPolicy::new(seeds.rng("random-actions")),
            batch_rng: seeds.rng("replay"),
            seeds,
            env_steps: 0,
            episodes: 0,
            task: None,
        }
    }

    /// Trains and evaluates on one fixed task (e.g. one goal of
    /// point-multi-goal, whose goal index the observation does not show).
    pub fn with_task(mut self, task: Option<Task>) -> Self {
        self.task = task;
        self
    }

    /// Episodes so far.
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// Saves the whole training state (agent, optimizers, replay buffer,
    /// generators, counters) into `dir`. Between episodes, so a resumed run
    /// continues exactly as if uninterrupted. The previous checkpoint in
    /// `dir` stays intact until the new one is complete.
    pub fn save(&self, dir: &std::path::Path) -> Result<(), CheckpointError> {
        write_dir_atomically(dir, |tmp| self.save_into(tmp))
    }

    /// Writes the training state into the (new, empty) directory `dir`, not
    /// atomically: for a caller that adds its own files to one checkpoint
    /// inside [`write_dir_atomically`].
    pub fn save_into(&self, dir: &std::path::Path) -> Result<(), CheckpointError> {
        self.sac.save(&dir.join("sac"))?;
        write_json(&dir.join("buffer.json"), &self.buffer.snapshot())?;
        let state = TrainerState {
            random_rng: self.random.rng().clone(),
            batch_rng: self.batch_rng.clone(),
            seeds: self.seeds,
            env_steps: self.env_steps,
            episodes: self.episodes,
            task: self.task,
        };
        write_json(&dir.join("trainer.json"), &state)
    }

    /// Restores a trainer saved by [`RlTrainer::save`].
    /// A save interrupted between its renames is found under its `.old`
    /// name; every file is checked against the checkpoint's manifest.
    pub fn load(dir: &std::path::Path) -> Result<Self, CheckpointError> {
        let dir = &crate::checkpoint::open_checkpoint(dir)?;
        let sac = Sac::load(&dir.join("sac"))?;
        let snapshot = read_json(&dir.join("buffer.json"))?;
        let buffer = TrajectoryBuffer::restore(snapshot).map_err(|e| CheckpointError::Buffer {
            path: dir.join("buffer.json"),
            what: e.to_string(),
        })?;
        let s: TrainerState = read_json(&dir.join("trainer.json"))?;
        Ok(Self {
            sac,
            buffer,
            random: RandomPolicy::new(s.random_rng),
            batch_rng: s.batch_rng,
            seeds: s.seeds,
            env_steps: s.env_steps,
            episodes: s.episodes,
            task: s.task,
        })
    }

    /// Environment steps so far.
    pub fn env_steps(&self) -> usize {
        self.env_steps
    }

    /// The training env's reset seed for episode `i` (its own stream).
    pub fn episode_seed(&self, i: usize) -> u64 {
        self.seeds.child("train-episodes").seed(&i.to_string())
    }

    /// Collects one episode, stores it, and runs its updates.
    pub fn episode(&mut self, env: &mut dyn Env) -> Result<EpisodeReport, TrainError> {
        let schedule = self.sac.config().schedule();
        let seed = self.episode_seed(self.episodes);
        let mut sac = SacPolicy {
            sac: &mut self.sac,
            deterministic: false,
        };
        let ep = warmup_rollout(
            env,
            &mut sac,
            &mut self.random,
            &schedule,
            self.env_steps as u64,
            seed,
            self.task,
        )?;
        let len = ep.trajectory.len();
        let episode_return = ep.trajectory.rewards().iter().map(|r| f64::from(*r)).sum();
        self.buffer.push(ep.trajectory)?;
        self.env_steps += len;
        self.episodes += 1;
        let mut last_update = None;
        if self.env_steps >= schedule.random_steps
            && self.buffer.transitions() >= schedule.batch_size
        {
            let (buffer, rng, sac) = (&self.buffer, &mut self.batch_rng, &mut self.sac);
            schedule.train(len, |size| {
                let batch = buffer.sample_transitions(size, rng)?;
                last_update = Some(sac.update(&batch));
                Ok::<(), TrainError>(())
            })?;
        }
        Ok(EpisodeReport {
            env_steps: self.env_steps,
            episodes: self.episodes,
            episode_return,
            last_update,
        })
    }

    /// Mean deterministic score (the env's metric) over `episodes` episodes
    /// reset with `seeds` (keep them apart from training seeds).
    pub fn evaluate(&mut self, env: &mut dyn Env, seeds: &[u64]) -> Result<f64, TrainError> {
        let metric = env.spec().metric;
        let mut total = 0.0;
        for &seed in seeds {
            let mut policy = SacPolicy {
                sac: &mut self.sac,
                deterministic: true,
            };
            total += rollout(env, &mut policy, seed, self.task)?
                .trajectory
                .score(metric);
        }
        Ok(total / seeds.len().max(1) as f64)
    }
}
