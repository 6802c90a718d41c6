//! One episode: T+1 observations, T actions, T rewards, and how it ended.

use crate::env::Metric;
use crate::task::Task;

/// Why a trajectory's arrays were rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// A trajectory needs at least one step.
    #[error("trajectory has no steps")]
    Empty,
    /// A size or dimension is 0.
    #[error("{what} dimension must be at least 1")]
    ZeroDimension {
        /// `observation` or `action`.
        what: &'static str,
    },
    /// Array lengths disagree with T and the dimensions.
    #[error("{what}: expected {expected} values, found {found}")]
    Length {
        /// Which array.
        what: &'static str,
        /// The length T and the dimensions imply.
        expected: usize,
        /// The actual length.
        found: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what} value {index} is {value}, not finite")]
    NonFinite {
        /// Which array.
        what: &'static str,
        /// Flat index.
        index: usize,
        /// The value.
        value: f32,
    },
    /// Both `terminated` and `truncated`, or neither, on a finished episode.
    #[error(
        "a finished trajectory is either terminated or truncated, not {terminated_truncated:?}"
    )]
    Ending {
        /// The two flags as given.
        terminated_truncated: (bool, bool),
    },
}

/// A finished episode with its arrays flattened row-major.
///
/// Variable length: Hopper episodes may terminate early. Exactly one of
/// `terminated` (a true terminal state) and `truncated` (the horizon) is set.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    obs_dim: usize,
    act_dim: usize,
    observations: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    terminated: bool,
    truncated: bool,
    task: Task,
}

/// The arrays of a trajectory before validation.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryParts {
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// (T+1) × obs_dim.
    pub observations: Vec<f32>,
    /// T × act_dim, normalised to [-1, 1].
    pub actions: Vec<f32>,
    /// T.
    pub rewards: Vec<f32>,
    /// The episode reached a true terminal state.
    pub terminated: bool,
    /// The episode hit the horizon.
    pub truncated: bool,
    /// The episode's task.
    pub task: Task,
}

impl Trajectory {
    /// Validates sizes, finiteness and the ending flags.
    pub fn new(p: TrajectoryParts) -> Result<Self, TrajectoryError> {
        if p.obs_dim == 0 {
            return Err(TrajectoryError::ZeroDimension {
                what: "observation",
            });
        }
        if p.act_dim == 0 {
            return Err(TrajectoryError::ZeroDimension { what: "action" });
        }
        let t = p.rewards.len();
        if t == 0 {
            return Err(TrajectoryError::Empty);
        }
        for (what, expected, found) in [
            ("observations", (t + 1) * p.obs_dim, p.observations.len()),
            ("actions", t * p.act_dim, p.actions.len()),
        ] {
            if expected != found {
                return Err(TrajectoryError::Length {
                    what,
                    expected,
                    found,
                });
            }
        }
        for (what, values) in [
            ("observation", &p.observations),
            ("action", &p.actions),
            ("reward", &p.rewards),
        ] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                return Err(TrajectoryError::NonFinite {
                    what,
                    index,
                    value: values[index],
                });
            }
        }
        if p.terminated == p.truncated {
            return Err(TrajectoryError::Ending {
                terminated_truncated: (p.terminated, p.truncated),
            });
        }
        Ok(Self {
            obs_dim: p.obs_dim,
            act_dim: p.act_dim,
            observations: p.observations,
            actions: p.actions,
            rewards: p.rewards,
            terminated: p.terminated,
            truncated: p.truncated,
            task: p.task,
        })
    }

    /// Number of steps T.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Always false: a trajectory has at least one step.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Observation s_k, k in 0..=T.
    pub fn obs(&self, k: usize) -> &[f32] {
        &self.observations[k * self.obs_dim..(k + 1) * self.obs_dim]
    }

    /// Action a_k, k in 0..T.
    pub fn action(&self, k: usize) -> &[f32] {
        &self.actions[k * self.act_dim..(k + 1) * self.act_dim]
    }

    /// All observations, (T+1) × obs_dim.
    pub fn observations(&self) -> &[f32] {
        &self.observations
    }

    /// All actions, T × act_dim.
    pub fn actions(&self) -> &[f32] {
        &self.actions
    }

    /// Rewards r_0..r_{T-1}.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Replaces the rewards (relabelling by the current encoder, docs/algorithm.md).
    pub fn set_rewards(&mut self, rewards: Vec<f32>) -> Result<(), TrajectoryError> {
        self.rewards = replacement(("rewards", "reward"), rewards, self.rewards.len())?;
        Ok(())
    }

    /// Replaces the actions, T × act_dim (an explorer's imitation labels,
    /// [`crate::algorithm::Explorer::imitation_buffer`]).
    pub fn set_actions(&mut self, actions: Vec<f32>) -> Result<(), TrajectoryError> {
        self.actions = replacement(("actions", "action"), actions, self.actions.len())?;
        Ok(())
    }

    /// Whether transition k (s_k → s_{k+1}) reached a true terminal state:
    /// the last one of a terminated episode (SAC does not bootstrap there).
    pub fn ends_terminally_at(&self, k: usize) -> bool {
        k + 1 == self.len() && self.terminated
    }

    /// A true terminal state ended the episode.
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    /// The horizon ended the episode.
    pub fn truncated(&self) -> bool {
        self.truncated
    }

    /// The episode's task.
    pub fn task(&self) -> Task {
        self.task
    }

    /// The episode's score under `metric`.
    pub fn score(&self, metric: Metric) -> f64 {
        // A trajectory is never empty, so the metric is always defined.
        metric.score(&self.rewards).unwrap_or(f64::NAN)
    }

    /// The arrays back, e.g. for serialisation.
    pub fn into_parts(self) -> TrajectoryParts {
        TrajectoryParts {
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            observations: self.observations,
            actions: self.actions,
            rewards: self.rewards,
            terminated: self.terminated,
            truncated: self.truncated,
            task: self.task,
        }
    }
}

/// `values` as the replacement of an array of `len` values named `names`
/// (plural, singular): the same length, every value finite.
fn replacement(
    (plural, singular): (&'static str, &'static str),
    values: Vec<f32>,
    len: usize,
) -> Result<Vec<f32>, TrajectoryError> {
    if values.len() != len {
        return Err(TrajectoryError::Length {
            what: plural,
            expected: len,
            found: values.len(),
        });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(TrajectoryError::NonFinite {
            what: singular,
            index,
            value: values[index],
        });
    }
    Ok(values)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A valid T-step trajectory whose values encode their position.
    pub(crate) fn toy(t: usize, obs_dim: usize, act_dim: usize) -> Trajectory {
        Trajectory::new(TrajectoryParts {
            obs_dim,
            act_dim,
            observations: (0..(t + 1) * obs_dim).map(|i| i as f32).collect(),
            actions: (0..t * act_dim).map(|i| (i as f32 * 0.01).sin()).collect(),
            rewards: (0..t).map(|i| -(i as f32)).collect(),
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .expect("valid toy trajectory")
    }

    #[test]
    fn accessors_and_validation() {
        let tr = toy(3, 2, 1);
        assert_eq!(tr.len(), 3);
        assert_eq!(tr.obs(3), &[6.0, 7.0]);
        assert_eq!(tr.score(Metric::FinalReward), -2.0);
        assert_eq!(tr.score(Metric::Return), -3.0);
        let mut p = tr.clone().into_parts();
        p.observations.pop();
        assert!(matches!(
            Trajectory::new(p),
            Err(TrajectoryError::Length {
                what: "observations",
                ..
            })
        ));
        let mut p = tr.clone().into_parts();
        p.actions[1] = f32::NAN;
        assert!(matches!(
            Trajectory::new(p),
            Err(TrajectoryError::NonFinite {
                what: "action",
                index: 1,
                ..
            })
        ));
        // Replacing rewards or actions keeps the same checks.
        let mut t = tr.clone();
        assert!(matches!(
            t.set_actions(vec![0.0; 2]),
            Err(TrajectoryError::Length {
                what: "actions",
                expected: 3,
                found: 2
            })
        ));
        assert!(matches!(
            t.set_rewards(vec![0.0, f32::INFINITY, 0.0]),
            Err(TrajectoryError::NonFinite {
                what: "reward",
                index: 1,
                ..
            })
        ));
        assert_eq!(t, tr, "a refused replacement changes nothing");
        t.set_actions(vec![0.5, -0.5, 0.25])
            .expect("3 finite actions");
        assert_eq!(t.actions(), &[0.5, -0.5, 0.25]);
        assert_eq!(t.observations(), tr.observations());
        let mut p = tr.into_parts();
        p.terminated = true;
        assert!(matches!(
            Trajectory::new(p),
            Err(TrajectoryError::Ending { .. })
        ));
    }
}
