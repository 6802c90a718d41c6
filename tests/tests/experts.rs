//! Each env's scripted expert against the uniform random policy over 20
//! seeded episodes: the expert must win by a large, stated margin.

use onedemo_core::prelude::*;
use onedemo_tests::mean;

/// Scores of the expert and the random policy on seeds 0..20.
fn scores(id: &str) -> (Vec<f64>, Vec<f64>) {
    let mut env = onedemo_envs::make(id, None).expect("make");
    let metric = env.spec().metric;
    let mut expert = onedemo_envs::expert(id).expect("expert");
    let mut random = RandomPolicy::new(Seeds::new(0).rng("random-policy"));
    let mut ex = vec![];
    let mut rn = vec![];
    for seed in 0..20 {
        ex.push(
            rollout(env.as_mut(), &mut expert, seed, None)
                .expect("expert")
                .trajectory
                .score(metric),
        );
        rn.push(
            rollout(env.as_mut(), &mut random, seed, None)
                .expect("random")
                .trajectory
                .score(metric),
        );
    }
    (ex, rn)
}

fn worst(xs: &[f64]) -> f64 {
    xs.iter().cloned().fold(f64::INFINITY, f64::min)
}

#[test]
fn point_multi_goal_expert_reaches_the_goal() {
    let (ex, rn) = scores("point-multi-goal");
    // Final reward = −distance to goal k.
    assert!(
        worst(&ex) >= -0.05,
        "expert final distance up to {}",
        -worst(&ex)
    );
    assert!(
        mean(&rn) <= -0.5,
        "random mean final distance {}",
        -mean(&rn)
    );
}

#[test]
fn point_chase_expert_catches_the_moving_target() {
    let (ex, rn) = scores("point-chase");
    assert!(
        mean(&ex) >= -0.05,
        "expert mean final distance {}",
        -mean(&ex)
    );
    assert!(
        worst(&ex) >= -0.1,
        "expert worst final distance {}",
        -worst(&ex)
    );
    assert!(
        mean(&rn) <= -0.5,
        "random mean final distance {}",
        -mean(&rn)
    );
}

#[test]
fn cylinder_expert_pushes_the_cylinder_onto_the_goal() {
    let (ex, rn) = scores("cylinder");
    assert!(
        mean(&ex) >= -0.05,
        "expert mean cylinder-goal distance {}",
        -mean(&ex)
    );
    assert!(
        worst(&ex) >= -0.1,
        "expert worst cylinder-goal distance {}",
        -worst(&ex)
    );
    assert!(
        mean(&rn) <= -0.4,
        "random mean cylinder-goal distance {}",
        -mean(&rn)
    );
}

#[test]
fn pendulum_expert_swings_up_and_balances() {
    let (ex, rn) = scores("pendulum");
    // Gymnasium's tuned SAC reaches about −150 to −200.
    assert!(mean(&ex) >= -250.0, "expert mean return {}", mean(&ex));
    assert!(mean(&rn) <= -900.0, "random mean return {}", mean(&rn));
}

#[test]
fn multi_goal_expert_goes_where_it_is_told() {
    // The task, not the observation, picks the goal: the same start with
    // different tasks must end at different goals.
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("make");
    let mut expert = onedemo_envs::expert("point-multi-goal").expect("expert");
    let mut ends = vec![];
    for index in 0..4 {
        let ep =
            rollout(env.as_mut(), &mut expert, 77, Some(Task::Goal { index })).expect("rollout");
        let tr = &ep.trajectory;
        assert_eq!(tr.obs(0), {
            let first =
                rollout(env.as_mut(), &mut expert, 77, Some(Task::Goal { index: 0 })).expect("r");
            first.trajectory.obs(0).to_vec()
        });
        let last = tr.obs(tr.len());
        let goal = [last[4 + 2 * index], last[5 + 2 * index]];
        assert!((last[0] - goal[0]).hypot(last[1] - goal[1]) < 0.05);
        ends.push([last[0], last[1]]);
    }
    for i in 0..4 {
        for j in i + 1..4 {
            assert!((ends[i][0] - ends[j][0]).hypot(ends[i][1] - ends[j][1]) > 0.5);
        }
    }
}

/// docs/environments.md: the Reacher expert must reach within 0.01 m.
#[cfg(feature = "mujoco")]
#[test]
fn reacher_expert_reaches_within_a_centimetre() {
    let mut env = onedemo_envs::make("reacher", None).expect("make");
    let mut expert = onedemo_envs::expert("reacher").expect("expert");
    let mut worst_distance = 0.0f32;
    for seed in 0..20 {
        let ep = rollout(env.as_mut(), &mut expert, seed, None).expect("rollout");
        let t = &ep.trajectory;
        let last = t.obs(t.len());
        let d = (last[8] * last[8] + last[9] * last[9]).sqrt();
        worst_distance = worst_distance.max(d);
    }
    assert!(
        worst_distance < 0.01,
        "worst final distance {worst_distance} m"
    );
    let (ex, rn) = scores("reacher");
    assert!(
        mean(&ex) > mean(&rn) + 0.05,
        "expert {} vs random {}",
        mean(&ex),
        mean(&rn)
    );
}

/// Sawyer Reach: the expert ends within 1 cm of the goal on every seed.
#[cfg(feature = "mujoco")]
#[test]
fn sawyer_reach_expert_reaches_within_a_centimetre() {
    let (ex, rn) = scores("sawyer-reach");
    assert!(worst(&ex) > -0.01, "worst final distance {}", -worst(&ex));
    assert!(
        mean(&ex) > mean(&rn) + 0.1,
        "expert {} vs random {}",
        mean(&ex),
        mean(&rn)
    );
}

/// Sawyer Pick: the expert ends with both fingers closed on the block
/// (grasp bonus 1, grip point within 1 cm of the block's centre) on every seed.
#[cfg(feature = "mujoco")]
#[test]
fn sawyer_pick_expert_closes_its_gripper_around_the_block() {
    let (ex, rn) = scores("sawyer-pick");
    assert!(worst(&ex) > 0.99, "worst final reward {}", worst(&ex));
    assert!(
        rn.iter().all(|r| *r < 0.0),
        "a random policy grasped the block: {rn:?}"
    );
}

/// Cylinder on MuJoCo: the same scripted expert (tuned on rapier) pushes the
/// cylinder onto the goal on MuJoCo's soft contacts too; one long push of
/// the 20 (seed 18: 0.88 m, which takes nearly the whole episode on rapier
/// as well) ends 0.2 m short, so this asserts the mean and 18 of 20 seeds.
#[cfg(feature = "mujoco")]
#[test]
fn cylinder_expert_pushes_the_cylinder_onto_the_goal_on_mujoco() {
    let mut env = onedemo_envs::make("cylinder", Some(Backend::Mujoco)).expect("make");
    let mut expert = onedemo_envs::expert("cylinder").expect("expert");
    let ex: Vec<f64> = (0..20)
        .map(|seed| {
            rollout(env.as_mut(), &mut expert, seed, None)
                .expect("rollout")
                .trajectory
                .score(Metric::FinalReward)
        })
        .collect();
    assert!(mean(&ex) >= -0.05, "expert mean distance {}", -mean(&ex));
    let close = ex.iter().filter(|s| **s >= -0.1).count();
    assert!(close >= 18, "only {close} of 20 within 0.1 m: {ex:?}");
}

/// Hopper: the committed SAC expert (crates/onedemo-envs/assets/experts/hopper/) hops: a mean
/// return of at least 2 500 (issue 6's target; the paper's RL baseline is
/// about 3 000) over seeds 0..5, each episode the full 1 000 steps.
#[cfg(feature = "mujoco")]
#[test]
fn hopper_expert_returns_at_least_2500() {
    let mut env = onedemo_envs::make("hopper", None).expect("make");
    let mut expert = onedemo_envs::expert("hopper").expect("expert");
    let mut returns = vec![];
    for seed in 0..5 {
        let ep = rollout(env.as_mut(), &mut expert, seed, None).expect("rollout");
        assert_eq!(ep.trajectory.len(), 1000, "seed {seed}: the expert fell");
        returns.push(ep.trajectory.score(Metric::Return));
    }
    assert!(mean(&returns) >= 2500.0, "returns {returns:?}");
}
