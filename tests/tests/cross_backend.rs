//! The point tasks on rapier and on MuJoCo under identical actions give
//! close trajectories (issue 6, item 6). Only with `--features mujoco`.
#![cfg(feature = "mujoco")]

use onedemo_core::prelude::*;
use onedemo_tests::make;

/// Replays `actions` from a reset with `seed`; returns the observations.
fn replay(env: &mut dyn Env, seed: u64, task: Option<Task>, actions: &[Vec<f32>]) -> Vec<Vec<f32>> {
    let mut obs = vec![env.reset(seed, task).expect("reset")];
    for a in actions {
        obs.push(env.step(a).expect("step").obs);
    }
    obs
}

fn max_position_gap(a: &[Vec<f32>], b: &[Vec<f32>]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2)).sqrt())
        .fold(0.0, f32::max)
}

#[test]
fn expert_actions_give_the_same_path_on_both_backends() {
    for id in ["point-multi-goal", "point-chase"] {
        for seed in 0..5u64 {
            let mut rapier = make(id, Backend::Rapier);
            let mut expert = onedemo_envs::expert(id).expect("expert");
            let ep = rollout(rapier.as_mut(), &mut expert, seed, None).expect("rollout");
            let t = &ep.trajectory;
            let actions: Vec<Vec<f32>> = (0..t.len()).map(|k| t.action(k).to_vec()).collect();
            let task = Some(t.task());
            let a = replay(make(id, Backend::Rapier).as_mut(), seed, task, &actions);
            let b = replay(make(id, Backend::Mujoco).as_mut(), seed, task, &actions);
            let gap = max_position_gap(&a, &b);
            // 200 steps (2 s) of the expert, never touching a wall.
            assert!(gap < 2e-3, "{id} seed {seed}: positions differ by {gap} m");
        }
    }
}

#[test]
fn random_actions_stay_close_for_half_a_second() {
    let mut rng = Seeds::new(3).rng("actions");
    let mut policy = RandomPolicy::new(rng.clone());
    let actions: Vec<Vec<f32>> = (0..50)
        .map(|_| {
            let mut a = vec![0.0; 2];
            policy.act(&[], &mut a);
            a
        })
        .collect();
    let _ = &mut rng;
    for seed in 0..5u64 {
        let a = replay(
            make("point-multi-goal", Backend::Rapier).as_mut(),
            seed,
            None,
            &actions,
        );
        let b = replay(
            make("point-multi-goal", Backend::Mujoco).as_mut(),
            seed,
            None,
            &actions,
        );
        let gap = max_position_gap(&a, &b);
        assert!(gap < 2e-3, "seed {seed}: positions differ by {gap} m");
    }
}
