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

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn reset(&mut self, task: Task) {
        (**self).reset(task)
    }
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        (**self).act(obs, action)
    }
}
