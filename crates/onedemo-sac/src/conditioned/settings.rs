//! The conditioned explorers' settings: `[goal]` (the goal explorer) and
//! `[latent]` (the latent explorer), with their checks; the formulas they
//! parameterise are in the module's documentation ([`super`]).

use crate::config::InvalidSetting;
use serde::{Deserialize, Serialize};

/// The goal explorer's settings (`[goal]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalConfig {
    /// Probability that a replayed transition's goal is relabelled to a later
    /// achieved state of its trajectory (HER "future"; 0.8 = their k = 4).
    pub relabel_probability: f64,
    /// Skew exponent α of the goal proposal p ∝ (density + ε)^α: −1 toward
    /// the rarest endings, 0 uniform over B's endings.
    pub skew: f64,
    /// Kernel bandwidth of the density, as a fraction of the goal box's diagonal.
    pub bandwidth: f64,
    /// c of the control cost −c·mean(a²) in the goal reward.
    pub action_cost: f64,
    /// c₂ of the jerk cost −c₂·mean((a_k − a_{k−1})²) in the goal reward.
    pub smoothness_cost: f64,
    /// Collect with the policy's mean action instead of a sample.
    pub deterministic: bool,
    /// Sample while the goal is unreached; from the first step φ(s) is
    /// within [`REACHED_FRACTION`] of g, act with the mean for the rest of
    /// the episode — the expert's "arrive, then hold still" (issue 31:
    /// SAC's sampling noise while it sits at its goal is most of an
    /// episode's steps, and unlike a demo's). No effect with `deterministic`.
    pub mean_once_reached: bool,
    /// Where goals are proposed from.
    pub proposal: GoalProposal,
    /// `proposal = "mixture"`: the probability of a goal uniform in the box.
    pub box_fraction: f64,
    /// Leave the env's declared task entries ([`EnvSpec::task_entries`])
    /// out of the explorer's input.
    pub hide_task_entries: bool,
    /// The goal reward's form.
    pub reward: GoalReward,
    /// k of the goal reward k·(r − costs): SAC's automatic temperature
    /// trades the entropy −log π against the reward's scale, so the scale
    /// decides how greedy ρ is (Haarnoja et al. 2018, §5.2: "the reward
    /// scale is the only hyperparameter that requires tuning"). 1: as before.
    pub reward_scale: f64,
    /// What π and E imitate in B's trajectories: the actions ρ took, or ρ's
    /// current mean action at each of their states.
    pub labels: ImitationLabels,
    /// How s and g enter the explorer's input.
    pub input_scaling: InputScaling,
    /// Also give the explorer g − φ(s), the offset still to go (scaled as
    /// the goal is): the quantity its reward is a function of.
    pub offset_input: bool,
    /// Evaluation episodes toward goals uniform in the box at each
    /// evaluation, for the competence diagnostic (issue 31 § 1; 0: none).
    pub competence_episodes: usize,
    /// Goals relative to the env's declared moving reference:
    /// φ(s) = s[goal_space] − s[goal_reference] (point-chase: the agent's
    /// offset from the target, so reaching a goal is pursuit). An env that
    /// declares no reference makes this a config error.
    pub relative: bool,
    /// The goal is these of the env's declared goal entries, by position in
    /// its goal space (hopper's `[0]`: forward velocity without torso height;
    /// issue 25); empty: all of them. A position the env does not declare is
    /// a config error.
    pub dims: Vec<usize>,
}

impl Default for GoalConfig {
    fn default() -> Self {
        Self {
            relabel_probability: 0.8,
            skew: -1.0,
            bandwidth: 0.05,
            action_cost: 0.0,
            smoothness_cost: 0.0,
            deterministic: false,
            mean_once_reached: false,
            proposal: GoalProposal::Buffer,
            box_fraction: 0.5,
            hide_task_entries: false,
            reward: GoalReward::Shifted,
            reward_scale: 1.0,
            labels: ImitationLabels::Taken,
            input_scaling: InputScaling::Raw,
            offset_input: false,
            competence_episodes: 10,
            relative: false,
            dims: Vec::new(),
        }
    }
}

/// The goal reward's form (`goal.reward`); each less the control and jerk costs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalReward {
    /// r = 1 − ‖φ(s') − g‖ / D: positive inside the box, so a terminating
    /// env never rewards ending early. With γ = 0.995 every Q is ≈ 1/(1 − γ)
    /// = 200 of which the distance is a small part.
    #[default]
    Shifted,
    /// r = −‖φ(s') − g‖ / D: the same differences without the constant,
    /// so Q is the distance's alone (for envs that never terminate).
    Distance,
    /// r = 0 within [`REACHED_FRACTION`] of the diagonal, else −1 (HER's own
    /// sparse reward, Andrychowicz et al. 2017).
    Sparse,
}

/// What the imitation steps learn from in the goal explorer's trajectories
/// (`goal.labels`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImitationLabels {
    /// The actions ρ took, as collected (Alg. 1: each trajectory's own
    /// (s, a) pairs).
    #[default]
    Taken,
    /// ρ's current mean action tanh(μ) at each state of B, for the goal the
    /// trajectory pursued — DART (Laskey et al. 2017): sampling noise in
    /// collection spreads the states π learns in, the clean supervisor's
    /// action is the label, and E reads clean actions as it does a demo's
    /// (issue 31: ρ's noisy actions make an expert's unlike anything in B).
    /// Recomputed with the current ρ once per iteration; nothing is stored.
    Mean,
    /// ρ's current mean action at each state of B for the goal the
    /// trajectory *reached*, φ(s_T) (a hindsight relabelling of the labels,
    /// as HER relabels goals): what ρ would do to end where this trajectory
    /// ended — consistent with its states where ρ missed its goal, as a
    /// demo's actions are with its ending.
    EndingMean,
}

/// The sparse goal reward's tolerance, in goal-box diagonals.
pub const REACHED_FRACTION: f64 = 0.05;

/// How the goal explorer's input is scaled (`goal.input_scaling`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputScaling {
    /// As observed (metres on the arm: a 3 cm miss is 0.03 in the input).
    #[default]
    Raw,
    /// Each observation entry mapped from its declared bounds to [−1, 1],
    /// g (and g − φ(s)) from the goal box's: the fixed counterpart of the
    /// running normaliser HER's implementations (Andrychowicz et al. 2017;
    /// OpenAI baselines) depend on, without statistics that would drift.
    Bounds,
}

/// Where the goal explorer's goals come from (`goal.proposal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalProposal {
    /// B's endings, weighted by (density + ε)^skew (Skew-Fit / MEGA).
    #[default]
    Buffer,
    /// Uniform in the declared goal box.
    Box,
    /// The box with probability `box_fraction`, else `buffer`.
    Mixture,
}

impl GoalConfig {
    /// One-line errors naming the key.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        if !(0.0..=1.0).contains(&self.relabel_probability) {
            return Err(format!(
                "goal.relabel_probability = {} must be in [0, 1]",
                self.relabel_probability
            )
            .into());
        }
        if !self.skew.is_finite() || self.skew > 0.0 {
            return Err(format!(
                "goal.skew = {} must be finite and ≤ 0 (0 = uniform over B's endings)",
                self.skew
            )
            .into());
        }
        if !(self.bandwidth.is_finite() && self.bandwidth > 0.0) {
            return Err(format!("goal.bandwidth = {} must be > 0", self.bandwidth).into());
        }
        if !(self.action_cost.is_finite() && self.action_cost >= 0.0) {
            return Err(format!("goal.action_cost = {} must be ≥ 0", self.action_cost).into());
        }
        if !(0.0..=1.0).contains(&self.box_fraction) {
            return Err(format!(
                "goal.box_fraction = {} must be in [0, 1]",
                self.box_fraction
            )
            .into());
        }
        if !(self.reward_scale.is_finite() && self.reward_scale > 0.0) {
            return Err(format!(
                "goal.reward_scale = {} must be finite and > 0",
                self.reward_scale
            )
            .into());
        }
        if !(self.smoothness_cost.is_finite() && self.smoothness_cost >= 0.0) {
            return Err(format!(
                "goal.smoothness_cost = {} must be ≥ 0",
                self.smoothness_cost
            )
            .into());
        }
        Ok(())
    }
}

/// Where the latent-conditioned explorer draws c from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatentSource {
    /// c ~ N(0, I).
    #[default]
    Normal,
    /// c = μ_τ of a uniformly drawn trajectory of B (N(0, I) while B is empty).
    Buffer,
}

/// The latent explorer's settings (`[latent]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LatentConfig {
    /// Where c comes from.
    pub source: LatentSource,
    /// σ²_min added to the posterior variance in the reward.
    pub var_floor: f64,
    /// λ of the DIAYN-faithful term that also trains E to recover c from
    /// the trajectory (docs/algorithm.md § latent_sac): the imitation loss
    /// gains λ · mean_i (1/d) Σ_k ½[(c_ik − μ_ik)²/(σ²_ik + σ²_min) +
    /// ln(σ²_ik + σ²_min)]. 0 (the default): E learns only from imitation.
    pub recovery_weight: f64,
}

impl Default for LatentConfig {
    fn default() -> Self {
        Self {
            source: LatentSource::Normal,
            var_floor: 0.1,
            recovery_weight: 0.0,
        }
    }
}

impl LatentConfig {
    /// One-line errors naming the key.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        if !(self.var_floor.is_finite() && self.var_floor > 0.0) {
            return Err(format!("latent.var_floor = {} must be > 0", self.var_floor).into());
        }
        if !(self.recovery_weight.is_finite() && self.recovery_weight >= 0.0) {
            return Err(format!(
                "latent.recovery_weight = {} must be ≥ 0",
                self.recovery_weight
            )
            .into());
        }
        Ok(())
    }

    /// R = log N(c; μ, σ² + σ²_min).
    pub fn reward(&self, c: &[f32], mean: &[f64], var: &[f64]) -> f64 {
        let ln_2pi = (2.0 * std::f64::consts::PI).ln();
        -0.5 * c
            .iter()
            .zip(mean.iter().zip(var))
            .map(|(c, (m, v))| {
                let s = v + self.var_floor;
                (f64::from(*c) - m).powi(2) / s + s.ln() + ln_2pi
            })
            .sum::<f64>()
    }
}
