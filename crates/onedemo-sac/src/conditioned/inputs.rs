//! What a conditioned explorer's input holds beyond s (t/T, a goal of the
//! env's goal space, a latent c) and the goal space's geometry: φ(s), its
//! box and diagonal D, the proposals, the reward (module docs of [`super`]).

use super::settings::*;
use crate::config::InvalidSetting;
use onedemo_core::env::{EnvSpec, to_unit};
use onedemo_core::seed::Rng;
use rand::Rng as _;
use serde::{Deserialize, Serialize};

/// The latent space as the explorer uses it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatentSpace {
    /// d (the encoder's latent size).
    pub dim: usize,
    /// Settings.
    pub config: LatentConfig,
}

/// What the explorer's input holds beyond s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionedInputs {
    /// Observation size of the env.
    pub obs_dim: usize,
    /// Horizon T (for t/T).
    pub horizon: usize,
    /// Append t/T.
    pub time_fraction: bool,
    /// The goal space, when goal-conditioned.
    pub goal: Option<GoalSpace>,
    /// The latent space, when latent-conditioned.
    #[serde(default)]
    pub latent: Option<LatentSpace>,
    /// Observation entries left out of the input (ascending).
    #[serde(default)]
    pub hidden: Vec<usize>,
    /// The declared observation bounds (`goal.input_scaling = "bounds"`).
    #[serde(default)]
    pub obs_low: Vec<f32>,
    /// See `obs_low`.
    #[serde(default)]
    pub obs_high: Vec<f32>,
}

/// The env's goal space as the explorer uses it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalSpace {
    /// Observation entries.
    pub entries: Vec<usize>,
    /// Entries subtracted from them, one by one (`goal.relative`); empty
    /// for absolute goals.
    #[serde(default)]
    pub reference: Vec<usize>,
    /// The box's diagonal D.
    pub diameter: f64,
    /// The box's lower corner (the `box` proposal draws in it).
    #[serde(default)]
    pub low: Vec<f32>,
    /// Its upper corner.
    #[serde(default)]
    pub high: Vec<f32>,
    /// Proposal and relabelling settings.
    pub config: GoalConfig,
}

/// Positions in `spec`'s goal space that `goal.dims` keeps (all when empty):
/// distinct, each one the env declares.
fn goal_dims(dims: &[usize], spec: &EnvSpec) -> Result<Vec<usize>, InvalidSetting> {
    let n = spec.goal_space.len();
    if dims.is_empty() {
        return Ok((0..n).collect());
    }
    let mut seen = vec![false; n];
    for &d in dims {
        if d >= n {
            return Err(format!(
                "goal.dims = {dims:?}: env `{}` declares {n} goal entries (positions 0–{})",
                spec.id,
                n - 1
            )
            .into());
        }
        if std::mem::replace(&mut seen[d], true) {
            return Err(format!("goal.dims = {dims:?}: position {d} is given twice").into());
        }
    }
    Ok(dims.to_vec())
}

impl ConditionedInputs {
    /// The inputs for `spec`; `goal` asks for goal conditioning, which needs
    /// a declared goal space (else a one-line error naming the key).
    pub fn new(
        spec: &EnvSpec,
        time_fraction: bool,
        goal: Option<GoalConfig>,
    ) -> Result<Self, InvalidSetting> {
        let hidden = match &goal {
            Some(g) if g.hide_task_entries => {
                if spec.task_entries.is_empty() {
                    return Err(format!(
                        "goal.hide_task_entries = true needs declared task entries, and env `{}` declares none",
                        spec.id
                    ).into());
                }
                let mut h = spec.task_entries.clone();
                h.sort_unstable();
                h.dedup();
                h
            }
            _ => Vec::new(),
        };
        let goal = match goal {
            None => None,
            Some(config) => {
                config.validate()?;
                if spec.goal_space.is_empty() {
                    return Err(format!(
                        "explorer = \"goal_sac\" needs a goal space, and env `{}` declares none",
                        spec.id
                    )
                    .into());
                }
                let reference = if config.relative {
                    if spec.goal_reference.len() != spec.goal_space.len() {
                        return Err(format!(
                            "goal.relative = true needs a moving reference of the goal space, and env `{}` declares none",
                            spec.id
                        ).into());
                    }
                    spec.goal_reference.clone()
                } else {
                    Vec::new()
                };
                let (low, high) = if config.relative {
                    spec.relative_goal_bounds()
                } else {
                    spec.goal_bounds()
                };
                let keep = goal_dims(&config.dims, spec)?;
                let pick = |v: &[usize]| -> Vec<usize> {
                    if v.is_empty() {
                        Vec::new()
                    } else {
                        keep.iter().map(|&k| v[k]).collect()
                    }
                };
                let entries = pick(&spec.goal_space);
                let reference = pick(&reference);
                let low: Vec<f32> = keep.iter().map(|&k| low[k]).collect();
                let high: Vec<f32> = keep.iter().map(|&k| high[k]).collect();
                let diameter = low
                    .iter()
                    .zip(&high)
                    .map(|(l, h)| f64::from(h - l).powi(2))
                    .sum::<f64>()
                    .sqrt();
                Some(GoalSpace {
                    entries,
                    reference,
                    diameter,
                    low,
                    high,
                    config,
                })
            }
        };
        Ok(Self {
            obs_dim: spec.obs_dim,
            horizon: spec.horizon,
            time_fraction,
            goal,
            latent: None,
            hidden,
            obs_low: spec.obs_low.clone(),
            obs_high: spec.obs_high.clone(),
        })
    }

    /// Latent conditioning with c ∈ R^dim (`explorer = "latent_sac"`).
    pub fn with_latent(mut self, dim: usize, config: LatentConfig) -> Result<Self, InvalidSetting> {
        config.validate()?;
        if self.goal.is_some() {
            return Err("an explorer is conditioned on a goal or on a latent, not both".into());
        }
        self.latent = Some(LatentSpace { dim, config });
        Ok(self)
    }

    /// Whether the input is the observation alone (the paper's explorer).
    /// Not `input_dim() == obs_dim`: hidden task entries can make a
    /// goal-conditioned input exactly as long as s.
    pub fn is_plain(&self) -> bool {
        !self.time_fraction && self.goal.is_none() && self.latent.is_none()
    }

    /// Size of the per-episode condition (goal or latent; 0 for none).
    pub(super) fn condition_dim(&self) -> usize {
        self.goal.as_ref().map_or(0, |g| g.entries.len())
            + self.latent.as_ref().map_or(0, |l| l.dim)
    }

    /// SAC's input size.
    pub fn input_dim(&self) -> usize {
        let offset = self
            .goal
            .as_ref()
            .filter(|g| g.config.offset_input)
            .map_or(0, |g| g.entries.len());
        self.obs_dim - self.hidden.len()
            + usize::from(self.time_fraction)
            + self.condition_dim()
            + offset
    }

    pub(super) fn scaled(&self) -> bool {
        self.goal
            .as_ref()
            .is_some_and(|g| g.config.input_scaling == InputScaling::Bounds)
    }

    /// Writes [s (less the hidden entries), g or c, t/T] into `out`.
    pub(super) fn write(&self, obs: &[f32], condition: &[f32], t: usize, out: &mut Vec<f32>) {
        let scaled = self.scaled();
        if self.hidden.is_empty() && !scaled {
            out.extend_from_slice(obs);
        } else {
            let mut hidden = self.hidden.iter().peekable();
            for (i, x) in obs.iter().enumerate() {
                if hidden.next_if_eq(&&i).is_none() {
                    out.push(if scaled {
                        to_unit(*x, self.obs_low[i], self.obs_high[i])
                    } else {
                        *x
                    });
                }
            }
        }
        match &self.goal {
            Some(goal) if scaled => out.extend(
                condition
                    .iter()
                    .enumerate()
                    .map(|(k, g)| to_unit(*g, goal.low[k], goal.high[k])),
            ),
            _ if self.condition_dim() > 0 => out.extend_from_slice(condition),
            _ => {}
        }
        if let Some(goal) = self.goal.as_ref().filter(|g| g.config.offset_input) {
            let at = goal.phi(obs);
            for (k, (g, a)) in condition.iter().zip(&at).enumerate() {
                let d = g - a;
                let width = goal.high[k] - goal.low[k];
                out.push(match (scaled, width > 0.0) {
                    (true, true) => 2.0 * d / width,
                    (true, false) => 0.0,
                    (false, _) => d,
                });
            }
        }
        if self.time_fraction {
            out.push(t as f32 / self.horizon.max(1) as f32);
        }
    }
}

impl GoalSpace {
    pub(super) fn phi(&self, obs: &[f32]) -> Vec<f32> {
        if self.reference.is_empty() {
            self.entries.iter().map(|&i| obs[i]).collect()
        } else {
            self.entries
                .iter()
                .zip(&self.reference)
                .map(|(&i, &r)| obs[i] - obs[r])
                .collect()
        }
    }

    pub(super) fn distance(&self, a: &[f32], b: &[f32]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| f64::from(x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// r = k·(1 − ‖φ(s') − g‖ / D − c·mean(a²)) (or the other [`GoalReward`]s),
    /// k = `reward_scale`.
    pub fn reward(&self, next_obs: &[f32], goal: &[f32], action: &[f32]) -> f32 {
        let effort =
            action.iter().map(|a| f64::from(a * a)).sum::<f64>() / action.len().max(1) as f64;
        let d = self.distance(&self.phi(next_obs), goal) / self.diameter;
        let r = match self.config.reward {
            GoalReward::Shifted => 1.0 - d,
            GoalReward::Distance => -d,
            GoalReward::Sparse => {
                if d <= REACHED_FRACTION {
                    0.0
                } else {
                    -1.0
                }
            }
        };
        (self.config.reward_scale * (r - self.config.action_cost * effort)) as f32
    }

    /// A goal uniform in the declared box.
    pub fn uniform_goal(&self, rng: &mut Rng) -> Vec<f32> {
        self.low
            .iter()
            .zip(&self.high)
            .map(|(l, h)| l + (h - l) * rng.random_range(0.0f32..1.0))
            .collect()
    }

    /// ‖a − b‖ / D: how far apart two goals are, in box diagonals.
    pub fn relative_distance(&self, a: &[f32], b: &[f32]) -> f64 {
        self.distance(a, b) / self.diameter
    }

    /// Skewed proposal weights over `candidates` (normalised to sum 1).
    pub fn proposal_weights(&self, candidates: &[Vec<f32>]) -> Vec<f64> {
        let h = self.config.bandwidth * self.diameter;
        let n = candidates.len();
        let mut w: Vec<f64> = candidates
            .iter()
            .map(|gi| {
                let density = candidates
                    .iter()
                    .map(|gj| (-self.distance(gi, gj).powi(2) / (2.0 * h * h)).exp())
                    .sum::<f64>()
                    / n as f64;
                (density + 1e-6).powf(self.config.skew)
            })
            .collect();
        let total: f64 = w.iter().sum();
        w.iter_mut().for_each(|x| *x /= total);
        w
    }
}
