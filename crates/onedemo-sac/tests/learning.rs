//! SAC validated by learning (thresholds, not "it ran"), each test on both
//! engines (`sac.engine = "burn" | "fused"`).

use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::prelude::*;
use onedemo_sac::{Engine, RlTrainer, Sac, SacConfig, Temperature};

/// Runs the test function `$name(engine)` as `$name::burn` and `$name::fused`.
macro_rules! on_both_engines {
    ($name:ident) => {
        mod $name {
            #[test]
            fn burn() {
                super::$name(onedemo_sac::Engine::Burn)
            }
            #[test]
            fn fused() {
                super::$name(onedemo_sac::Engine::Fused)
            }
        }
    };
}

/// Evaluation seeds, apart from the training streams and the demos (≥ 1000).
fn eval_seeds() -> Vec<u64> {
    (500..510).collect()
}

on_both_engines!(pendulum_reaches_minus_250_within_20k_steps);
fn pendulum_reaches_minus_250_within_20k_steps(engine: Engine) {
    let mut env = onedemo_envs::make("pendulum", None).expect("env");
    let spec = env.spec().clone();
    let seeds = Seeds::new(0);
    let sac = Sac::new(
        spec.obs_dim,
        spec.act_dim,
        SacConfig {
            gamma: 0.99,
            engine,
            ..SacConfig::default()
        },
        &seeds,
    );
    let mut trainer = RlTrainer::new(sac, seeds);
    let mut best = f64::NEG_INFINITY;
    while trainer.env_steps() < 20_000 {
        trainer.episode(env.as_mut()).expect("episode");
        if trainer.env_steps() >= 8_000 && trainer.env_steps().is_multiple_of(2_000) {
            let score = trainer.evaluate(env.as_mut(), &eval_seeds()).expect("eval");
            eprintln!(
                "{} steps: mean deterministic return {score:.1}",
                trainer.env_steps()
            );
            best = best.max(score);
            if best >= -200.0 {
                break;
            }
        }
    }
    assert!(best >= -250.0, "best evaluation return {best}");
}

/// Trains SAC's critic on 20 terminated 10-step trajectories whose only
/// reward, `terminal_reward`, sits on the last transition; returns the mean
/// Q1 at the terminal (s, a) and whether a sampled batch ever held it.
fn critic_after_training(terminal_reward: f32, engine: Engine) -> (f32, bool) {
    let mut buffer = TrajectoryBuffer::new(10_000);
    let mut rng = Seeds::new(3).rng("data");
    for _ in 0..20 {
        let t = 10;
        let tr = Trajectory::new(TrajectoryParts {
            obs_dim: 2,
            act_dim: 1,
            observations: (0..(t + 1) * 2)
                .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
                .collect(),
            actions: (0..t)
                .map(|_| onedemo_core::seed::uniform(&mut rng, -1.0, 1.0) as f32)
                .collect(),
            rewards: vec![0.0; t],
            terminated: true,
            truncated: false,
            task: Task::Empty,
        })
        .expect("valid");
        let id = buffer.push(tr).expect("push");
        buffer
            .set_terminal_reward(id, terminal_reward)
            .expect("relabel");
    }
    let seeds = Seeds::new(1);
    // A negligible fixed α isolates the reward path from the entropy bonus.
    let config = SacConfig {
        lr: 1e-3,
        temperature: Temperature::Fixed { alpha: 1e-6 },
        engine,
        ..SacConfig::default()
    };
    let mut sac = Sac::new(2, 1, config, &seeds);
    let mut batch_rng = seeds.rng("replay");
    let mut saw_reward = false;
    for _ in 0..1000 {
        let batch = buffer
            .sample_transitions(64, &mut batch_rng)
            .expect("batch");
        saw_reward |= terminal_reward != 0.0 && batch.rewards.contains(&terminal_reward);
        sac.update(&batch);
    }
    let mut obs = vec![];
    let mut act = vec![];
    for (_, tr) in buffer.iter() {
        obs.extend_from_slice(tr.obs(tr.len() - 1));
        act.extend_from_slice(tr.action(tr.len() - 1));
    }
    let q = sac.q_values(&obs, &act);
    (q.iter().sum::<f32>() / q.len() as f32, saw_reward)
}

on_both_engines!(a_reward_only_on_the_last_transition_reaches_the_critic);
fn a_reward_only_on_the_last_transition_reaches_the_critic(engine: Engine) {
    // Regression test for docs/reference-code.md item 1: the authors' code dropped
    // the terminal transition, so SAC saw only zeros.
    let (q_with, saw) = critic_after_training(10.0, engine);
    let (q_without, _) = critic_after_training(0.0, engine);
    eprintln!("Q at terminal steps: {q_with:.2} with the reward, {q_without:.2} without");
    assert!(saw, "the terminal reward never reached a sampled batch");
    assert!(q_with > 5.0, "critic ignores the terminal reward: {q_with}");
    assert!(q_without.abs() < 1.0, "{q_without}");
}

on_both_engines!(resuming_continues_exactly_as_if_uninterrupted);
fn resuming_continues_exactly_as_if_uninterrupted(engine: Engine) {
    let mut env = onedemo_envs::make("pendulum", None).expect("env");
    let spec = env.spec().clone();
    let config = SacConfig {
        buffer_capacity: 600,
        engine,
        ..SacConfig::default()
    };
    let fresh = || {
        RlTrainer::new(
            Sac::new(spec.obs_dim, spec.act_dim, config.clone(), &Seeds::new(9)),
            Seeds::new(9),
        )
    };
    // N = 6 episodes (1 200 steps; the buffer wraps, so eviction is covered).
    let mut straight = fresh();
    for _ in 0..6 {
        straight.episode(env.as_mut()).expect("episode");
    }
    let mut first = fresh();
    for _ in 0..3 {
        first.episode(env.as_mut()).expect("episode");
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let ckpt = dir.path().join("checkpoint");
    first.save(&ckpt).expect("save");
    first.save(&ckpt).expect("overwrite");
    drop(first);
    let mut resumed = RlTrainer::load(&ckpt).expect("load");
    for _ in 0..3 {
        resumed.episode(env.as_mut()).expect("episode");
    }
    assert_eq!(resumed.env_steps(), straight.env_steps());
    let probe = [0.3f32, -0.9, 1.5];
    assert_eq!(
        resumed.sac.act(&probe, true),
        straight.sac.act(&probe, true),
        "policies differ"
    );
    assert_eq!(
        resumed.sac.act(&probe, false),
        straight.sac.act(&probe, false),
        "noise streams differ"
    );
    assert_eq!(
        resumed.sac.alpha().to_bits(),
        straight.sac.alpha().to_bits()
    );
    let seeds = eval_seeds();
    assert_eq!(
        resumed
            .evaluate(env.as_mut(), &seeds)
            .expect("eval")
            .to_bits(),
        straight
            .evaluate(env.as_mut(), &seeds)
            .expect("eval")
            .to_bits()
    );
    // A damaged checkpoint is a typed error.
    std::fs::write(ckpt.join("trainer.json"), "{").expect("corrupt");
    assert!(RlTrainer::load(&ckpt).is_err());
}

on_both_engines!(point_multi_goal_with_the_true_reward_reaches_the_goal);
fn point_multi_goal_with_the_true_reward_reaches_the_goal(engine: Engine) {
    // The goal index is hidden from the observation, so SAC on the true
    // reward is trained and evaluated on one fixed task (goal 0).
    let mut env = onedemo_envs::make("point-multi-goal", None).expect("env");
    let spec = env.spec().clone();
    let seeds = Seeds::new(4);
    // The paper's Table 1 settings, unchanged.
    let config = SacConfig {
        engine,
        ..SacConfig::default()
    };
    let sac = Sac::new(spec.obs_dim, spec.act_dim, config, &seeds);
    let task = Some(Task::Goal { index: 0 });
    let mut trainer = RlTrainer::new(sac, seeds).with_task(task);
    let mut best = f64::NEG_INFINITY;
    while trainer.env_steps() < 30_000 {
        trainer.episode(env.as_mut()).expect("episode");
        if trainer.env_steps() >= 6_000 && trainer.env_steps().is_multiple_of(2_000) {
            let score = trainer.evaluate(env.as_mut(), &eval_seeds()).expect("eval");
            eprintln!(
                "{} steps: mean final distance {:.3}",
                trainer.env_steps(),
                -score
            );
            best = best.max(score);
            if best >= -0.05 {
                break;
            }
        }
    }
    assert!(best >= -0.1, "best mean final distance {}", -best);
}

// The exported plain-numbers policy acts exactly like the SAC actor's
// deterministic action (up to f32 summation order), on a network that has
// been trained a little so no parameter is at its initial value.
on_both_engines!(the_exported_policy_matches_the_deterministic_actor);
fn the_exported_policy_matches_the_deterministic_actor(engine: Engine) {
    let seeds = Seeds::new(3);
    let config = SacConfig {
        random_steps: 50,
        engine,
        ..SacConfig::default()
    };
    let mut env = onedemo_envs::make("pendulum", None).expect("env");
    let sac = Sac::new(3, 1, config, &seeds);
    let mut trainer = RlTrainer::new(sac, seeds);
    trainer.episode(env.as_mut()).expect("episode");
    let policy = trainer.sac.export_policy("test".into());
    policy.validate().expect("valid");
    assert_eq!((policy.input(), policy.output()), (3, 1));
    assert_eq!(policy.layers.len(), 4, "3 hidden layers and the mean");
    let mut max_err = 0.0f32;
    for k in 0..50 {
        let t = k as f32 * 0.37;
        let obs = [t.cos(), t.sin(), 8.0 * (t * 1.7).sin()];
        let a = trainer.sac.act(&obs, true);
        let b = policy.action(&obs);
        max_err = max_err.max((a[0] - b[0]).abs());
    }
    assert!(max_err < 1e-5, "max |Δa| = {max_err}");
}
