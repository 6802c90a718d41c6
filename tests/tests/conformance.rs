//! One conformance suite over every registered env and backend
//! (docs/environments.md, "The contract every environment keeps").

use onedemo_core::prelude::*;
use onedemo_tests::{all_envs, make};

/// Runs `steps` seeded random actions from `seed`; returns every observation.
fn random_run(env: &mut dyn Env, seed: u64, steps: usize, action_seed: u64) -> Vec<Vec<f32>> {
    let mut policy = RandomPolicy::new(Seeds::new(action_seed).rng("conformance"));
    let act_dim = env.spec().act_dim;
    let mut out = vec![env.reset(seed, None).expect("reset")];
    let mut a = vec![0.0; act_dim];
    for _ in 0..steps {
        policy.act(out.last().expect("obs"), &mut a);
        let s = env.step(&a).expect("step");
        let done = s.terminated || s.truncated;
        out.push(s.obs);
        if done {
            break;
        }
    }
    out
}

#[test]
fn every_env_is_deterministic_across_resets() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        let first = random_run(env.as_mut(), 11, 150, 1);
        // Another episode in between must not leak into the next one.
        random_run(env.as_mut(), 12, 150, 2);
        let again = random_run(env.as_mut(), 11, 150, 1);
        assert_eq!(
            first, again,
            "{id}: same seed and actions must give bit-identical observations"
        );
        let fresh = random_run(make(&id, b).as_mut(), 11, 150, 1);
        assert_eq!(
            first, fresh,
            "{id}: a new env instance must reproduce the episode"
        );
    }
}

#[test]
fn goal_spaces_name_distinct_bounded_observation_entries() {
    for (id, b) in all_envs() {
        let spec = make(&id, b).spec().clone();
        let mut seen = spec.goal_space.clone();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), spec.goal_space.len(), "{id}: repeated entry");
        for &k in &spec.goal_space {
            assert!(k < spec.obs_dim, "{id}: goal entry {k} ≥ obs_dim");
            assert!(
                spec.obs_low[k] < spec.obs_high[k],
                "{id}: goal entry {k} is constant"
            );
        }
        // A declared goal box (issue 25: hopper's behaviour features) has one
        // non-empty interval per goal entry, inside the observation bounds.
        assert_eq!(
            spec.goal_low.len(),
            spec.goal_high.len(),
            "{id}: goal box corners"
        );
        if !spec.goal_low.is_empty() {
            assert_eq!(spec.goal_low.len(), spec.goal_space.len(), "{id}: goal box");
            for (k, &e) in spec.goal_space.iter().enumerate() {
                let (lo, hi) = (spec.goal_low[k], spec.goal_high[k]);
                assert!(
                    spec.obs_low[e] <= lo && lo < hi && hi <= spec.obs_high[e],
                    "{id}: goal box of entry {e}: [{lo}, {hi}]"
                );
            }
        }
        // A moving reference (`goal.relative`) pairs one bounded, non-goal
        // entry with each goal entry, or is absent.
        let r = &spec.goal_reference;
        assert!(
            r.is_empty() || r.len() == spec.goal_space.len(),
            "{id}: reference length"
        );
        for &k in r {
            assert!(
                k < spec.obs_dim && !spec.goal_space.contains(&k),
                "{id}: reference {k}"
            );
            assert!(
                spec.obs_low[k] < spec.obs_high[k],
                "{id}: reference {k} is constant"
            );
        }
    }
    // The one env that declares one: point-chase, agent − target.
    let chase = make("point-chase", Backend::Rapier).spec().clone();
    assert_eq!(
        (chase.goal_space, chase.goal_reference),
        (vec![0, 1], vec![4, 5])
    );
}

#[test]
fn observations_are_finite_and_within_declared_bounds() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        let spec = env.spec().clone();
        assert_eq!(spec.obs_low.len(), spec.obs_dim, "{id}");
        assert_eq!(spec.obs_high.len(), spec.obs_dim, "{id}");
        let mut expert = onedemo_envs::expert(&id).expect("expert");
        for seed in 0..8 {
            let mut runs = vec![random_run(env.as_mut(), seed, spec.horizon, seed)];
            let ep = rollout(env.as_mut(), &mut expert, seed, None).expect("expert rollout");
            runs.push(
                ep.trajectory
                    .observations()
                    .chunks(spec.obs_dim)
                    .map(<[f32]>::to_vec)
                    .collect(),
            );
            for obs in runs.iter().flatten() {
                assert_eq!(obs.len(), spec.obs_dim, "{id}");
                for (k, x) in obs.iter().enumerate() {
                    assert!(x.is_finite(), "{id}: obs[{k}] = {x}");
                    assert!(
                        (spec.obs_low[k]..=spec.obs_high[k]).contains(x),
                        "{id}: obs[{k}] = {x} outside [{}, {}]",
                        spec.obs_low[k],
                        spec.obs_high[k]
                    );
                }
            }
        }
    }
}

/// Observation dimensions that record an event neither random actions nor
/// the expert cause, per env: Sawyer Reach's finger-contact flags (7, 8)
/// exist for its shared layout with Pick, but its block is only a
/// distractor. Each such dimension is shown to move in its own test
/// (`sawyer_reach_contact_flags_can_fire` in tests/sawyer.rs).
const EVENT_DIMS: [(&str, &[usize]); 1] = [("sawyer-reach", &[7, 8])];

#[test]
fn resets_are_randomised_and_no_observation_dimension_is_constant() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        let spec = env.spec().clone();
        let starts: Vec<Vec<f32>> = (0..10)
            .map(|s| env.reset(s, None).expect("reset"))
            .collect();
        assert!(
            starts.windows(2).any(|w| w[0] != w[1]),
            "{id}: different seeds must give different initial states"
        );
        let mut all: Vec<Vec<f32>> = (0..5)
            .flat_map(|s| random_run(env.as_mut(), s, spec.horizon, s))
            .collect();
        // The expert's episodes too: some dimensions only move when the task
        // is done (Sawyer Pick's finger contacts).
        let mut expert = onedemo_envs::expert(&id).expect("expert");
        for seed in 0..2 {
            let ep = rollout(env.as_mut(), &mut expert, seed, None).expect("expert");
            all.extend(
                ep.trajectory
                    .observations()
                    .chunks(spec.obs_dim)
                    .map(<[f32]>::to_vec),
            );
        }
        // Dimensions the spec declares constant (low == high, e.g. Reacher's
        // fingertip − target z, as in Gymnasium) are exempt, and so are those
        // listed in EVENT_DIMS.
        let events = EVENT_DIMS
            .iter()
            .find(|(e, _)| *e == id)
            .map_or(&[][..], |(_, d)| *d);
        for k in (0..spec.obs_dim)
            .filter(|k| spec.obs_low[*k] < spec.obs_high[*k] && !events.contains(k))
        {
            let lo = all.iter().map(|o| o[k]).fold(f32::INFINITY, f32::min);
            let hi = all.iter().map(|o| o[k]).fold(f32::NEG_INFINITY, f32::max);
            assert!(
                hi > lo,
                "{id}: observation dimension {k} is constant ({lo})"
            );
        }
    }
}

/// Envs with a true terminal state (docs/environments.md: Hopper terminates when
/// unhealthy); every other task runs to its horizon.
const TERMINATING: [&str; 1] = ["hopper"];

#[test]
fn episodes_truncate_at_the_horizon_and_then_refuse_to_step() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        let spec = env.spec().clone();
        let mut policy = RandomPolicy::new(Seeds::new(3).rng("t"));
        let ep = rollout(env.as_mut(), &mut policy, 5, None).expect("rollout");
        let tr = &ep.trajectory;
        if TERMINATING.contains(&id.as_str()) {
            // Random actions make the hopper fall: a terminal state, before T
            // and not a truncation; the expert runs the full horizon.
            assert!(tr.terminated() && !tr.truncated(), "{id}");
            assert!(tr.len() < spec.horizon, "{id}");
            let mut expert = onedemo_envs::expert(&id).expect("expert");
            let ep = rollout(env.as_mut(), &mut expert, 5, None).expect("expert");
            assert_eq!(ep.trajectory.len(), spec.horizon, "{id}: expert falls");
            assert!(ep.trajectory.truncated() && !ep.trajectory.terminated());
        } else {
            assert_eq!(tr.len(), spec.horizon, "{id}");
            assert!(tr.truncated() && !tr.terminated(), "{id}");
        }
        let err = env
            .step(&vec![0.0; spec.act_dim])
            .expect_err("step after the end");
        assert!(matches!(err, EnvError::NotRunning { .. }), "{id}: {err}");
        let fresh = make(&id, b)
            .step(&vec![0.0; spec.act_dim])
            .expect_err("step before reset");
        assert!(
            matches!(fresh, EnvError::NotRunning { .. }),
            "{id}: {fresh}"
        );
    }
}

#[test]
fn bad_actions_are_rejected_without_changing_the_state() {
    for (id, b) in all_envs() {
        let spec = make(&id, b).spec().clone();
        let mut clean = make(&id, b);
        let mut poked = make(&id, b);
        clean.reset(21, None).expect("reset");
        poked.reset(21, None).expect("reset");
        let a = vec![0.3; spec.act_dim];
        for k in 0..50 {
            if k == 10 {
                let mut nan = a.clone();
                nan[0] = f32::NAN;
                let e = poked.step(&nan).expect_err("NaN action");
                assert!(
                    matches!(e, EnvError::NonFiniteAction { index: 0, .. }),
                    "{id}: {e}"
                );
                let inf = vec![f32::INFINITY; spec.act_dim];
                assert!(poked.step(&inf).is_err(), "{id}: infinite action accepted");
                let e = poked
                    .step(&vec![0.0; spec.act_dim + 1])
                    .expect_err("wrong size");
                assert!(matches!(e, EnvError::ActionSize { .. }), "{id}: {e}");
            }
            let x = clean.step(&a).expect("step");
            let y = poked.step(&a).expect("step");
            assert_eq!(x, y, "{id}: a rejected action changed the state (step {k})");
            if x.terminated {
                assert!(k > 10, "{id}: terminated before the bad actions");
                break;
            }
        }
    }
}

#[test]
fn out_of_range_actions_are_clipped() {
    for (id, b) in all_envs() {
        let spec = make(&id, b).spec().clone();
        let mut big = make(&id, b);
        let mut unit = make(&id, b);
        big.reset(4, None).expect("reset");
        unit.reset(4, None).expect("reset");
        for _ in 0..20 {
            let x = big.step(&vec![7.0; spec.act_dim]).expect("step");
            let y = unit.step(&vec![1.0; spec.act_dim]).expect("step");
            assert_eq!(x, y, "{id}: action 7 must act as 1");
            if x.terminated {
                break;
            }
        }
    }
}

#[test]
fn tasks_are_imposed_and_foreign_tasks_rejected() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        let n = env.spec().num_tasks;
        if n > 1 {
            for index in 0..n {
                env.reset(9, Some(Task::Goal { index }))
                    .expect("reset with task");
                assert_eq!(env.task(), Task::Goal { index }, "{id}");
            }
            let e = env
                .reset(9, Some(Task::Goal { index: n }))
                .expect_err("bad task");
            assert!(matches!(e, EnvError::BadTask { .. }), "{id}: {e}");
        } else {
            env.reset(9, Some(Task::Empty)).expect("empty task");
            assert!(env.reset(9, Some(Task::Goal { index: 0 })).is_err(), "{id}");
        }
    }
}

#[test]
fn reward_parts_sum_to_the_reward() {
    for (id, b) in all_envs() {
        let mut env = make(&id, b);
        env.reset(1, None).expect("reset");
        let s = env.step(&vec![0.5; env.spec().act_dim]).expect("step");
        let sum: f32 = s.parts.iter().map(|p| p.value).sum();
        assert!(
            (sum - s.reward).abs() <= 1e-5 * s.reward.abs().max(1.0),
            "{id}: {sum} vs {}",
            s.reward
        );
    }
}
