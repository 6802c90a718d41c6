//! Algorithm 1 of the paper — the explore / encode / imitate loop — as one
//! function that reads top to bottom like the pseudo-code. The networks
//! enter through two small behaviour traits, so this crate stays free of
//! burn and the loop is tested with mocks.
//!
//! ```text
//! repeat:
//!   roll out ρ → new trajectories into B
//!   for n_imitation_steps: sample {τ_i} ⊂ B; step θ_im, θ_en on Σ‖π(s, E(τ_i)) − a‖²
//!   for each τ_i in the comparison set: R_i = Σ_j KL(N_i ‖ N_j); write R_i at τ_i's terminal step
//!   for n_exploration_steps: SAC update on transitions of B with the relabelled rewards
//! ```
//!
//! The reward line is Eq. 6 by default; `LoopConfig::reward` selects the
//! rest of the family (kNN diversity, the per-step prefix reward of
//! Eqs. 7–8, `crate::reward`). Explorers with an objective of their own
//! (goal- or latent-conditioned) see each new trajectory through
//! [`Explorer::collected`] and draw their own batches in
//! [`Explorer::explore_step`].

use crate::buffer::{BufferError, TrajectoryBuffer, TrajectoryId, TransitionBatch};
use crate::diversity::{RewardNormalisation, euclidean_diversity, kl_diversity, normalise_rewards};
use crate::env::Env;
use crate::gaussian::{GaussianBatch, GaussianError};
use crate::knn::{KnnError, knn_diversity};
use crate::policy::{Policy, RandomPolicy};
use crate::prefix::prefix_kl_diversity;
use crate::reward::{DiversityReward, RewardConfigError, prefix_signal, spread_terminal};
use crate::rollout::RolloutError;
use crate::schedule::{OffPolicySchedule, warmup_rollout};
use crate::seed::{Rng, Seeds};
use crate::trajectory::Trajectory;

/// The exploration policy ρ (SAC in the paper).
pub trait Explorer {
    /// The policy that collects trajectories (stochastic).
    fn policy(&mut self) -> &mut dyn Policy;
    /// One gradient step on a replay batch.
    fn update(&mut self, batch: &TransitionBatch);

    /// Told of each trajectory as it enters B, with its id (a conditioned
    /// explorer records the goal or latent it pursued). Default: nothing.
    fn collected(&mut self, id: TrajectoryId, trajectory: &Trajectory) {
        let _ = (id, trajectory);
    }

    /// An explorer with its own terminal reward computed from the current
    /// encodings (the latent explorer: how well E recovers its c) returns
    /// it here, one per `ids` (B's order); the relabelling then writes it in
    /// place of the diversity reward. Default: `None` (diversity).
    fn own_rewards(
        &mut self,
        ids: &[TrajectoryId],
        encodings: &GaussianBatch<f64>,
    ) -> Option<Vec<f64>> {
        let _ = (ids, encodings);
        None
    }

    /// The latent c each trajectory of `ids` was collected with, when the
    /// explorer asks E to learn to recover it (the latent explorer with
    /// `latent.recovery_weight > 0`, DIAYN's discriminator loss); the
    /// imitation steps then call [`Imitator::imitation_step_with_latents`].
    /// Default: `Ok(None)`. An id without a recorded c is an error.
    fn latent_targets(
        &self,
        ids: &[TrajectoryId],
    ) -> Result<Option<Vec<Vec<f32>>>, ComponentError> {
        let _ = ids;
        Ok(None)
    }

    /// What the imitation steps of this iteration learn from, when it is
    /// not B itself: a copy of B with the same ids and states whose actions
    /// are the explorer's labels (the goal explorer's `goal.labels =
    /// "mean"`: its current mean action at each of B's states, DART's
    /// clean supervisor on noisy states). Called once per iteration, before
    /// the imitation steps. Default: `Ok(None)` (B's own actions, Alg. 1).
    fn imitation_buffer(
        &mut self,
        buffer: &TrajectoryBuffer,
    ) -> Result<Option<TrajectoryBuffer>, ComponentError> {
        let _ = buffer;
        Ok(None)
    }

    /// One exploration update (Alg. 1's SAC step). The default samples
    /// `batch` transitions of B with the relabelled diversity rewards and
    /// calls [`Explorer::update`]; explorers with their own objective
    /// override it to build their own batch from B.
    fn explore_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        rng: &mut Rng,
        batch: usize,
    ) -> Result<(), BufferError> {
        let b = buffer.sample_transitions(batch, rng)?;
        self.update(&b);
        Ok(())
    }
}

/// An error from a behaviour implementation (the networks live in other crates).
pub type ComponentError = Box<dyn std::error::Error + Send + Sync>;

/// The encoder E and context policy π, trained together.
pub trait Imitator {
    /// One joint step on the trajectories `ids` of `buffer` (their own
    /// (s, a) pairs); returns the loss.
    fn imitation_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError>;
    /// [`Imitator::imitation_step`] when the explorer relabelled B for
    /// imitation ([`Explorer::imitation_buffer`]): E and π learn from
    /// `labelled`, a copy of `taken` (B as collected: the same trajectories,
    /// lengths and states, other actions). An imitator that trains baselines
    /// beside E and π trains them on `taken`'s actions at the same rows, so
    /// they learn from B as they would without labels: the labels are what
    /// the explorer offers E (a hindsight policy handed the reached ending
    /// would otherwise learn actions aimed at the goal pursued). Default: the
    /// step on `labelled` alone.
    fn labelled_imitation_step(
        &mut self,
        labelled: &TrajectoryBuffer,
        taken: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        let _ = taken;
        self.imitation_step(labelled, ids, rng)
    }
    /// [`Imitator::imitation_step`] with an extra term training E to
    /// recover `targets` (one latent per id, [`Explorer::latent_targets`]).
    /// Default: an error, so an imitator that cannot use them never
    /// silently ignores them.
    fn imitation_step_with_latents(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        targets: &[Vec<f32>],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        let _ = (buffer, ids, targets, rng);
        Err("this imitator cannot train E to recover the explorer's latents".into())
    }

    /// The posterior N(μ_τ, σ²_τ) of each trajectory (Eq. 4).
    fn encode(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<GaussianBatch<f64>, ComponentError>;

    /// Every prefix posterior of each trajectory (row j: steps 0..=j), for
    /// the per-step reward of Eqs. 7–8. Default: unsupported (an error).
    fn encode_prefixes(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<Vec<GaussianBatch<f64>>, ComponentError> {
        let _ = trajectories;
        Err("this imitator has no prefix encodings (loop.reward.kind = \"prefix_kl\")".into())
    }
}

/// Which trajectories R_i is summed over (docs/algorithm.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ComparisonSet {
    /// Every trajectory in B (the default, as the authors' code; O(N·d)).
    #[default]
    Buffer,
    /// The trajectories collected this iteration (Alg. 1 lines 12–13).
    NewTrajectories,
}

/// The loop's settings (docs/algorithm.md's decisions table).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoopConfig {
    /// Trajectories collected per iteration (authors' code: 10).
    pub trajectories_per_iteration: usize,
    /// Imitation gradient steps per iteration (10).
    pub imitation_steps: usize,
    /// Trajectories per imitation minibatch (Table 1: 20).
    pub imitation_batch: usize,
    /// Over which trajectories R_i is summed.
    pub comparison: ComparisonSet,
    /// Normalisation of R before scaling.
    pub normalisation: RewardNormalisation,
    /// Per-environment reward scale (paper App. B).
    pub reward_scale: f64,
    /// Which diversity reward (Eq. 6 by default).
    pub reward: DiversityReward,
    /// A terminal reward is spread evenly over each trajectory's last this
    /// many steps (1: the terminal step only, as the paper).
    pub reward_steps: usize,
}

impl LoopConfig {
    /// Checks the counts ([`LoopConfig::validate_counts`]) and the reward
    /// settings; `buffer_trajectories` is the most
    /// trajectories B can hold (its capacity over the horizon).
    pub fn validate(&self, buffer_trajectories: usize) -> Result<(), RewardConfigError> {
        self.validate_counts()?;
        let comparison_size = match self.comparison {
            ComparisonSet::Buffer => buffer_trajectories,
            ComparisonSet::NewTrajectories => self.trajectories_per_iteration,
        };
        self.reward
            .validate(comparison_size, self.normalisation, self.reward_steps)
    }
}

impl LoopConfig {
    /// Checks what needs no env: the counts of Alg. 1's schedule (1..=2²⁰
    /// each) and the reward scale (positive, finite: App. B's per-env
    /// factor; 0 would erase the reward, a negative one reverse it).
    pub fn validate_counts(&self) -> Result<(), RewardConfigError> {
        for (key, v) in [
            (
                "trajectories_per_iteration",
                self.trajectories_per_iteration,
            ),
            ("imitation_steps", self.imitation_steps),
            ("imitation_batch", self.imitation_batch),
        ] {
            if !(1..=1 << 20).contains(&v) {
                return Err(RewardConfigError::Invalid {
                    key,
                    why: format!("{v} must be in 1..={}", 1 << 20),
                });
            }
        }
        if !(self.reward_scale.is_finite() && self.reward_scale > 0.0) {
            return Err(RewardConfigError::Invalid {
                key: "reward_scale",
                why: format!("{} must be a positive finite number", self.reward_scale),
            });
        }
        Ok(())
    }
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            trajectories_per_iteration: 10,
            imitation_steps: 10,
            imitation_batch: 20,
            comparison: ComparisonSet::Buffer,
            normalisation: RewardNormalisation::None,
            reward_scale: 1.0,
            reward: DiversityReward::KlSum,
            reward_steps: 1,
        }
    }
}

/// Errors of an iteration.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// Collecting a trajectory failed.
    #[error(transparent)]
    Rollout(#[from] RolloutError),
    /// The buffer rejected a trajectory or a relabelling.
    #[error(transparent)]
    Buffer(#[from] BufferError),
    /// The encodings were invalid (NaN, zero variance, wrong sizes).
    #[error("encoder output: {0}")]
    Encoding(#[from] GaussianError),
    /// The imitator failed.
    #[error("imitator: {0}")]
    Imitator(ComponentError),
    /// The explorer could not say what its trajectories pursued.
    #[error("explorer: {0}")]
    Explorer(ComponentError),
    /// The kNN reward could not be computed.
    #[error("kNN reward: {0}")]
    Knn(#[from] KnnError),
    /// The reward settings are inconsistent.
    #[error(transparent)]
    RewardConfig(#[from] RewardConfigError),
    /// The imitator returned a number of encodings other than requested.
    #[error("encoder returned {found} posteriors for {expected} trajectories")]
    EncodingCount {
        /// Trajectories encoded.
        expected: usize,
        /// Posteriors returned.
        found: usize,
    },
}

/// What one iteration measured.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationReport {
    /// Environment steps collected this iteration.
    pub env_steps: usize,
    /// Mean imitation loss over this iteration's steps.
    pub imitation_loss: f64,
    /// Mean and maximum diversity reward written (after scaling).
    pub reward_mean: f64,
    /// See `reward_mean`.
    pub reward_max: f64,
    /// Wall time of each step of the iteration.
    pub times: PhaseTimes,
}

/// Wall-clock seconds spent in each step of Algorithm 1 (the iteration
/// benchmark of `docs/benchmarks.md`).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseTimes {
    /// Rolling out ρ.
    pub collect: f64,
    /// The imitation steps.
    pub imitate: f64,
    /// Encoding the comparison set and writing R_i.
    pub relabel: f64,
    /// The SAC updates.
    pub explore: f64,
}

impl PhaseTimes {
    /// Adds another iteration's times.
    pub fn add(&mut self, other: &PhaseTimes) {
        self.collect += other.collect;
        self.imitate += other.imitate;
        self.relabel += other.relabel;
        self.explore += other.explore;
    }

    /// The sum of the phases.
    pub fn total(&self) -> f64 {
        self.collect + self.imitate + self.relabel + self.explore
    }
}

/// The loop's own random streams and counters (serialisable, so a resumed
/// run continues exactly).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct LoopStreams {
    episode_seeds: Seeds,
    minibatch: Rng,
    replay: Rng,
    random_actions: Rng,
    /// Eq. 9's samples z ~ N(μ, σ²) (absent from checkpoints written before
    /// `loop.reward = {kind = "euclidean"}` existed, which never used it).
    #[serde(default)]
    diversity_noise: Option<Rng>,
    episodes: u64,
    env_steps: u64,
}

impl LoopStreams {
    /// Streams derived from the run's master seeds.
    pub fn new(seeds: &Seeds) -> Self {
        Self {
            episode_seeds: seeds.child("explore-episodes"),
            minibatch: seeds.rng("imitation-minibatch"),
            replay: seeds.rng("sac-replay"),
            random_actions: seeds.rng("random-initial-actions"),
            diversity_noise: Some(seeds.rng("diversity-noise")),
            episodes: 0,
            env_steps: 0,
        }
    }

    /// Trajectories collected so far.
    pub fn episodes(&self) -> u64 {
        self.episodes
    }

    /// The reset seed of collected episode `k` (0-based), as `collect` drew
    /// it: with the trajectory's actions it replays the episode (pictures of
    /// what B holds, issue 30).
    pub fn episode_seed(&self, k: u64) -> u64 {
        self.episode_seeds.seed(&k.to_string())
    }

    /// Environment steps collected so far.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }
}

/// One outer iteration of Algorithm 1.
pub fn iteration(
    env: &mut dyn Env,
    explorer: &mut dyn Explorer,
    imitator: &mut dyn Imitator,
    buffer: &mut TrajectoryBuffer,
    streams: &mut LoopStreams,
    config: &LoopConfig,
    schedule: &OffPolicySchedule,
) -> Result<IterationReport, LoopError> {
    let mut clock = Stopwatch::start();
    let (new_ids, env_steps) = collect(env, explorer, buffer, streams, config, schedule)?;
    let collect_s = clock.lap();
    let imitation_loss = imitate(imitator, explorer, buffer, streams, config)?;
    let imitate_s = clock.lap();
    let noise = streams
        .diversity_noise
        .get_or_insert_with(|| Seeds::new(0).rng("diversity-noise"));
    let rewards = relabel(imitator, explorer, buffer, &new_ids, config, noise)?;
    let relabel_s = clock.lap();
    explore(explorer, buffer, streams, schedule, env_steps)?;
    let explore_s = clock.lap();
    let reward_mean = rewards.iter().sum::<f64>() / rewards.len().max(1) as f64;
    let reward_max = rewards.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(IterationReport {
        env_steps,
        imitation_loss,
        reward_mean,
        reward_max,
        times: PhaseTimes {
            collect: collect_s,
            imitate: imitate_s,
            relabel: relabel_s,
            explore: explore_s,
        },
    })
}

/// Seconds between laps.
struct Stopwatch(std::time::Instant);

impl Stopwatch {
    fn start() -> Self {
        Self(std::time::Instant::now())
    }
    fn lap(&mut self) -> f64 {
        let now = std::time::Instant::now();
        let s = (now - self.0).as_secs_f64();
        self.0 = now;
        s
    }
}

/// Alg. 1: roll out ρ → new trajectories into B.
fn collect(
    env: &mut dyn Env,
    explorer: &mut dyn Explorer,
    buffer: &mut TrajectoryBuffer,
    streams: &mut LoopStreams,
    config: &LoopConfig,
    schedule: &OffPolicySchedule,
) -> Result<(Vec<TrajectoryId>, usize), LoopError> {
    let mut ids = Vec::with_capacity(config.trajectories_per_iteration);
    let mut steps = 0;
    for _ in 0..config.trajectories_per_iteration {
        let seed = streams.episode_seeds.seed(&streams.episodes.to_string());
        streams.episodes += 1;
        let mut random = RandomPolicy::new(streams.random_actions.clone());
        let episode = warmup_rollout(
            env,
            explorer.policy(),
            &mut random,
            schedule,
            streams.env_steps,
            seed,
            None,
        )?;
        streams.random_actions = random.rng().clone();
        streams.env_steps += episode.trajectory.len() as u64;
        steps += episode.trajectory.len();
        let id = buffer.push(episode.trajectory)?;
        if let Some(t) = buffer.get(id) {
            explorer.collected(id, t);
        }
        ids.push(id);
    }
    Ok((ids, steps))
}

/// z_i = μ_i + σ_i ε_i for every Gaussian of `encodings`, row-major (Eq. 9).
fn sample_points(encodings: &GaussianBatch<f64>, noise: &mut Rng) -> Vec<f64> {
    encodings
        .means()
        .iter()
        .zip(encodings.vars())
        .map(|(m, v)| m + v.sqrt() * crate::seed::standard_normal(noise))
        .collect()
}

/// Alg. 1 lines 5–10: imitation steps on minibatches of B.
/// The explorer is asked only for the latents its trajectories pursued (the
/// DIAYN term of the latent explorer, off by default) and for its action
/// labels ([`Explorer::imitation_buffer`], off by default).
fn imitate(
    imitator: &mut dyn Imitator,
    explorer: &mut dyn Explorer,
    buffer: &TrajectoryBuffer,
    streams: &mut LoopStreams,
    config: &LoopConfig,
) -> Result<f64, LoopError> {
    let taken = buffer;
    let labelled = explorer
        .imitation_buffer(taken)
        .map_err(LoopError::Explorer)?;
    let buffer = labelled.as_ref().unwrap_or(taken);
    let mut total = 0.0;
    for _ in 0..config.imitation_steps {
        let ids = buffer.sample_ids(config.imitation_batch, &mut streams.minibatch)?;
        let rng = &mut streams.minibatch;
        total += match explorer.latent_targets(&ids).map_err(LoopError::Explorer)? {
            None if labelled.is_some() => {
                imitator.labelled_imitation_step(buffer, taken, &ids, rng)
            }
            None => imitator.imitation_step(buffer, &ids, rng),
            Some(targets) => imitator.imitation_step_with_latents(buffer, &ids, &targets, rng),
        }
        .map_err(LoopError::Imitator)?;
    }
    Ok(total / config.imitation_steps.max(1) as f64)
}

/// Eq. 6: R_i = Σ_j KL(N_i ‖ N_j) over the comparison set (or the kNN or
/// prefix form, `config.reward`), recomputed with the current encoder for
/// every trajectory of B (relabelling), normalised, scaled and written at
/// each trajectory's terminal transition (or its last `reward_steps`, or
/// every step for the prefix form). Returns each trajectory's total.
fn relabel(
    imitator: &mut dyn Imitator,
    explorer: &mut dyn Explorer,
    buffer: &mut TrajectoryBuffer,
    new_ids: &[TrajectoryId],
    config: &LoopConfig,
    noise: &mut Rng,
) -> Result<Vec<f64>, LoopError> {
    let ids: Vec<TrajectoryId> = buffer.iter().map(|(id, _)| id).collect();
    let all: Vec<&Trajectory> = buffer.iter().map(|(_, t)| t).collect();
    let lens: Vec<usize> = all.iter().map(|t| t.len()).collect();
    // The comparison set, as indices into B's order.
    let comparison: Vec<usize> = match config.comparison {
        ComparisonSet::Buffer => (0..ids.len()).collect(),
        ComparisonSet::NewTrajectories => (0..ids.len())
            .filter(|i| new_ids.contains(&ids[*i]))
            .collect(),
    };
    let (totals, per_step) = match config.reward {
        DiversityReward::PrefixKl { signal } => {
            let prefixes = imitator
                .encode_prefixes(&all)
                .map_err(LoopError::Imitator)?;
            if prefixes.len() != all.len() {
                return Err(LoopError::EncodingCount {
                    expected: all.len(),
                    found: prefixes.len(),
                });
            }
            let levels = prefix_kl_diversity(&prefixes, &comparison)?;
            let finals: Vec<f64> = levels
                .iter()
                .map(|l| l.last().copied().unwrap_or(0.0))
                .collect();
            // Rank is not affine (rejected by `LoopConfig::validate`; a typed
            // error here for callers that skipped it).
            let (a, b) =
                config
                    .normalisation
                    .affine(&finals)
                    .ok_or(RewardConfigError::Invalid {
                        key: "normalisation",
                        why: "rank cannot be applied to per-step prefix rewards".into(),
                    })?;
            let (a, b) = (a * config.reward_scale, b * config.reward_scale);
            let steps: Vec<Vec<f32>> = levels
                .iter()
                .map(|l| prefix_signal(l, signal, a, b))
                .collect();
            (finals.iter().map(|r| a * r + b).collect::<Vec<_>>(), steps)
        }
        DiversityReward::KlSum | DiversityReward::Knn { .. } | DiversityReward::Euclidean => {
            let encodings = imitator.encode(&all).map_err(LoopError::Imitator)?;
            if encodings.len() != all.len() {
                return Err(LoopError::EncodingCount {
                    expected: all.len(),
                    found: encodings.len(),
                });
            }
            // The comparison set is all of B by default: then it is the
            // encodings themselves (no copy, and Eq. 6 shares one pass).
            let subset;
            let reference = if comparison.iter().copied().eq(0..all.len()) {
                &encodings
            } else {
                let rows: Vec<_> = comparison.iter().map(|&i| encodings.get(i)).collect();
                subset = GaussianBatch::from_gaussians(&rows)?;
                &subset
            };
            let own = explorer.own_rewards(&ids, &encodings);
            let mut totals = match config.reward {
                _ if own.is_some() => own.unwrap_or_default(),
                DiversityReward::Knn { k, distance } => {
                    let self_index: Vec<Option<usize>> = (0..all.len())
                        .map(|i| comparison.iter().position(|c| *c == i))
                        .collect();
                    // While the comparison set is small (first iterations), every other member.
                    let k = k.min(reference.len().saturating_sub(1));
                    if k == 0 {
                        vec![0.0; all.len()]
                    } else {
                        knn_diversity(&encodings, reference, &self_index, k, distance)?
                    }
                }
                DiversityReward::Euclidean => {
                    let z = sample_points(&encodings, noise);
                    let d = encodings.dim();
                    let picked: Vec<f64> = comparison
                        .iter()
                        .flat_map(|&i| z[i * d..(i + 1) * d].iter().copied())
                        .collect();
                    euclidean_diversity(&z, &picked, d)?
                }
                _ => kl_diversity(&encodings, reference)?,
            };
            normalise_rewards(&mut totals, config.normalisation, config.reward_scale);
            let steps: Vec<Vec<f32>> = totals
                .iter()
                .zip(&lens)
                .map(|(r, len)| spread_terminal(*r, *len, config.reward_steps))
                .collect();
            (totals, steps)
        }
    };
    for (id, rewards) in ids.iter().zip(per_step) {
        buffer.set_rewards(*id, rewards)?;
    }
    Ok(totals)
}

/// Alg. 1: SAC updates on B with the relabelled rewards, one per env step.
fn explore(
    explorer: &mut dyn Explorer,
    buffer: &TrajectoryBuffer,
    streams: &mut LoopStreams,
    schedule: &OffPolicySchedule,
    env_steps: usize,
) -> Result<(), LoopError> {
    schedule.train(env_steps, |batch| {
        explorer.explore_step(buffer, &mut streams.replay, batch)
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{Backend, EnvError, EnvSpec, EpisodeClock, Metric, StepOutcome};
    use crate::policy::RandomPolicy;
    use crate::task::Task;
    use std::cell::RefCell;
    use std::rc::Rc;

    /// Table 1's schedule (SAC's defaults; core declares none).
    fn table1() -> OffPolicySchedule {
        OffPolicySchedule {
            random_steps: 200,
            updates_per_step: 1,
            batch_size: 64,
        }
    }

    type Log = Rc<RefCell<Vec<&'static str>>>;

    /// x ← x + 0.1 a on a line, T = 5.
    struct Line {
        spec: EnvSpec,
        clock: EpisodeClock,
        x: f32,
    }

    impl Line {
        fn new() -> Self {
            Self {
                spec: EnvSpec {
                    id: "line".into(),
                    version: 1,
                    backend: Backend::Analytic,
                    obs_dim: 1,
                    act_dim: 1,
                    horizon: 5,
                    dt: 0.1,
                    metric: Metric::FinalReward,
                    num_tasks: 1,
                    obs_low: vec![-10.0],
                    obs_high: vec![10.0],
                    goal_space: vec![0],
                    goal_reference: vec![],
                    task_entries: vec![],
                    goal_low: vec![],
                    goal_high: vec![],
                    forward_velocity: None,
                },
                clock: EpisodeClock::default(),
                x: 0.0,
            }
        }
    }

    impl Env for Line {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, seed: u64, task: Option<Task>) -> Result<Vec<f32>, EnvError> {
            self.spec.require_empty_task(task)?;
            self.x = (seed % 7) as f32 * 0.1;
            self.clock.start();
            Ok(vec![self.x])
        }
        fn task(&self) -> Task {
            Task::Empty
        }
        fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
            let a = self.clock.begin_step(&self.spec, action)?;
            self.x += 0.1 * a[0];
            let truncated = self.clock.tick(&self.spec, false);
            Ok(StepOutcome {
                obs: vec![self.x],
                reward: -1.0,
                terminated: false,
                truncated,
                parts: vec![],
            })
        }
    }

    struct MockExplorer {
        policy: LoggingPolicy,
        log: Log,
        terminal_rewards_seen: usize,
        other_rewards_nonzero: usize,
        /// Label every action [`LABEL`] in an imitation buffer of its own.
        labels: bool,
    }

    /// The mock explorer's imitation label (no random action is exactly it).
    const LABEL: f32 = 0.125;

    struct LoggingPolicy {
        inner: RandomPolicy,
        log: Log,
    }

    impl Policy for LoggingPolicy {
        fn act(&mut self, obs: &[f32], action: &mut [f32]) {
            self.log.borrow_mut().push("act");
            self.inner.act(obs, action);
        }
    }

    impl Explorer for MockExplorer {
        fn policy(&mut self) -> &mut dyn Policy {
            &mut self.policy
        }
        fn imitation_buffer(
            &mut self,
            buffer: &TrajectoryBuffer,
        ) -> Result<Option<TrajectoryBuffer>, ComponentError> {
            if !self.labels {
                return Ok(None);
            }
            self.log.borrow_mut().push("label");
            let mut labelled = buffer.clone();
            for (id, t) in buffer.iter() {
                labelled.set_actions(id, vec![LABEL; t.actions().len()])?;
            }
            Ok(Some(labelled))
        }
        fn update(&mut self, batch: &TransitionBatch) {
            self.log.borrow_mut().push("update");
            for r in &batch.rewards {
                // The env's own reward (−1) must have been replaced.
                if *r > 0.0 {
                    self.terminal_rewards_seen += 1;
                } else if *r != 0.0 {
                    self.other_rewards_nonzero += 1;
                }
            }
        }
    }

    struct MockImitator {
        log: Log,
    }

    impl Imitator for MockImitator {
        fn imitation_step(
            &mut self,
            buffer: &TrajectoryBuffer,
            ids: &[TrajectoryId],
            _rng: &mut Rng,
        ) -> Result<f64, ComponentError> {
            self.log.borrow_mut().push("imitate");
            assert!(ids.iter().all(|id| buffer.get(*id).is_some()));
            let labelled = ids
                .iter()
                .filter_map(|id| buffer.get(*id))
                .all(|t| t.actions().iter().all(|a| *a == LABEL));
            if labelled {
                self.log.borrow_mut().push("labelled");
            }
            Ok(1.0)
        }
        fn labelled_imitation_step(
            &mut self,
            labelled: &TrajectoryBuffer,
            taken: &TrajectoryBuffer,
            ids: &[TrajectoryId],
            rng: &mut Rng,
        ) -> Result<f64, ComponentError> {
            // Where baselines would learn: B's own actions, same trajectories.
            let collected = ids
                .iter()
                .filter_map(|id| taken.get(*id))
                .all(|t| t.actions().iter().all(|a| *a != LABEL));
            if collected && ids.iter().all(|id| taken.get(*id).is_some()) {
                self.log.borrow_mut().push("taken");
            }
            self.imitation_step(labelled, ids, rng)
        }
        fn encode(
            &mut self,
            trajectories: &[&Trajectory],
        ) -> Result<GaussianBatch<f64>, ComponentError> {
            self.log.borrow_mut().push("encode");
            // Posterior mean = the trajectory's final position: distinct trajectories.
            let mean = trajectories
                .iter()
                .map(|t| f64::from(t.obs(t.len())[0]))
                .collect();
            Ok(GaussianBatch::new(1, mean, vec![0.1; trajectories.len()])?)
        }
        fn encode_prefixes(
            &mut self,
            trajectories: &[&Trajectory],
        ) -> Result<Vec<GaussianBatch<f64>>, ComponentError> {
            self.log.borrow_mut().push("encode");
            // Prefix j's mean = the position after step j.
            trajectories
                .iter()
                .map(|t| {
                    let mean: Vec<f64> = (1..=t.len()).map(|k| f64::from(t.obs(k)[0])).collect();
                    let var = vec![0.1; mean.len()];
                    Ok(GaussianBatch::new(1, mean, var)?)
                })
                .collect()
        }
    }

    fn run(
        config: &LoopConfig,
    ) -> (
        Vec<&'static str>,
        MockExplorer,
        TrajectoryBuffer,
        IterationReport,
    ) {
        run_with(config, &table1())
    }

    fn run_with(
        config: &LoopConfig,
        schedule: &OffPolicySchedule,
    ) -> (
        Vec<&'static str>,
        MockExplorer,
        TrajectoryBuffer,
        IterationReport,
    ) {
        run_labelled(config, schedule, false)
    }

    fn run_labelled(
        config: &LoopConfig,
        schedule: &OffPolicySchedule,
        labels: bool,
    ) -> (
        Vec<&'static str>,
        MockExplorer,
        TrajectoryBuffer,
        IterationReport,
    ) {
        let log: Log = Rc::default();
        let seeds = Seeds::new(1);
        let mut explorer = MockExplorer {
            policy: LoggingPolicy {
                inner: RandomPolicy::new(seeds.rng("actions")),
                log: log.clone(),
            },
            log: log.clone(),
            terminal_rewards_seen: 0,
            other_rewards_nonzero: 0,
            labels,
        };
        let mut imitator = MockImitator { log: log.clone() };
        let mut buffer = TrajectoryBuffer::new(1_000);
        let mut streams = LoopStreams::new(&seeds);
        let mut env = Line::new();
        let report = iteration(
            &mut env,
            &mut explorer,
            &mut imitator,
            &mut buffer,
            &mut streams,
            config,
            schedule,
        )
        .expect("iteration");
        let calls = log.borrow().clone();
        (calls, explorer, buffer, report)
    }

    #[test]
    fn loop_counts_and_reward_scale_are_checked_without_an_env() {
        assert!(LoopConfig::default().validate_counts().is_ok());
        for (bad, key) in [
            (
                LoopConfig {
                    trajectories_per_iteration: 0,
                    ..LoopConfig::default()
                },
                "loop.trajectories_per_iteration",
            ),
            (
                LoopConfig {
                    imitation_steps: (1 << 20) + 1,
                    ..LoopConfig::default()
                },
                "loop.imitation_steps",
            ),
            (
                LoopConfig {
                    imitation_batch: 0,
                    ..LoopConfig::default()
                },
                "loop.imitation_batch",
            ),
            (
                LoopConfig {
                    reward_scale: -1.0,
                    ..LoopConfig::default()
                },
                "loop.reward_scale",
            ),
            (
                LoopConfig {
                    reward_scale: f64::NAN,
                    ..LoopConfig::default()
                },
                "loop.reward_scale",
            ),
        ] {
            let e = bad.validate_counts().expect_err(key).to_string();
            assert!(e.starts_with(key), "{e}");
            // `validate` (with the buffer's size) includes them.
            assert!(bad.validate(1000).is_err(), "{key}");
        }
    }

    #[test]
    fn the_loop_runs_algorithm_1_in_order() {
        let config = LoopConfig {
            trajectories_per_iteration: 4,
            imitation_steps: 3,
            ..LoopConfig::default()
        };
        let schedule = OffPolicySchedule {
            batch_size: 8,
            random_steps: 0,
            ..table1()
        };
        let (calls, _, buffer, report) = run_with(&config, &schedule);
        let mut phases: Vec<&str> = calls.clone();
        phases.dedup();
        assert_eq!(phases, ["act", "imitate", "encode", "update"]);
        assert_eq!(calls.iter().filter(|c| **c == "act").count(), 4 * 5);
        assert_eq!(calls.iter().filter(|c| **c == "imitate").count(), 3);
        assert_eq!(calls.iter().filter(|c| **c == "encode").count(), 1);
        // One SAC update per environment step collected.
        assert_eq!(
            calls.iter().filter(|c| **c == "update").count(),
            report.env_steps
        );
        assert_eq!(report.env_steps, 20);
        assert_eq!(buffer.len(), 4);
    }

    /// An explorer's imitation buffer is asked for once per iteration,
    /// before the imitation steps, and every step learns from it; B keeps
    /// the actions taken. Without one, the steps learn from B.
    #[test]
    fn the_imitation_steps_learn_from_the_explorers_labels_when_it_has_them() {
        let config = LoopConfig {
            imitation_steps: 3,
            ..LoopConfig::default()
        };
        for labels in [false, true] {
            let (calls, _, buffer, _) = run_labelled(&config, &table1(), labels);
            let count = |what: &str| calls.iter().filter(|c| **c == what).count();
            assert_eq!(count("imitate"), 3);
            assert_eq!(count("label"), usize::from(labels));
            assert_eq!(count("labelled"), if labels { 3 } else { 0 });
            assert_eq!(count("taken"), if labels { 3 } else { 0 });
            if labels {
                let first = calls.iter().position(|c| *c == "imitate");
                assert!(calls.iter().position(|c| *c == "label") < first);
            }
            let taken = buffer.iter().flat_map(|(_, t)| t.actions().to_vec());
            assert!(taken.into_iter().all(|a| a != LABEL), "B keeps its actions");
        }
    }

    #[test]
    fn terminal_diversity_rewards_reach_the_sac_batches() {
        let config = LoopConfig {
            trajectories_per_iteration: 6,
            ..LoopConfig::default()
        };
        let schedule = OffPolicySchedule {
            batch_size: 16,
            ..table1()
        };
        let (_, explorer, buffer, report) = run_with(&config, &schedule);
        // Each trajectory's rewards are 0 except its last, which is R_i ≥ 0.
        for (_, t) in buffer.iter() {
            let r = t.rewards();
            assert!(r[..r.len() - 1].iter().all(|x| *x == 0.0));
            assert!(r[r.len() - 1] >= 0.0);
        }
        assert!(report.reward_max > 0.0);
        assert!(
            explorer.terminal_rewards_seen > 0,
            "no terminal reward in any SAC batch"
        );
        assert_eq!(
            explorer.other_rewards_nonzero, 0,
            "the env's reward leaked into SAC"
        );
    }

    #[test]
    fn rewards_follow_the_comparison_set_and_scale() {
        let base = LoopConfig {
            trajectories_per_iteration: 5,
            ..LoopConfig::default()
        };
        let scaled = LoopConfig {
            reward_scale: 3.0,
            ..base.clone()
        };
        let (_, _, _, a) = run(&base);
        let (_, _, _, b) = run(&scaled);
        assert!((b.reward_mean - 3.0 * a.reward_mean).abs() < 1e-9 * a.reward_mean.abs().max(1.0));
        let new_only = LoopConfig {
            comparison: ComparisonSet::NewTrajectories,
            ..base
        };
        // On the first iteration every trajectory is new: same rewards.
        let (_, _, _, c) = run(&new_only);
        assert!((c.reward_mean - a.reward_mean).abs() < 1e-9);
    }

    #[test]
    fn the_reward_family_writes_where_it_says() {
        let base = LoopConfig {
            trajectories_per_iteration: 6,
            ..LoopConfig::default()
        };
        let run = |c: &LoopConfig| {
            let schedule = OffPolicySchedule {
                random_steps: 0,
                ..table1()
            };
            run_with(c, &schedule)
        };
        // Spread over the last 2 steps: equal halves, the total unchanged.
        let spread = LoopConfig {
            reward_steps: 2,
            ..base.clone()
        };
        let (_, _, b1, r1) = run(&base);
        let (_, _, b2, r2) = run(&spread);
        assert_eq!(r1.reward_mean, r2.reward_mean);
        for ((_, t1), (_, t2)) in b1.iter().zip(b2.iter()) {
            let (x, y) = (t1.rewards(), t2.rewards());
            assert_eq!(y[3], y[4]);
            assert!((y[3] + y[4] - x[4]).abs() < 1e-5 * x[4].abs().max(1.0));
            assert!(y[..3].iter().all(|r| *r == 0.0));
        }
        // Prefix KL: rewards before the terminal step, increments summing
        // to each trajectory's total.
        let prefix = LoopConfig {
            reward: DiversityReward::PrefixKl {
                signal: crate::reward::PrefixSignal::Increment,
            },
            ..base.clone()
        };
        let (_, _, b3, r3) = run(&prefix);
        let mut early = 0;
        let mut totals = vec![];
        for (_, t) in b3.iter() {
            early += t.rewards()[..4].iter().filter(|r| **r != 0.0).count();
            totals.push(t.rewards().iter().map(|r| f64::from(*r)).sum::<f64>());
        }
        assert!(early > 0, "prefix rewards only at the end");
        let mean = totals.iter().sum::<f64>() / totals.len() as f64;
        assert!((mean - r3.reward_mean).abs() < 1e-4 * mean.abs().max(1.0));
        // kNN: finite, non-negative, at the terminal step (k clipped to 5
        // while B holds 6 trajectories).
        let knn = LoopConfig {
            reward: DiversityReward::Knn {
                k: 12,
                distance: crate::knn::KnnDistance::Euclidean,
            },
            ..base
        };
        let (_, _, b4, r4) = run(&knn);
        assert!(r4.reward_max > 0.0 && r4.reward_max.is_finite());
        for (_, t) in b4.iter() {
            assert!(t.rewards()[..4].iter().all(|r| *r == 0.0));
        }
        // Eq. 9: Σ_j ‖z_i − z_j‖² of sampled points: non-negative, at the
        // terminal step.
        let euclid = LoopConfig {
            reward: DiversityReward::Euclidean,
            normalisation: RewardNormalisation::None,
            ..knn
        };
        let (_, _, b5, r5) = run(&euclid);
        assert!(r5.reward_max > 0.0 && r5.reward_max.is_finite());
        for (_, t) in b5.iter() {
            assert!(t.rewards()[..4].iter().all(|r| *r == 0.0));
            assert!(t.rewards()[4] >= 0.0);
        }
    }

    /// Eq. 9's points: z = μ + σ ε with ε from the given stream, so the
    /// same stream gives the same points and their spread matches σ².
    #[test]
    fn eq9_samples_each_posterior_with_its_own_standard_deviation() {
        let n = 4000;
        let mean: Vec<f64> = (0..n).flat_map(|_| [1.0, -2.0]).collect();
        let var: Vec<f64> = (0..n).flat_map(|_| [0.25, 4.0]).collect();
        let b = GaussianBatch::new(2, mean, var).expect("batch");
        let z = sample_points(&b, &mut Seeds::new(1).rng("z"));
        assert_eq!(z, sample_points(&b, &mut Seeds::new(1).rng("z")));
        for (k, (m, v)) in [(1.0, 0.25), (-2.0, 4.0)].into_iter().enumerate() {
            let xs: Vec<f64> = z.iter().skip(k).step_by(2).copied().collect();
            let mu = xs.iter().sum::<f64>() / n as f64;
            let s2 = xs.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / n as f64;
            assert!((mu - m).abs() < 0.1, "mean {mu} vs {m}");
            assert!((s2 / v - 1.0).abs() < 0.1, "variance {s2} vs {v}");
        }
    }

    #[test]
    fn the_first_random_steps_use_uniform_actions_not_the_explorer() {
        let config = LoopConfig {
            trajectories_per_iteration: 4,
            ..LoopConfig::default()
        };
        let schedule = OffPolicySchedule {
            random_steps: 7,
            ..table1()
        };
        let (calls, _, buffer, _) = run_with(&config, &schedule);
        // 20 steps collected, the first 7 random: ρ acted 13 times.
        assert_eq!(calls.iter().filter(|c| **c == "act").count(), 13);
        assert_eq!(buffer.transitions(), 20);
    }
}
