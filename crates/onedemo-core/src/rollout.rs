//! The one loop in the project that calls [`Env::step`].

use crate::env::{Env, EnvError, RewardPart};
use crate::policy::Policy;
use crate::task::Task;
use crate::trajectory::{Trajectory, TrajectoryError, TrajectoryParts};

/// Why a rollout failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RolloutError {
    /// The env rejected a reset or an action (e.g. the policy produced NaN).
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The env ran past its horizon without setting `truncated`.
    #[error("env `{env}` ran past its horizon of {horizon} steps without ending the episode")]
    HorizonOverrun {
        /// Env id.
        env: String,
        /// Its declared horizon.
        horizon: usize,
    },
    /// The recorded arrays were invalid (an env broke its contract).
    #[error("env produced an invalid trajectory: {0}")]
    Trajectory(#[from] TrajectoryError),
}

/// A finished episode and the reward parts of its last step.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The recorded trajectory.
    pub trajectory: Trajectory,
    /// The named reward parts of the final step (docs/evaluation.md records them).
    pub final_parts: Vec<RewardPart>,
}

/// Resets `env` with `seed` (and `task`, if imposed), tells `policy` the
/// episode's task, and steps until `terminated` or `truncated`.
pub fn rollout(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    seed: u64,
    task: Option<Task>,
) -> Result<Episode, RolloutError> {
    rollout_observed(env, policy, seed, task, &mut |_, _| {})
}

/// [`rollout`], calling `observe(env, k)` with the env in the state of step
/// k: after the reset (k = 0) and after each step — how a video records an
/// episode (issue 30) without a second loop that steps envs. `observe` sees
/// the env read-only, so it cannot change the episode.
pub fn rollout_observed(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    seed: u64,
    task: Option<Task>,
    observe: &mut dyn FnMut(&dyn Env, usize),
) -> Result<Episode, RolloutError> {
    let spec = env.spec().clone();
    let mut obs = env.reset(seed, task)?;
    let episode_task = env.task();
    policy.reset(episode_task);
    observe(&*env, 0);

    let mut observations = Vec::with_capacity((spec.horizon + 1) * spec.obs_dim);
    let mut actions = Vec::with_capacity(spec.horizon * spec.act_dim);
    let mut rewards = Vec::with_capacity(spec.horizon);
    let mut action = vec![0.0f32; spec.act_dim];
    observations.extend_from_slice(&obs);
    loop {
        policy.act(&obs, &mut action);
        let out = env.step(&action)?;
        // Store the action as the env used it: clipped to [-1, 1], one scale
        // for demos and training data (docs/reference-code.md 5).
        actions.extend(action.iter().map(|a| a.clamp(-1.0, 1.0)));
        rewards.push(out.reward);
        observe(&*env, rewards.len());
        observations.extend_from_slice(&out.obs);
        obs = out.obs;
        if rewards.len() > spec.horizon {
            return Err(RolloutError::HorizonOverrun {
                env: spec.id,
                horizon: spec.horizon,
            });
        }
        if out.terminated || out.truncated {
            let trajectory = Trajectory::new(TrajectoryParts {
                obs_dim: spec.obs_dim,
                act_dim: spec.act_dim,
                observations,
                actions,
                rewards,
                terminated: out.terminated,
                truncated: out.truncated,
                task: episode_task,
            })?;
            return Ok(Episode {
                trajectory,
                final_parts: out.parts,
            });
        }
    }
}
