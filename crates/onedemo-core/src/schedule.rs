//! The off-policy schedule shared by every SAC loop (One-Demo's explorer,
//! the RL baseline, GAIL's π): Table 1's random initial steps, minibatch
//! size and gradient steps per environment step; the warm-up policy that
//! takes the random steps, the one warm-up episode every loop collects with
//! ([`warmup_rollout`]), and the one update loop that runs the gradient
//! steps due ([`OffPolicySchedule::train`]).
//!
//! The values are declared once, in SAC's own config
//! (`onedemo_sac::SacConfig::schedule`); the loops read them from there.

use crate::env::Env;
use crate::policy::{Policy, RandomPolicy};
use crate::rollout::{Episode, RolloutError, rollout};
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

    /// The gradient steps due for `collected` new environment steps
    /// (Table 1: one per step).
    pub fn gradient_steps(&self, collected: usize) -> usize {
        collected * self.updates_per_step
    }

    /// The update half of every off-policy loop (Algorithm 1's explore
    /// step, SAC on the true reward, GAIL's π): the gradient steps due for
    /// `collected` new environment steps, each one call of `update` with
    /// the minibatch size, which samples its minibatch from its own source
    /// (B with relabelled rewards, a replay buffer, GAIL's rows) and
    /// updates. Stops at the first error; returns how many ran.
    pub fn train<E>(
        &self,
        collected: usize,
        mut update: impl FnMut(usize) -> Result<(), E>,
    ) -> Result<usize, E> {
        let steps = self.gradient_steps(collected);
        for _ in 0..steps {
            update(self.batch_size)?;
        }
        Ok(steps)
    }
}

/// One episode of `policy` from reset `seed` (and `task`), its first steps
/// uniformly random while the warm-up lasts (`env_steps` taken so far;
/// [`WarmupPolicy`]), the random actions drawn from `random`, whose state
/// carries to the next episode. Every loop that collects for SAC does it
/// this way: Algorithm 1's explorer and SAC on the true reward.
pub fn warmup_rollout(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    random: &mut RandomPolicy,
    schedule: &OffPolicySchedule,
    env_steps: u64,
    seed: u64,
    task: Option<Task>,
) -> Result<Episode, RolloutError> {
    let mut warmup = WarmupPolicy {
        random,
        policy,
        remaining: schedule.random_steps_left(env_steps),
    };
    rollout(env, &mut warmup, seed, task)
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
    fn gradient_steps_are_updates_per_step_times_the_steps_collected() {
        let s = OffPolicySchedule {
            random_steps: 0,
            updates_per_step: 3,
            batch_size: 8,
        };
        assert_eq!(s.gradient_steps(0), 0);
        assert_eq!(s.gradient_steps(200), 600);
    }

    #[test]
    fn train_runs_the_due_updates_with_the_minibatch_size_and_stops_at_an_error() {
        let s = OffPolicySchedule {
            random_steps: 0,
            updates_per_step: 2,
            batch_size: 8,
        };
        let mut sizes = vec![];
        let ran = s.train(5, |b| {
            sizes.push(b);
            Ok::<(), ()>(())
        });
        assert_eq!((ran, sizes.len()), (Ok(10), 10));
        assert!(sizes.iter().all(|b| *b == 8));
        let mut calls = 0;
        let failed = s.train(5, |_| {
            calls += 1;
            if calls == 3 { Err("third") } else { Ok(()) }
        });
        assert_eq!((failed, calls), (Err("third"), 3));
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
