//! The off-policy schedule shared by every SAC loop (One-Demo's explorer and
//! the RL baseline): Table 1's random initial steps, minibatch size and
//! gradient steps per environment step, and the warm-up policy that takes
//! the random steps.
//!
//! The values are declared once, in SAC's own config
//! (`onedemo_sac::SacConfig::schedule`); the loops read them from there.

use crate::policy::{Policy, RandomPolicy};
use crate::task::Task;

/// When an off-policy learner collects and trains (Table 1). It has no
/// defaults of its own: Table 1's values are SAC's
/// (`onedemo_sac::SacConfig::default().schedule()`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OffPolicySchedule {
    /// Environment steps taken with uniform random actions before the
    /// learner acts (Table 1: 200).
    pub random_steps: usize,
    /// Gradient steps per environment step collected (Table 1: 1).
    pub updates_per_step: usize,
    /// Transitions per minibatch (Table 1: 64).
    pub batch_size: usize,
}

impl OffPolicySchedule {
    /// How many of the coming steps are still random, `env_steps` taken so far.
    pub fn random_steps_left(&self, env_steps: u64) -> u64 {
        (self.random_steps as u64).saturating_sub(env_steps)
    }
}

/// Uniform random actions for the first `remaining` steps, then `policy`
/// (Table 1's random initial steps). The random generator is borrowed, so
/// its state carries from episode to episode (and into checkpoints).
pub struct WarmupPolicy<'a> {
    /// The random actions.
    pub random: &'a mut RandomPolicy,
    /// The learner, after the warm-up.
    pub policy: &'a mut dyn Policy,
    /// Random steps left.
    pub remaining: u64,
}

impl Policy for WarmupPolicy<'_> {
    fn reset(&mut self, task: Task) {
        self.policy.reset(task);
    }
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        if self.remaining > 0 {
            self.remaining -= 1;
            self.random.act(obs, action);
        } else {
            self.policy.act(obs, action);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::Seeds;

    struct Zero;
    impl Policy for Zero {
        fn act(&mut self, _obs: &[f32], action: &mut [f32]) {
            action.fill(0.0);
        }
    }

    #[test]
    fn the_first_steps_are_random_then_the_policy_acts() {
        let mut random = RandomPolicy::new(Seeds::new(1).rng("r"));
        let mut zero = Zero;
        let mut w = WarmupPolicy {
            random: &mut random,
            policy: &mut zero,
            remaining: 2,
        };
        let mut a = [0.0f32; 3];
        for _ in 0..2 {
            w.act(&[], &mut a);
            assert!(a.iter().any(|x| *x != 0.0), "random step: {a:?}");
        }
        w.act(&[], &mut a);
        assert_eq!(a, [0.0; 3]);
    }

    #[test]
    fn random_steps_left_saturates() {
        let s = OffPolicySchedule {
            random_steps: 200,
            updates_per_step: 1,
            batch_size: 64,
        };
        assert_eq!(s.random_steps_left(0), 200);
        assert_eq!(s.random_steps_left(150), 50);
        assert_eq!(s.random_steps_left(10_000), 0);
    }
}
