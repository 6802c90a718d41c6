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

/// Cylinder: under the rapier expert's actions, the pusher's path agrees
/// within 2 mm on both backends until the first contact moves the cylinder;
/// after that the contact models differ (rapier's rigid contact vs MuJoCo's
/// soft one), and so do the pushes — how much is printed, not asserted.
#[test]
fn cylinder_paths_agree_until_the_first_contact() {
    for seed in 0..5u64 {
        let mut rapier = make("cylinder", Backend::Rapier);
        let mut expert = onedemo_envs::expert("cylinder").expect("expert");
        let ep = rollout(rapier.as_mut(), &mut expert, seed, None).expect("rollout");
        let t = &ep.trajectory;
        let actions: Vec<Vec<f32>> = (0..t.len()).map(|k| t.action(k).to_vec()).collect();
        let a = replay(
            make("cylinder", Backend::Rapier).as_mut(),
            seed,
            None,
            &actions,
        );
        let b = replay(
            make("cylinder", Backend::Mujoco).as_mut(),
            seed,
            None,
            &actions,
        );
        let moving = |o: &Vec<f32>| o[6].abs() + o[7].abs() > 1e-6;
        let contact = a
            .iter()
            .zip(&b)
            .position(|(x, y)| moving(x) || moving(y))
            .expect("the expert pushes the cylinder");
        assert!(contact > 10, "seed {seed}: contact at step {contact}");
        let gap = max_position_gap(&a[..contact], &b[..contact]);
        assert!(
            gap < 2e-3,
            "seed {seed}: pusher paths differ by {gap} m before contact"
        );
        let c = |o: &Vec<f32>| [o[4], o[5]];
        let (ca, cb) = (c(&a[a.len() - 1]), c(&b[b.len() - 1]));
        let end_gap = ((ca[0] - cb[0]).powi(2) + (ca[1] - cb[1]).powi(2)).sqrt();
        eprintln!(
            "seed {seed}: first contact at step {contact}; pusher gap before it {gap:.2e} m; \
             cylinder end positions {end_gap:.3} m apart (open loop)"
        );
    }
}
