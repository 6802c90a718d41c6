//! The behaviour trait every actor implements: experts, random, SAC's
//! explorer, the context policy π(s, z).

use crate::seed::Rng;
use crate::task::Task;
use rand::Rng as _;

/// Something that maps observations to normalised actions in [-1, 1].
pub trait Policy {
    /// Called by [`crate::rollout::rollout`] after each env reset, with the
    /// episode's task. Scripted experts read the task here (the multi-goal
    /// expert must know which goal); learned policies usually ignore it.
    fn reset(&mut self, task: Task) {
        let _ = task;
    }

    /// Writes the action for `obs` into `action` (length act_dim).
    fn act(&mut self, obs: &[f32], action: &mut [f32]);
}

/// Uniform random actions in [-1, 1]: the `random` baseline of docs/evaluation.md.
#[derive(Debug, Clone)]
pub struct RandomPolicy {
    rng: Rng,
}

impl RandomPolicy {
    /// A random policy drawing from `rng`.
    pub fn new(rng: Rng) -> Self {
        Self { rng }
    }

    /// The generator's current state (for checkpoints).
    pub fn rng(&self) -> &Rng {
        &self.rng
    }
}

impl Policy for RandomPolicy {
    fn act(&mut self, _obs: &[f32], action: &mut [f32]) {
        for a in action {
            *a = self.rng.random_range(-1.0..=1.0);
        }
    }
}

/// Plays a recorded action sequence back, one action per `act`, then zeros:
/// with the recorded reset seed and task, it re-enacts a demonstration step
/// for step (envs are bit-reproducible in their seed), so a demo file —
/// which stores observations, not simulator states — can be rendered.
#[derive(Debug, Clone)]
pub struct ReplayPolicy {
    actions: Vec<f32>,
    act_dim: usize,
    next: usize,
}

impl ReplayPolicy {
    /// Replays `actions` (row-major, `act_dim` per step).
    pub fn new(actions: Vec<f32>, act_dim: usize) -> Self {
        Self {
            actions,
            act_dim,
            next: 0,
        }
    }
}

impl Policy for ReplayPolicy {
    fn reset(&mut self, _task: Task) {
        self.next = 0;
    }

    fn act(&mut self, _obs: &[f32], action: &mut [f32]) {
        let start = self.next * self.act_dim;
        match self.actions.get(start..start + self.act_dim) {
            Some(a) if a.len() == action.len() => action.copy_from_slice(a),
            _ => action.fill(0.0),
        }
        self.next += 1;
    }
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn reset(&mut self, task: Task) {
        (**self).reset(task)
    }
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        (**self).act(obs, action)
    }
}
