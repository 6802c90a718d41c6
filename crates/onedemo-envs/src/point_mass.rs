//! What the point tasks share: the agent (a 1 kg point mass pushed by 10·a N
//! per axis), the arena [-1, 1]², and the PD controller their experts use.

use onedemo_core::env::{Backend, EnvError, EnvSpec, Metric, RewardPart, StepOutcome};

pub use crate::scene::{
    AGENT_DAMPING, AGENT_MASS, AGENT_RADIUS, ARENA_HALF, DT, FORCE_GAIN, VEL_BOUND,
};

/// The force for a clipped, normalised action.
pub(crate) fn force(action: &[f32]) -> [f32; 2] {
    [FORCE_GAIN * action[0], FORCE_GAIN * action[1]]
}

/// Observation bounds for `[x, y, vx, vy]` blocks and position pairs.
pub(crate) fn bounds(layout: &[Dim]) -> (Vec<f32>, Vec<f32>) {
    layout
        .iter()
        .map(|d| match d {
            Dim::Pos => (-ARENA_HALF, ARENA_HALF),
            Dim::Vel => (-VEL_BOUND, VEL_BOUND),
            Dim::Diff => (-2.0 * ARENA_HALF, 2.0 * ARENA_HALF),
        })
        .unzip()
}

/// The kind of an observation entry, for [`bounds`].
#[derive(Debug, Clone, Copy)]
pub(crate) enum Dim {
    /// A coordinate inside the arena.
    Pos,
    /// A velocity.
    Vel,
    /// A difference of two coordinates.
    Diff,
}

/// A point uniform in the square [-half, half]² (x drawn first, then y).
pub(crate) fn uniform_point(rng: &mut onedemo_core::seed::Rng, half: f64) -> [f32; 2] {
    let x = onedemo_core::seed::uniform(rng, -half, half) as f32;
    let y = onedemo_core::seed::uniform(rng, -half, half) as f32;
    [x, y]
}

/// ‖a − b‖.
pub(crate) fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Errors with [`EnvError::Diverged`] if the observation is not finite.
pub(crate) fn check_finite(spec: &EnvSpec, step: usize, obs: &[f32]) -> Result<(), EnvError> {
    match obs.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(EnvError::Diverged {
            env: spec.id.clone(),
            step,
            what: format!("observation entry {i} is {}", obs[i]),
        }),
    }
}

/// PD control of the point mass toward `target` with a desired velocity:
/// a = clip((ω²·(target − p) + 2ω·(v_des − v)) · m / F), a critically damped
/// second-order response of natural frequency ω.
pub(crate) fn pd_action(
    pos: [f32; 2],
    vel: [f32; 2],
    target: [f32; 2],
    target_vel: [f32; 2],
    omega: f32,
) -> [f32; 2] {
    let mut a = [0.0; 2];
    for k in 0..2 {
        let acc = omega * omega * (target[k] - pos[k]) + 2.0 * omega * (target_vel[k] - vel[k]);
        a[k] = (acc * AGENT_MASS / FORCE_GAIN).clamp(-1.0, 1.0);
    }
    a
}

/// The spec of a point task on rapier: dt = 0.01, actions 2, final-reward
/// metric, observation bounds from the layout.
pub(crate) fn point_spec(id: &str, layout: &[Dim], horizon: usize, num_tasks: usize) -> EnvSpec {
    let (obs_low, obs_high) = bounds(layout);
    EnvSpec {
        id: id.into(),
        version: 1,
        backend: Backend::Rapier,
        obs_dim: layout.len(),
        act_dim: 2,
        horizon,
        dt: 0.01,
        metric: Metric::FinalReward,
        num_tasks,
        obs_low,
        obs_high,
        // The agent's position (every point task's obs 0, 1); tasks with
        // an object override it.
        goal_space: vec![0, 1],
        goal_reference: vec![],
        task_entries: vec![],
        goal_low: vec![],
        goal_high: vec![],
        forward_velocity: None,
    }
}

/// The outcome of a point-task step whose reward is −`distance` (one part,
/// `distance`); the point tasks never terminate.
pub(crate) fn distance_outcome(obs: Vec<f32>, distance: f32, truncated: bool) -> StepOutcome {
    StepOutcome {
        obs,
        reward: -distance,
        terminated: false,
        truncated,
        parts: vec![RewardPart {
            name: "distance",
            value: -distance,
        }],
    }
}

/// A scripted explorer for the point-mass tasks (a diagnostic alternative to
/// SAC, never an expert): each episode it draws a target uniformly in
/// [-0.9, 0.9]² and drives there with the PD controller, then holds. It knows
/// nothing of goals or tasks; it only covers "go somewhere and stop" evenly.
#[derive(Debug, Clone)]
pub struct RandomTargetExplorer {
    /// The target stream (one draw per episode).
    pub rng: onedemo_core::seed::Rng,
    target: [f32; 2],
}

impl RandomTargetExplorer {
    /// An explorer drawing its targets from `rng`.
    pub fn new(rng: onedemo_core::seed::Rng) -> Self {
        Self {
            rng,
            target: [0.0; 2],
        }
    }
}

impl onedemo_core::policy::Policy for RandomTargetExplorer {
    fn reset(&mut self, _task: onedemo_core::task::Task) {
        self.target = uniform_point(&mut self.rng, 0.9);
    }

    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let a = pd_action(
            [obs[0], obs[1]],
            [obs[2], obs[3]],
            self.target,
            [0.0, 0.0],
            8.0,
        );
        action.copy_from_slice(&a);
    }
}
