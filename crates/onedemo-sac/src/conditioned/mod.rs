//! Explorers built on SAC whose input is more than the observation:
//!
//! * **time fraction** — t/T appended to the explorer's input only (π and E
//!   never see it). The paper's reward is given once, at the end of the
//!   whole trajectory, so it is not Markov in s alone; with t/T it is
//!   Markov in (s, t/T).
//! * **goal-conditioned coverage** (`explorer = "goal_sac"`) — the learned
//!   counterpart of the scripted random-target control of docs/results.md.
//!   Each episode pursues a goal g in the env's declared goal space
//!   ([`EnvSpec::goal_space`]), drawn from the final states B's
//!   trajectories reached, skewed toward rarely reached ones; SAC is rewarded
//!   for being near g, with hindsight relabelling. No task or demonstration
//!   enters: only which observation entries say where the agent is.
//!
//! ## The goal explorer's formulas (docs/algorithm.md § goal_sac)
//! * Goal space: φ(s) = s[goal_space]; D = ‖high − low‖ the diagonal of its
//!   declared box (so distances are dimensionless). With `relative`,
//!   φ(s) = s[goal_space] − s[goal_reference] (the env's declared moving
//!   reference, e.g. point-chase's target), its box [low_g − high_r,
//!   high_g − low_r].
//! * Goal proposal (`proposal`): `buffer` (the default) — Skew-Fit (Pong
//!   et al. 2020) / MEGA (Pitis et al. 2020), below; `box` — g uniform in
//!   the declared goal box; `mixture` — the box with probability
//!   `box_fraction`, else the buffer rule. Drawn only from B's own endings,
//!   proposals can feed on themselves: on sawyer-reach they drift into the
//!   workspace's ceiling, where the clipped hand piles up and nothing ever
//!   proposes lower (issue 31); the box keeps proposing the whole space.
//!   The buffer rule: candidates are the final achieved goals φ(s_T) of B's trajectories;
//!   each gets weight p_i ∝ (ρ̂(g_i) + ε)^α with the Gaussian kernel density
//!   ρ̂(g_i) = mean_j exp(−‖g_i − g_j‖² / 2h²), h = `bandwidth`·D,
//!   ε = 1e-6, α = `skew` (−1 by default: MEGA-like, toward the frontier;
//!   0: uniform over B's endings). B empty (the first episode): g = φ(s_0).
//! * Reward of transition s_k → s_{k+1} with action a_k for goal g:
//!   r = 1 − ‖φ(s_{k+1}) − g‖ / D − c·mean_i a_{k,i}², at every step, with
//!   c = `action_cost` (0 by default). The control cost asks for the calm,
//!   decaying actions of a controller that stops at its goal rather than
//!   SAC's saturated bang-bang, whose (s, a) pairs look unlike a demo's.
//!   With `smoothness_cost` c₂ the reward also loses c₂·mean_i (a_{k,i} −
//!   a_{k−1,i})² (k ≥ 1): a jerk penalty against step-to-step jitter.
//! * Acting: a sample of SAC's policy, or its mean tanh(μ) with
//!   `deterministic = true` (exploration then comes from the goals alone;
//!   SAC's sampling noise is the largest part of its action jitter); with
//!   `mean_once_reached`, a sample until ‖φ(s) − g‖ / D ≤ 0.05 (the sparse
//!   reward's tolerance) is first met in the episode, the mean from then on
//!   (the expert's hold at its goal). Its return is largest for
//!   reaching g early and staying there — "go somewhere and stop", the
//!   behaviour a demonstration of a reaching task shows. It is positive
//!   inside the box, so a terminating env never rewards falling.
//! * Hindsight (HER "future", Andrychowicz et al. 2017): with probability
//!   `relabel_probability` a replayed transition's goal is replaced by
//!   φ(s_k') for k' uniform in k+1..=T of the same trajectory.
//! * Input: [s, g] (and t/T when `time_fraction`); with
//!   `hide_task_entries`, s without the env's declared task entries
//!   ([`EnvSpec::task_entries`]: sawyer's goal and hand − goal, which change
//!   every episode and say nothing of where ρ's own goal is).
//! * Competence (issue 31 § 1): for each episode ρ acted in, the distance
//!   from its ending to the goal it pursued, ÷ D ([`ConditionedSac::goal_misses`]);
//!   and [`ConditionedSac::reach_goals`] runs evaluation episodes toward
//!   given goals (not added to B) with the mean action.
//!
//! * **latent-conditioned** (`explorer = "latent_sac"`) — DIAYN (Eysenbach
//!   et al. 2019) with the encoder E as the discriminator: ρ(s, c) with c
//!   drawn once per episode, from N(0, I) or from the posterior means of
//!   B's trajectories (`latent.source`), and rewarded at the trajectory's end
//!   by how well E recovers c from what ρ did:
//!   R = log N(c; μ_τ, σ²_τ + σ²_min)
//!   = −½ Σ_k [ (c_k − μ_{τ,k})² / (σ²_{τ,k} + σ²_min) + ln 2π(σ²_{τ,k} + σ²_min) ],
//!   recomputed with the current E for all of B at every relabelling (as
//!   Eq. 6 is). σ²_min = `latent.var_floor`: the posterior variance shrinks
//!   ~1/T, and without a floor R would be dominated by the ln σ² term and
//!   explode for confident posteriors. E trains only through the imitation
//!   loss, so "what E can tell apart" and "what ρ does" are pushed to agree.
//!   Input: [s, c] (and t/T).

mod inputs;
mod settings;

pub use inputs::{ConditionedInputs, GoalSpace, LatentSpace};
pub use settings::{
    GoalConfig, GoalProposal, GoalReward, ImitationLabels, InputScaling, LatentConfig,
    LatentSource, REACHED_FRACTION,
};

use crate::Sac;
use onedemo_core::algorithm::Explorer;
use onedemo_core::buffer::{BufferError, TrajectoryBuffer, TrajectoryId, TransitionBatch};
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::policy::Policy;
use onedemo_core::seed::Rng;
use onedemo_core::task::Task;
use onedemo_core::trajectory::Trajectory;
use rand::Rng as _;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The explorer's per-trajectory records and random stream (checkpointed).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ConditionedState {
    /// The goal each trajectory of B pursued.
    goals: BTreeMap<u64, Vec<f32>>,
    /// The final achieved goal φ(s_T) of each trajectory of B.
    endings: BTreeMap<u64, Vec<f32>>,
    /// The latent c each trajectory of B was collected with.
    #[serde(default)]
    latents: BTreeMap<u64, Vec<f32>>,
    /// B's posterior means at the last relabelling (`latent.source = "buffer"`).
    #[serde(default)]
    means: Vec<Vec<f32>>,
    /// How far each trajectory of B that ρ acted in ended from the goal it
    /// pursued, ÷ D (absent in checkpoints written before issue 31).
    #[serde(default)]
    misses: BTreeMap<u64, f32>,
    /// Whether ρ acted in the episode being collected (not Table 1's random steps).
    #[serde(default)]
    acted: bool,
    /// Whether the episode being collected has reached its goal
    /// (`goal.mean_once_reached`).
    #[serde(default)]
    reached: bool,
    /// The goal of the episode being collected.
    pending: Option<Vec<f32>>,
    /// Steps of the current episode so far.
    t: usize,
    /// Goal proposals and hindsight relabelling.
    rng: Option<Rng>,
}

/// SAC with [s, g, t/T] inputs: the time-fraction and goal explorers.
pub struct ConditionedSac {
    /// The agent (input size [`ConditionedInputs::input_dim`]).
    pub sac: Sac,
    inputs: ConditionedInputs,
    state: ConditionedState,
    rng: Rng,
    scratch: Vec<f32>,
}

impl ConditionedSac {
    /// A fresh explorer over `sac` (whose input size must match).
    pub fn new(sac: Sac, inputs: ConditionedInputs, rng: Rng) -> Self {
        Self {
            sac,
            inputs,
            state: ConditionedState::default(),
            rng,
            scratch: vec![],
        }
    }

    /// The inputs it was built with.
    pub fn inputs(&self) -> &ConditionedInputs {
        &self.inputs
    }

    /// The records and stream to checkpoint.
    pub fn state(&self) -> ConditionedState {
        ConditionedState {
            rng: Some(self.rng.clone()),
            ..self.state.clone()
        }
    }

    /// Restores what [`ConditionedSac::state`] returned.
    pub fn restore(&mut self, mut state: ConditionedState) {
        if let Some(rng) = state.rng.take() {
            self.rng = rng;
        }
        self.state = state;
    }

    /// The goal each trajectory in B pursued (goal explorer), by id.
    pub fn goal_of(&self, id: TrajectoryId) -> Option<&[f32]> {
        self.state.goals.get(&id.0).map(Vec::as_slice)
    }

    /// Issue 31 § 1: (id, ‖φ(s_T) − g‖ / D) for each trajectory of B that ρ
    /// acted in (the random warm-up episodes pursued nothing), in id order.
    pub fn goal_misses(&self) -> impl Iterator<Item = (TrajectoryId, f32)> + '_ {
        self.state
            .misses
            .iter()
            .map(|(id, d)| (TrajectoryId(*id), *d))
    }

    /// Evaluation episodes toward `goals` on `env` (reset with `seeds`, one
    /// per goal), acting with the mean action tanh(μ) so that neither SAC's
    /// noise stream nor B nor the explorer's records change: returns each
    /// episode's ‖φ(s_T) − g‖ / D. Only for the goal explorer.
    pub fn reach_goals(
        &mut self,
        env: &mut dyn onedemo_core::env::Env,
        goals: &[Vec<f32>],
        seeds: &[u64],
    ) -> Result<Vec<f64>, onedemo_core::env::EnvError> {
        let Some(space) = self.inputs.goal.clone() else {
            return Ok(vec![]);
        };
        let mut misses = Vec::with_capacity(goals.len());
        let mut input = Vec::new();
        for (g, seed) in goals.iter().zip(seeds) {
            let mut obs = env.reset(*seed, None)?;
            for t in 0..env.spec().horizon {
                input.clear();
                self.inputs.write(&obs, g, t, &mut input);
                let action = self.sac.act(&input, true);
                let out = env.step(&action)?;
                obs = out.obs;
                if out.terminated || out.truncated {
                    break;
                }
            }
            misses.push(space.relative_distance(&space.phi(&obs), g));
        }
        Ok(misses)
    }

    /// Draws the next episode's latent c.
    fn draw_latent(&mut self, latent: &LatentSpace) -> Vec<f32> {
        if latent.config.source == LatentSource::Buffer && !self.state.means.is_empty() {
            let j = self.rng.random_range(0..self.state.means.len());
            return self.state.means[j].clone();
        }
        (0..latent.dim)
            .map(|_| onedemo_core::seed::standard_normal(&mut self.rng) as f32)
            .collect()
    }

    /// Draws the next episode's goal from B's endings (None: B is empty),
    /// or its latent.
    fn propose(&mut self) -> Option<Vec<f32>> {
        if let Some(latent) = self.inputs.latent.clone() {
            return Some(self.draw_latent(&latent));
        }
        let goal = self.inputs.goal.as_ref()?;
        let from_box = match goal.config.proposal {
            GoalProposal::Buffer => false,
            GoalProposal::Box => true,
            GoalProposal::Mixture => self.rng.random_range(0.0..1.0) < goal.config.box_fraction,
        };
        if from_box && !goal.low.is_empty() {
            return Some(goal.uniform_goal(&mut self.rng));
        }
        let candidates: Vec<Vec<f32>> = self.state.endings.values().cloned().collect();
        if candidates.is_empty() {
            return None;
        }
        let weights = goal.proposal_weights(&candidates);
        let u: f64 = self.rng.random_range(0.0..1.0);
        let mut acc = 0.0;
        for (c, w) in candidates.iter().zip(&weights) {
            acc += w;
            if u < acc {
                return Some(c.clone());
            }
        }
        candidates.last().cloned()
    }

    /// A goal-relabelled batch at `locations` of B (HER "future").
    fn goal_batch(
        &mut self,
        buffer: &TrajectoryBuffer,
        locations: &[(TrajectoryId, usize)],
    ) -> Result<TransitionBatch, BufferError> {
        let goal = self.inputs.goal.clone().ok_or(BufferError::Empty)?;
        let dim = self.inputs.input_dim();
        let n = locations.len();
        let mut b = TransitionBatch {
            obs: Vec::with_capacity(n * dim),
            actions: Vec::with_capacity(n * self.sac_act_dim()),
            rewards: Vec::with_capacity(n),
            next_obs: Vec::with_capacity(n * dim),
            terminated: Vec::with_capacity(n),
        };
        for &(id, k) in locations {
            let tr = buffer.get(id).ok_or(BufferError::UnknownId(id))?;
            let relabel = self.rng.random_range(0.0..1.0) < goal.config.relabel_probability;
            let g = match self.state.goals.get(&id.0) {
                Some(g) if !relabel => g.clone(),
                _ => {
                    let future = self.rng.random_range(k + 1..=tr.len());
                    goal.phi(tr.obs(future))
                }
            };
            self.inputs.write(tr.obs(k), &g, k, &mut b.obs);
            self.inputs.write(tr.obs(k + 1), &g, k + 1, &mut b.next_obs);
            b.actions.extend_from_slice(tr.action(k));
            let mut r = goal.reward(tr.obs(k + 1), &g, tr.action(k));
            if k > 0 && goal.config.smoothness_cost > 0.0 {
                let (a, p) = (tr.action(k), tr.action(k - 1));
                let jerk = a.iter().zip(p).map(|(x, y)| (x - y) * (x - y)).sum::<f32>()
                    / a.len().max(1) as f32;
                r -= (goal.config.reward_scale * goal.config.smoothness_cost) as f32 * jerk;
            }
            b.rewards.push(r);
            b.terminated
                .push(if tr.ends_terminally_at(k) { 1.0 } else { 0.0 });
        }
        Ok(b)
    }

    /// The batch at `locations` with B's relabelled rewards (diversity, or
    /// the latent reward), with c and t/T appended.
    fn timed_batch(
        &self,
        buffer: &TrajectoryBuffer,
        locations: &[(TrajectoryId, usize)],
    ) -> Result<TransitionBatch, BufferError> {
        let mut b = TransitionBatch {
            obs: vec![],
            actions: vec![],
            rewards: vec![],
            next_obs: vec![],
            terminated: vec![],
        };
        for &(id, k) in locations {
            let tr = buffer.get(id).ok_or(BufferError::UnknownId(id))?;
            let c = self.state.latents.get(&id.0).map_or(&[][..], Vec::as_slice);
            self.inputs.write(tr.obs(k), c, k, &mut b.obs);
            self.inputs.write(tr.obs(k + 1), c, k + 1, &mut b.next_obs);
            b.actions.extend_from_slice(tr.action(k));
            b.rewards.push(tr.rewards()[k]);
            b.terminated
                .push(if tr.ends_terminally_at(k) { 1.0 } else { 0.0 });
        }
        Ok(b)
    }

    fn sac_act_dim(&self) -> usize {
        self.sac.act_dim()
    }

    /// Forgets the records of trajectories B has evicted.
    /// Called on every update: a no-op unless B evicted something since.
    fn prune(&mut self, buffer: &TrajectoryBuffer) {
        let Some((oldest, _)) = buffer.iter().next() else {
            return;
        };
        let first = |m: &BTreeMap<u64, Vec<f32>>| m.keys().next().is_some_and(|k| *k < oldest.0);
        let missed = self
            .state
            .misses
            .keys()
            .next()
            .is_some_and(|k| *k < oldest.0);
        if first(&self.state.goals)
            || first(&self.state.endings)
            || first(&self.state.latents)
            || missed
        {
            self.state.misses.retain(|id, _| *id >= oldest.0);
            self.state.goals.retain(|id, _| *id >= oldest.0);
            self.state.endings.retain(|id, _| *id >= oldest.0);
            self.state.latents.retain(|id, _| *id >= oldest.0);
        }
    }
}

impl Policy for ConditionedSac {
    fn reset(&mut self, _task: Task) {
        self.state.t = 0;
        self.state.acted = false;
        self.state.reached = false;
        self.state.pending = self.propose();
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        if let (Some(goal), None) = (&self.inputs.goal, &self.state.pending) {
            // No ending in B yet: pursue the start.
            self.state.pending = Some(goal.phi(obs));
        }
        let mut input = std::mem::take(&mut self.scratch);
        input.clear();
        let g = self.state.pending.clone().unwrap_or_default();
        self.inputs.write(obs, &g, self.state.t, &mut input);
        let deterministic = match &self.inputs.goal {
            Some(goal) => {
                if goal.config.mean_once_reached && !self.state.reached {
                    let miss = goal.relative_distance(&goal.phi(obs), &g);
                    self.state.reached = miss <= REACHED_FRACTION;
                }
                goal.config.deterministic || self.state.reached
            }
            None => false,
        };
        action.copy_from_slice(&self.sac.act(&input, deterministic));
        self.scratch = input;
        self.state.t += 1;
        self.state.acted = true;
    }
}

impl Explorer for ConditionedSac {
    fn policy(&mut self) -> &mut dyn Policy {
        self
    }

    fn update(&mut self, batch: &TransitionBatch) {
        self.sac.update(batch);
    }

    fn collected(&mut self, id: TrajectoryId, trajectory: &Trajectory) {
        self.state.t = 0;
        if let Some(goal) = &self.inputs.goal {
            let ending = goal.phi(trajectory.obs(trajectory.len()));
            // An episode ρ never acted in (Table 1's random steps) pursued
            // what it reached.
            let pursued = self.state.pending.take().unwrap_or_else(|| ending.clone());
            if self.state.acted {
                let miss = goal.relative_distance(&ending, &pursued) as f32;
                self.state.misses.insert(id.0, miss);
            }
            self.state.goals.insert(id.0, pursued);
            self.state.endings.insert(id.0, ending);
        }
        if let Some(latent) = self.inputs.latent.clone() {
            // The warm-up episode never asked ρ: give it a latent anyway.
            let c = match self.state.pending.take() {
                Some(c) => c,
                None => self.draw_latent(&latent),
            };
            self.state.latents.insert(id.0, c);
        }
    }

    /// `goal.labels = "mean"`: B with each step's action replaced by ρ's
    /// mean action there, for the goal its trajectory pursued (the input ρ
    /// acted on: s, g, g − φ(s), t/T); `"ending_mean"`: for the goal it
    /// reached. No draws: the run's streams are untouched.
    fn imitation_buffer(
        &mut self,
        buffer: &TrajectoryBuffer,
    ) -> Result<Option<TrajectoryBuffer>, onedemo_core::algorithm::ComponentError> {
        let (records, name) = match self.inputs.goal.as_ref().map(|g| g.config.labels) {
            None | Some(ImitationLabels::Taken) => return Ok(None),
            Some(ImitationLabels::Mean) => (&self.state.goals, "mean"),
            Some(ImitationLabels::EndingMean) => (&self.state.endings, "ending_mean"),
        };
        let goals: Vec<Vec<f32>> = buffer
            .iter()
            .map(|(id, _)| {
                records.get(&id.0).cloned().ok_or_else(|| {
                    format!(
                        "goal.labels = \"{name}\": no goal recorded for trajectory {}",
                        id.0
                    )
                })
            })
            .collect::<Result<_, _>>()?;
        let mut labelled = buffer.clone();
        let mut input = Vec::new();
        for ((id, tr), g) in buffer.iter().zip(goals) {
            let mut actions = Vec::with_capacity(tr.actions().len());
            for k in 0..tr.len() {
                input.clear();
                self.inputs.write(tr.obs(k), &g, k, &mut input);
                actions.extend_from_slice(&self.sac.act(&input, true));
            }
            labelled.set_actions(id, actions)?;
        }
        Ok(Some(labelled))
    }

    fn latent_targets(
        &self,
        ids: &[TrajectoryId],
    ) -> Result<Option<Vec<Vec<f32>>>, onedemo_core::algorithm::ComponentError> {
        match &self.inputs.latent {
            Some(latent) if latent.config.recovery_weight > 0.0 => ids
                .iter()
                .map(|id| {
                    self.state.latents.get(&id.0).cloned().ok_or_else(|| {
                        format!("trajectory {} has no recorded latent c", id.0).into()
                    })
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
            _ => Ok(None),
        }
    }

    fn own_rewards(
        &mut self,
        ids: &[TrajectoryId],
        encodings: &GaussianBatch<f64>,
    ) -> Option<Vec<f64>> {
        let latent = self.inputs.latent.as_ref()?;
        self.state.means = (0..encodings.len())
            .map(|i| encodings.mean(i).iter().map(|m| *m as f32).collect())
            .collect();
        Some(
            ids.iter()
                .enumerate()
                .map(|(i, id)| match self.state.latents.get(&id.0) {
                    Some(c) => latent.config.reward(c, encodings.mean(i), encodings.var(i)),
                    // Not collected by this explorer: no reward.
                    None => 0.0,
                })
                .collect(),
        )
    }

    fn explore_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        rng: &mut Rng,
        batch: usize,
    ) -> Result<(), BufferError> {
        self.prune(buffer);
        let locations = buffer.sample_locations(batch, rng)?;
        let b = if self.inputs.goal.is_some() {
            self.goal_batch(buffer, &locations)?
        } else {
            self.timed_batch(buffer, &locations)?
        };
        self.sac.update(&b);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SacConfig;
    use onedemo_core::env::{Backend, EnvSpec, Metric};
    use onedemo_core::seed::Seeds;
    use onedemo_core::trajectory::TrajectoryParts;

    fn spec(goal_space: Vec<usize>) -> EnvSpec {
        EnvSpec {
            id: "plane".into(),
            version: 1,
            backend: Backend::Analytic,
            obs_dim: 3,
            act_dim: 1,
            horizon: 4,
            dt: 0.1,
            metric: Metric::FinalReward,
            num_tasks: 1,
            obs_low: vec![-1.0, -1.0, -5.0],
            obs_high: vec![1.0, 1.0, 5.0],
            goal_space,
            goal_reference: vec![],
            task_entries: vec![],
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity: None,
        }
    }

    #[test]
    fn goal_dims_keep_the_chosen_entries_of_the_goal_space() {
        let with = |dims: Vec<usize>| {
            ConditionedInputs::new(
                &spec(vec![0, 1]),
                false,
                Some(GoalConfig {
                    dims,
                    ..GoalConfig::default()
                }),
            )
        };
        let all = with(vec![]).expect("all");
        let one = with(vec![1]).expect("one");
        let (ga, g1) = (all.goal.as_ref().unwrap(), one.goal.as_ref().unwrap());
        assert_eq!(ga.entries, vec![0, 1]);
        assert_eq!(g1.entries, vec![1]);
        assert_eq!(
            (g1.low.clone(), g1.high.clone()),
            (vec![ga.low[1]], vec![ga.high[1]])
        );
        assert!((g1.diameter - f64::from(ga.high[1] - ga.low[1])).abs() < 1e-9);
        assert_eq!(one.input_dim(), all.input_dim() - 1);
        assert_eq!(g1.phi(&[0.9, -0.2, 3.0]), vec![-0.2]);
        assert_eq!(with(vec![1, 0]).unwrap().goal.unwrap().entries, vec![1, 0]);
        let e = with(vec![2]).expect_err("out of range").to_string();
        assert!(
            e.starts_with("goal.dims") && e.contains("declares 2"),
            "{e}"
        );
        let e = with(vec![1, 1]).expect_err("twice").to_string();
        assert!(e.starts_with("goal.dims") && e.contains("twice"), "{e}");
    }

    /// A 4-step trajectory whose obs k is (0.1k + x0, −0.1k, 9k).
    fn trajectory(x0: f32) -> Trajectory {
        let observations = (0..=4)
            .flat_map(|k| [x0 + 0.1 * k as f32, -0.1 * k as f32, 9.0 * k as f32])
            .collect();
        Trajectory::new(TrajectoryParts {
            obs_dim: 3,
            act_dim: 1,
            observations,
            actions: vec![0.5; 4],
            rewards: vec![0.0; 4],
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .expect("trajectory")
    }

    fn explorer(goal: Option<GoalConfig>, time: bool) -> ConditionedSac {
        let inputs = ConditionedInputs::new(&spec(vec![0, 1]), time, goal).expect("inputs");
        let config = SacConfig {
            hidden: 8,
            layers: 1,
            batch_size: 8,
            ..SacConfig::default()
        };
        let seeds = Seeds::new(3);
        let sac = Sac::new(inputs.input_dim(), 1, config, &seeds);
        ConditionedSac::new(sac, inputs, seeds.rng("goals"))
    }

    #[test]
    fn the_proposal_favours_rare_endings_and_is_uniform_without_skew() {
        let space = ConditionedInputs::new(&spec(vec![0, 1]), false, Some(GoalConfig::default()))
            .expect("inputs")
            .goal
            .expect("goal space");
        let mut candidates: Vec<Vec<f32>> = (0..9).map(|i| vec![0.001 * i as f32, 0.0]).collect();
        candidates.push(vec![0.9, 0.9]);
        let w = space.proposal_weights(&candidates);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(w[9] > 5.0 * w[0], "{w:?}");
        let flat = GoalSpace {
            config: GoalConfig {
                skew: 0.0,
                ..GoalConfig::default()
            },
            ..space.clone()
        };
        let u = flat.proposal_weights(&candidates);
        assert!(u.iter().all(|x| (x - 0.1).abs() < 1e-12));
        // The reward: 1 at the goal, 0 a whole diagonal away (D = √8).
        assert_eq!(space.reward(&[0.5, 0.5, 3.0], &[0.5, 0.5], &[0.0]), 1.0);
        assert!(space.reward(&[1.0, 1.0, 0.0], &[-1.0, -1.0], &[0.0]).abs() < 1e-6);
        let costly = GoalSpace {
            config: GoalConfig {
                action_cost: 0.5,
                ..GoalConfig::default()
            },
            ..space.clone()
        };
        assert!((costly.reward(&[0.5, 0.5, 3.0], &[0.5, 0.5], &[1.0, 0.0]) - 0.75).abs() < 1e-6);
    }

    /// `goal.relative`: φ(s) = s[goal_space] − s[goal_reference], the box
    /// and D from the difference's bounds, hindsight goals and endings in
    /// the same relative space; an env without a reference is a config error.
    #[test]
    fn relative_goals_are_offsets_from_the_declared_reference() {
        let relative = GoalConfig {
            relative: true,
            ..GoalConfig::default()
        };
        let e = ConditionedInputs::new(&spec(vec![0]), false, Some(relative.clone()))
            .expect_err("no reference");
        assert!(e.contains("goal.relative") && e.contains("plane"), "{e}");
        let with_reference = EnvSpec {
            goal_reference: vec![1],
            ..spec(vec![0])
        };
        let space = ConditionedInputs::new(&with_reference, false, Some(relative))
            .expect("inputs")
            .goal
            .expect("goal space");
        // obs 0 − obs 1 ranges over [−1 − 1, 1 + 1] = [−2, 2]: D = 4.
        assert_eq!(space.diameter, 4.0);
        assert_eq!(space.phi(&[0.25, -0.5, 7.0]), vec![0.75]);
        // At offset 0.75 from the reference, wherever both are.
        assert_eq!(space.reward(&[0.25, -0.5, 7.0], &[0.75], &[0.0]), 1.0);
        assert_eq!(space.reward(&[-0.25, -1.0, 0.0], &[0.75], &[0.0]), 1.0);
        assert!((space.reward(&[0.5, 0.5, 0.0], &[1.0], &[0.0]) - 0.75).abs() < 1e-6);
        // The absolute space of the same env is unchanged by the declaration.
        let absolute = ConditionedInputs::new(&with_reference, false, Some(GoalConfig::default()))
            .expect("inputs")
            .goal
            .expect("goal space");
        assert_eq!(absolute.phi(&[0.25, -0.5, 7.0]), vec![0.25]);
        assert_eq!(absolute.diameter, 2.0);
    }

    /// Issue 31's options: box proposals stay in the declared box, hidden
    /// task entries leave the input, bounds scaling maps to [−1, 1], the
    /// offset input is g − φ(s), and the reward forms differ as documented.
    #[test]
    fn box_proposals_hidden_entries_scaling_offset_and_reward_forms() {
        let with_task = EnvSpec {
            task_entries: vec![2],
            ..spec(vec![0, 1])
        };
        let config = GoalConfig {
            proposal: GoalProposal::Box,
            hide_task_entries: true,
            input_scaling: InputScaling::Bounds,
            offset_input: true,
            ..GoalConfig::default()
        };
        let inputs =
            ConditionedInputs::new(&with_task, false, Some(config.clone())).expect("inputs");
        assert!(!inputs.is_plain());
        // s without entry 2 (2), g (2), g − φ(s) (2): as long as s here.
        assert_eq!(inputs.input_dim(), 6);
        let mut out = vec![];
        inputs.write(&[0.5, -1.0, 4.0], &[0.0, 1.0], 0, &mut out);
        // s scaled from [−1, 1]: unchanged; g from the goal box [−1, 1]²;
        // offset (−0.5, 2) × 2 / width 2.
        assert_eq!(out, vec![0.5, -1.0, 0.0, 1.0, -0.5, 2.0]);
        // One of three entries hidden, a 1-d goal: as long as s, still conditioned.
        let same_length = ConditionedInputs::new(
            &EnvSpec {
                task_entries: vec![2],
                ..spec(vec![0])
            },
            false,
            Some(GoalConfig {
                hide_task_entries: true,
                ..GoalConfig::default()
            }),
        )
        .expect("inputs");
        assert_eq!(same_length.input_dim(), 3);
        assert!(!same_length.is_plain());
        let e = ConditionedInputs::new(&spec(vec![0, 1]), false, Some(config.clone()))
            .expect_err("no task entries");
        assert!(e.contains("goal.hide_task_entries"), "{e}");
        // Box proposals: never from B, always inside the box.
        let sac = Sac::new(inputs.input_dim(), 1, SacConfig::default(), &Seeds::new(2));
        let mut ex = ConditionedSac::new(sac, inputs, Seeds::new(2).rng("goals"));
        let mut buffer = TrajectoryBuffer::new(100);
        let id = buffer.push(trajectory(0.0)).expect("push");
        Policy::reset(&mut ex, Task::Empty);
        ex.collected(id, buffer.get(id).expect("stored"));
        let goals: Vec<Vec<f32>> = (0..50).map(|_| ex.propose().expect("goal")).collect();
        assert!(goals.iter().flatten().all(|x| (-1.0..=1.0).contains(x)));
        assert!(goals.iter().any(|g| g != &goals[0]));
        assert!(goals.iter().all(|g| g != &[0.4, -0.4]), "never B's ending");
        // Reward forms: 1 − d/D, −d/D, sparse 0 / −1 at 5 % of D.
        let space = |reward| GoalSpace {
            config: GoalConfig {
                reward,
                ..GoalConfig::default()
            },
            ..ex.inputs().goal.clone().expect("goal space")
        };
        let d = 8f32.sqrt();
        let (far, near) = ([1.0, 1.0, 0.0], [0.0, 0.0, 0.0]);
        assert!(
            (space(GoalReward::Shifted).reward(&far, &[0.0, 0.0], &[0.0])
                - (1.0 - 2f32.sqrt() / d))
                .abs()
                < 1e-6
        );
        assert!(
            (space(GoalReward::Distance).reward(&far, &[0.0, 0.0], &[0.0]) + 2f32.sqrt() / d).abs()
                < 1e-6
        );
        assert_eq!(
            space(GoalReward::Sparse).reward(&far, &[0.0, 0.0], &[0.0]),
            -1.0
        );
        assert_eq!(
            space(GoalReward::Sparse).reward(&near, &[0.1, 0.0], &[0.0]),
            0.0
        );
        let bad = GoalConfig {
            box_fraction: 1.5,
            ..GoalConfig::default()
        };
        assert!(
            bad.validate()
                .expect_err("bad")
                .starts_with("goal.box_fraction")
        );
    }

    /// The competence records: only episodes ρ acted in count, each with its
    /// miss ÷ D; evaluation episodes toward given goals leave B, the records
    /// and the explorer's stream untouched.
    #[test]
    fn misses_are_recorded_for_acted_episodes_only() {
        let mut ex = explorer(Some(GoalConfig::default()), false);
        let mut buffer = TrajectoryBuffer::new(100);
        // Warm-up: never acted.
        Policy::reset(&mut ex, Task::Empty);
        let id0 = buffer.push(trajectory(0.0)).expect("push");
        ex.collected(id0, buffer.get(id0).expect("stored"));
        // Acted, pursuing B's only ending (0.4, −0.4); it ends at (0.9, −0.4).
        Policy::reset(&mut ex, Task::Empty);
        let mut a = [0.0f32];
        ex.act(&[0.5, 0.0, 0.0], &mut a);
        let id1 = buffer.push(trajectory(0.5)).expect("push");
        ex.collected(id1, buffer.get(id1).expect("stored"));
        let misses: Vec<_> = ex.goal_misses().collect();
        assert_eq!(misses.len(), 1);
        assert_eq!(misses[0].0, id1);
        let goal = ex.goal_of(id1).expect("goal").to_vec();
        let end = [0.9f32, -0.4];
        let expect = ((end[0] - goal[0]).powi(2) + (end[1] - goal[1]).powi(2)).sqrt() / 8f32.sqrt();
        assert!(
            (misses[0].1 - expect).abs() < 1e-6,
            "{misses:?} vs {expect}"
        );
    }

    #[test]
    fn hindsight_goals_are_later_states_of_the_same_trajectory() {
        let mut buffer = TrajectoryBuffer::new(100);
        let mut ex = explorer(
            Some(GoalConfig {
                relabel_probability: 1.0,
                ..GoalConfig::default()
            }),
            true,
        );
        for x0 in [0.0, 0.5] {
            Policy::reset(&mut ex, Task::Empty);
            let id = buffer.push(trajectory(x0)).expect("push");
            ex.collected(id, buffer.get(id).expect("stored"));
        }
        let mut rng = Seeds::new(1).rng("replay");
        let locations = buffer.sample_locations(64, &mut rng).expect("locations");
        let b = ex.goal_batch(&buffer, &locations).expect("batch");
        // Input [s (3), g (2), t/T (1)].
        assert_eq!(b.obs.len(), 64 * 6);
        for (row, (id, k)) in locations.iter().enumerate() {
            let tr = buffer.get(*id).expect("stored");
            let x = &b.obs[row * 6..row * 6 + 6];
            assert_eq!(&x[..3], tr.obs(*k));
            let g = &x[3..5];
            let future = (k + 1..=tr.len()).any(|f| tr.obs(f)[..2] == *g);
            assert!(future, "goal {g:?} is not a later state of row {row}");
            assert!((x[5] - *k as f32 / 4.0).abs() < 1e-6);
            let dist =
                ((tr.obs(k + 1)[0] - g[0]).powi(2) + (tr.obs(k + 1)[1] - g[1]).powi(2)).sqrt();
            // action_cost = 0 by default.
            assert!((b.rewards[row] - (1.0 - dist / 8f32.sqrt())).abs() < 1e-5);
        }
    }

    #[test]
    fn without_relabelling_the_pursued_goal_is_replayed() {
        let mut buffer = TrajectoryBuffer::new(100);
        let mut ex = explorer(
            Some(GoalConfig {
                relabel_probability: 0.0,
                ..GoalConfig::default()
            }),
            false,
        );
        // First episode: B empty, so ρ pursues its start state.
        Policy::reset(&mut ex, Task::Empty);
        let mut a = [0.0f32];
        ex.act(&[0.2, 0.3, 0.0], &mut a);
        let id = buffer.push(trajectory(0.0)).expect("push");
        ex.collected(id, buffer.get(id).expect("stored"));
        assert_eq!(ex.goal_of(id), Some(&[0.2f32, 0.3][..]));
        // Second: proposed from B's one ending, (0.4, −0.4).
        Policy::reset(&mut ex, Task::Empty);
        let id2 = buffer.push(trajectory(0.5)).expect("push");
        ex.collected(id2, buffer.get(id2).expect("stored"));
        let g2 = ex.goal_of(id2).expect("goal").to_vec();
        assert!(
            (g2[0] - 0.4).abs() < 1e-6 && (g2[1] + 0.4).abs() < 1e-6,
            "{g2:?}"
        );
        let mut rng = Seeds::new(2).rng("replay");
        let locations = buffer.sample_locations(32, &mut rng).expect("locations");
        let b = ex.goal_batch(&buffer, &locations).expect("batch");
        for (row, (lid, _)) in locations.iter().enumerate() {
            assert_eq!(
                &b.obs[row * 5 + 3..row * 5 + 5],
                ex.goal_of(*lid).expect("goal")
            );
        }
    }

    #[test]
    fn the_reward_scale_multiplies_the_whole_goal_reward() {
        let reward = |reward_scale: f64, reward: GoalReward| {
            let config = GoalConfig {
                reward_scale,
                reward,
                action_cost: 0.25,
                ..GoalConfig::default()
            };
            let inputs =
                ConditionedInputs::new(&spec(vec![0, 1]), false, Some(config)).expect("inputs");
            let goal = inputs.goal.expect("a goal space");
            goal.reward(&[0.3, 0.4, 0.0], &[0.0, 0.0], &[0.5])
        };
        for form in [
            GoalReward::Shifted,
            GoalReward::Distance,
            GoalReward::Sparse,
        ] {
            let (one, three) = (reward(1.0, form), reward(3.0, form));
            assert!(one != 0.0, "{form:?}");
            assert!(
                (three - 3.0 * one).abs() < 1e-5,
                "{form:?}: {three} vs 3 × {one}"
            );
        }
        let bad = GoalConfig {
            reward_scale: 0.0,
            ..GoalConfig::default()
        };
        let e = bad.validate().expect_err("a zero scale erases the reward");
        assert!(e.0.contains("goal.reward_scale"), "{}", e.0);
    }

    #[test]
    fn the_jerk_cost_charges_action_changes_and_deterministic_acting_repeats() {
        let mut t = trajectory(0.0).into_parts();
        t.actions = vec![1.0, -1.0, -1.0, 1.0];
        let t = Trajectory::new(t).expect("trajectory");
        let mut buffer = TrajectoryBuffer::new(100);
        let config = GoalConfig {
            relabel_probability: 0.0,
            smoothness_cost: 0.5,
            deterministic: true,
            ..GoalConfig::default()
        };
        let mut ex = explorer(Some(config), false);
        Policy::reset(&mut ex, Task::Empty);
        let id = buffer.push(t).expect("push");
        ex.collected(id, buffer.get(id).expect("stored"));
        let locations: Vec<_> = (0..4).map(|k| (id, k)).collect();
        let b = ex.goal_batch(&buffer, &locations).expect("batch");
        let g = ex.goal_of(id).expect("goal").to_vec();
        let tr = buffer.get(id).expect("stored");
        let space = ex.inputs().goal.clone().expect("goal space");
        for (k, jerk) in [(0, 0.0), (1, 4.0), (2, 0.0), (3, 4.0)] {
            let base = space.reward(tr.obs(k + 1), &g, tr.action(k));
            assert!(
                (b.rewards[k] - (base - 0.5 * jerk)).abs() < 1e-5,
                "step {k}"
            );
        }
        // The mean action: the same observation gives the same action.
        let (mut a1, mut a2) = ([0.0f32], [0.0f32]);
        Policy::reset(&mut ex, Task::Empty);
        ex.act(&[0.1, 0.2, 0.0], &mut a1);
        ex.state.t = 0;
        ex.act(&[0.1, 0.2, 0.0], &mut a2);
        assert_eq!(a1, a2);
    }

    /// `labels = "mean"`: the imitation buffer is B with ρ's mean action
    /// (for the trajectory's goal, at its step) in place of each taken one;
    /// ids, states and rewards unchanged, no draws from ρ's stream.
    /// `"taken"`: no buffer of its own (the loop uses B).
    #[test]
    fn mean_labels_replace_the_taken_actions_with_the_mean_for_the_pursued_goal() {
        let mut buffer = TrajectoryBuffer::new(100);
        let mean = GoalConfig {
            labels: ImitationLabels::Mean,
            ..GoalConfig::default()
        };
        let mut taken = explorer(Some(GoalConfig::default()), true);
        let mut ex = explorer(Some(mean.clone()), true);
        let mut twin = explorer(Some(mean), true);
        for x0 in [0.0, 0.3] {
            let id = buffer.push(trajectory(x0)).expect("push");
            for e in [&mut ex, &mut twin, &mut taken] {
                Policy::reset(e, Task::Empty);
                e.collected(id, buffer.get(id).expect("stored"));
            }
        }
        assert!(taken.imitation_buffer(&buffer).expect("labels").is_none());
        let labelled = ex
            .imitation_buffer(&buffer)
            .expect("labels")
            .expect("a buffer");
        // ρ's sampling stream is where its twin's is.
        let (mut a, mut b) = ([0.0f32], [0.0f32]);
        for (e, out) in [(&mut ex, &mut a), (&mut twin, &mut b)] {
            Policy::reset(e, Task::Empty);
            e.act(&[0.1, 0.2, 0.0], out);
        }
        assert_eq!(a, b);
        assert_eq!(labelled.len(), buffer.len());
        for ((id, tr), (lid, ltr)) in buffer.iter().zip(labelled.iter()) {
            assert_eq!(id, lid);
            assert_eq!(tr.observations(), ltr.observations());
            assert_eq!(tr.rewards(), ltr.rewards());
            assert_ne!(tr.actions(), ltr.actions(), "the taken 0.5s are replaced");
            let g = ex.goal_of(id).expect("goal").to_vec();
            for k in 0..tr.len() {
                let mut input = vec![];
                ex.inputs.write(tr.obs(k), &g, k, &mut input);
                assert_eq!(
                    ltr.action(k),
                    ex.sac.act(&input, true).as_slice(),
                    "step {k}"
                );
            }
        }
        // "ending_mean": the same, for the ending φ(s_T) instead of the goal.
        let mut ending = explorer(
            Some(GoalConfig {
                labels: ImitationLabels::EndingMean,
                ..GoalConfig::default()
            }),
            true,
        );
        for (id, tr) in buffer.iter() {
            Policy::reset(&mut ending, Task::Empty);
            ending.state.pending = Some(vec![9.0, 9.0]);
            ending.collected(id, tr);
        }
        let relabelled = ending
            .imitation_buffer(&buffer)
            .expect("labels")
            .expect("a buffer");
        for ((id, tr), (_, ltr)) in buffer.iter().zip(relabelled.iter()) {
            assert_eq!(ending.goal_of(id), Some(&[9.0f32, 9.0][..]));
            let g = ending
                .inputs
                .goal
                .as_ref()
                .expect("goal")
                .phi(tr.obs(tr.len()));
            let mut input = vec![];
            ending.inputs.write(tr.obs(1), &g, 1, &mut input);
            assert_eq!(ltr.action(1), ending.sac.act(&input, true).as_slice());
        }
        // A trajectory without a recorded goal is an error, not a guess.
        let mut other = TrajectoryBuffer::new(100);
        other.push(trajectory(0.0)).expect("push");
        other.push(trajectory(0.0)).expect("push");
        other.push(trajectory(0.0)).expect("push");
        let e = ex
            .imitation_buffer(&other)
            .expect_err("id 2 pursued nothing");
        assert!(e.to_string().contains("trajectory 2"), "{e}");
    }

    /// `mean_once_reached`: samples away from the goal, the mean from the
    /// first step at it on — even after leaving it — until the next episode.
    #[test]
    fn mean_once_reached_samples_until_the_goal_then_holds_with_the_mean() {
        let config = GoalConfig {
            mean_once_reached: true,
            ..GoalConfig::default()
        };
        let mut ex = explorer(Some(config), false);
        Policy::reset(&mut ex, Task::Empty);
        ex.state.pending = Some(vec![0.5, 0.5]);
        let acts = |ex: &mut ConditionedSac, obs: &[f32]| {
            let (mut a1, mut a2) = ([0.0f32], [0.0f32]);
            ex.act(obs, &mut a1);
            ex.state.t -= 1;
            ex.act(obs, &mut a2);
            (a1, a2)
        };
        let far = [-0.5, -0.5, 0.0];
        let (a1, a2) = acts(&mut ex, &far);
        assert_ne!(a1, a2, "far from g: samples");
        assert!(!ex.state.reached);
        let (a1, a2) = acts(&mut ex, &[0.5, 0.5, 0.0]);
        assert_eq!(a1, a2, "at g: the mean");
        assert!(ex.state.reached);
        let (a1, a2) = acts(&mut ex, &far);
        assert_eq!(a1, a2, "reached once: the mean for the rest of the episode");
        Policy::reset(&mut ex, Task::Empty);
        ex.state.pending = Some(vec![0.5, 0.5]);
        let (a1, a2) = acts(&mut ex, &far);
        assert_ne!(a1, a2, "a new episode samples again");
    }

    #[test]
    fn the_latent_explorer_is_rewarded_by_how_well_e_recovers_its_c() {
        let inputs = ConditionedInputs::new(&spec(vec![0, 1]), false, None)
            .expect("inputs")
            .with_latent(2, LatentConfig::default())
            .expect("latent");
        assert_eq!(inputs.input_dim(), 3 + 2);
        let sac = Sac::new(5, 1, SacConfig::default(), &Seeds::new(1));
        let mut ex = ConditionedSac::new(sac, inputs, Seeds::new(1).rng("c"));
        let mut buffer = TrajectoryBuffer::new(100);
        let mut ids = vec![];
        for x0 in [0.0, 0.1] {
            Policy::reset(&mut ex, Task::Empty);
            let id = buffer.push(trajectory(x0)).expect("push");
            ex.collected(id, buffer.get(id).expect("stored"));
            ids.push(id);
        }
        let c0 = ex.state.latents[&ids[0].0].clone();
        // Posterior 0 sits on c0, posterior 1 far from its c: R0 > R1.
        let c1 = ex.state.latents[&ids[1].0].clone();
        let mean = vec![
            f64::from(c0[0]),
            f64::from(c0[1]),
            f64::from(c1[0]) + 3.0,
            f64::from(c1[1]),
        ];
        let enc = GaussianBatch::new(2, mean, vec![0.01; 4]).expect("encodings");
        let r = ex.own_rewards(&ids, &enc).expect("latent rewards");
        let floor = 0.01 + 0.1;
        let at_c = -(floor * 2.0 * std::f64::consts::PI).ln();
        assert!((r[0] - at_c).abs() < 1e-6, "{r:?}");
        assert!((r[1] - (at_c - 0.5 * 9.0 / floor)).abs() < 1e-6, "{r:?}");
        // Batches carry each trajectory's own c.
        let locations = vec![(ids[0], 1), (ids[1], 2)];
        let b = ex.timed_batch(&buffer, &locations).expect("batch");
        assert_eq!(&b.obs[3..5], c0.as_slice());
        assert_eq!(&b.obs[8..10], c1.as_slice());
        // A goal and a latent at once is refused.
        let both = ConditionedInputs::new(&spec(vec![0]), false, Some(GoalConfig::default()))
            .expect("goal")
            .with_latent(2, LatentConfig::default());
        assert!(both.is_err());
    }

    #[test]
    fn the_state_round_trips_and_bad_settings_name_their_key() {
        let mut ex = explorer(Some(GoalConfig::default()), false);
        let mut buffer = TrajectoryBuffer::new(100);
        for x0 in [0.0, 0.3, -0.4] {
            Policy::reset(&mut ex, Task::Empty);
            let id = buffer.push(trajectory(x0)).expect("push");
            ex.collected(id, buffer.get(id).expect("stored"));
        }
        let saved = serde_json::to_string(&ex.state()).expect("json");
        let mut other = explorer(Some(GoalConfig::default()), false);
        other.restore(serde_json::from_str(&saved).expect("parse"));
        for _ in 0..5 {
            assert_eq!(ex.propose(), other.propose());
        }
        let e = ConditionedInputs::new(&spec(vec![]), false, Some(GoalConfig::default()))
            .expect_err("no goal space");
        assert!(e.contains("goal_sac") && e.contains("plane"), "{e}");
        for bad in [
            GoalConfig {
                relabel_probability: 1.5,
                ..GoalConfig::default()
            },
            GoalConfig {
                skew: 1.0,
                ..GoalConfig::default()
            },
            GoalConfig {
                bandwidth: 0.0,
                ..GoalConfig::default()
            },
        ] {
            assert!(bad.validate().expect_err("bad").starts_with("goal."));
        }
    }
}
