//! What the run tests share: a run that takes seconds, and the parts of a
//! record that do not depend on wall time.
#![allow(dead_code)]

use onedemo_train::config::TrainConfig;
use onedemo_train::run::{EvalRecord, Run};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, train};

/// A run of 4 iterations at tiny sizes, evaluated and checkpointed every 2.
pub fn tiny(seed: u64) -> TrainConfig {
    TrainConfig::default()
        .with_overrides(&[
            format!("seed={seed}"),
            "iterations=4".into(),
            "eval_every=2".into(),
            "checkpoint_every=2".into(),
            "loop.trajectories_per_iteration=2".into(),
            "loop.imitation_steps=3".into(),
            "sac.batch_size=16".into(),
            "sac.hidden=16".into(),
            "sac.layers=2".into(),
            "encoder.hidden=16".into(),
            "encoder.latent=4".into(),
            "policy.hidden=16".into(),
            "baselines.bc_steps=5".into(),
            "loop.normalisation=\"divide_by_mean\"".into(),
        ])
        .expect("tiny config")
}

/// The parts of a record that must not depend on wall time.
#[allow(clippy::type_complexity)]
pub fn learned(r: &EvalRecord) -> (usize, u64, f64, f64, f64, Vec<f64>, f64, f64, String) {
    (
        r.iteration,
        r.env_steps,
        r.one_demo,
        r.no_encoder,
        r.hindsight,
        r.per_demo.clone(),
        r.imitation_loss,
        r.reward_mean,
        format!("{:?}", r.diagnostics),
    )
}

/// `config` trained from scratch into `dir`.
pub fn train_fresh(config: TrainConfig, dir: &std::path::Path) -> Run {
    train(
        &RunDir::new(dir),
        Start::Fresh(Box::new(config)),
        &mut |_: &Run, _| {},
    )
    .expect("train")
}

/// `config` trained for 2 iterations into `dir`, then resumed there to 4.
pub fn stopped_at_2_resumed_to_4(mut config: TrainConfig, dir: &std::path::Path) -> Run {
    config.iterations = 2;
    train_fresh(config, dir);
    train(
        &RunDir::new(dir),
        Start::Resume { total: Some(4) },
        &mut |_: &Run, _| {},
    )
    .expect("resume")
}
